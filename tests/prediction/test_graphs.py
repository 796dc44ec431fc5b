"""Action-centric graphs: frame round trips, invariance to rigid motions, graph layout."""

import math

import numpy as np
import pytest
import torch

from prediction.push.graphs import (
    action_frames,
    build_graphs,
    node_features,
    quat_to_rotation,
    rotation_to_quat,
    scene_graphs,
    shape_descriptors,
    to_action_frame,
    to_world,
    unflatten,
)


def _random_scenes(b: int, k: int, seed: int = 0):
    generator = torch.Generator().manual_seed(seed)
    position = torch.rand(b, k, 3, generator=generator, dtype=torch.float64)
    rotation = quat_to_rotation(torch.randn(b, k, 4, generator=generator, dtype=torch.float64))
    size = 0.05 + 0.15 * torch.rand(b, k, 3, generator=generator, dtype=torch.float64)
    kind = torch.randint(0, 2, (b, k), generator=generator)
    size = shape_descriptors(size, kind)  # [B, K, 4]: bounding box and shape kind
    angle = 2 * math.pi * torch.rand(b, generator=generator, dtype=torch.float64)
    zeros = torch.zeros(b, dtype=torch.float64)
    direction = torch.stack([torch.cos(angle), torch.sin(angle), zeros], -1)
    end = torch.rand(b, 3, generator=generator, dtype=torch.float64)
    return position, rotation, size, direction, end


def _yaw(angle: float) -> torch.Tensor:
    c, s = math.cos(angle), math.sin(angle)
    return torch.tensor([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], dtype=torch.float64)


def test_push_along_x_ending_at_the_origin_is_the_world_frame() -> None:
    frames = action_frames(torch.tensor([[2.0, 0.0, 0.0]]), torch.zeros(1, 3))
    torch.testing.assert_close(frames.rotation[0], torch.eye(3))
    frames = action_frames(torch.tensor([[0.0, 1.0, 0.0]]), torch.zeros(1, 3))
    # x along +y, y = z × x along −x, z up; right-handed
    torch.testing.assert_close(frames.rotation[0], _yaw(math.pi / 2).float(), atol=1e-7,
                               rtol=0)
    assert torch.linalg.det(frames.rotation[0]) == pytest.approx(1.0)


def test_world_round_trip() -> None:
    position, rotation, _, direction, end = _random_scenes(6, 4)
    frames = action_frames(direction, end)
    local = to_action_frame(frames, position, rotation)
    back_position, back_rotation = to_world(frames, *local)
    torch.testing.assert_close(back_position, position)
    torch.testing.assert_close(back_rotation, rotation)


def test_the_endpoint_is_the_origin_and_the_direction_the_x_axis() -> None:
    _, _, _, direction, end = _random_scenes(5, 1)
    frames = action_frames(direction, end)
    points = torch.stack([end, end + 0.3 * direction], dim=1)
    local, _ = to_action_frame(frames, points, torch.eye(3, dtype=torch.float64).expand(5, 2, 3, 3))
    torch.testing.assert_close(local[:, 0], torch.zeros(5, 3, dtype=torch.float64))
    torch.testing.assert_close(local[:, 1], torch.tensor([[0.3, 0.0, 0.0]] * 5,
                                                         dtype=torch.float64))


@pytest.mark.parametrize("angle", [0.0, 0.7, -2.5, math.pi])
def test_graphs_are_invariant_to_rotating_and_translating_scene_and_push(angle: float) -> None:
    position, rotation, size, direction, end = _random_scenes(4, 5, seed=1)
    mask = torch.ones(4, 5, dtype=torch.bool)
    mask[1, 3:] = False
    yaw, shift = _yaw(angle), torch.tensor([0.4, -1.3, 0.2], dtype=torch.float64)
    moved, _ = scene_graphs(position @ yaw.T + shift, yaw @ rotation, size, mask,
                            direction @ yaw.T, end @ yaw.T + shift)
    original, _ = scene_graphs(position, rotation, size, mask, direction, end)
    torch.testing.assert_close(moved.x, original.x)
    torch.testing.assert_close(moved.edge_attr, original.edge_attr)
    assert torch.equal(moved.edge_index, original.edge_index)


