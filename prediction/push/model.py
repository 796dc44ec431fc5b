"""Encode-process-decode graph network for push effects (thesis §4.1.3).

The encoder maps vertex and edge features independently into latent vectors; the
processor applies a full graph network block (edge, vertex and global update, sum
aggregation, batch normalization) `steps` times; the decoder maps each vertex's latent
vector to its pose after the push in the action frame: position (3) and rotation matrix
(9), made a proper rotation by symmetric orthogonalization (SVD).

`THESIS_CONFIG` is the thesis architecture: encoder/decoder MLPs [64, 64], ten separate
core blocks with edge MLP [128, 96], vertex MLP [256, 128, 96], global MLP [64, 64],
absolute poses as output, no normalization. `PushModelConfig()` (the default) keeps
the layer sizes and adds what measured better here: the output is the change of the
pose (residual), inputs and outputs are standardized with statistics of the training
set (`Normalization`, passed in as in learned_simulator), and the blocks after the
first add their output to their input (residual latent updates). `small` (shipped: 5
narrower blocks) trains and predicts several times faster at the same accuracy on this
data; `small-mean` pools by mean instead of sum, which keeps the scale of the pooled
messages independent of the number of objects and generalizes from 2-3 to 6-8 objects
(docs/benchmarks.md, "Push prediction").

The first layer of each MLP that reads gathered inputs (an edge reads its two vertices
and its scene's global) is computed per vertex and per scene and then gathered, which is
the same function as concatenating first but several times cheaper on dense graphs.
"""

import copy
import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import torch
from torch import Tensor, nn

from prediction.orthogonalize import orthogonalize
from prediction.push.graphs import (
    BOX_NODE_FEATURES,
    EDGE_FEATURES,
    NODE_FEATURES,
    POSE_FEATURES,
    SceneGraphs,
)
from prediction.scatter import scatter


@dataclass(frozen=True)
class PushModelConfig:
    """Architecture of the push graph network."""

    encoder_mlp: tuple[int, ...] = (64, 64)
    decoder_mlp: tuple[int, ...] = (64, 64)
    edge_mlp: tuple[int, ...] = (128, 96)
    node_mlp: tuple[int, ...] = (256, 128, 96)
    global_mlp: tuple[int, ...] = (64, 64)
    steps: int = 10
    """Applications of the core block."""
    shared_weights: bool = False
    """One set of core weights for steps 2..`steps` (step 1 maps encoder to core sizes)."""
    residual: bool = True
    """Steps 2..`steps` add their output to their input latent vectors."""
    predict_delta: bool = True
    """Output the pose change (added to the input pose) instead of the pose."""
    normalize: bool = True
    """Standardize inputs and outputs with training-set statistics."""
    global_aggregation: str = "sum"
    """How the global update pools vertices and edges: "sum" (thesis) or "mean" (the same
    scale for any number of objects)."""
    node_aggregation: str = "sum"
    """How a vertex pools its incoming edges: "sum" (thesis) or "mean"."""
    shape_feature: bool = False
    """Read each vertex's shape kind (box or cylinder) besides its bounding box; the
    thesis's vertex (and the boxes-only models) has no such feature."""

    @property
    def node_inputs(self) -> int:
        """How many of the graphs' vertex features the network reads (the first ones)."""
        return NODE_FEATURES if self.shape_feature else BOX_NODE_FEATURES

    def __post_init__(self) -> None:
        for name in ("encoder_mlp", "decoder_mlp", "edge_mlp", "node_mlp", "global_mlp"):
            sizes = getattr(self, name)
            if not sizes or any(int(s) < 1 for s in sizes):
                raise ValueError(f"{name}: expected layer sizes >= 1, got {sizes}")
            object.__setattr__(self, name, tuple(int(s) for s in sizes))
        if self.steps < 1:
            raise ValueError(f"steps: expected >= 1, got {self.steps}")
        for name in ("global_aggregation", "node_aggregation"):
            if getattr(self, name) not in ("sum", "mean"):
                raise ValueError(f"{name}: expected 'sum' or 'mean', got "
                                 f"{getattr(self, name)!r}")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, values: dict) -> "PushModelConfig":
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown model config key(s) {unknown}; expected {sorted(known)}")
        return cls(**values)


THESIS_CONFIG = PushModelConfig(residual=False, predict_delta=False, normalize=False)
"""The thesis's network as described in §4.1.3."""

