"""One-stage, two-stage and mixed-horizon bag predictors (thesis §4.2.4).

M^one-stage_h(G) = PPM_h(G); M^two-stage_h(G) = APM_h(G) ⊙ PPM_h(G): the PPM's position
is taken only for vertices the APM calls active (p > 0.5), the others keep their input
position exactly. The mixed-horizon chain predicts frame t from frame 0 by ⌊t/5⌋ steps
of M5 and then t mod 5 steps of M1 (both two-stage); the recursive baselines chain M1 t
times. A rollout feeds each prediction back as the next input graph; the fixed flags,
radii and the controlled target's path (the action) come from the plan, not the model.
"""

from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor

from prediction.bag.data import BagTrajectory, graphs_at
from prediction.bag.graphs import BagGraphs
from prediction.bag.model import BagGNN

SCHEMES = ("one_stage", "two_stage", "mixed")


def mixed_schedule(t: int, long: int = 5) -> list[int]:
    """Horizons of the mixed-horizon chain to frame t: ⌊t/long⌋ × long, then t mod long × 1."""
    if t < 0:
        raise ValueError(f"t: expected >= 0, got {t}")
    return [long] * (t // long) + [1] * (t % long)


def combine(position_in: Tensor, position_ppm: Tensor, active: Tensor) -> Tensor:
    """APM ⊙ PPM: the PPM's position where `active` [..., N] (bool), the input elsewhere
    (positions [..., N, 3])."""
    return torch.where(active[..., None], position_ppm, position_in)


@dataclass
class BagModels:
    """The trained modules by horizon: `ppm[h]`, `apm[h]`."""

    ppm: dict[int, BagGNN]
    apm: dict[int, BagGNN]

    def step(self, graphs: BagGraphs, horizon: int, two_stage: bool) -> Tensor:
        """Positions after one step of `horizon` frames in the action frame: [B, N, 3]."""
        with torch.no_grad():
            position = self.ppm[horizon].predict_position(graphs)
            if not two_stage:
                return position
            active = self.apm[horizon].active_probability(graphs) > 0.5
            return combine(graphs.position, position, active)


def rollout(models: BagModels, trajectories: list[BagTrajectory], scheme: str,
            horizon_frames: int) -> np.ndarray:
    """Predicted world positions at frames 1..T from frame 0: (B, T, n, 3) (all
    `trajectories` must have the same vertex count n).

    `scheme` "one_stage" / "two_stage" chain M1; "mixed" predicts each frame t by
    `mixed_schedule(t)` from frame 0 (M5 steps are shared between frames).
    """
    if scheme not in SCHEMES:
        raise ValueError(f"scheme: expected one of {SCHEMES}, got {scheme!r}")
    b = len(trajectories)
    n = trajectories[0].position_m.shape[1]
    out = np.zeros((b, horizon_frames, n, 3))
    start = [t.position_m[0] for t in trajectories]
    if scheme != "mixed":
        current = start
        for frame in range(horizon_frames):
            current = _advance(models, trajectories, current, frame, 1, scheme == "two_stage")
            out[:, frame] = np.stack(current)
        return out
    # Mixed: the M5 chain to 5⌊t/5⌋, then M1 steps from there.
    anchors = {0: start}
    for frame in range(0, horizon_frames - 4, 5):
        anchors[frame + 5] = _advance(models, trajectories, anchors[frame], frame, 5, True)
    for t in range(1, horizon_frames + 1):
        base = 5 * (t // 5)
        current = anchors[base]
        for frame in range(base, t):
            current = _advance(models, trajectories, current, frame, 1, True)
        out[:, t - 1] = np.stack(current)
    return out


def _advance(models: BagModels, trajectories: list[BagTrajectory], positions: list[np.ndarray],
             frame: int, horizon: int, two_stage: bool) -> list[np.ndarray]:
    frames = np.full(len(trajectories), frame)
    graphs = graphs_at(trajectories, frames, horizon, positions_m=positions)
    local = models.step(graphs, horizon, two_stage).double().numpy()
    return [local[i, :len(p)] + t.target_m[frame]
            for i, (p, t) in enumerate(zip(positions, trajectories, strict=True))]
