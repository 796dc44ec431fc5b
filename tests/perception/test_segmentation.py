"""Table-top segmentation: table plane, Euclidean clusters, LCCP split of touching objects."""

import numpy as np
import pytest

from perception.errors import InputError
from perception.segmentation import (
    DEFAULT_SEGMENTATION_PARAMETERS,
    SegmentationParameters,
    SegmentationWarning,
    convex_connections,
    fit_table_plane,
    match_segments,
    segment_cloud,
)

TABLE_Z_M = 0.85
VIEWPOINT_M = np.array([0.0, 0.0, 1.6])
SPACING_M = 0.003


def _grid(u_range, v_range, spacing=SPACING_M):
    u = np.arange(u_range[0], u_range[1] + 1e-9, spacing)
    v = np.arange(v_range[0], v_range[1] + 1e-9, spacing)
    return np.array(np.meshgrid(u, v)).reshape(2, -1).T


def table_points(rng, noise_m=0.001, size=(0.3, 1.0, -0.45, 0.45)):
    uv = _grid(size[:2], size[2:], 0.006)
    z = TABLE_Z_M + rng.normal(scale=noise_m, size=len(uv))
    return np.column_stack([uv, z])


def box_points(centre_xy, size, rng, noise_m=0.001, front_from_z_m=TABLE_Z_M):
    """Top and front (−x) faces of an axis-aligned box on the table, as a camera at
    `VIEWPOINT_M` (in front, above) sees them; the front face from `front_from_z_m` up
    (lower parts hidden behind another object)."""
    (cx, cy), (sx, sy, sz) = centre_xy, size
    top = _grid((cx - sx / 2, cx + sx / 2), (cy - sy / 2, cy + sy / 2))
    front = _grid((cy - sy / 2, cy + sy / 2), (front_from_z_m, TABLE_Z_M + sz))
    points = np.concatenate([np.column_stack([top, np.full(len(top), TABLE_Z_M + sz)]),
                             np.column_stack([np.full(len(front), cx - sx / 2), front])])
    return points + rng.normal(scale=noise_m, size=points.shape)


def labelled(*parts):
    points = np.concatenate(parts)
    labels = np.concatenate([np.full(len(p), k - 1) for k, p in enumerate(parts)])
    return points, labels  # label -1: the table


def best_ious(points, labels, rng, objects):
    segmentation = segment_cloud(points, VIEWPOINT_M, rng)
    return match_segments(segmentation.labels, labels, np.arange(objects)).best_iou(), \
        segmentation


def test_table_plane_is_found_under_objects():
    rng = np.random.default_rng(0)
    points, _ = labelled(table_points(rng), box_points((0.6, 0.0), (0.1, 0.1, 0.1), rng))
    plane = fit_table_plane(points, rng, DEFAULT_SEGMENTATION_PARAMETERS)
    assert plane is not None
    assert plane.normal[2] > np.cos(np.radians(1.0))
    assert -plane.offset_m / plane.normal[2] == pytest.approx(TABLE_Z_M, abs=0.002)
    assert plane.residual_std_m == pytest.approx(0.001, rel=0.3)


def test_plane_removal_keeps_only_object_points():
    rng = np.random.default_rng(1)
    points, labels = labelled(table_points(rng), box_points((0.6, 0.0), (0.1, 0.1, 0.1), rng))
    segmentation = segment_cloud(points, VIEWPOINT_M, rng)
    assert segmentation.count == 1
    table_labelled = np.mean(segmentation.labels[labels == -1] >= 0)
    assert table_labelled < 0.002  # table points left over
    assert np.mean(segmentation.labels[labels == 0] == 0) > 0.9  # box kept (bottom rim goes)


def test_separated_objects_are_clustered_apart():
    rng = np.random.default_rng(2)
    points, labels = labelled(table_points(rng), box_points((0.55, -0.2), (0.1, 0.08, 0.12), rng),
                              box_points((0.7, 0.0), (0.06, 0.06, 0.06), rng),
                              box_points((0.6, 0.25), (0.12, 0.1, 0.05), rng))
    ious, segmentation = best_ious(points, labels, rng, 3)
    assert segmentation.cluster_count == 3 and segmentation.count == 3
    assert np.all(ious > 0.9), ious


