"""Sum or mean of the slices of a tensor that share an index, as `torch_geometric.utils.scatter`
computes them (the same operations), without importing torch_geometric: its import pulls in
torch._dynamo and takes seconds, longer than a `stacktamp predict` of 1000 pushes."""

from torch import Tensor

REDUCTIONS = ("sum", "mean")


def scatter(src: Tensor, index: Tensor, dim: int = 0, dim_size: int | None = None,
            reduce: str = "sum") -> Tensor:
    """Slice i of `src` along `dim` pooled into slice `index[i]` of the result, which has
    `dim_size` slices (default: `index.max() + 1`); an index no slice names gets zeros."""
    if reduce not in REDUCTIONS:
        raise ValueError(f"reduce: expected one of {REDUCTIONS}, got {reduce!r}")
    if index.dim() != 1:
        raise ValueError(f"index: expected one dimension, got {index.dim()}")
    dim = dim + src.dim() if dim < 0 else dim
    if dim_size is None:
        dim_size = int(index.max()) + 1 if index.numel() > 0 else 0
    size = (*src.shape[:dim], dim_size, *src.shape[dim + 1:])
    out = src.new_zeros(size).scatter_add_(dim, _broadcast(index, src, dim), src)
    if reduce == "sum":
        return out
    count = src.new_zeros(dim_size).scatter_add_(0, index, src.new_ones(src.shape[dim]))
    return out / _broadcast(count.clamp(min=1), out, dim)


def _broadcast(values: Tensor, like: Tensor, dim: int) -> Tensor:
    """The 1-D `values` laid along `dim` and expanded to `like`'s shape."""
    shape = (1,) * dim + (-1,) + (1,) * (like.dim() - dim - 1)
    return values.view(shape).expand_as(like)