CONFIGS = {
    "default": PushModelConfig(),
    "thesis": THESIS_CONFIG,
    "small": PushModelConfig(edge_mlp=(64, 64), node_mlp=(128, 64), global_mlp=(32, 32),
                             encoder_mlp=(64, 64), decoder_mlp=(64, 64), steps=5),
    "small-global-mean": PushModelConfig(
        edge_mlp=(64, 64), node_mlp=(128, 64), global_mlp=(32, 32), steps=5,
        global_aggregation="mean"),
    "small-mean": PushModelConfig(
        edge_mlp=(64, 64), node_mlp=(128, 64), global_mlp=(32, 32), steps=5,
        global_aggregation="mean", node_aggregation="mean"),
    "small-mean-shapes": PushModelConfig(
        edge_mlp=(64, 64), node_mlp=(128, 64), global_mlp=(32, 32), steps=5,
        global_aggregation="mean", node_aggregation="mean", shape_feature=True),
    "medium-mean-shapes": PushModelConfig(
        encoder_mlp=(128, 128), decoder_mlp=(128, 128), edge_mlp=(128, 128),
        node_mlp=(256, 128), global_mlp=(64, 64), steps=5, global_aggregation="mean",
        node_aggregation="mean", shape_feature=True),
}
"""Named configurations for `stacktamp train push --config NAME`."""


@dataclass(frozen=True)
class Normalization:
    """Per-feature mean and standard deviation of a training set."""

    node_mean: Tensor
    """[F]: F = `PushModelConfig.node_inputs`"""
    node_std: Tensor
    """[F]"""
    edge_mean: Tensor
    """[3]"""
    edge_std: Tensor
    """[3]"""
    target_mean: Tensor
    """[12]: of the pose change if the model predicts deltas, else of the pose."""
    target_std: Tensor
    """[12]"""

    @classmethod
    def identity(cls, node_inputs: int = BOX_NODE_FEATURES) -> "Normalization":
        return cls(torch.zeros(node_inputs), torch.ones(node_inputs),
                   torch.zeros(EDGE_FEATURES), torch.ones(EDGE_FEATURES),
                   torch.zeros(POSE_FEATURES), torch.ones(POSE_FEATURES))

    @classmethod
    def of(cls, x: Tensor, edge_attr: Tensor, target: Tensor, min_std: float = 1e-2
           ) -> "Normalization":
        """Statistics of vertex features [V, F], edge features [E, 3], targets [V, 12]."""
        def stats(values: Tensor) -> tuple[Tensor, Tensor]:
            values = values.double()
            return values.mean(0).float(), values.std(0).clamp_min(min_std).float()
        return cls(*stats(x), *stats(edge_attr), *stats(target))


class GatheredLinear(nn.Module):
    """Linear map of a concatenation of parts, each gathered by its own index.

    `forward([(x_k, index_k), ...]) = Σ_k (x_k W_kᵀ)[index_k] + b`: equal to
    `Linear(cat([x_k[index_k]]))`, but each part is multiplied before it is gathered.
    """

    def __init__(self, part_sizes: Sequence[int], out_size: int) -> None:
        super().__init__()
        self.part_sizes = tuple(part_sizes)
        self.linear = nn.Linear(sum(part_sizes), out_size)

    def weights(self) -> tuple[Tensor, ...]:
        """The weight block of each part: [out, part_size] each."""
        return self.linear.weight.split(self.part_sizes, dim=1)

    def forward(self, parts: Sequence[tuple[Tensor, Tensor | None]]) -> Tensor:
        (first, first_index), *rest = parts
        weights = self.weights()
        if first_index is None:  # bias and the first product in one call
            out = torch.addmm(self.linear.bias, first, weights[0].T)
        else:
            out = (first @ weights[0].T).index_select(0, first_index) + self.linear.bias
        for (values, index), weight in zip(rest, weights[1:], strict=True):
            projected = values @ weight.T
            out += projected if index is None else projected.index_select(0, index)
        return out


