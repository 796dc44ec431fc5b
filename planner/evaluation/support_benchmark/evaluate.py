"""Evaluating the support strategies on benchmark scenes (thesis §3.4, Tables 3.1, 3.2, 3.4).

For a generated scene the hypotheses are made as `stacktamp support SCENE` makes them, with
the same seeds, so one scene's numbers can be reproduced with that command: the scenario is
loaded and settled; without perception the deterministic strategies see the true geometry and
`prob` samples it with `ground_truth_noise`; with perception (head camera, the scenario's
depth noise unless overridden, RANSAC fitting) the deterministic strategies see each object's
mean primitive or, by default, its classic RANSAC fit (`deterministic_fits`), and `prob`
samples the fitted distributions. An object the camera does not perceive predicts no support
at all (its ground-truth edges count as missed).
"""

import multiprocessing
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from perception.errors import InputError
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS
from perception.parameters import SUPPORT, SupportParameters
from perception.scene import Scene, SceneObject, Table
from perception.support import (
    RESTING,
    ExtractionStrategy,
    GaussianGeometry,
    GeometryDistribution,
    GeometryNoise,
    RestingParameters,
    extract_support,
    probabilistic_support,
)
from planner.evaluation.support_benchmark.dataset import SCENE_FILE, TRUTH_CSV
from planner.evaluation.support_benchmark.groups import GROUPS
from planner.evaluation.support_benchmark.kit_sr import load_kit_sr_scene, read_support_csv
from planner.evaluation.support_benchmark.metrics import (
    AddedEdges,
    Mistake,
    Pair,
    PairCounts,
    added_edges,
    score,
)
from planner.execution.perception_pipeline import PerceptionWarning, perceive
from planner.execution.second_look import VIEW_COUNTS, look_again_if_in_doubt
from planner.scenario.loading import load_scenario
from robot.depth_camera import head_camera
from robot.settle import build_and_settle

STRATEGIES = ("a0", "a10n", "a10s", "a0+spa", "a10n+spa", "a10s+spa", "prob")
DETERMINISTIC_FITS = ("max-inlier", "mean")
"""Perceived geometry of the deterministic strategies: classic RANSAC's hypothesis with the
most inliers (the thesis's deterministic pipeline, §3.2/§3.4.2) or the mean of the
probabilistic fit (a stronger baseline: it already averages over the hypotheses)."""
SECOND_LOOK_SEED = 1_000_021
"""The second look draws its noise and fits from [the look's seed..., SECOND_LOOK_SEED]
(a tag no draw number reaches)."""
PROB_STRATEGY = "a10n+spa"
"""The deterministic extraction inside the Monte-Carlo estimate (as `stacktamp support`)."""


