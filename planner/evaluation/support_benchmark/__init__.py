"""The support relation benchmark (thesis §3.4, Appendix A): generated scenes in the six KIT-SR
complexity groups plus an OSD-like set, ground truth by removal, and the evaluation of the
extraction strategies (precision, recall, F1, Brier score); also readers for the KIT-SR
layout (labeled.pcd, support.csv).

`stacktamp datagen support` and `stacktamp eval support` are the command-line front ends.
"""

from planner.evaluation.support_benchmark.dataset import (
    BenchmarkSpec,
    SceneRecord,
    generate,
    generate_scene,
    pending_jobs,
    scene_dir,
)
from planner.evaluation.support_benchmark.evaluate import (
    STRATEGIES,
    EvalOptions,
    SceneResult,
    evaluate_generated_scene,
    evaluate_kit_sr_scene,
    evaluate_scenes,
    generated_scene_folders,
    pooled,
)
from planner.evaluation.support_benchmark.groups import GROUPS, KIT_SR_GROUPS, OSD_GROUP, SceneGroup
from planner.evaluation.support_benchmark.kit_sr import (
    KitSrScene,
    load_kit_sr_scene,
    read_support_csv,
)
from planner.evaluation.support_benchmark.metrics import Mistake, PairCounts, score, scored_pairs

__all__ = [
    "GROUPS",
    "KIT_SR_GROUPS",
    "OSD_GROUP",
    "STRATEGIES",
    "BenchmarkSpec",
    "EvalOptions",
    "KitSrScene",
    "Mistake",
    "PairCounts",
    "SceneGroup",
    "SceneRecord",
    "SceneResult",
    "evaluate_generated_scene",
    "evaluate_kit_sr_scene",
    "evaluate_scenes",
    "generate",
    "generate_scene",
    "generated_scene_folders",
    "load_kit_sr_scene",
    "pending_jobs",
    "pooled",
    "read_support_csv",
    "scene_dir",
    "score",
    "scored_pairs",
]
