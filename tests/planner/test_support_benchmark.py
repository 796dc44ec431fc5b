"""Support benchmark: scene generation, ground truth files, resume, metrics, PCD and KIT-SR
reading, `stacktamp eval support`."""

import json
from pathlib import Path

import numpy as np
import pytest

from perception.errors import InputError
from perception.fitting import BoxModel, ProbabilisticObject, StateGaussian, visible_surface_points
from perception.pcd import read_pcd, write_pcd
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Table
from perception.support import DepthView, PosedPrimitive, rest_hidden_bottoms
from planner.cli import main
from planner.evaluation.support_benchmark.dataset import (
    SCENE_FILE,
    TRUTH_CSV,
    BenchmarkSpec,
    generate,
    scene_dir,
)
from planner.evaluation.support_benchmark.evaluate import (
    EvalOptions,
    evaluate_generated_scene,
    generated_scene_folders,
)
from planner.evaluation.support_benchmark.groups import GROUPS, KIT_SR_GROUPS
from planner.evaluation.support_benchmark.kit_sr import load_kit_sr_scene, read_support_csv
from planner.evaluation.support_benchmark.metrics import (
    AddedEdges,
    PairCounts,
    added_edges,
    score,
    scored_pairs,
)
from planner.scenario.loading import load_scenario
from robot.settle import build_and_settle
from robot.support_truth import support_by_removal

TINY = BenchmarkSpec(seed=1, per_group=1, osd=1)
BENCH_TABLE = Table(size_m=(1.2, 1.6, 0.04), top_z_m=0.85, center_xy_m=(0.75, 0.0))


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("support-benchmark")
    assert main(["datagen", "support", "--out", str(out), "--per-group", "1", "--osd", "1",
                 "--seed", "1", "--workers", "1", "--quiet"]) == 0
    return out


def test_every_group_gets_a_loadable_scene_whose_csv_is_the_removal_truth(tiny: Path) -> None:
    for group in GROUPS:
        folder = scene_dir(tiny, group, 0)
        scenario = load_scenario(folder / SCENE_FILE)
        assert len(scenario.scene.objects) >= group.min_objects
        world, data, settled = build_and_settle(scenario.scene)
        assert settled.at_rest
        moved = np.linalg.norm(world.object_qpos(data)[:, :3]
                               - scenario.scene.positions_m(), axis=1)
        assert moved.max() < 0.01  # the file holds settled poses
        truth = support_by_removal(world, data.qpos.copy())
        assert set(read_support_csv(folder / TRUTH_CSV)) == {
            (e.supporter, e.supported) for e in truth.direct_edges()}
        assert (folder / TRUTH_CSV).read_text().splitlines()[0] == "source,target"
    free = read_support_csv(scene_dir(tiny, KIT_SR_GROUPS[0], 0) / TRUTH_CSV)
    assert {supporter for supporter, _ in free} == {"table"}


def test_rerun_skips_finished_scenes_and_remakes_missing_ones_identically(tiny: Path) -> None:
    folder = scene_dir(tiny, KIT_SR_GROUPS[3], 0)
    csv = (folder / TRUTH_CSV).read_text()
    scene = (folder / SCENE_FILE).read_text()
    untouched = scene_dir(tiny, KIT_SR_GROUPS[1], 0) / SCENE_FILE
    stamp = untouched.stat().st_mtime_ns
    (folder / TRUTH_CSV).unlink()
    (folder / "stray.tmp-1").write_text("left by an interrupted run")
    made = generate(tiny, TINY)
    assert [(r.group, r.index) for r in made] == [(KIT_SR_GROUPS[3].slug, 0)]
    assert (folder / TRUTH_CSV).read_text() == csv and (folder / SCENE_FILE).read_text() == scene
    assert untouched.stat().st_mtime_ns == stamp
    assert not (folder / "stray.tmp-1").exists()
    assert generate(tiny, TINY) == []


