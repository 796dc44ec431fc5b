"""Turning pydantic validation errors into messages a person can act on."""

import types
import typing

from pydantic import BaseModel, ValidationError

from perception.errors import InputError
from planner.scenario.yaml_source import KeyPath, YamlSource

_EXPECTED = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "int_from_float": "an integer",
    "string_type": "a string",
    "bool_type": "true or false",
    "list_type": "a list",
    "dict_type": "a mapping of keys to values",
    "model_type": "a mapping of keys to values",
    "model_attributes_type": "a mapping of keys to values",
    "finite_number": "a finite number",
}


def _model_at(model: type[BaseModel], path: KeyPath) -> type[BaseModel] | None:
    """The pydantic model class that validates the mapping at `path`, if any."""
    current: object = model
    for part in path:
        if isinstance(part, int):
            continue
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return None
        field = current.model_fields.get(part)
        if field is None:
            return None
        current = _unwrap(field.annotation)
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _unwrap(annotation: object) -> object:
    """list[X] -> X, X | None -> X, Annotated[X, ...] -> X."""
    while True:
        origin = typing.get_origin(annotation)
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if origin is typing.Annotated or origin in (list, typing.Union, types.UnionType):
            annotation = args[0]
        else:
            return annotation


def _describe_one(error: dict, model: type[BaseModel]) -> tuple[KeyPath, str]:
    path: KeyPath = tuple(error["loc"])
    kind, found, context = error["type"], error.get("input"), error.get("ctx") or {}
    if kind == "missing":
        owner = _model_at(model, path[:-1])
        return path[:-1], f"missing required key {path[-1]!r}" + (
            f" (keys here: {', '.join(owner.model_fields)})" if owner else "")
    if kind == "extra_forbidden":
        owner = _model_at(model, path[:-1])
        allowed = f"; expected one of: {', '.join(owner.model_fields)}" if owner else ""
        return path, f"unknown key {path[-1]!r}{allowed}"
    shown = f"{found!r}" if not isinstance(found, dict) else "a mapping"
    if kind == "literal_error":
        return path, f"found {shown}, expected one of {context.get('expected')}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        bound = {"greater_than": "> ", "greater_than_equal": ">= ", "less_than": "< ",
                 "less_than_equal": "<= "}[kind]
        value = next(iter(context.values()))
        return path, f"found {shown}, expected a number {bound}{value}"
    if kind in ("too_short", "too_long"):
        low, high = context.get("min_length"), context.get("max_length")
        return path, f"found {shown}, expected a list of {low}" + (
            f" to {high}" if high not in (None, low) else "") + " items"
    if kind == "string_pattern_mismatch":
        return path, (f"found {shown}, expected a name of letters, digits, '_' and '-' that "
                      "starts with a letter (it is used in PDDL)")
    if kind in _EXPECTED:
        return path, f"found {shown} ({type(found).__name__}), expected {_EXPECTED[kind]}"
    return path, f"found {shown}: {error['msg']}"


def describe_validation_error(
    error: ValidationError, source: YamlSource, model: type[BaseModel]
) -> InputError:
    """One paragraph: the first problem with file, line and key path, then a count of others."""
    problems = [_describe_one(item, model) for item in error.errors()]
    path, message = problems[0]
    first = source.error(path, message)
    if len(problems) == 1:
        return first
    others = "; ".join(
        f"{source.error(p, m)}".split(": ", 1)[1] for p, m in problems[1:4]
    )
    more = f" (and {len(problems) - 4} more)" if len(problems) > 4 else ""
    return InputError(f"{first}\n  also: {others}{more}")