def test_fully_connected_graphs_per_scene_with_relative_positions() -> None:
    position, rotation, size, direction, end = _random_scenes(3, 4, seed=2)
    mask = torch.tensor([[True, True, True, True], [True, False, True, False],
                         [True, False, False, False]])
    graphs, _ = scene_graphs(position, rotation, size, mask, direction, end)
    counts = mask.sum(1)
    assert graphs.x.shape == (int(counts.sum()), 16)
    assert graphs.edge_index.shape == (2, int((counts * (counts - 1)).sum()))
    source, target = graphs.edge_index
    assert torch.equal(graphs.batch[source], graphs.batch[target])  # no edges across scenes
    assert not torch.any(source == target)
    pairs = {(int(s), int(t)) for s, t in zip(source, target, strict=True)}
    assert len(pairs) == graphs.edge_index.shape[1]  # each ordered pair once
    torch.testing.assert_close(graphs.edge_attr, graphs.x[target, :3] - graphs.x[source, :3])
    assert graphs.batch.tolist() == [0, 0, 0, 0, 1, 1, 2]
    # Vertex features are [t, R, s] in the action frame; unflatten restores the layout.
    local_position, local_rotation = to_action_frame(action_frames(direction, end), position,
                                                     rotation)
    padded = unflatten(graphs.x, graphs)
    expected = node_features(local_position, local_rotation, size)
    torch.testing.assert_close(padded[mask], expected[mask])
    assert torch.all(padded[~mask] == 0)


def test_a_single_object_has_no_edges() -> None:
    features = torch.zeros(2, 1, 15)
    graphs = build_graphs(features, torch.ones(2, 1, dtype=torch.bool))
    assert graphs.edge_index.shape == (2, 0) and graphs.edge_attr.shape == (0, 3)


def test_quaternion_round_trip() -> None:
    quat = torch.randn(200, 4, dtype=torch.float64)
    quat = quat / quat.norm(dim=-1, keepdim=True)
    quat = torch.where(quat[:, :1] < 0, -quat, quat)
    back = rotation_to_quat(quat_to_rotation(quat))
    torch.testing.assert_close(back, quat)
    rotation = quat_to_rotation(quat)
    torch.testing.assert_close(rotation @ rotation.transpose(-1, -2),
                               torch.eye(3, dtype=torch.float64).expand(200, 3, 3))
    # Agrees with perception's convention ([w, x, y, z]).
    from perception.rotations import rotation_from_quat

    np.testing.assert_allclose(quat_to_rotation(quat[:1])[0].numpy(),
                               rotation_from_quat(quat[0].numpy()), atol=1e-12)


def test_mirroring_is_a_reflection_that_keeps_rotations_proper() -> None:
    from prediction.push.graphs import mirror_y

    position, rotation, _, _, _ = _random_scenes(4, 3, seed=3)
    flip = torch.tensor([True, False, True, False])
    mirrored_position, mirrored_rotation = mirror_y(position, rotation, flip)
    torch.testing.assert_close(mirrored_position[1], position[1])
    torch.testing.assert_close(mirrored_position[0, :, 1], -position[0, :, 1])
    torch.testing.assert_close(torch.linalg.det(mirrored_rotation),
                               torch.ones(4, 3, dtype=torch.float64))
    # A point on the box, reflected, is the reflected box's point.
    corner = torch.tensor([0.05, 0.02, -0.03], dtype=torch.float64)
    m = torch.diag(torch.tensor([1.0, -1.0, 1.0], dtype=torch.float64))
    torch.testing.assert_close(m @ (rotation[0, 0] @ corner),
                               mirrored_rotation[0, 0] @ (m @ corner))
    twice = mirror_y(mirrored_position, mirrored_rotation, flip)
    torch.testing.assert_close(twice[0], position)
    torch.testing.assert_close(twice[1], rotation)
