"""Reading and writing PDDL through unified-planning, with errors that name the file.

Every reader returns a `unified_planning.model.Problem`; every failure to read is an
`InputError` whose message names the file (or says that the text was generated) and,
where the parser reports one, the line and column.

PDDL is case-insensitive and unified-planning lower-cases what it reads, so the names
in a parsed problem (objects, actions, predicates) are lower case.
"""

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from unified_planning.io import PDDLReader, PDDLWriter
from unified_planning.model import Problem
from unified_planning.shortcuts import get_environment

from perception.errors import InputError

__all__ = [
    "DOMAINS_DIR",
    "PddlText",
    "domain_names",
    "problem_text",
    "domain_name",
    "read_domain",
    "read_domain_text",
    "read_problem",
    "read_problem_from_parts",
    "read_problem_text",
    "resolve_domain",
    "write_pddl",
]

DOMAINS_DIR = Path(__file__).resolve().parents[2] / "domains"


def domain_names() -> tuple[str, ...]:
    """Names of the domains shipped in `DOMAINS_DIR`, e.g. ``("push-planning", ...)``."""
    return tuple(sorted(path.stem for path in DOMAINS_DIR.glob("*.pddl")))


def resolve_domain(name_or_path: str | Path) -> Path:
    """A path as given if it exists, else the shipped domain of that name
    (``"push-planning"`` -> ``domains/push-planning.pddl``); a path that does not exist
    otherwise is returned unchanged, so that reading it reports it as missing."""
    path = Path(name_or_path)
    if path.exists():
        return path
    shipped = DOMAINS_DIR / f"{path.name}.pddl"
    if path.parent == Path(".") and path.suffix == "" and shipped.is_file():
        return shipped
    return path


@dataclass(frozen=True)
class PddlText:
    """PDDL source text and where it came from (a path, or a description such as
    ``"generated problem"``), used in error messages."""

    text: str
    origin: str

    @classmethod
    def from_file(cls, path: str | Path, what: str) -> "PddlText":
        """Read `path`; `what` ("domain", "problem") is used in the error message."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8-sig")
        except FileNotFoundError:
            shipped = ", ".join(domain_names()) if what == "domain" else ""
            hint = f" or the name of a shipped domain ({shipped})" if shipped else ""
            raise InputError(
                f"{path}: PDDL {what} file not found. Give the path of an existing .pddl "
                f"file{hint}; relative paths are taken from the current directory, "
                f"{Path.cwd()}."
            ) from None
        except IsADirectoryError:
            raise InputError(
                f"{path}: is a directory, expected a PDDL {what} file. Name the .pddl file "
                f"itself, e.g. {path / 'domain.pddl'}."
            ) from None
        except (OSError, UnicodeDecodeError) as error:
            raise InputError(
                f"{path}: cannot read the PDDL {what} file ({error}). It must be a readable "
                "UTF-8 text file."
            ) from None
        return cls(text=text, origin=str(path))


def _reader() -> PDDLReader:
    return PDDLReader(get_environment())


def _location(error: Exception) -> str:
    """'line L, column C: ' for pyparsing errors, '' for others (whose message already
    carries the location when unified-planning knows it)."""
    line = getattr(error, "lineno", None)
    column = getattr(error, "col", None)
    if isinstance(line, int) and isinstance(column, int):
        return f"line {line}, column {column}: "
    return ""


def _describe(error: Exception) -> str:
    message = getattr(error, "msg", None) if _location(error) else None
    text = str(message or error).strip() or type(error).__name__
    return " ".join(text.split())


def _parse(domain: PddlText, problem: PddlText | None) -> Problem:
    reader = _reader()
    try:
        parsed = reader.parse_problem_string(domain.text, None)
    except Exception as error:  # the reader raises pyparsing, SyntaxError, UP and KeyErrors
        raise InputError(
            f"{domain.origin}: not a valid PDDL domain: {_location(error)}{_describe(error)}. "
            "Check the parentheses, the :requirements, and that every type and predicate "
            "an action uses is declared."
        ) from None
    if problem is None:
        return parsed
    try:
        return reader.parse_problem_string(domain.text, problem.text)
    except Exception as error:
        raise InputError(
            f"{problem.origin}: not a valid PDDL problem for the domain in {domain.origin}: "
            f"{_location(error)}{_describe(error)}. Check the parentheses and that every "
            "object, predicate and type the problem names is declared (objects in "
            ":objects or as domain :constants)."
        ) from None


def read_domain(domain_path: str | Path) -> Problem:
    """The domain alone, as a problem without objects, initial state or goal."""
    return _parse(PddlText.from_file(domain_path, "domain"), None)


def read_problem(domain_path: str | Path, problem_path: str | Path) -> Problem:
    """A domain file and a problem file, as unified-planning reads them."""
    domain = PddlText.from_file(domain_path, "domain")
    problem = PddlText.from_file(problem_path, "problem")
    return _parse(domain, problem)


def read_domain_text(domain: PddlText) -> Problem:
    """A domain given as text, as a problem without objects, initial state or goal."""
    return _parse(domain, None)


def read_problem_text(domain: PddlText, problem: PddlText) -> Problem:
    """A domain and a problem given as text."""
    return _parse(domain, problem)


def domain_name(parsed: Problem) -> str:
    """The name a problem file gives in ``(:domain NAME)`` for the domain `parsed`."""
    name = parsed.name
    return name[: -len("_domain")] if name.endswith("_domain") else name


def problem_text(
    domain_name: str,
    goal: str,
    objects: Mapping[str, str],
    init: Iterable[str],
    name: str = "task",
) -> str:
    """A PDDL problem from its parts.

    goal: a PDDL goal expression, e.g. ``"(on-side large_box small_box right)"``.
    objects: object name -> type name, e.g. ``{"large_box": "movable", "table": "item"}``.
    init: ground facts, e.g. ``["(free small_box behind)", "(supp table small_box)"]``.
    """
    by_type: dict[str, list[str]] = {}
    for object_name, type_name in objects.items():
        by_type.setdefault(type_name, []).append(object_name)
    object_lines = "\n".join(
        f"    {' '.join(names)} - {type_name}" for type_name, names in by_type.items()
    )
    init_lines = "\n".join(f"    {fact.strip()}" for fact in init)
    return (
        f"(define (problem {name})\n"
        f"  (:domain {domain_name})\n"
        f"  (:objects\n{object_lines}\n  )\n"
        f"  (:init\n{init_lines}\n  )\n"
        f"  (:goal {goal.strip()})\n"
        ")\n"
    )


def read_problem_from_parts(
    domain: str | Path | PddlText,
    goal: str,
    objects: Mapping[str, str],
    init: Iterable[str],
    name: str = "task",
) -> Problem:
    """A problem from a domain (a path or `PddlText`), a goal expression, typed objects
    and initial facts: how a scenario's ``task.goal`` is planned against the facts
    grounded from its scene. See `problem_text` for the form of each part."""
    if not isinstance(domain, PddlText):
        domain = PddlText.from_file(domain, "domain")
    text = problem_text(domain_name(_parse(domain, None)), goal, objects, init, name=name)
    origin = f"problem generated from goal {goal.strip()!r} and {len(objects)} objects"
    return _parse(domain, PddlText(text=text, origin=origin))


def write_pddl(problem: Problem) -> tuple[str, str]:
    """(domain text, problem text) as unified-planning's PDDLWriter writes them; reading
    them back gives an equivalent problem (names may be renamed to valid PDDL names)."""
    writer = PDDLWriter(problem)
    return writer.get_domain(), writer.get_problem()
