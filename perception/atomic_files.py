"""Files written so that an interruption loses nothing: the content goes to a temporary
file beside the target (``NAME.tmp-PID``, which resumable jobs sweep up) and is renamed
onto it only when complete, so a reader sees the old file or the new one, never half."""

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "write_text_atomically"]


@contextmanager
def atomic_path(path: str | Path, durable: bool = False, suffix: str = "") -> Iterator[Path]:
    """A temporary path to write `path`'s new content to; renamed onto `path` when the
    block ends, removed when it raises. `durable`: flushed to disk before the rename.
    `suffix` ends the temporary name, for writers that choose the format by it (ffmpeg)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f"{path.name}.tmp-{os.getpid()}{suffix}")
    try:
        yield temporary
        if durable:
            with temporary.open("rb+") as handle:
                os.fsync(handle.fileno())
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def write_text_atomically(path: str | Path, text: str, durable: bool = False) -> None:
    """`text` (UTF-8) as the whole content of `path`."""
    with atomic_path(path, durable) as temporary:
        temporary.write_text(text, encoding="utf-8")
