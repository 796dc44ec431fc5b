"""`stacktamp eval perception`: generated single-view table-top scenes, perceived by the
head camera, scored against the simulator's ground truth."""

from planner.evaluation.perception_benchmark.evaluate import (
    PerceptionEvalConfig,
    evaluate_perception,
)
from planner.evaluation.perception_benchmark.scenes import (
    BENCHMARK_TABLE,
    SceneGeneratorConfig,
    generate_scene,
    touching_pairs,
)

__all__ = [
    "BENCHMARK_TABLE",
    "PerceptionEvalConfig",
    "SceneGeneratorConfig",
    "evaluate_perception",
    "generate_scene",
    "touching_pairs",
]
