"""The push graph network: rotation output, permutation invariance, training, resume."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch

from prediction.orthogonalize import orthogonalize, orthogonalize_svd
from prediction.push.data import PushData, split_by_scene
from prediction.push.graphs import quat_to_rotation, scene_graphs, shape_descriptors, unflatten
from prediction.push.model import (
    CONFIGS,
    THESIS_CONFIG,
    PushGNN,
    PushModelConfig,
    fold_batch_norm,
)
from prediction.push.shards import DatasetSpec, generate
from prediction.push.training import TrainConfig, evaluate, load_weights, save_weights, train

TINY = PushModelConfig(encoder_mlp=(16,), decoder_mlp=(16,), edge_mlp=(16,), node_mlp=(16,),
                       global_mlp=(8,), steps=2)


def _scenes(b: int, k: int, seed: int = 0):
    generator = torch.Generator().manual_seed(seed)
    position = torch.rand(b, k, 3, generator=generator) * torch.tensor([0.6, 0.6, 0.1])
    rotation = quat_to_rotation(torch.randn(b, k, 4, generator=generator))
    size = 0.05 + 0.15 * torch.rand(b, k, 3, generator=generator)
    kind = torch.randint(0, 2, (b, k), generator=generator)
    size = shape_descriptors(size, kind)  # [B, K, 4]: bounding box and shape kind
    angle = 6.3 * torch.rand(b, generator=generator)
    direction = torch.stack([torch.cos(angle), torch.sin(angle), torch.zeros(b)], -1)
    end = torch.rand(b, 3, generator=generator) * 0.3
    return position, rotation, size, direction, end


def _trained_bn(config: PushModelConfig) -> PushGNN:
    """A randomly initialised model whose batch-norm statistics have seen data."""
    torch.manual_seed(0)
    model = PushGNN(config)
    position, rotation, size, direction, end = _scenes(64, 4, seed=5)
    graphs, _ = scene_graphs(position, rotation, size, torch.ones(64, 4, dtype=torch.bool),
                             direction, end)
    model.train()
    with torch.no_grad():
        model(graphs)
    return model.eval()


def test_symmetric_orthogonalization_gives_the_nearest_rotation() -> None:
    matrices = torch.randn(500, 3, 3, dtype=torch.float64)
    rotation = orthogonalize(matrices)
    eye = torch.eye(3, dtype=torch.float64).expand(500, 3, 3)
    torch.testing.assert_close(rotation @ rotation.transpose(-1, -2), eye)
    torch.testing.assert_close(torch.linalg.det(rotation), torch.ones(500, dtype=torch.float64))
    true = quat_to_rotation(torch.randn(50, 4, dtype=torch.float64))
    torch.testing.assert_close(orthogonalize(true), true)
    torch.testing.assert_close(orthogonalize(true + 1e-3 * torch.randn(50, 3, 3,
                                                                       dtype=torch.float64)),
                               true, atol=5e-3, rtol=0)
    # No other rotation among random ones is nearer to the matrix.
    others = quat_to_rotation(torch.randn(200, 4, dtype=torch.float64))
    best = torch.linalg.matrix_norm(rotation[:1] - matrices[:1])
    assert torch.all(torch.linalg.matrix_norm(others - matrices[:1]) >= best - 1e-12)


@pytest.mark.parametrize("name", ["default", "thesis"])
def test_shuffling_objects_permutes_the_predictions(name: str) -> None:
    model = _trained_bn(CONFIGS[name] if name == "thesis" else
                        PushModelConfig(steps=3, edge_mlp=(32, 32), node_mlp=(32, 32)))
    position, rotation, size, direction, end = _scenes(3, 5, seed=1)
    mask = torch.ones(3, 5, dtype=torch.bool)
    permutation = torch.tensor([3, 0, 4, 2, 1])
    with torch.no_grad():
        graphs, _ = scene_graphs(position, rotation, size, mask, direction, end)
        shuffled, _ = scene_graphs(position[:, permutation], rotation[:, permutation],
                                   size[:, permutation], mask, direction, end)
        out = unflatten(torch.cat([p.flatten(1) for p in model.predict(graphs)], 1), graphs)
        out_shuffled = unflatten(torch.cat([p.flatten(1) for p in model.predict(shuffled)], 1),
                                 shuffled)
    torch.testing.assert_close(out_shuffled, out[:, permutation], atol=2e-5, rtol=1e-4)


def test_thesis_configuration_is_the_described_architecture() -> None:
    model = PushGNN(THESIS_CONFIG)
    assert len(model.blocks) == 10 and len({id(b) for b in model.blocks}) == 10
    block = model.blocks[1]
    linears = [m.out_features for m in block.edge_mlp.modules() if isinstance(m, torch.nn.Linear)]
    assert linears == [128, 96]
    linears = [m.out_features for m in block.node_mlp.modules() if isinstance(m, torch.nn.Linear)]
    assert linears == [256, 128, 96]
    linears = [m.out_features for m in block.global_mlp.modules()
               if isinstance(m, torch.nn.Linear)]
    assert linears == [64, 64]
    assert any(isinstance(m, torch.nn.BatchNorm1d) for m in block.modules())
    assert not (THESIS_CONFIG.predict_delta or THESIS_CONFIG.normalize or THESIS_CONFIG.residual)
    shared = PushGNN(PushModelConfig(shared_weights=True))
    assert len({id(b) for b in shared.blocks}) == 2


def test_folding_batch_norm_keeps_the_function() -> None:
    model = _trained_bn(PushModelConfig(steps=3))
    position, rotation, size, direction, end = _scenes(8, 3, seed=2)
    graphs, _ = scene_graphs(position, rotation, size, torch.ones(8, 3, dtype=torch.bool),
                             direction, end)
    with torch.no_grad():
        torch.testing.assert_close(fold_batch_norm(model)(graphs), model(graphs), atol=1e-5,
                                   rtol=1e-4)


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A few hundred generated pushes in scenes of 1-2 boxes."""
    folder = tmp_path_factory.mktemp("push") / "data"
    generate(folder, DatasetSpec(seed=11, scenes=10, pushes_per_scene=30, scenes_per_shard=5,
                                 min_objects=1, max_objects=2))
    return folder


