"""The learned model under physics it was not trained on (issue 20 item 5).

The thesis measured its model on a real robot (Table 4.1 "Real": the error about doubled).
Here the held-out pushes are simulated again, each from its recorded start and with its
true parameters, under perturbed physics: another time step, solver, contact softness,
friction cone, or hand speed. The learned model's prediction does not change (it knows
none of this); its error against each perturbed outcome says how much it degrades, beside
how far the perturbed physics itself moves from the nominal one (MuJoCo nominal against
perturbed).
"""

import dataclasses
from pathlib import Path

from prediction.push.comparison import (
    held_out_cases,
    learned_outcomes,
    object_errors,
    simulated_outcomes,
)
from prediction.push.predictor import PushPredictor
from prediction.push.trajectory import PUSH_MOTION, PushMotion
from robot.physics import PUSH_PHYSICS, PhysicsConfig

__all__ = ["PERTURBATIONS", "robustness"]

PERTURBATIONS: dict[str, tuple[PhysicsConfig, PushMotion]] = {
    "nominal": (PUSH_PHYSICS, PUSH_MOTION),
    "time step 1 ms": (dataclasses.replace(PUSH_PHYSICS, timestep_s=0.001), PUSH_MOTION),
    "time step 4 ms": (dataclasses.replace(PUSH_PHYSICS, timestep_s=0.004), PUSH_MOTION),
    "solver CG": (dataclasses.replace(PUSH_PHYSICS, solver="CG"), PUSH_MOTION),
    "soft contacts (solref 20 ms)": (dataclasses.replace(PUSH_PHYSICS, solref=(0.02, 1.0)),
                                     PUSH_MOTION),
    "pyramidal friction cone": (dataclasses.replace(PUSH_PHYSICS, cone="pyramidal"),
                                PUSH_MOTION),
    "hand 5 cm/s": (PUSH_PHYSICS, dataclasses.replace(PUSH_MOTION, push_speed_m_s=0.05)),
    "hand 25 cm/s": (PUSH_PHYSICS, dataclasses.replace(PUSH_MOTION, push_speed_m_s=0.25)),
}
"""Each perturbation's physics and hand motion; "nominal" is the data's own."""


def robustness(data_dir: Path, model_path: Path, n_pushes: int, seed: int = 0,
               test_split: bool = True,
               perturbations: dict[str, tuple[PhysicsConfig, PushMotion]] = PERTURBATIONS
               ) -> dict:
    """Per perturbation: the learned model's error against the perturbed outcomes, and the
    nominal simulation's, on `n_pushes` held-out pushes of `data_dir`."""
    cases, config = held_out_cases(data_dir, n_pushes, seed, test_split=test_split)
    predictor = PushPredictor.load(model_path)
    learned, _ = learned_outcomes(cases, predictor, config)
    nominal, _ = simulated_outcomes(cases, config, False, *perturbations["nominal"])
    rows = {}
    for name, (physics, motion) in perturbations.items():
        truth = nominal if name == "nominal" else \
            simulated_outcomes(cases, config, False, physics, motion)[0]
        perturbed = [dataclasses.replace(c, qpos_after=t) for c, t in zip(cases, truth,
                                                                          strict=True)]
        rows[name] = {
            "learned": object_errors(perturbed, learned, lambda case, obj: True).summary(),
            "mujoco_nominal": object_errors(perturbed, nominal, lambda case, obj: True).summary(),
        }
    base = rows["nominal"]["learned"]["position_cm_mean"]
    for row in rows.values():
        row["learned_position_ratio"] = row["learned"]["position_cm_mean"] / base \
            if base > 0 else float("nan")
    return {"data": str(data_dir), "model": str(model_path), "pushes": len(cases),
            "seed": seed, "test_split": test_split, "perturbations": rows}