def test_other_seed_in_the_same_folder_is_refused(tiny: Path) -> None:
    with pytest.raises(InputError, match="seed"):
        generate(tiny, BenchmarkSpec(seed=2, per_group=1, osd=1))


def test_perfect_hypothesis_scores_f1_one_and_brier_zero() -> None:
    objects = ["a", "b", "c"]
    truth = {("table", "a"), ("table", "b"), ("a", "c"), ("c", "a")}
    counts, mistakes = score(objects, truth, {pair: 1.0 for pair in truth})
    assert (counts.precision, counts.recall, counts.f1, counts.brier) == (1.0, 1.0, 1.0, 0.0)
    assert counts.pairs == 9 == len(scored_pairs(["table", *objects])) and mistakes == []


def test_all_wrong_hypothesis_scores_zero_and_brier_one() -> None:
    objects = ["a", "b"]
    truth = {("table", "a"), ("a", "b")}
    wrong = {pair: 0.0 if pair in truth else 1.0 for pair in scored_pairs(objects)}
    counts, mistakes = score(objects, truth, wrong)
    assert counts == PairCounts(pairs=4, true_positives=0, false_positives=2,
                                false_negatives=2, squared_error=4.0)
    assert (counts.precision, counts.recall, counts.f1, counts.brier) == (0.0, 0.0, 0.0, 1.0)
    assert len(mistakes) == 4


def test_probabilities_binarize_above_one_half_and_pool_by_addition() -> None:
    objects = ["a", "b"]
    truth = {("table", "a"), ("table", "b")}
    counts, _ = score(objects, truth, {("table", "a"): 0.5, ("table", "b"): 0.9,
                                       ("b", "a"): 0.2})
    assert (counts.true_positives, counts.false_negatives, counts.false_positives) == (1, 1, 0)
    assert counts.brier == pytest.approx((0.25 + 0.01 + 0.04) / 4)
    pooled = counts + counts
    assert pooled.pairs == 8 and pooled.brier == pytest.approx(counts.brier)
    assert np.isnan(PairCounts().precision)  # nothing claimed: undefined, shown as "–"


def test_spa_added_edges_split_by_truth_and_by_an_unsupported_target() -> None:
    objects = ["box", "plank", "weight", "loose", "cap"]
    truth = {("table", "box"), ("box", "plank"), ("plank", "weight"), ("weight", "plank"),
             ("table", "loose"), ("loose", "cap")}
    # without SPA: `loose` is not perceived on the table (given no supporter), `plank` is
    without = {("table", "box"): 1.0, ("box", "plank"): 1.0, ("plank", "weight"): 1.0,
               ("loose", "cap"): 1.0}
    with_spa = without | {("weight", "plank"): 1.0, ("cap", "loose"): 1.0,
                          ("box", "weight"): 0.4}  # P <= 0.5: not claimed, not added
    added = added_edges(objects, truth, without, with_spa)
    assert added == AddedEdges(true=1, false=1, true_to_unsupported=0, false_to_unsupported=1)
    assert added + added == AddedEdges(2, 2, 0, 2)
    assert added_edges(objects, truth, without, without) == AddedEdges()


@pytest.mark.parametrize("binary", [True, False])
def test_pcd_round_trip_skips_other_fields_and_non_finite_points(tmp_path: Path,
                                                                 binary: bool) -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform(-1.0, 1.0, (50, 3)).astype(np.float32)
    points[7] = np.nan  # organized clouds mark missing pixels so
    labels = rng.integers(0, 5, 50)
    path = tmp_path / "labeled.pcd"
    write_pcd(path, points, labels=labels, binary=binary, rgb=rng.integers(0, 256, (50, 3)))
    cloud = read_pcd(path).finite()
    keep = np.isfinite(points).all(axis=1)
    np.testing.assert_allclose(cloud.points_m, points[keep], rtol=1e-6)
    np.testing.assert_array_equal(cloud.labels, labels[keep])