def test_a_tiny_training_run_reduces_the_loss(tiny_data: Path, tmp_path: Path) -> None:
    data = PushData.load(tiny_data)
    assert len(data) == 300 and set(data.n_objects.tolist()) <= {1, 2}
    config = TrainConfig(data=str(tiny_data), model=TINY, epochs=6, batch=32, lr=3e-3,
                         patience=10)
    result = train(config, tmp_path / "run.ckpt", data=data)
    losses = [r.train_loss for r in result.history]
    assert losses[-1] < 0.8 * losses[0]
    assert {len(v) for v in result.splits.values()} and \
        sum(len(v) for v in result.splits.values()) == len(data)
    save_weights(tmp_path / "w.pt", result.model, {"train_config": config.to_dict()})
    loaded, metadata = load_weights(tmp_path / "w.pt")
    assert metadata["train_config"]["epochs"] == 6
    index = result.splits["val"]
    np.testing.assert_allclose(evaluate(loaded, data, index).position_m,
                               evaluate(result.model, data, index).position_m, atol=1e-6)


def test_an_interrupted_run_resumes_to_the_same_weights(tiny_data: Path, tmp_path: Path) -> None:
    data = PushData.load(tiny_data)
    config = TrainConfig(data=str(tiny_data), model=TINY, epochs=3, batch=64, patience=10)
    straight = train(config, tmp_path / "straight.ckpt", data=data)
    # "Interrupted" after one epoch: a run with a zero time budget stops after it.
    partial = train(config, tmp_path / "resumed.ckpt", max_minutes=0.0, data=data)
    assert len(partial.history) == 1 and partial.stopped == "time budget"
    resumed = train(config, tmp_path / "resumed.ckpt", data=data)
    assert len(resumed.history) == 3
    for key, value in straight.model.state_dict().items():
        torch.testing.assert_close(resumed.model.state_dict()[key], value)
    other = TrainConfig(data=str(tiny_data), model=TINY, epochs=3, batch=32)
    from perception.errors import InputError

    with pytest.raises(InputError, match="other parameters"):
        train(other, tmp_path / "resumed.ckpt", data=data)


def test_split_is_by_scene_and_seeded() -> None:
    scene_index = np.repeat(np.arange(20), 7)
    splits = split_by_scene(scene_index, seed=4)
    scenes = {name: set(scene_index[index].tolist()) for name, index in splits.items()}
    assert [len(s) for s in scenes.values()] == [14, 4, 2]
    assert not (scenes["train"] & scenes["val"] or scenes["train"] & scenes["test"]
                or scenes["val"] & scenes["test"])
    again = split_by_scene(scene_index, seed=4)
    assert all(np.array_equal(splits[k], again[k]) for k in splits)


def test_fast_orthogonalization_agrees_with_the_svd() -> None:
    near = quat_to_rotation(torch.randn(300, 4)) + 0.05 * torch.randn(300, 3, 3)
    far = torch.randn(300, 3, 3)
    for matrices in (near, far, -near):
        torch.testing.assert_close(orthogonalize(matrices), orthogonalize_svd(matrices),
                                   atol=2e-5, rtol=0)


@pytest.mark.parametrize("aggregation", [("sum", "sum"), ("mean", "sum"), ("mean", "mean")])
@pytest.mark.parametrize("k", [1, 4])
def test_dense_layout_computes_the_same_function(aggregation: tuple[str, str], k: int) -> None:
    from prediction.push.graphs import dense_edges

    model = _trained_bn(PushModelConfig(steps=3, edge_mlp=(32, 32), node_mlp=(32, 32),
                                        global_aggregation=aggregation[0],
                                        node_aggregation=aggregation[1]))
    position, rotation, size, direction, end = _scenes(6, k, seed=3)
    graphs, _ = scene_graphs(position, rotation, size, torch.ones(6, k, dtype=torch.bool),
                             direction, end)
    x = unflatten(graphs.x, graphs)
    with torch.no_grad():
        torch.testing.assert_close(model.forward_dense(x, dense_edges(x)),
                                   unflatten(model(graphs), graphs), atol=2e-5, rtol=1e-4)
    with pytest.raises(RuntimeError, match="evaluation mode"):
        model.train().forward_dense(x, dense_edges(x))


def test_only_a_model_with_the_shape_feature_reads_the_shape_kind() -> None:
    position, rotation, size, direction, end = _scenes(8, 3, seed=4)
    mask = torch.ones(8, 3, dtype=torch.bool)
    flipped = size.clone()
    flipped[..., 3] = 1.0 - flipped[..., 3]
    for shape_feature in (False, True):
        model = _trained_bn(dataclasses.replace(TINY, shape_feature=shape_feature))
        assert model.node_encoder.first.linear.in_features == 15 + shape_feature
        with torch.no_grad():
            outputs = [model(scene_graphs(position, rotation, s, mask, direction, end)[0])
                       for s in (size, flipped)]
        assert torch.equal(*outputs) != shape_feature