class MLP(nn.Module):
    """Linear → BatchNorm → ReLU per layer; the first layer reads gathered parts."""

    def __init__(self, part_sizes: Sequence[int], sizes: Sequence[int]) -> None:
        super().__init__()
        self.first = GatheredLinear(part_sizes, sizes[0])
        layers: list[nn.Module] = [nn.BatchNorm1d(sizes[0]), nn.ReLU()]
        for previous, size in zip(sizes[:-1], sizes[1:], strict=True):
            layers += [nn.Linear(previous, size), nn.BatchNorm1d(size), nn.ReLU()]
        self.rest = nn.Sequential(*layers)
        self.out_size = sizes[-1]

    def forward(self, parts: Sequence[tuple[Tensor, Tensor | None]]) -> Tensor:
        return self.rest(self.first(parts))


class GraphNetworkBlock(nn.Module):
    """Full GN block (Battaglia et al. 2018): edge, then vertex, then global update."""

    def __init__(self, edge_in: int, node_in: int, global_in: int,
                 config: PushModelConfig) -> None:
        super().__init__()
        self.edge_mlp = MLP((edge_in, node_in, node_in, global_in), config.edge_mlp)
        edge_out = self.edge_mlp.out_size
        self.node_mlp = MLP((node_in, edge_out, global_in), config.node_mlp)
        node_out = self.node_mlp.out_size
        self.global_mlp = MLP((global_in, node_out, edge_out), config.global_mlp)
        self.global_reduce = config.global_aggregation
        self.node_reduce = config.node_aggregation

    def forward(self, x: Tensor, edge_attr: Tensor, u: Tensor, graphs: SceneGraphs
                ) -> tuple[Tensor, Tensor, Tensor]:
        # x: [V, F_v], edge_attr: [E, F_e], u: [B, F_u]
        source, target = graphs.edge_index
        edge_batch = graphs.batch.index_select(0, source)
        # edge_attr: [E, F_e'] from [e_ij, v_i, v_j, u]; the scene's global is added to
        # the source vertex's part before gathering (batch[source] is the edge's scene).
        w_edge, w_source, w_target, w_global = self.edge_mlp.first.weights()
        # source_part, target_part: [V, H]
        source_part = torch.addmm((u @ w_global.T).index_select(0, graphs.batch), x, w_source.T)
        target_part = x @ w_target.T
        hidden = torch.addmm(self.edge_mlp.first.linear.bias, edge_attr, w_edge.T)
        hidden += source_part.index_select(0, source)
        hidden += target_part.index_select(0, target)
        edge_attr = self.edge_mlp.rest(hidden)
        # received: [V, F_e'], pooled over incoming edges
        received = scatter(edge_attr, target, dim=0, dim_size=x.shape[0], reduce=self.node_reduce)
        x = self.node_mlp([(x, None), (received, None), (u, graphs.batch)])
        # u: [B, F_u'] from [u, Σ v, Σ e]
        node_pool = scatter(x, graphs.batch, dim=0, dim_size=graphs.num_graphs,
                            reduce=self.global_reduce)
        edge_pool = scatter(edge_attr, edge_batch, dim=0, dim_size=graphs.num_graphs,
                            reduce=self.global_reduce)
        u = self.global_mlp([(u, None), (node_pool, None), (edge_pool, None)])
        return x, edge_attr, u


    def forward_dense(self, x: Tensor, edge_attr: Tensor, u: Tensor
                      ) -> tuple[Tensor, Tensor, Tensor]:
        """The same update on B complete graphs of K vertices in dense layout.

        `x` [B, K, F_v], `edge_attr` [B, K, K, F_e] (edge i → j at [b, i, j]; the diagonal
        is computed but left out of every sum), `u` [B, F_u]. Evaluation mode only: batch
        statistics would include the diagonal.
        """
        b, k, _ = x.shape
        w_edge, w_source, w_target, w_global = self.edge_mlp.first.weights()
        # source_part, target_part: [B, K, H]
        source_part = x @ w_source.T + (u @ w_global.T)[:, None, :]
        target_part = x @ w_target.T
        hidden = torch.addmm(self.edge_mlp.first.linear.bias, edge_attr.reshape(b * k * k, -1),
                             w_edge.T).view(b, k, k, -1)
        hidden += source_part[:, :, None, :]
        hidden += target_part[:, None, :, :]
        edge_attr = self.edge_mlp.rest(hidden.view(b * k * k, -1)).view(b, k, k, -1)
        diagonal = torch.diagonal(edge_attr, dim1=1, dim2=2).transpose(1, 2)
        # received: [B, K, F_e'], Σ over sources i ≠ j
        received = edge_attr.sum(dim=1) - diagonal
        edge_total = received.sum(dim=1)
        if self.node_reduce == "mean":
            received = received / max(k - 1, 1)
        x = self.node_mlp([(x.reshape(b * k, -1), None), (received.reshape(b * k, -1), None),
                           (u, torch.arange(b, device=x.device).repeat_interleave(k))])
        x = x.view(b, k, -1)
        node_pool, edge_pool = x.sum(dim=1), edge_total
        if self.global_reduce == "mean":
            node_pool, edge_pool = node_pool / k, edge_pool / max(k * (k - 1), 1)
        u = self.global_mlp([(u, None), (node_pool, None), (edge_pool, None)])
        return x, edge_attr, u