def test_pcd_reader_rejects_what_it_cannot_read(tmp_path: Path) -> None:
    path = tmp_path / "compressed.pcd"
    path.write_bytes(b"VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\n"
                     b"COUNT 1 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary_compressed\n")
    with pytest.raises(InputError, match="binary_compressed"):
        read_pcd(path)  # no data after the header
    folder = path.parent / "scene"
    folder.mkdir()
    (folder / "labeled.pcd").write_bytes(b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                         b"COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n")
    with pytest.raises(InputError, match="label"):
        load_kit_sr_scene(folder, np.random.default_rng(0))


def _floating_box(bottom_m: float) -> ProbabilisticObject:
    """A 10 cm box fit whose bottom ends at `bottom_m` (its top at 0.95 m)."""
    height = 0.95 - bottom_m
    mean = np.array([0.7, 0.0, 0.95 - height / 2, 0, 0, 0, 0.1, 0.1, height])
    covariance = np.diag([1e-6] * 6 + [1e-6, 1e-6, 4e-4])
    gaussian = StateGaussian(BoxModel(), mean, covariance, np.eye(3), 50.0)
    return ProbabilisticObject({"box": 1.0}, {"box": gaussian})


def _view(depth_m: float) -> DepthView:
    """A camera in front of and above the box, seeing a constant depth everywhere."""
    eye, target = np.array([0.1, 0.0, 1.3]), np.array([0.7, 0.0, 0.88])
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    rotation = np.column_stack([right, np.cross(right, forward), -forward])
    return DepthView(np.full((120, 160), depth_m), 140.0, eye, rotation)


def test_hidden_bottom_rests_on_the_table_but_not_over_seen_free_space() -> None:
    fits = {"box": _floating_box(0.88)}
    occluded = rest_hidden_bottoms(fits, BENCH_TABLE, _view(0.3))["box"]  # something in front
    primitive, pose = occluded.mean_primitive()
    assert pose.position_m[2] - primitive.half_height_m(pose.rotation) == pytest.approx(0.85)
    assert pose.position_m[2] + primitive.half_height_m(pose.rotation) == pytest.approx(0.95)
    bottoms = [p.pose.position_m[2] - p.primitive.half_height_m(p.pose.rotation)
               for p in (PosedPrimitive(*s) for s in occluded.sample(np.random.default_rng(0),
                                                                     200))]
    assert np.std(bottoms) < 0.005  # resting pins the bottom; the fit's 2 cm spread is gone
    seen_through = rest_hidden_bottoms(fits, BENCH_TABLE, _view(5.0))["box"]  # table far behind
    assert seen_through.gaussians["box"] is fits["box"].gaussians["box"]
    resting_already = {"box": _floating_box(0.852)}
    unchanged = rest_hidden_bottoms(resting_already, BENCH_TABLE, _view(0.3))["box"]
    assert unchanged.gaussians["box"] is resting_already["box"].gaussians["box"]


def _kit_sr_scene(folder: Path, rng: np.random.Generator) -> None:
    """A table (label 0), a box on it (1) and a box on that (2), as a camera sees them, in
    millimetres like the KIT-SR clouds."""
    camera = np.array([0.1, 0.0, 1.55])
    grid = np.stack(np.meshgrid(np.linspace(0.45, 1.05, 60), np.linspace(-0.4, 0.4, 80)),
                    axis=-1).reshape(-1, 2)
    parts = [(np.column_stack([grid, np.full(len(grid), 0.85)]), 0)]
    lower = (Box((0.20, 0.16, 0.10)), Pose(np.array([0.70, 0.0, 0.90]), quat_from_yaw(0.3)))
    upper = (Box((0.12, 0.08, 0.06)), Pose(np.array([0.70, 0.0, 0.98]), quat_from_yaw(0.3)))
    for label, (box, pose) in ((1, lower), (2, upper)):
        points, _ = visible_surface_points(box, pose, camera, 1500, rng, noise_std_m=0.001)
        if label == 1:  # the upper box hides part of the lower box's top
            hidden = (points[:, 2] > 0.945) & (np.abs(points[:, 0] - 0.70) < 0.05)
            points = points[~hidden]
        parts.append((points, label))
    points = np.vstack([p for p, _ in parts])
    labels = np.concatenate([np.full(len(p), label) for p, label in parts])
    folder.mkdir(parents=True)
    write_pcd(folder / "labeled.pcd", 1000.0 * points, labels=labels)
    (folder / "support.csv").write_text("source,target\n0,1\n1,2\n")


