"""`stacktamp datagen push --ray-address`: the same shards as local workers, resumable."""

import sys
from pathlib import Path

import pytest

from planner.cli import main
from prediction.push.shards import DatasetSpec, generate, shard_path

SPEC = DatasetSpec(seed=3, scenes=2, pushes_per_scene=2, scenes_per_shard=1)
ARGS = ["datagen", "push", "--scenes", "2", "--pushes-per-scene", "2", "--scenes-per-shard",
        "1", "--seed", "3", "--quiet"]


@pytest.mark.long  # about a minute: `make test-long` (CI stays under 15 min)
def test_ray_tasks_write_the_local_shards_and_resume(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    local, cluster = tmp_path / "local", tmp_path / "ray"
    generate(local, SPEC)
    assert main([*ARGS, "--out", str(cluster), "--ray-address", "local"]) == 0
    kept = shard_path(cluster, 0).stat().st_mtime_ns
    shard_path(cluster, 1).unlink()
    assert main([*ARGS, "--out", str(cluster), "--ray-address", "local"]) == 0
    assert shard_path(cluster, 0).stat().st_mtime_ns == kept
    for shard in range(SPEC.n_shards):
        assert shard_path(cluster, shard).read_bytes() == shard_path(local, shard).read_bytes()


def test_missing_ray_names_the_extra(tmp_path: Path, capsys: pytest.CaptureFixture,
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    assert main([*ARGS, "--out", str(tmp_path / "out"), "--ray-address", "auto"]) == 2
    assert "pip install 'stacktamp[ray]'" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("address", "message"), [
    ("127.0.0.1:1", "cannot reach 127.0.0.1:1"),
    ("ray://127.0.0.1:1", "cannot reach 127.0.0.1:1"),
    ("head-node", "expected auto, local, HOST:PORT or ray://HOST:PORT"),
])
def test_bad_address_exits_2_at_once(tmp_path: Path, capsys: pytest.CaptureFixture,
                                     address: str, message: str) -> None:
    pytest.importorskip("ray")
    assert main([*ARGS, "--out", str(tmp_path / "out"), "--ray-address", address]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