def test_touching_boxes_are_split_by_convexity():
    """A low box touching a taller one in front of it: one Euclidean cluster, but the low
    box's top meets the taller box's front face in a concave edge."""
    rng = np.random.default_rng(3)
    low = box_points((0.55, 0.0), (0.1, 0.12, 0.06), rng)
    tall = box_points((0.65, 0.02), (0.1, 0.1, 0.14), rng, front_from_z_m=TABLE_Z_M + 0.06)
    points, labels = labelled(table_points(rng), low, tall)
    ious, segmentation = best_ious(points, labels, rng, 2)
    assert segmentation.cluster_count == 1
    assert segmentation.count == 2
    assert np.all(ious > 0.85), ious


def test_convexity_criterion_on_two_faces():
    parameters = DEFAULT_SEGMENTATION_PARAMETERS
    up, front = np.array([0.0, 0.0, 1.0]), np.array([-1.0, 0.0, 0.0])
    # A box's top (i) and front (j) meet convexly.
    centroids = np.array([[0.0, 0.0, 0.05], [-0.05, 0.0, 0.0]])
    assert convex_connections(centroids, np.array([up, front]), np.array([[0, 1]]), parameters)[0]
    # A lower box's top (i) against a taller box's front face (j) above it: concave.
    centroids = np.array([[-0.05, 0.0, 0.0], [0.0, 0.0, 0.05]])
    assert not convex_connections(centroids, np.array([up, front]), np.array([[0, 1]]),
                                  parameters)[0]
    # Nearly flat (within the concavity tolerance) counts as convex.
    tilted = np.array([np.sin(np.radians(5.0)), 0.0, np.cos(np.radians(5.0))])
    centroids = np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0]])
    assert convex_connections(centroids, np.array([up, tilted]), np.array([[0, 1]]),
                              parameters)[0]


def test_same_seed_same_segments():
    points, _ = labelled(table_points(np.random.default_rng(4)),
                         box_points((0.55, 0.0), (0.1, 0.12, 0.06), np.random.default_rng(5)),
                         box_points((0.65, 0.02), (0.1, 0.1, 0.14), np.random.default_rng(6),
                                    front_from_z_m=TABLE_Z_M + 0.06))
    first = segment_cloud(points, VIEWPOINT_M, np.random.default_rng(7))
    second = segment_cloud(points, VIEWPOINT_M, np.random.default_rng(7))
    assert np.array_equal(first.labels, second.labels)


def test_empty_and_tiny_clouds_warn_and_give_no_segments():
    rng = np.random.default_rng(8)
    for points in (np.zeros((0, 3)), rng.normal(size=(10, 3))):
        with pytest.warns(SegmentationWarning):
            segmentation = segment_cloud(points, VIEWPOINT_M, rng)
        assert segmentation.count == 0 and segmentation.names == ()
        assert len(segmentation.labels) == len(points)


def test_table_without_objects_warns():
    rng = np.random.default_rng(9)
    with pytest.warns(SegmentationWarning, match="above the table"):
        segmentation = segment_cloud(table_points(rng), VIEWPOINT_M, rng)
    assert segmentation.count == 0 and segmentation.plane is not None


def test_nan_points_are_ignored_with_a_warning():
    rng = np.random.default_rng(10)
    points, labels = labelled(table_points(rng), box_points((0.6, 0.0), (0.1, 0.1, 0.1), rng))
    points[::50] = np.nan
    with pytest.warns(SegmentationWarning, match="non-finite"):
        segmentation = segment_cloud(points, VIEWPOINT_M, rng)
    assert segmentation.count == 1
    assert np.all(segmentation.labels[::50] == -1)


def test_bad_input_raises_input_error():
    rng = np.random.default_rng(11)
    with pytest.raises(InputError, match="shape"):
        segment_cloud(np.zeros((5, 2)), VIEWPOINT_M, rng)
    with pytest.raises(InputError, match="viewpoint"):
        segment_cloud(np.zeros((5, 3)), [0.0, np.nan, 1.0], rng)
    with pytest.raises(InputError, match="voxel_size_m"):
        SegmentationParameters(voxel_size_m=0.0)


def test_match_segments_scores():
    truth = np.array([0, 0, 0, 0, 1, 1, 1, 1, -1, -1])
    # Object 0 split in two segments, object 1 merged with the table.
    segments = np.array([0, 0, 1, 1, 2, 2, 2, 2, 2, 2])
    match = match_segments(segments, truth, np.array([0, 1]))
    assert match.best_iou() == pytest.approx([0.5, 4 / 6])
    assert list(match.over_segmented()) == [True, False]
    assert list(match.under_segmented()) == [False, False]
    assert list(match.majority()) == [0, 0, 1]
    merged = match_segments(np.array([0] * 8 + [-1, -1]), truth, np.array([0, 1]))
    assert list(merged.under_segmented()) == [True, True]
