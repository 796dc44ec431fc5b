"""The symbolic state of a scene (docs/DESIGN.md §2), and whether a scene shows an action's effects.

    state = ground_scene(scene, domain, support=estimate)
    state.pddl_facts()      # ["(free small_box left)", "(on-side sponge small_box right)", ...]
    check_effects(GroundAction("make-side-free", ("sponge", "small_box", "right")),
                  domain, predicted_scene).holds

Geometry (seen from the robot: front -x, behind +x, left +y, right -y):

- ``region(o, s)``: the rectangle adjacent to o's axis-aligned footprint on side s,
  `region_depth_m` deep, as wide as the footprint plus `region_margin_m` at each end.
- ``on-side(t, o, s)``: t's footprint centre lies in region(o, s) and t's footprint does not
  overlap o's.
- ``occupies(c, o, s)``: c's footprint intersects region(o, s) (so on-side implies it).
- ``free(o, s)``: no other object's footprint intersects region(o, s).
- ``supp(a, b)``: P(SUPP(a, b)) >= `support_threshold`; the table is the item ``table``.
- ``hand-free(h)`` for every hand not listed as busy.

Footprints are shrunk by `contact_tolerance_m` before overlap tests, so objects that touch
(or interpenetrate by perception noise) do not count as overlapping. `margin_m` makes the
checks conservative, as the refinement wants of a state it will rely on: on-side needs the
centre `margin_m` inside the region, and free and occupies test the region grown by
`margin_m` (a side is free only with that much clearance).

Only predicates the domain declares are grounded; objects are typed as both shipped domains
expect (scene objects ``movable``, ``table - item``, hands ``hand``). PDDL names are the
scene names in lower case (the scenario loader rejects names equal up to case).
"""

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import shapely
from shapely.geometry import Polygon

from perception.errors import InputError
from perception.scene import TABLE, Scene, SceneObject
from perception.support import SupportEstimate
from perception.support_graph import SupportGraph
from planner.pddl.atoms import Atom, format_atom
from planner.pddl.domain import Domain
from planner.pddl.symbolic import GroundAction

__all__ = ["DEFAULT_GROUNDING", "SIDES", "EffectCheck", "GroundingConfig", "HiddenState",
           "SymbolicState",
           "check_effects", "ground_scene", "is_free", "occupies", "on_side", "side_region",
           "support_probabilities"]

SIDES = ("front", "behind", "left", "right")
"""The domain constants, seen from the robot."""


