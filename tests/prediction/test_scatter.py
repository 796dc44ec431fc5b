"""The push model's scatter gives torch_geometric's sums and means, gradients included."""

import pytest
import torch

from prediction.scatter import scatter

pyg_scatter = pytest.importorskip("torch_geometric.utils").scatter


@pytest.mark.parametrize("reduce", ["sum", "mean"])
@pytest.mark.parametrize("dim", [0, 1, -1])
def test_sums_and_means_are_torch_geometrics(reduce: str, dim: int) -> None:
    generator = torch.Generator().manual_seed(0)
    src = torch.randn(7, 9, 5, generator=generator, requires_grad=True)
    index = torch.randint(0, 4, (src.shape[dim],), generator=generator)
    ours = scatter(src, index, dim=dim, dim_size=6, reduce=reduce)  # groups 4 and 5: empty
    theirs = pyg_scatter(src, index, dim=dim, dim_size=6, reduce=reduce)
    torch.testing.assert_close(ours, theirs, rtol=0, atol=0)
    weights = torch.randn(ours.shape, generator=generator)
    (ours_grad,) = torch.autograd.grad((ours * weights).sum(), src)
    (theirs_grad,) = torch.autograd.grad((theirs * weights).sum(), src)
    torch.testing.assert_close(ours_grad, theirs_grad, rtol=0, atol=0)


def test_the_size_defaults_to_the_largest_index_and_bad_reductions_are_refused() -> None:
    src = torch.ones(4, 2)
    out = scatter(src, torch.tensor([0, 2, 2, 0]))
    assert out.tolist() == [[2.0, 2.0], [0.0, 0.0], [2.0, 2.0]]
    with pytest.raises(ValueError, match="reduce"):
        scatter(src, torch.tensor([0, 1, 1, 0]), reduce="max")
