"""Bag prediction: tasks, data generation and resume, keypoint graphs, APM ⊙ PPM,
the mixed-horizon schedule, a tiny training run, and bad input."""

import dataclasses
from pathlib import Path

import h5py
import numpy as np
import pytest
import torch

from perception.errors import InputError
from planner.cli import main
from prediction.bag import shards
from prediction.bag.data import graphs_at, load_trajectories, split_of, targets_at
from prediction.bag.episodes import EPISODES
from prediction.bag.graphs import keypoint_connections, keypoints
from prediction.bag.model import BagGNN, BagModelConfig
from prediction.bag.predictors import BagModels, combine, mixed_schedule, rollout
from prediction.bag.record import KEYPOINT_RADIUS_M
from prediction.bag.shards import BagDatasetSpec, generate, read_task, task_path
from prediction.bag.tasks import TASK_BY_ID, TASKS, parse_tasks
from prediction.bag.training import BagTrainConfig, train

# 0.8 s trajectories (9 frames) so that the whole module runs in seconds.
SHORT = dataclasses.replace(EPISODES, duration_s=0.8, frames=9, settle_s=0.1, drop_s=0.2,
                            motion_time_s=(0.5, 0.7))
SPEC = BagDatasetSpec(seed=3, trajectories=3, task_ids=(1, 9), per_part=1, episodes=SHORT)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("bag")
    assert generate(folder, SPEC) == 6
    return folder


def test_task_table_matches_appendix_b() -> None:
    assert len(TASKS) == 20
    assert [t.action for t in TASKS[:10]] == ["push"] * 2 + ["circle"] * 4 + ["open"] * 2 \
        + ["lift"] * 2
    assert all(t.stiffness == "soft" for t in TASKS[:10])
    assert all(t.stiffness == "stiff" for t in TASKS[10:])
    assert TASK_BY_ID[5].right == "released" and TASK_BY_ID[3].right == "fixed"
    assert [t.task_id for t in parse_tasks("lift")] == [9, 10, 19, 20]
    assert [t.task_id for t in parse_tasks("3,1-2")] == [1, 2, 3]


@pytest.mark.parametrize("text", ["banana", "0", "21", "1-99"])
def test_unknown_task_is_input_error(text: str) -> None:
    with pytest.raises(InputError, match="--tasks"):
        parse_tasks(text)


def test_cli_unknown_task_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["datagen", "bag", "--out", str(tmp_path), "--tasks", "banana"]) == 2
    assert "unknown task 'banana'" in capsys.readouterr().err


def test_generated_file_is_valid_hdf5(dataset: Path) -> None:
    assert not list(dataset.glob("*.parts")) and not list(dataset.glob("*.tmp-*"))
    with h5py.File(task_path(dataset, TASK_BY_ID[1]), "r") as file:
        assert file.attrs["task"] == "01-push-soft-inside-right-fixed"
        assert file["posCloth"].shape == (3, 9, 241, 3)
        assert file["posRigid"].shape == (3, 9, 10, 4)
        assert file["posEffector"].shape == (3, 9, 1, 4)
        assert file["graspidx_l"].shape == (3, 9, 20)
        for key in ("clothmaterial_bend", "ballinside", "numRigid", "graspnum_l", "graspnum_r",
                    "circletype", "sampleflag", "towardsflag", "initSpeedEffector"):
            assert key in file
        assert np.all(file["stable"][()])
        assert np.all(file["ballinside"][()] == 1)
        assert np.all(file["graspnum_l"][()] == 3) and np.all(file["graspnum_r"][()] == 3)
        assert np.all(np.isfinite(file["posCloth"][()]))
    lift = read_task(task_path(dataset, TASK_BY_ID[9]))
    assert np.all(lift["graspnum_r"] == 0) and np.all(lift["graspidx_r"] == -1)
    assert np.all(lift["clothmaterial_bend"] == np.float32(0.1))


