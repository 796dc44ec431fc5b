"""The one atomic writer: the old content or the new, never half, and no leftovers."""

import pytest

from perception.atomic_files import atomic_path, write_text_atomically


def test_the_new_content_replaces_the_old_only_when_complete(tmp_path) -> None:
    path = tmp_path / "deep" / "file.txt"
    write_text_atomically(path, "old")
    with pytest.raises(RuntimeError), atomic_path(path) as temporary:
        temporary.write_text("half")
        raise RuntimeError("interrupted")
    assert path.read_text() == "old"
    write_text_atomically(path, "new", durable=True)
    assert path.read_text() == "new"
    assert sorted(p.name for p in path.parent.iterdir()) == ["file.txt"]