def test_eval_on_a_kit_sr_folder(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    _kit_sr_scene(tmp_path / "kit" / "20", np.random.default_rng(3))
    assert main(["eval", "support", "--kit-sr", str(tmp_path / "kit"), "--strategies", "a10n",
                 "prob", "--samples", "20", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["layout"] == "kit-sr" and report["scenes"] == 1 and report["objects"] == 2
    assert set(report["groups"]) == {"two-support"}  # folder 20: KIT-SR scenes 20-29
    for strategy in ("a10n", "prob"):
        assert report["parts"]["KIT-SR"][strategy]["f1"] == 1.0
        assert report["parts"]["KIT-SR"][strategy]["pairs"] == 4


def test_eval_spa_variant_flags(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    _kit_sr_scene(tmp_path / "kit" / "20", np.random.default_rng(3))
    for flags, margin in ((["--spa-as-printed"], None), (["--com-margin", "0.004"], 0.004)):
        assert main(["eval", "support", "--kit-sr", str(tmp_path / "kit"), "--strategies",
                     "a10n+spa", *flags, "--no-raise-tops", "--json"]) == 0
        report = json.loads(capsys.readouterr().out)
        assert report["centre_of_mass_margin_m"] == margin
        assert report["raise_hidden_tops"] is False
        assert report["extend_hidden_sides"] and report["check_types"]
        assert report["one_face_boxes"]
        assert report["parts"]["KIT-SR"]["a10n+spa"]["f1"] == 1.0
    assert main(["eval", "support", "--kit-sr", str(tmp_path / "kit"), "--strategies", "a10n",
                 "--no-hidden-sides", "--no-type-check", "--no-one-face-boxes", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert not (report["extend_hidden_sides"] or report["check_types"]
                or report["one_face_boxes"])
    assert main(["eval", "support", "--kit-sr", str(tmp_path / "kit"), "--com-margin",
                 "-0.01"]) == 2
    assert "--com-margin" in capsys.readouterr().err


@pytest.mark.slow
def test_eval_tables_on_the_tiny_benchmark(tiny: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["eval", "support", "--data", str(tiny), "--samples", "20", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "cf. thesis Table 3.4" in out and "Table 3.1" in out and "Table 3.2" in out
    assert main(["eval", "support", "--data", str(tiny), "--perceive", "--strategies", "a10n",
                 "prob", "--samples", "20", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["geometry"] == "perceived" and report["scenes"] == len(GROUPS)
    assert set(report["groups"]) == {g.slug for g in GROUPS}
    assert 0.0 <= report["parts"]["KIT-SR-like (six groups)"]["prob"]["brier"] <= 1.0


def test_missing_folders_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["eval", "support", "--data", str(tmp_path / "nothing")]) == 2
    assert "no such folder" in capsys.readouterr().err
    assert main(["eval", "support", "--kit-sr", str(tmp_path / "nothing")]) == 2
    (tmp_path / "empty").mkdir()
    assert main(["eval", "support", "--data", str(tmp_path / "empty")]) == 2
    assert "no finished scenes" in capsys.readouterr().err
    assert main(["datagen", "support", "--out", str(tmp_path / "x"), "--per-group", "-1",
                 "--quiet"]) == 2


def test_draws_pool_perceptions_and_draw_zero_is_the_single_perception(tiny: Path) -> None:
    folder = generated_scene_folders(tiny)[2]  # two-support: objects on objects
    single = evaluate_generated_scene(folder, EvalOptions(("a10n", "prob"), perceive=True,
                                                          samples=20))
    pooled_two = evaluate_generated_scene(folder, EvalOptions(("a10n", "prob"), perceive=True,
                                                              samples=20, draws=2))
    assert pooled_two.draws == 2
    for strategy in ("a10n", "prob"):
        assert pooled_two.counts[strategy].pairs == 2 * single.counts[strategy].pairs
        draw_zero = [m for m in pooled_two.mistakes[strategy] if m.draw == 0]
        assert draw_zero == single.mistakes[strategy]
    mean_fits = evaluate_generated_scene(folder, EvalOptions(
        ("a10n", "prob"), perceive=True, samples=20, deterministic_fits="mean"))
    assert mean_fits.counts["prob"] == single.counts["prob"]  # prob never sees them
    with pytest.raises(InputError, match="--draws"):
        EvalOptions(draws=0)
    with pytest.raises(InputError, match="--deterministic-fits"):
        EvalOptions(deterministic_fits="median")


def test_several_sets_pool_and_the_ordering_gets_bootstrap_intervals(
        tiny: Path, capsys: pytest.CaptureFixture) -> None:
    args = ["eval", "support", "--strategies", "a10n", "a10n+spa", "prob", "--samples", "10"]
    assert main([*args, "--data", str(tiny), "--json"]) == 0
    single = json.loads(capsys.readouterr().out)
    assert main([*args, "--data", str(tiny), str(tiny), "--json"]) == 0
    twice = json.loads(capsys.readouterr().out)
    assert twice["scenes"] == 2 * single["scenes"]
    part = "KIT-SR-like (six groups)"
    for strategy in ("a10n", "prob"):
        pooled_twice, once = twice["parts"][part][strategy], single["parts"][part][strategy]
        assert pooled_twice["pairs"] == 2 * once["pairs"] and pooled_twice["f1"] == once["f1"]
    for pair in ("prob - a10n+spa", "a10n+spa - a10n"):
        f1 = twice["differences"][part][pair]["f1"]
        assert f1["low"] <= f1["observed"] <= f1["high"]
        assert f1["observed"] == pytest.approx(single["differences"][part][pair]["f1"]["observed"])
    assert all(m["scene"].startswith(tiny.name + "/") for m in twice["mistakes"])
    counts, added = twice["parts"][part], twice["spa_added"][part]["a10n+spa"]
    # SPA only adds edges: what it adds is the difference of the counts
    assert added["true"] == counts["a10n+spa"]["tp"] - counts["a10n"]["tp"]
    assert added["false"] == counts["a10n+spa"]["fp"] - counts["a10n"]["fp"]
    assert 0 <= added["true_to_unsupported"] <= added["true"]
    assert 0 <= added["false_to_unsupported"] <= added["false"]
    assert added == {k: 2 * v for k, v in single["spa_added"][part]["a10n+spa"].items()}
    assert main([*args, "--data", str(tiny), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "paired bootstrap" in out and "edges SPA adds: a10n+spa" in out


def test_two_views_look_again_only_where_support_is_in_doubt(
        tiny: Path, capsys: pytest.CaptureFixture) -> None:
    args = ["eval", "support", "--data", str(tiny), "--perceive", "--strategies", "a10n",
            "prob", "--samples", "20", "--json"]
    assert main(args) == 0
    one = json.loads(capsys.readouterr().out)
    assert main([*args, "--views", "2"]) == 0
    two = json.loads(capsys.readouterr().out)
    assert one["views"] == 1 and one["second_looks"] == 0
    assert two["views"] == 2 and 0 <= two["second_looks"] <= two["scenes"]
    if two["second_looks"] == 0:  # no second look anywhere: the same perception
        assert two["parts"] == one["parts"]
    assert main(["eval", "support", "--data", str(tiny), "--views", "2"]) == 2  # no --perceive
    with pytest.raises(SystemExit) as refused:
        main(["eval", "support", "--data", str(tiny), "--perceive", "--views", "3"])
    assert refused.value.code == 2
    with pytest.raises(InputError, match="--views"):
        EvalOptions(views=3)