@dataclass(frozen=True)
class EvalOptions:
    strategies: tuple[str, ...] = STRATEGIES
    perceive: bool = False
    noise: str | None = None
    """Depth noise for perception (`none` | `kinect`); None: the scenario's."""
    samples: int | None = None
    """Monte-Carlo samples; None: the scenario's `perception.support_samples` (KIT-SR: 100)."""
    ground_truth_noise: GeometryNoise = GeometryNoise()
    """Noise `prob` puts on true geometry when not perceiving."""
    resting: bool = True
    """Perception rests fits with hidden bottoms on the surface below (False: ablation)."""
    raise_hidden_tops: bool = True
    """With resting, a fit under a still-floating fit is raised to it (False: ablation)."""
    extend_hidden_sides: bool = True
    """With resting, hidden sides of box fits under other fits are extended (False:
    ablation)."""
    check_types: bool = True
    """With resting, primitive types the camera contradicts are dropped (False: ablation)."""
    one_face_boxes: bool = True
    """Fitting: one-face box hypotheses where no two-face box is found (False: ablation)."""
    centre_of_mass_margin_m: float | None = SUPPORT.centre_of_mass_margin_m
    """SPA's centre-of-mass check (`SupportParameters`); None: Algorithm 2 as printed."""
    holders_beyond_tipping_line: bool = SUPPORT.holders_beyond_tipping_line
    """SPA's holding-side check (`SupportParameters`); False: every object on A holds it."""
    deterministic_fits: str = "max-inlier"
    """With perception: the geometry the deterministic strategies see (`DETERMINISTIC_FITS`)."""
    draws: int = 1
    """With perception: perceptions per scene (camera noise, fitting and Monte-Carlo seeds);
    their pairs are pooled, so strategy differences smaller than one draw's noise show."""
    views: int = 1
    """With perception: 1 (the thesis's protocol) or 2, a second look from the robot's best
    reachable view wherever the first look's support is in doubt (`second_look`)."""
    table_label: int | None = None
    unit: str = "auto"

    def __post_init__(self) -> None:
        if self.deterministic_fits not in DETERMINISTIC_FITS:
            raise InputError(f"--deterministic-fits: found {self.deterministic_fits!r}, "
                             f"expected one of {list(DETERMINISTIC_FITS)}")
        unknown = [s for s in self.strategies if s not in STRATEGIES]
        if unknown or not self.strategies:
            raise InputError(f"unknown strategies {unknown}; valid strategies: "
                             f"{list(STRATEGIES)}")
        if self.views not in VIEW_COUNTS:
            raise InputError(f"--views: found {self.views}, expected one of {list(VIEW_COUNTS)}")
        if self.draws < 1:
            raise InputError(f"--draws: found {self.draws}, expected an integer >= 1")
        if self.samples is not None and self.samples < 1:
            raise InputError(f"--samples: found {self.samples}, expected an integer >= 1")
        if self.unit not in ("auto", "m", "mm"):
            raise InputError(f"--unit: found {self.unit!r}, expected auto, m or mm")
        margin = self.centre_of_mass_margin_m
        if margin is not None and not (np.isfinite(margin) and margin >= 0.0):
            raise InputError(f"--com-margin: found {margin}, expected a length >= 0 or none")

    @property
    def max_inlier(self) -> bool:
        """Whether the deterministic strategies see classic RANSAC's fits."""
        return self.deterministic_fits == "max-inlier"

    @property
    def support(self) -> SupportParameters:
        return replace(SUPPORT, centre_of_mass_margin_m=self.centre_of_mass_margin_m,
                       holders_beyond_tipping_line=self.holders_beyond_tipping_line)


@dataclass(frozen=True)
class SceneResult:
    group: str
    scene: str
    objects: int
    unperceived: tuple[str, ...]
    counts: dict[str, PairCounts]
    mistakes: dict[str, list[Mistake]] = field(default_factory=dict)
    draws: int = 1
    """Perceptions summed in `counts` (`unperceived` lists each draw's)."""
    spa_added: dict[str, AddedEdges] = field(default_factory=dict)
    """Each scored `X+spa` whose `X` was scored too: the edges SPA adds to X's graph."""
    looked_again: int = 0
    """Draws in which a second look (`EvalOptions.views` 2) was taken."""


def hypotheses(table: Table, mean_scene: Scene,
               distributions: Mapping[str, GeometryDistribution], seed: int | list[int],
               samples: int,
               strategies: tuple[str, ...], params: SupportParameters = SUPPORT
               ) -> dict[str, dict[Pair, float]]:
    """P(SUPP) of each pair under each strategy (pairs with p = 0 left out)."""
    result: dict[str, dict[Pair, float]] = {}
    for strategy in strategies:
        if not mean_scene.objects:
            result[strategy] = {}
            continue
        if strategy == "prob":
            graph = probabilistic_support(
                table, distributions, np.random.default_rng(seed), samples,
                ExtractionStrategy.from_name(PROB_STRATEGY), params).graph()
        else:
            graph = extract_support(mean_scene, strategy, params)
        result[strategy] = {(e.supporter, e.supported): e.probability for e in graph.edges}
    return result


def _scored(group: str, scene: str, objects: tuple[str, ...], unperceived: tuple[str, ...],
            truth: frozenset[Pair], predicted: dict[str, dict[Pair, float]], draw: int = 0
            ) -> SceneResult:
    counts, mistakes = {}, {}
    for strategy, hypothesis in predicted.items():
        counts[strategy], mistakes[strategy] = score(objects, truth, hypothesis, draw)
    spa_added = {strategy: added_edges(objects, truth, predicted[strategy.removesuffix("+spa")],
                                       hypothesis)
                 for strategy, hypothesis in predicted.items()
                 if strategy.endswith("+spa") and strategy.removesuffix("+spa") in predicted}
    return SceneResult(group, scene, len(objects), unperceived, counts, mistakes,
                       spa_added=spa_added)


