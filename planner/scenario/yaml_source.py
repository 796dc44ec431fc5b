"""Reading YAML with the line of every key, so errors can point into the file."""

from dataclasses import dataclass
from pathlib import Path

import yaml

from perception.errors import InputError

KeyPath = tuple[str | int, ...]

MAX_DEPTH = 32
"""Deepest nesting of lists and mappings read; a scenario needs 4 (the composer recurses)."""


def format_key_path(path: KeyPath) -> str:
    """('objects', 2, 'size') -> 'objects[2].size'."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


@dataclass(frozen=True)
class YamlSource:
    """A parsed YAML document and the 1-based line where each key path starts."""

    path: Path
    data: object
    lines: dict[KeyPath, int]

    def line_of(self, key_path: KeyPath) -> int | None:
        """Line of the deepest known prefix of `key_path`."""
        for end in range(len(key_path), -1, -1):
            if key_path[:end] in self.lines:
                return self.lines[key_path[:end]]
        return None

    def error(self, key_path: KeyPath, message: str) -> InputError:
        """An InputError that names the file, the line and the key path."""
        line = self.line_of(key_path)
        where = f"{self.path}:{line}" if line else str(self.path)
        return InputError(f"{where}: {format_key_path(key_path)}: {message}")


def _index_lines(node: yaml.Node, prefix: KeyPath, lines: dict[KeyPath, int]) -> None:
    lines.setdefault(prefix, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = (*prefix, key_node.value)
            lines[key] = key_node.start_mark.line + 1
            _index_lines(value_node, key, lines)
            lines[key] = key_node.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            _index_lines(item, (*prefix, index), lines)


@dataclass
class _Open:
    """A list or mapping open in the event stream, and where in it the next node goes."""

    mapping: bool
    index: int = 0
    key: str | int = "?"
    wants_key: bool = True

    def done(self, scalar: object) -> None:
        """A child node ended (`scalar`: its value, if it was one)."""
        if not self.mapping:
            self.index += 1
        elif self.wants_key:
            self.key, self.wants_key = scalar if isinstance(scalar, str) else "?", False
        else:
            self.wants_key = True


def _event_path(stack: list[_Open]) -> KeyPath:
    """Key path of the node that starts next (a mapping's key: the mapping's path)."""
    parts = [frame.key if frame.mapping else frame.index for frame in stack]
    if stack and stack[-1].mapping and stack[-1].wants_key:
        parts.pop()
    return tuple(parts)


def _check_plain(text: str, path: Path) -> None:
    """Refuses anchors, aliases and deep nesting, from the event stream (which does not recurse):
    an alias may refer to itself (`&a [*a]`) or grow a document exponentially."""
    stack: list[_Open] = []
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        mark = event.start_mark
        where = f"{path}:{mark.line + 1}: {format_key_path(_event_path(stack))}"
        plain = "expected plain YAML without anchors and aliases (write the value out)"
        if isinstance(event, yaml.AliasEvent):
            raise InputError(f"{where}: found the alias *{event.anchor}; {plain}")
        if getattr(event, "anchor", None) is not None:
            raise InputError(f"{where}: found the anchor &{event.anchor}; {plain}")
        if isinstance(event, yaml.CollectionStartEvent):
            if len(stack) >= MAX_DEPTH:
                raise InputError(f"{where}: found lists or mappings nested more than "
                                 f"{MAX_DEPTH} deep; expected a scenario's few levels")
            stack.append(_Open(mapping=isinstance(event, yaml.MappingStartEvent)))
        elif isinstance(event, yaml.CollectionEndEvent):
            stack.pop()
            if stack:
                stack[-1].done(None)
        elif isinstance(event, yaml.ScalarEvent) and stack:
            stack[-1].done(event.value)


def read_yaml(path: Path) -> YamlSource:
    """Parses a YAML file; a missing file or a syntax error is an InputError with its line."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a directory, expected a scenario YAML file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read the file ({error})") from None
    try:
        _check_plain(text, path)
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = " ".join(str(part) for part in (error.context, error.problem) if part)
        raise InputError(f"{where}: YAML syntax error: {problem}") from None
    except yaml.YAMLError as error:
        raise InputError(f"{path}: YAML error: {error}") from None
    lines: dict[KeyPath, int] = {}
    if node is not None:
        _index_lines(node, (), lines)
    return YamlSource(path=path, data=data, lines=lines)