def test_resume_after_interruption_gives_the_same_data(dataset: Path, tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    spec = dataclasses.replace(SPEC, task_ids=(1,))
    original = shards.write_part
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(args)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return original(*args, **kwargs)

    monkeypatch.setattr(shards, "write_part", interrupted)
    with pytest.raises(KeyboardInterrupt):
        generate(tmp_path, spec)
    monkeypatch.setattr(shards, "write_part", original)
    parts = tmp_path / "task-01.parts"
    assert sorted(p.name for p in parts.iterdir()) == ["part-00000.h5"]
    (parts / "part-00001.h5.tmp-123").write_bytes(b"half-written")
    assert shards.pending(tmp_path, spec) == [(TASK_BY_ID[1], 1), (TASK_BY_ID[1], 2)]
    assert generate(tmp_path, spec) == 2  # only the missing parts
    resumed, reference = read_task(task_path(tmp_path, TASK_BY_ID[1])), \
        read_task(task_path(dataset, TASK_BY_ID[1]))
    for key, value in reference.items():
        np.testing.assert_array_equal(resumed[key], value, err_msg=key)
    with pytest.raises(InputError, match="other parameters"):
        generate(tmp_path, dataclasses.replace(spec, seed=4))


def test_split_is_80_10_10() -> None:
    names = split_of(20, 0)
    assert [int(np.sum(names == s)) for s in ("train", "val", "test")] == [16, 2, 2]
    assert list(split_of(20, 0)) == list(names)


def test_keypoint_graph_counts_flags_and_features(dataset: Path) -> None:
    points = keypoints()
    assert len(points) == len(set(points)) == 21
    connected = keypoint_connections()
    assert np.array_equal(connected, connected.T) and not connected.diagonal().any()
    trajectories = {t.task.task_id: t for t in load_trajectories(dataset)}
    push, lift = trajectories[1], trajectories[9]
    frames = np.array([2, 2])
    graphs = graphs_at([push, lift], frames, 1)
    n_rigid = int(read_task(task_path(dataset, TASK_BY_ID[1]))["numRigid"][push.index])
    n_push = 21 + n_rigid + 1  # keypoints, spheres, effector
    assert graphs.vertex_counts.tolist() == [n_push, lift.position_m.shape[1]]
    assert int(graphs.edge_mask[0].sum()) == n_push * (n_push - 1)
    x = graphs.x[0, :n_push]
    # Radii: keypoints 1e-5, spheres and effector their own radius.
    assert torch.allclose(x[:21, 3], torch.full((21,), KEYPOINT_RADIUS_M))
    assert torch.all(x[21:, 3] > 0.01)
    # Fixed flags: both handle tops held in a push task, the effector, nothing else.
    assert x[:6, 4].tolist() == [1.0] * 6 and x[-1, 4] == 1.0
    assert torch.all(x[6:-1, 4] == 0)
    # Lifting: the right handle is released.
    assert graphs.x[1, :6, 4].tolist() == [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    # Action frame: origin at the target (effector) position at the step's start.
    expected = push.position_m[2] - push.target_m[2]
    assert torch.allclose(x[:, :3], torch.from_numpy(expected).float(), atol=1e-6)
    # Edge i → j: t_j − t_i and the connection flag (keypoint pairs only).
    edge = graphs.edge_attr[0]
    assert torch.allclose(edge[3, 7, :3], x[7, :3] - x[3, :3], atol=1e-6)
    assert torch.equal(edge[:21, :21, 3].bool(), torch.from_numpy(connected.copy()))
    assert torch.all(edge[21:, :, 3] == 0) and torch.all(edge[:, 21:, 3] == 0)
    # Global: the target's displacement over the step and its radius.
    shift = push.target_m[3] - push.target_m[2]
    assert torch.allclose(graphs.u[0, :3], torch.from_numpy(shift).float(), atol=1e-6)
    assert graphs.u[0, 3] == pytest.approx(push.target_radius_m)
    assert graphs.u[1, 3] == pytest.approx(KEYPOINT_RADIUS_M)
    after = targets_at([push, lift], frames, 1)
    assert after.shape == (2, graphs.x.shape[1], 3)


def test_apm_masking_leaves_inactive_vertices_exactly_unchanged(dataset: Path) -> None:
    trajectories = load_trajectories(dataset)[:3]
    graphs = graphs_at(trajectories, np.array([0, 3, 5]), 1)
    torch.manual_seed(0)
    ppm = BagGNN(BagModelConfig("ppm", 1))
    apm = BagGNN(BagModelConfig("apm", 1))
    ppm.eval()
    apm.eval()
    # An APM that calls every third vertex active.
    probability = (torch.arange(graphs.mask.numel()).reshape(graphs.mask.shape) % 3 == 0)
    apm.active_probability = lambda _graphs: probability.float()
    models = BagModels(ppm={1: ppm}, apm={1: apm})
    one = models.step(graphs, 1, two_stage=False)
    two = models.step(graphs, 1, two_stage=True)
    active = probability
    assert not torch.equal(one[~active], graphs.position[~active])  # the PPM moves them
    assert torch.equal(two[~active], graphs.position[~active])
    assert torch.equal(two[active], one[active])
    position = torch.rand(4, 3)
    moved = position + 1.0
    mask = torch.tensor([True, False, True, False])
    assert torch.equal(combine(position, moved, mask)[~mask], position[~mask])


@pytest.mark.parametrize(("t", "expected"), [
    (0, []), (1, [1]), (4, [1, 1, 1, 1]), (5, [5]), (7, [5, 1, 1]), (23, [5] * 4 + [1] * 3),
    (60, [5] * 12), (64, [5] * 12 + [1] * 4)])
def test_mixed_horizon_schedule(t: int, expected: list[int]) -> None:
    schedule = mixed_schedule(t)
    assert schedule == expected
    assert sum(schedule) == t


class _ConstantVelocity(torch.nn.Module):
    """A fake module: every vertex moves +h cm in z per step; all active."""

    def __init__(self, horizon: int, log: list[int]) -> None:
        super().__init__()
        self.horizon, self.log = horizon, log

    def predict_position(self, graphs):
        self.log.append(self.horizon)
        return graphs.position + torch.tensor([0.0, 0.0, 0.01 * self.horizon])

    def active_probability(self, graphs):
        return torch.ones(graphs.mask.shape)


def test_rollouts_follow_their_schedules(dataset: Path) -> None:
    trajectory = load_trajectories(dataset)[0]
    log: list[int] = []
    models = BagModels(ppm={h: _ConstantVelocity(h, log) for h in (1, 5)},
                       apm={h: _ConstantVelocity(h, log) for h in (1, 5)})
    frames = trajectory.frames - 1  # 8
    for scheme in ("one_stage", "two_stage", "mixed"):
        log.clear()
        predicted = rollout(models, [trajectory], scheme, frames)
        rise = predicted[0, :, :, 2] - trajectory.position_m[0][None, :, 2]
        assert np.allclose(rise, 0.01 * np.arange(1, frames + 1)[:, None], atol=1e-6)
        if scheme == "mixed":
            assert log.count(5) == 1  # the M5 step to frame 5 is shared by frames 5-8


def test_tiny_training_run_reduces_loss(dataset: Path) -> None:
    trajectories = load_trajectories(dataset)
    train_set = [t for t in trajectories if t.split != "test"]
    val_set = [t for t in trajectories if t.split == "val"]
    config = BagModelConfig("ppm", 1, latent=16, message=8, global_size=8, steps=1)
    model, history, best = train(config, BagTrainConfig(epochs=4, batch=16, lr=3e-3,
                                                        patience=10), train_set, val_set)
    assert history[-1].train_loss < history[0].train_loss
    assert not model.training and 0 <= best < 4