def evaluate_generated_scene(folder: Path, options: EvalOptions) -> SceneResult:
    """Scores the strategies on one scene folder of `stacktamp datagen support`, summed over
    `options.draws` perceptions (draw 0 with the scenario's seed, as `stacktamp support`;
    draw r with the seed [seed, r]); without perception the true geometry is scored once."""
    scenario = load_scenario(folder / SCENE_FILE)
    truth = frozenset(read_support_csv(folder / TRUTH_CSV))
    world, data, _ = build_and_settle(scenario.scene)
    scene = world.current_scene(data)
    samples = options.samples or scenario.perception.support_samples
    if not options.perceive:
        distributions = {obj.name: GaussianGeometry.from_object(obj, options.ground_truth_noise)
                         for obj in scene.objects}
        predicted = hypotheses(scene.table, scene, distributions, scenario.seed, samples,
                               options.strategies, options.support)
        return _scored(folder.parent.name, folder.name, tuple(scene.names), (), truth,
                       predicted)
    results = []
    for draw in range(options.draws):
        seed = scenario.seed if draw == 0 else [scenario.seed, draw]
        perception = _perceived(world, data, seed, scenario.perception.noise, options)
        looked = False
        if options.views == 2:
            look = _second_look(world, data, scene, seed, scenario, perception, samples,
                                options)
            perception, looked = look.perception, look.looked
        predicted = hypotheses(scene.table, perception.mean_scene(scene, options.max_inlier),
                               dict(perception.objects), seed, samples, options.strategies,
                               options.support)
        unperceived = tuple(name for name in scene.names if name not in perception.objects)
        results.append(replace(_scored(folder.parent.name, folder.name, tuple(scene.names),
                                       unperceived, truth, predicted, draw),
                               looked_again=int(looked)))
    return _summed(results)


def _second_look(world, data, scene: Scene, seed, scenario, first, samples: int,
                 options: EvalOptions):
    """`stacktamp support --perceive --views 2`'s second look: doubt from the first look's
    `prob` estimate (the same Monte-Carlo seed), a view of the scenario's robot."""
    graph = probabilistic_support(
        world.scene.table, dict(first.objects), np.random.default_rng(seed), samples,
        ExtractionStrategy.from_name(PROB_STRATEGY), options.support).graph()
    resting = _resting(options)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PerceptionWarning)
        return look_again_if_in_doubt(
            world, data, np.random.default_rng([*np.atleast_1d(seed).tolist(), SECOND_LOOK_SEED]),
            first, graph, scenario.robot, head_camera(world),
            options.noise or scenario.perception.noise, options.max_inlier, resting)


def _perceived(world, data, seed: int | list[int], noise: str, options: EvalOptions):
    """`stacktamp support --perceive`'s perception, with the options' ablations."""
    resting = _resting(options)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PerceptionWarning)
        return perceive(world, data, np.random.default_rng(seed), options.noise or noise,
                        head_camera(world),
                        replace(DEFAULT_FIT_PARAMETERS, one_face_boxes=options.one_face_boxes),
                        resting=resting,
                        max_inlier_fits=options.max_inlier)


def _resting(options: EvalOptions) -> RestingParameters | None:
    """The resting prior with the options' ablations (None: no resting)."""
    return replace(RESTING, raise_hidden_tops=options.raise_hidden_tops,
                   extend_hidden_sides=options.extend_hidden_sides,
                   check_types=options.check_types) if options.resting else None