class PushGNN(nn.Module):
    """Predicts every object's pose after a push from an action-centric scene graph."""

    def __init__(self, config: PushModelConfig = PushModelConfig(),
                 normalization: Normalization | None = None) -> None:
        super().__init__()
        self.config = config
        normalization = normalization or Normalization.identity(config.node_inputs)
        for name in ("node_mean", "node_std", "edge_mean", "edge_std", "target_mean",
                     "target_std"):
            self.register_buffer(name, getattr(normalization, name).clone().float())
        latent = config.encoder_mlp[-1]
        self.node_encoder = MLP((config.node_inputs,), config.encoder_mlp)
        self.edge_encoder = MLP((EDGE_FEATURES,), config.encoder_mlp)
        self.global_latent = nn.Parameter(torch.zeros(config.global_mlp[-1]))
        """The scene-level input: no global features (the action is in the frame)."""
        first = GraphNetworkBlock(latent, latent, config.global_mlp[-1], config)
        sizes = (first.edge_mlp.out_size, first.node_mlp.out_size, first.global_mlp.out_size)
        count = config.steps - 1
        if config.shared_weights and count:
            shared = GraphNetworkBlock(*sizes, config)
            self.blocks = nn.ModuleList([first] + [shared] * count)
        else:
            self.blocks = nn.ModuleList([first] + [GraphNetworkBlock(*sizes, config)
                                                   for _ in range(count)])
        self.decoder = MLP((sizes[1],), config.decoder_mlp)
        self.output = nn.Linear(config.decoder_mlp[-1], POSE_FEATURES)

    @property
    def normalization(self) -> Normalization:
        return Normalization(self.node_mean, self.node_std, self.edge_mean, self.edge_std,
                             self.target_mean, self.target_std)

    def forward(self, graphs: SceneGraphs) -> Tensor:
        """The network's raw output per vertex, in standardized target units: [V, 12]."""
        x = graphs.x[:, :self.config.node_inputs]
        edge_attr = graphs.edge_attr
        if self.config.normalize:
            x = (x - self.node_mean) / self.node_std
            edge_attr = (edge_attr - self.edge_mean) / self.edge_std
        # x: [V, L], edge_attr: [E, L], u: [B, L_u]
        x = self.node_encoder([(x, None)])
        edge_attr = self.edge_encoder([(edge_attr, None)])
        u = self.global_latent.expand(graphs.num_graphs, -1)
        for step, block in enumerate(self.blocks):
            new_x, new_edge_attr, new_u = block(x, edge_attr, u, graphs)
            if self.config.residual and step > 0:
                x, edge_attr, u = x + new_x, edge_attr + new_edge_attr, u + new_u
            else:
                x, edge_attr, u = new_x, new_edge_attr, new_u
        return self.output(self.decoder([(x, None)]))

    def forward_dense(self, x: Tensor, edge_attr: Tensor) -> Tensor:
        """`forward` for B complete graphs of K vertices: `x` [B, K, 16], `edge_attr`
        [B, K, K, 3] (`prediction.push.graphs.dense_graphs`); output [B, K, 12]. Evaluation
        mode only. Faster than the edge-list layout when every scene has K objects."""
        if self.training:
            raise RuntimeError("forward_dense is for evaluation mode (batch statistics would "
                               "include the diagonal edges)")
        b, k, _ = x.shape
        x = x[..., :self.config.node_inputs]
        if self.config.normalize:
            x = (x - self.node_mean) / self.node_std
            edge_attr = (edge_attr - self.edge_mean) / self.edge_std
        x = self.node_encoder([(x.reshape(b * k, -1), None)]).view(b, k, -1)
        edge_attr = self.edge_encoder([(edge_attr.reshape(b * k * k, -1), None)])
        edge_attr = edge_attr.view(b, k, k, -1)
        u = self.global_latent.expand(b, -1)
        for step, block in enumerate(self.blocks):
            new_x, new_edge_attr, new_u = block.forward_dense(x, edge_attr, u)
            if self.config.residual and step > 0:
                x, edge_attr, u = x + new_x, edge_attr + new_edge_attr, u + new_u
            else:
                x, edge_attr, u = new_x, new_edge_attr, new_u
        return self.output(self.decoder([(x.reshape(b * k, -1), None)])).view(b, k, -1)

    def predict_dense(self, x: Tensor, edge_attr: Tensor) -> tuple[Tensor, Tensor]:
        """Position [B, K, 3] and rotation [B, K, 3, 3] after the push, action frame."""
        b, k, _ = x.shape
        pose = self.forward_dense(x, edge_attr).reshape(b * k, -1) * self.target_std \
            + self.target_mean
        if self.config.predict_delta:
            pose = pose + x.reshape(b * k, -1)[:, :POSE_FEATURES]
        rotation = orthogonalize(pose[:, 3:].reshape(-1, 3, 3))
        return pose[:, :3].view(b, k, 3), rotation.view(b, k, 3, 3)

    def target(self, graphs: SceneGraphs, position_after: Tensor, rotation_after: Tensor
               ) -> Tensor:
        """The training target [V, 12] for poses after the push ([V, 3], [V, 3, 3], action
        frame), in the units of `forward`'s output."""
        pose = torch.cat([position_after, rotation_after.flatten(-2)], dim=-1)
        if self.config.predict_delta:
            pose = pose - graphs.x[:, :POSE_FEATURES]
        return (pose - self.target_mean) / self.target_std

    def loss(self, graphs: SceneGraphs, position_after: Tensor, rotation_after: Tensor,
             huber_delta: float | None = None) -> Tensor:
        """MSE over position and rotation (not size), as thesis §4.1.3; with `huber_delta`
        the Huber loss instead (quadratic below, linear above that many standard units)."""
        output = self(graphs)
        target = self.target(graphs, position_after, rotation_after)
        if huber_delta is None:
            return nn.functional.mse_loss(output, target)
        return nn.functional.huber_loss(output, target, delta=huber_delta) / huber_delta

    def poses(self, output: Tensor, graphs: SceneGraphs) -> tuple[Tensor, Tensor]:
        """Position [V, 3] and rotation [V, 3, 3] (orthogonalized) in the action frame."""
        pose = output * self.target_std + self.target_mean
        if self.config.predict_delta:
            pose = pose + graphs.x[:, :POSE_FEATURES]
        return pose[:, :3], orthogonalize(pose[:, 3:].reshape(-1, 3, 3))

    def predict(self, graphs: SceneGraphs) -> tuple[Tensor, Tensor]:
        """Position [V, 3] and rotation [V, 3, 3] after the push, in the action frame."""
        return self.poses(self(graphs), graphs)


def _fold(linear: nn.Linear, norm: nn.BatchNorm1d) -> None:
    scale = norm.weight / torch.sqrt(norm.running_var + norm.eps)
    linear.weight.mul_(scale[:, None])
    linear.bias.copy_((linear.bias - norm.running_mean) * scale + norm.bias)


def fold_batch_norm(model: PushGNN) -> PushGNN:
    """A copy for inference with every batch normalization folded into the linear layer
    before it (the same function as `model` in evaluation mode, fewer passes over memory)."""
    folded = copy.deepcopy(model).eval()
    with torch.no_grad():
        for mlp in [m for m in folded.modules() if isinstance(m, MLP)]:
            layers = list(mlp.rest)
            linears = [mlp.first.linear] + [m for m in layers if isinstance(m, nn.Linear)]
            norms = [m for m in layers if isinstance(m, nn.BatchNorm1d)]
            for linear, norm in zip(linears, norms, strict=True):
                _fold(linear, norm)
            mlp.rest = nn.Sequential(*[nn.ReLU(inplace=True) if isinstance(m, nn.ReLU) else m
                                       for m in layers if not isinstance(m, nn.BatchNorm1d)])
    for parameter in folded.parameters():
        parameter.requires_grad_(False)
    return folded
