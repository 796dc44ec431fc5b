"""Bag prediction errors (thesis §4.2.5, Figs. 4.14-4.16) and their plots.

Error of a prediction: the mean, over the graph's vertices (keypoints, spheres,
effector), of the Euclidean distance between predicted and recorded position [m].
Single step: every (trajectory, frame) pair of a split, h = 1, one-stage (PPM) and
two-stage (APM ⊙ PPM); reported as the mean over pairs and, as in the thesis's bars,
the mean and standard deviation over tasks of the per-task means. Long horizon: from
frame 0 of each trajectory, the prediction of every frame 1-60 by the recursive
one-stage and two-stage models and the mixed-horizon chain, averaged per action.
"""

from collections import defaultdict
from pathlib import Path

import numpy as np

from prediction.bag.data import SPLITS, BagTrajectory, graphs_at, samples, targets_at
from prediction.bag.predictors import SCHEMES, BagModels, rollout
from prediction.bag.tasks import ACTION_TITLES, ACTIONS

STAGES = ("one_stage", "two_stage")
BASELINE = "no_motion"
"""Predicting that nothing moves: its error is the motion in the data (context only)."""


def _errors(predicted: np.ndarray, truth: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Mean vertex error per graph: predicted, truth (B, N, 3), mask (B, N) → (B,)."""
    distance = np.linalg.norm(predicted - truth, axis=-1) * mask
    return distance.sum(axis=1) / mask.sum(axis=1)


def single_step_errors(models: BagModels, trajectories: list[BagTrajectory],
                       batch: int = 256) -> dict[str, np.ndarray]:
    """Per-pair mean vertex error [m] of each stage at h = 1, plus each pair's task id."""
    pairs = samples(trajectories, 1)
    out: dict[str, list[np.ndarray]] = {"one_stage": [], "two_stage": [], BASELINE: [],
                                        "task": []}
    for start in range(0, len(pairs), batch):
        chunk = pairs[start:start + batch]
        chosen = [trajectories[i] for i in chunk[:, 0]]
        graphs = graphs_at(chosen, chunk[:, 1], 1)
        truth = targets_at(chosen, chunk[:, 1], 1)
        mask = graphs.mask.numpy()
        for stage in STAGES:
            predicted = models.step(graphs, 1, two_stage=stage == "two_stage").double().numpy()
            out[stage].append(_errors(predicted, truth, mask))
        out[BASELINE].append(_errors(graphs.position.double().numpy(), truth, mask))
        out["task"].append(np.array([t.task.task_id for t in chosen]))
    return {key: np.concatenate(values) for key, values in out.items()}


def _task_summary(errors: np.ndarray, tasks: np.ndarray) -> dict:
    per_task = [float(errors[tasks == t].mean()) for t in np.unique(tasks)]
    return {"mean_m": float(errors.mean()), "task_mean_m": float(np.mean(per_task)),
            "task_std_m": float(np.std(per_task)), "pairs": int(len(errors)),
            "tasks": int(len(per_task))}


def single_step_report(models: BagModels, trajectories: list[BagTrajectory]) -> dict:
    """Single-step errors by split, and by stiffness on the test split."""
    report: dict = {"by_split": {}, "by_stiffness": {}}
    for split in SPLITS:
        chosen = [t for t in trajectories if t.split == split]
        if not chosen:
            continue
        errors = single_step_errors(models, chosen)
        report["by_split"][split] = {s: _task_summary(errors[s], errors["task"])
                                     for s in (*STAGES, BASELINE)}
    test = [t for t in trajectories if t.split == "test"]
    for stiffness in ("soft", "stiff"):
        chosen = [t for t in test if t.task.stiffness == stiffness]
        if chosen:
            errors = single_step_errors(models, chosen)
            report["by_stiffness"][stiffness] = {
                s: _task_summary(errors[s], errors["task"]) for s in (*STAGES, BASELINE)}
    return report


def long_horizon_report(models: BagModels, trajectories: list[BagTrajectory],
                        frames: int = 60) -> dict:
    """Per action and scheme: mean and standard deviation over trajectories of the error at
    each frame 1..`frames` (lists of length `frames`), from the given (test) trajectories."""
    groups: dict[tuple[str, int], list[BagTrajectory]] = defaultdict(list)
    for t in trajectories:
        groups[(t.task.action, t.position_m.shape[1])].append(t)
    per_action: dict[str, dict[str, list[np.ndarray]]] = defaultdict(lambda: defaultdict(list))
    for (action, _), group in sorted(groups.items()):
        truth = np.stack([t.position_m[1:frames + 1] for t in group])
        for scheme in SCHEMES:
            predicted = rollout(models, group, scheme, frames)
            per_action[action][scheme].append(
                np.linalg.norm(predicted - truth, axis=-1).mean(axis=-1))
        still = np.stack([t.position_m[0] for t in group])[:, None]
        per_action[action][BASELINE].append(np.linalg.norm(still - truth, axis=-1).mean(-1))
    report = {}
    for action in ACTIONS:
        if action not in per_action:
            continue
        report[action] = {}
        for scheme in (*SCHEMES, BASELINE):
            errors = np.concatenate(per_action[action][scheme])  # (trajectories, frames)
            report[action][scheme] = {"mean_m": errors.mean(axis=0).tolist(),
                                      "std_m": errors.std(axis=0).tolist(),
                                      "trajectories": int(len(errors))}
    return report


def summary(single: dict, long: dict) -> dict:
    """The `stacktamp eval bag --json` object: test-split means [m]."""
    test = single["by_split"].get("test", {})
    return {"single_step": {s: test[s]["mean_m"] for s in STAGES if s in test},
            "t60": {action: {scheme: values[scheme]["mean_m"][-1] for scheme in SCHEMES}
                    for action, values in long.items()}}


def plot_reports(single: dict, long: dict, out_dir: Path) -> list[Path]:
    """bag_single_step.png (by split and by stiffness) and bag_long_horizon.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for axis, (key, title) in zip(axes, (("by_split", "by split"),
                                         ("by_stiffness", "test split by stiffness")),
                                  strict=True):
        groups = list(single[key])
        x = np.arange(len(groups))
        for k, stage in enumerate(STAGES):
            means = [100 * single[key][g][stage]["task_mean_m"] for g in groups]
            stds = [100 * single[key][g][stage]["task_std_m"] for g in groups]
            axis.bar(x + (k - 0.5) * 0.38, means, 0.38, yerr=stds, capsize=3,
                     label=stage.replace("_", "-"))
        axis.set_xticks(x, groups)
        axis.set_ylabel("mean position error [cm]")
        axis.set_title(f"single step (h = 1), {title}")
        axis.legend()
    figure.tight_layout()
    single_path = out_dir / "bag_single_step.png"
    figure.savefig(single_path, dpi=100)
    plt.close(figure)

    figure, axes = plt.subplots(1, len(long), figsize=(4 * len(long), 3.6), squeeze=False)
    for axis, (action, values) in zip(axes[0], long.items(), strict=True):
        for scheme in SCHEMES:
            mean = 100 * np.array(values[scheme]["mean_m"])
            std = 100 * np.array(values[scheme]["std_m"])
            t = np.arange(1, len(mean) + 1)
            axis.plot(t, mean, label=scheme.replace("_", "-"))
            axis.fill_between(t, np.maximum(mean - std, 0), mean + std, alpha=0.15)
        axis.set_title(ACTION_TITLES[action], fontsize=10)
        axis.set_xlabel("time step t (0.1 s)")
        axis.set_ylabel("mean position error [cm]")
        axis.legend(fontsize=8)
    figure.tight_layout()
    long_path = out_dir / "bag_long_horizon.png"
    figure.savefig(long_path, dpi=100)
    plt.close(figure)
    return [single_path, long_path]
