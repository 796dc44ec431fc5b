"""A scenario's `task.goal` checked against its domain and scene, with errors that name the
field: the formula's atoms first (predicate, arity, objects), then unified-planning's reading."""

from pathlib import Path

from perception.errors import InputError
from perception.scene import TABLE, Scene
from planner.abstraction.grounding import DEFAULT_GROUNDING
from planner.pddl.atoms import format_atom, formula_atoms
from planner.pddl.domain import Domain
from planner.pddl.progression import task_problem
from planner.scenario.yaml_source import YamlSource

__all__ = ["check_goal"]


def check_goal(goal: str, domain_path: Path, scene: Scene, source: YamlSource,
               sides: tuple[str, ...], hands: tuple[str, ...]) -> None:
    """Raises the error naming `task.goal` when the goal is no formula, names a predicate
    the domain lacks or with the wrong arity, or an object that is neither the table, a
    scene object nor one of `sides` and `hands`; then unified-planning must read it."""
    key = ("task", "goal")
    try:
        atoms = formula_atoms(goal)
    except ValueError as error:
        raise source.error(key, f"found {goal!r}: {error}; expected a PDDL goal formula such "
                           "as (on-side large_box small_box right)") from None
    try:
        domain = Domain.from_file(domain_path)
    except InputError as error:
        raise source.error(("task", "domain"), f"cannot read PDDL domain {domain_path}: "
                           f"{error}") from None
    predicates = domain.predicates
    known = {name.lower() for name in scene.names} | {TABLE, *sides, *hands}
    for atom in atoms:
        name, arguments = atom[0], atom[1:]
        if predicates and name not in predicates:
            raise source.error(key, f"found predicate {name!r} in {format_atom(atom)}, which "
                               f"domain {domain_path.name} does not declare; expected one "
                               f"of: {', '.join(sorted(predicates))}")
        if predicates and len(arguments) != predicates[name]:
            raise source.error(key, f"found {format_atom(atom)} with {len(arguments)} "
                               f"arguments; expected {predicates[name]} for {name!r}")
        for argument in arguments:
            if not argument.startswith("?") and argument not in known:
                raise source.error(
                    key, f"found unknown object {argument!r} in {format_atom(atom)}; expected "
                    f"one of the scene's objects ({', '.join([TABLE, *scene.names])}) or a "
                    f"side ({', '.join(sides)})",
                )
    objects = {TABLE: "item", **{n.lower(): "movable" for n in scene.names},
               **{hand.lower(): "hand" for hand in DEFAULT_GROUNDING.hands}}
    try:
        task_problem(domain, objects, goal)  # what unified-planning makes of it
    except InputError as error:
        raise source.error(key, f"found {goal!r}, which the domain {domain_path.name} does "
                           f"not accept: {error}") from None
