"""APM and PPM (thesis §4.2.4): encode-process-decode graph networks on bag graphs.

Encoder (vertex and global MLPs), `steps` residual GN blocks (`BagBlock`: edge,
vertex and global update, mean pooling) on dense complete graphs, decoder (vertex
MLP). The PPM regresses each vertex's position after h frames (as the change of its
position, standardized with training-set statistics); the APM classifies each vertex
as active (moves more than the threshold within h frames) with two logits, trained with
cross-entropy and read through a softmax.
"""

import dataclasses
from dataclasses import dataclass

import torch
from torch import Tensor, nn

from prediction.bag.graphs import EDGE_FEATURES, GLOBAL_FEATURES, NODE_FEATURES, BagGraphs

KINDS = ("apm", "ppm")


@dataclass(frozen=True)
class BagModelConfig:
    """Architecture of an APM or PPM."""

    kind: str
    """"apm" (active classifier) or "ppm" (position regression)."""
    horizon: int
    """Frames predicted ahead (1 or 5 in the thesis)."""
    latent: int = 48
    """Width of the vertex latents and MLPs."""
    message: int = 16
    """Width of the edge messages (the cost of a step is mostly N² × this)."""
    global_size: int = 16
    steps: int = 3
    """Core blocks (residual)."""
    active_threshold_m: float = 0.002
    """APM label: a vertex is active when it moves more than this within the horizon
    (2 mm per 0.1 s frame is 2 cm/s)."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind: expected one of {KINDS}, got {self.kind!r}")
        if self.horizon < 1 or self.steps < 1:
            raise ValueError(f"horizon and steps must be >= 1, got {self.horizon}, {self.steps}")
        for name in ("latent", "message", "global_size"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}: expected >= 1, got {getattr(self, name)}")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, values: dict) -> "BagModelConfig":
        return cls(**values)


@dataclass(frozen=True)
class BagNormalization:
    """Per-feature mean and standard deviation of a training set."""

    node_mean: Tensor
    node_std: Tensor
    edge_mean: Tensor
    edge_std: Tensor
    global_mean: Tensor
    global_std: Tensor
    delta_mean: Tensor
    """Of the position change over the horizon: [3]."""
    delta_std: Tensor

    @classmethod
    def of(cls, graphs: BagGraphs, delta: Tensor, min_std: float = 1e-3) -> "BagNormalization":
        """Statistics of the real vertices and edges of `graphs` and of the position
        changes `delta` [B, N, 3]."""
        def stats(values: Tensor) -> tuple[Tensor, Tensor]:
            values = values.double()
            return values.mean(0).float(), values.std(0).clamp_min(min_std).float()
        node_mean, node_std = stats(graphs.x[graphs.mask])
        edge_mean, edge_std = stats(graphs.edge_attr[graphs.edge_mask])
        # Flags stay 0/1: standardizing a rare flag would blow it up.
        node_mean[4], node_std[4], edge_mean[3], edge_std[3] = 0.0, 1.0, 0.0, 1.0
        return cls(node_mean, node_std, edge_mean, edge_std, *stats(graphs.u),
                   *stats(delta[graphs.mask]))

    @classmethod
    def identity(cls) -> "BagNormalization":
        return cls(torch.zeros(NODE_FEATURES), torch.ones(NODE_FEATURES),
                   torch.zeros(EDGE_FEATURES), torch.ones(EDGE_FEATURES),
                   torch.zeros(GLOBAL_FEATURES), torch.ones(GLOBAL_FEATURES),
                   torch.zeros(3), torch.ones(3))


class BagBlock(nn.Module):
    """One GN block (Battaglia et al. 2018) on dense graphs: edge, vertex, global update.

    The edge update φe(e, v_i, v_j, u) reads the input edge features rather than an edge
    latent carried from block to block: the graphs are complete (about 900 edges to 30
    vertices), and carrying 64-wide edge latents through batch-normalized MLPs as the
    push model does cost 2 s per batch of 64 graphs on these CPUs. Its first layer is
    computed per vertex and broadcast over the edges (the same function as concatenating
    first). Messages are averaged per receiving vertex, vertices per graph.
    """

    def __init__(self, latent: int, message: int, global_size: int) -> None:
        super().__init__()
        self.edge = nn.Linear(EDGE_FEATURES, message)
        self.source = nn.Linear(latent, message, bias=False)
        self.target = nn.Linear(latent, message, bias=False)
        self.edge_global = nn.Linear(global_size, message, bias=False)
        self.node = nn.Sequential(nn.Linear(latent + message + global_size, latent), nn.ReLU(),
                                  nn.Linear(latent, latent))
        self.glob = nn.Sequential(nn.Linear(global_size + latent, global_size), nn.ReLU(),
                                  nn.Linear(global_size, global_size))

    def forward(self, h: Tensor, edge_attr: Tensor, edge_weight: Tensor, u: Tensor,
                graphs: BagGraphs) -> tuple[Tensor, Tensor]:
        # h: [B, N, L], edge_attr: [B, N, N, 4] (standardized), edge_weight: [B, N, N, 1]
        # (1 for real edges), u: [B, G]
        messages = self.edge(edge_attr)
        messages += self.source(h)[:, :, None, :] + self.target(h)[:, None, :, :]
        messages += self.edge_global(u)[:, None, None, :]
        messages = torch.relu(messages) * edge_weight
        # received: [B, N, M], the mean over the n − 1 senders of each vertex
        counts = graphs.vertex_counts.clamp_min(2)[:, None, None].float()
        received = messages.sum(dim=1) / (counts - 1)
        n = h.shape[1]
        update = self.node(torch.cat([h, received, u[:, None, :].expand(-1, n, -1)], dim=-1))
        h = (h + update) * graphs.mask[..., None]
        pooled = h.sum(dim=1) / counts[:, 0]
        return h, u + self.glob(torch.cat([u, pooled], dim=-1))


class BagGNN(nn.Module):
    """An APM (2 logits per vertex) or a PPM (position change per vertex)."""

    def __init__(self, config: BagModelConfig,
                 normalization: BagNormalization | None = None) -> None:
        super().__init__()
        self.config = config
        normalization = normalization or BagNormalization.identity()
        for name, value in dataclasses.asdict(normalization).items():
            self.register_buffer(name, value.clone().float())
        latent, g = config.latent, config.global_size
        self.node_encoder = nn.Sequential(nn.Linear(NODE_FEATURES, latent), nn.ReLU(),
                                          nn.Linear(latent, latent))
        self.global_encoder = nn.Sequential(nn.Linear(GLOBAL_FEATURES, g), nn.ReLU(),
                                            nn.Linear(g, g))
        self.blocks = nn.ModuleList([BagBlock(latent, config.message, g)
                                     for _ in range(config.steps)])
        self.decoder = nn.Sequential(nn.Linear(latent, latent), nn.ReLU(),
                                     nn.Linear(latent, 2 if config.kind == "apm" else 3))

    def forward(self, graphs: BagGraphs) -> Tensor:
        """Raw output per vertex: logits [B, N, 2] (APM) or standardized change [B, N, 3]."""
        x = (graphs.x - self.node_mean) / self.node_std
        edge_attr = (graphs.edge_attr - self.edge_mean) / self.edge_std
        u = self.global_encoder((graphs.u - self.global_mean) / self.global_std)
        h = self.node_encoder(x)
        edge_weight = graphs.edge_mask[..., None].float()
        for block in self.blocks:
            h, u = block(h, edge_attr, edge_weight, u, graphs)
        return self.decoder(h)

    def active_labels(self, graphs: BagGraphs, position_after: Tensor) -> Tensor:
        """Ground-truth active flags [B, N] (int64) for positions after the step [B, N, 3]."""
        moved = torch.linalg.vector_norm(position_after - graphs.position, dim=-1)
        return (moved > self.config.active_threshold_m).long()

    def loss(self, graphs: BagGraphs, position_after: Tensor) -> Tensor:
        """Cross-entropy of the active flags (APM) or MSE of the standardized change (PPM),
        over the real vertices."""
        output = self(graphs)[graphs.mask]
        if self.config.kind == "apm":
            labels = self.active_labels(graphs, position_after)[graphs.mask]
            return nn.functional.cross_entropy(output, labels)
        change = (position_after - graphs.position)[graphs.mask]
        return nn.functional.mse_loss(output, (change - self.delta_mean) / self.delta_std)

    def predict_position(self, graphs: BagGraphs) -> Tensor:
        """PPM: positions after the step in the action frame [B, N, 3]."""
        if self.config.kind != "ppm":
            raise ValueError("predict_position needs a PPM")
        return graphs.position + self(graphs) * self.delta_std + self.delta_mean

    def active_probability(self, graphs: BagGraphs) -> Tensor:
        """APM: probability that each vertex moves within the step [B, N] (softmax)."""
        if self.config.kind != "apm":
            raise ValueError("active_probability needs an APM")
        return torch.softmax(self(graphs), dim=-1)[..., 1]