@dataclass(frozen=True)
class GroundingConfig:
    """Parameters of the geometric predicates (docs/DESIGN.md §2)."""

    region_depth_m: float = 0.25
    region_margin_m: float = 0.05
    """How far region(o, s) extends past o's footprint at each end."""
    support_threshold: float = 0.5
    """supp(a, b) holds when P(SUPP(a, b)) >= this."""
    contact_tolerance_m: float = 0.002
    """Footprints are shrunk by this before overlap and intersection tests."""
    margin_m: float = 0.0
    """Safety margin of the conservative checks (see the module docstring); 0 for the state."""
    hands: tuple[str, ...] = ("left_hand", "right_hand")

    def __post_init__(self) -> None:
        for name in ("region_depth_m", "region_margin_m", "contact_tolerance_m", "margin_m"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0 or (name == "region_depth_m" and value == 0):
                raise InputError(f"GroundingConfig.{name}: found {value}, expected a finite "
                                 f"number {'> 0' if name == 'region_depth_m' else '>= 0'} (m)")
        if not 0.0 < self.support_threshold <= 1.0:
            raise InputError(f"GroundingConfig.support_threshold: found "
                             f"{self.support_threshold}, expected a probability in (0, 1]")

    def with_margin(self, margin_m: float) -> "GroundingConfig":
        return GroundingConfig(self.region_depth_m, self.region_margin_m, self.support_threshold,
                               self.contact_tolerance_m, margin_m, self.hands)


DEFAULT_GROUNDING = GroundingConfig()


def _check_side(side: str) -> None:
    if side not in SIDES:
        raise InputError(f"unknown side {side!r}; sides: {', '.join(SIDES)}")


def _region_of_bounds(bounds: tuple[float, float, float, float], side: str,
                      config: GroundingConfig) -> Polygon:
    minx, miny, maxx, maxy = bounds
    depth, end = config.region_depth_m, config.region_margin_m
    if side == "front":
        return shapely.box(minx - depth, miny - end, minx, maxy + end)
    if side == "behind":
        return shapely.box(maxx, miny - end, maxx + depth, maxy + end)
    if side == "left":
        return shapely.box(minx - end, maxy, maxx + end, maxy + depth)
    return shapely.box(minx - end, miny - depth, maxx + end, miny)


def side_region(obj: SceneObject, side: str, config: GroundingConfig = DEFAULT_GROUNDING
                ) -> Polygon:
    """region(o, s): the rectangle next to o's axis-aligned footprint on side s."""
    _check_side(side)
    return _region_of_bounds(obj.footprint().bounds, side, config)


class _Geometry:
    """Footprints, their cores and the regions of one object, computed once."""

    def __init__(self, obj: SceneObject, config: GroundingConfig) -> None:
        self.name = obj.name
        footprint = obj.footprint()
        core = footprint.buffer(-config.contact_tolerance_m)
        self.core = footprint if core.is_empty else core
        self.centre = footprint.centroid
        bounds = footprint.bounds
        self.regions = {side: _region_of_bounds(bounds, side, config) for side in SIDES}
        if config.margin_m > 0:  # the regions are rectangles: grown and shrunk as such
            self.inner = {side: _grown(region, -config.margin_m)
                          for side, region in self.regions.items()}
            self.outer = {side: _grown(region, config.margin_m)
                          for side, region in self.regions.items()}
        else:
            self.inner = self.outer = self.regions


def _grown(rectangle: Polygon, margin_m: float) -> Polygon:
    """An axis-aligned `rectangle` grown by `margin_m` on every side (shrunk if negative;
    empty once nothing is left): its mitred buffer, without the buffer's cost."""
    minx, miny, maxx, maxy = rectangle.bounds
    minx, miny, maxx, maxy = minx - margin_m, miny - margin_m, maxx + margin_m, maxy + margin_m
    if minx >= maxx or miny >= maxy:
        return Polygon()
    return shapely.box(minx, miny, maxx, maxy)


def _geometry(obj: SceneObject, config: GroundingConfig) -> _Geometry:
    """`_Geometry(obj, config)`, kept with the (frozen) object: refinement grounds the same
    predicted objects several times."""
    cache = obj.__dict__.get("_grounding_geometry")
    if cache is None:
        cache = {}
        object.__setattr__(obj, "_grounding_geometry", cache)
    if config not in cache:
        cache[config] = _Geometry(obj, config)
    return cache[config]


def _on_side(t: _Geometry, o: _Geometry, side: str) -> bool:
    region = o.inner[side]
    if t.name == o.name or region.is_empty or not region.covers(t.centre):
        return False
    return not t.core.intersects(o.core)


def _occupies(c: _Geometry, o: _Geometry, side: str) -> bool:
    return c.name != o.name and c.core.intersects(o.outer[side])


def on_side(target: SceneObject, obj: SceneObject, side: str,
            config: GroundingConfig = DEFAULT_GROUNDING) -> bool:
    """on-side(t, o, s): t's footprint centre in region(o, s), footprints not overlapping."""
    _check_side(side)
    return _on_side(_geometry(target, config), _geometry(obj, config), side)


def occupies(other: SceneObject, obj: SceneObject, side: str,
             config: GroundingConfig = DEFAULT_GROUNDING) -> bool:
    """occupies(c, o, s): c's footprint intersects region(o, s) (grown by the margin)."""
    _check_side(side)
    return _occupies(_geometry(other, config), _geometry(obj, config), side)


def is_free(scene: Scene, obj: SceneObject, side: str,
            config: GroundingConfig = DEFAULT_GROUNDING) -> bool:
    """free(o, s): no other object of the scene occupies region(o, s)."""
    _check_side(side)
    o = _geometry(obj, config)
    return not any(_occupies(_geometry(other, config), o, side) for other in scene.objects)


def support_probabilities(support: SupportEstimate | SupportGraph | Mapping | None
                          ) -> dict[tuple[str, str], float]:
    """(supporter, supported) -> P(SUPP) from an estimate, a graph or a ready mapping."""
    if support is None:
        return {}
    if isinstance(support, SupportEstimate):
        support = support.graph()
    if isinstance(support, SupportGraph):
        return {(e.supporter, e.supported): float(e.probability) for e in support.edges}
    return {tuple(pair): float(p) for pair, p in support.items()}


@dataclass(frozen=True)
class SymbolicState:
    """Typed objects and true facts of a grounded scene (closed world)."""

    objects: Mapping[str, str]
    """PDDL object name -> type, table first, then scene objects, then hands."""
    facts: frozenset[Atom]
    scene_names: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    """PDDL name -> scene name (they differ only in case)."""

    def holds(self, atom: Atom) -> bool:
        return atom in self.facts

    def pddl_facts(self) -> list[str]:
        return sorted(format_atom(atom) for atom in self.facts)

    def facts_of(self, predicate: str) -> list[Atom]:
        return sorted(atom for atom in self.facts if atom[0] == predicate)


def _typed_objects(scene: Scene, config: GroundingConfig) -> dict[str, str]:
    objects = {TABLE: "item"}
    objects.update({obj.name.lower(): "movable" for obj in scene.objects})
    objects.update({hand.lower(): "hand" for hand in config.hands})
    return objects


def _geometric_facts(scene: Scene, predicates: Mapping[str, int],
                     config: GroundingConfig) -> set[Atom]:
    facts: set[Atom] = set()
    geometry = [_geometry(obj, config) for obj in scene.objects]
    for o in geometry:
        o_name = o.name.lower()
        for side in SIDES:
            occupied = False
            for c in geometry:
                if c.name == o.name:
                    continue
                c_name = c.name.lower()
                if _occupies(c, o, side):
                    occupied = True
                    if "occupies" in predicates:
                        facts.add(("occupies", c_name, o_name, side))
                    # on-side implies occupies: t's centre lies in its footprint's core
                    if "on-side" in predicates and _on_side(c, o, side):
                        facts.add(("on-side", c_name, o_name, side))
            if "free" in predicates and not occupied:
                facts.add(("free", o_name, side))
    return facts


OBSTRUCTS = "obstructs"
"""push-planning's learned fact (`planner.refinement.obstruction`): never grounded from a scene."""
OBSERVABLE_PREDICATES = frozenset({"on-side", "occupies", "free", "supp"})
"""Predicates grounded from geometry and support; `supp` only between scene items."""


def observable(atom: Atom, config: GroundingConfig = DEFAULT_GROUNDING) -> bool:
    """Whether the camera can show `atom` (supp by a hand cannot be seen)."""
    hands = {hand.lower() for hand in config.hands}
    return atom[0] in OBSERVABLE_PREDICATES and not (atom[0] == "supp" and atom[1] in hands)


@dataclass(frozen=True)
class HiddenState:
    """What the camera cannot show: facts such as `(pushed a)`, `(lifted a)` and
    `(supp right_hand a)`, and the hands that hold or secure something."""

    facts: frozenset[Atom] = frozenset()
    busy_hands: frozenset[str] = frozenset()

    def after(self, domain: Domain, action: GroundAction,
              config: GroundingConfig = DEFAULT_GROUNDING) -> "HiddenState":
        """The hidden state once `action`'s unobservable effects took place."""
        operator = domain.operator(action)
        facts = set(self.facts)
        busy = set(self.busy_hands)
        for atom in operator.delete - operator.add:
            if atom[0] == "hand-free":
                busy.add(atom[1])
            elif not observable(atom, config):
                facts.discard(atom)
        for atom in operator.add:
            if atom[0] == "hand-free":
                busy.discard(atom[1])
            elif not observable(atom, config):
                facts.add(atom)
        return HiddenState(frozenset(facts), frozenset(busy))

    def without(self, predicate: str, *args: str) -> "HiddenState":
        """Forgets the facts of `predicate` whose first arguments are `args`."""
        kept = {a for a in self.facts if not (a[0] == predicate and a[1:1 + len(args)] == args)}
        return HiddenState(frozenset(kept), self.busy_hands)

    def freeing(self, hand: str) -> "HiddenState":
        return HiddenState(self.facts, self.busy_hands - {hand})


NOTHING_HIDDEN = HiddenState()


def ground_scene(
    scene: Scene,
    domain: Domain | Mapping[str, int],
    support: SupportEstimate | SupportGraph | Mapping | None = None,
    config: GroundingConfig = DEFAULT_GROUNDING,
    busy_hands: Iterable[str] = (),
    extra_facts: Iterable[Atom] = (),
    hidden: HiddenState = NOTHING_HIDDEN,
) -> SymbolicState:
    """The symbolic state of `scene` for the predicates `domain` declares.

    support: P(SUPP) for `supp` facts (ignored when the domain has no `supp`).
    busy_hands: hands that hold or secure something (no `hand-free`).
    extra_facts: facts the scene cannot show, e.g. `(pushed box)` after a push.
    hidden: more of both (what executed actions did that the camera cannot see).
    """
    busy_hands = (*busy_hands, *hidden.busy_hands)
    extra_facts = (*extra_facts, *hidden.facts)
    predicates = domain.predicates if isinstance(domain, Domain) else domain
    facts = _geometric_facts(scene, predicates, config)
    if "supp" in predicates:
        known = {TABLE, *(obj.name for obj in scene.objects)}
        for (supporter, supported), p in support_probabilities(support).items():
            if p >= config.support_threshold and supporter in known and supported in known:
                facts.add(("supp", supporter.lower(), supported.lower()))
    if "hand-free" in predicates:
        busy = {hand.lower() for hand in busy_hands}
        facts |= {("hand-free", hand.lower()) for hand in config.hands if hand.lower() not in busy}
    facts |= {tuple(a.lower() for a in atom) for atom in extra_facts}
    names = {obj.name.lower(): obj.name for obj in scene.objects}
    objects = _typed_objects(scene, config)
    # what the camera cannot see but the hidden facts name (held or handed-over objects)
    # stays an object of the problem: a goal or a hand-over may name it; the domain's
    # constants (the sides an `obstructs` fact names) are no objects
    constants = domain.constants if isinstance(domain, Domain) else {}
    for atom in hidden.facts:
        for arg in atom[1:]:
            if arg.lower() not in constants:
                objects.setdefault(arg.lower(), "movable")
    return SymbolicState(MappingProxyType(objects), frozenset(facts), MappingProxyType(names))


@dataclass(frozen=True)
class EffectCheck:
    """Whether a scene shows the symbolic effects of an action."""

    action: GroundAction
    missing_adds: tuple[Atom, ...]
    """Add effects that do not hold."""
    surviving_deletes: tuple[Atom, ...]
    """Delete effects (not also added) that still hold."""
    deciding: bool = False
    """Whether the deletes decide: an action without observable add effects
    (push-out-of-side) is achieved when its observable deletes hold no more."""

    @property
    def adds_hold(self) -> bool:
        return not self.missing_adds

    @property
    def achieved(self) -> bool:
        """The effects that decide whether the action did its job hold: its observable
        adds, or, where it has none, its observable deletes."""
        return self.adds_hold and not (self.deciding and self.surviving_deletes)

    @property
    def holds(self) -> bool:
        return not self.missing_adds and not self.surviving_deletes

    def describe(self) -> str:
        if self.holds:
            return f"the effects of {self.action} hold"
        parts = [f"{format_atom(a)} does not hold" for a in self.missing_adds]
        parts += [f"{format_atom(a)} still holds" for a in self.surviving_deletes]
        return "; ".join(parts)


def check_effects(
    action: GroundAction,
    domain: Domain,
    scene: Scene,
    support: SupportEstimate | SupportGraph | Mapping | None = None,
    config: GroundingConfig = DEFAULT_GROUNDING,
    state: SymbolicState | None = None,
) -> EffectCheck:
    """Grounds `scene` (unless `state` is given) and compares it with `action`'s effects.

    Only predicates the scene can show are checked (those the grounding produces);
    effects on others (`pushed`, `lifted`, `hand-free`) are taken as given.
    """
    operator = domain.operator(action)
    if state is None:
        state = ground_scene(scene, domain, support, config)
    observable = {"on-side", "occupies", "free"} | ({"supp"} if support is not None else set())
    adds = sorted(a for a in operator.add if a[0] in observable and a not in state.facts)
    deletes = sorted(a for a in operator.delete - operator.add
                     if a[0] in observable and a in state.facts)
    deciding = not any(a[0] in observable for a in operator.add)
    return EffectCheck(operator.action, tuple(adds), tuple(deletes), deciding)