def _summed(results: list[SceneResult]) -> SceneResult:
    """One scene's results of several draws as one: counts summed, mistakes and unperceived
    objects of every draw."""
    first = results[0]
    counts = {s: sum((r.counts[s] for r in results), PairCounts()) for s in first.counts}
    mistakes = {s: [m for r in results for m in r.mistakes[s]] for s in first.counts}
    unperceived = tuple(name for r in results for name in r.unperceived)
    spa_added = {s: sum((r.spa_added[s] for r in results), AddedEdges())
                 for s in first.spa_added}
    return SceneResult(first.group, first.scene, first.objects, unperceived, counts, mistakes,
                       len(results), spa_added, sum(r.looked_again for r in results))


def evaluate_kit_sr_scene(folder: Path, options: EvalOptions, seed: int = 0) -> SceneResult:
    """Scores the strategies on one KIT-SR scene folder (labeled.pcd + support.csv)."""
    loaded = load_kit_sr_scene(folder, np.random.default_rng(seed), options.table_label,
                               options.unit)
    mean_objects = []
    for name, fitted in (loaded.max_inlier if options.max_inlier else loaded.fitted).items():
        primitive, pose = fitted.mean_primitive()
        mean_objects.append(SceneObject(name, primitive, pose, 1.0))
    mean_scene = Scene(loaded.table, tuple(mean_objects))
    unperceived = tuple(name for name in loaded.objects if name not in loaded.fitted)
    predicted = hypotheses(loaded.table, mean_scene, loaded.fitted, seed,
                           options.samples or SUPPORT.monte_carlo_samples, options.strategies,
                           options.support)
    return _scored(loaded.group, loaded.name, loaded.objects, unperceived, loaded.truth,
                   predicted)


def generated_scene_folders(root: Path) -> list[Path]:
    """Finished scene folders of a generated benchmark, in group order."""
    if not root.is_dir():
        raise InputError(f"--data {root}: no such folder (make one with `stacktamp datagen "
                         "support --out DIR`)")
    folders = [folder for group in GROUPS
               for folder in sorted((root / group.slug).glob("[0-9]*"))
               if (folder / TRUTH_CSV).is_file() and (folder / SCENE_FILE).is_file()]
    if not folders:
        raise InputError(f"--data {root}: no finished scenes (folders <group>/<NN> with "
                         f"{SCENE_FILE} and {TRUTH_CSV})")
    return folders


def _work(job: tuple[str, Path, EvalOptions]) -> SceneResult:
    kind, folder, options = job
    if kind == "kit-sr":
        return evaluate_kit_sr_scene(folder, options)
    return evaluate_generated_scene(folder, options)


def evaluate_scenes(folders: list[Path], options: EvalOptions, kit_sr: bool = False,
                    workers: int = 1, on_scene: Callable[[SceneResult], None] | None = None
                    ) -> list[SceneResult]:
    """Results of every scene folder, in the folders' order."""
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    jobs = [("kit-sr" if kit_sr else "generated", folder, options) for folder in folders]
    results: list[SceneResult] = []
    if workers == 1 or len(jobs) <= 1:
        for job in jobs:
            results.append(_work(job))
            if on_scene:
                on_scene(results[-1])
        return results
    with multiprocessing.get_context("spawn").Pool(min(workers, len(jobs))) as pool:
        for result in pool.imap(_work, jobs):
            results.append(result)
            if on_scene:
                on_scene(result)
    return results


def pooled(results: list[SceneResult], groups: tuple[str, ...] | None = None
           ) -> dict[str, PairCounts]:
    """Counts per strategy summed over the scenes of `groups` (None: all scenes)."""
    return _summed_per_strategy(results, groups, lambda r: r.counts, PairCounts())


def pooled_spa_added(results: list[SceneResult], groups: tuple[str, ...] | None = None
                     ) -> dict[str, AddedEdges]:
    """The edges SPA adds (`SceneResult.spa_added`) summed over the scenes of `groups`."""
    return _summed_per_strategy(results, groups, lambda r: r.spa_added, AddedEdges())


def _summed_per_strategy(results: list[SceneResult], groups: tuple[str, ...] | None,
                         per_scene: Callable[[SceneResult], Mapping[str, Any]], zero: Any
                         ) -> dict[str, Any]:
    total: dict[str, Any] = {}
    for result in results:
        if groups is None or result.group in groups:
            for strategy, value in per_scene(result).items():
                total[strategy] = total.get(strategy, zero) + value
    return total
