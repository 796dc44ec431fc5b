"""ACT relation from separating planes (thesis §3.3.1) and the first support hypothesis.

ACT(B, A) (B acts on A due to gravity) holds when B lies above the separating plane of the
pair and A below it; then SUPP(A, B). The plane's normal is the pair's mean contact normal,
and the plane's angle to the gravity vector is α = asin(|n_z|): a plane with α < α_max is
vertical and handled by the strategy's `VerticalPlanePolicy`.
"""

import numpy as np

from perception.parameters import SupportParameters
from perception.support.contacts import ContactField
from perception.support.strategy import ExtractionStrategy, VerticalPlanePolicy
from perception.support_graph import SupportKind

NO_EDGE, ACT_EDGE, UNKNOWN_EDGE, TOP_DOWN_EDGE = 0, 1, 2, 3
"""Edge codes of the (m, N, N) kind tensors: kinds[k, a, b] != 0 means SUPP(a, b) in sample k."""
KIND_OF_CODE = {
    ACT_EDGE: SupportKind.ACT,
    UNKNOWN_EDGE: SupportKind.UNKNOWN,
    TOP_DOWN_EDGE: SupportKind.TOP_DOWN,
}

_EXACTLY_VERTICAL = 1e-9
"""|n_z| below this is a vertical plane even for α0, where the object centres' heights decide."""


def act_support(
    field: ContactField,
    center_z_m: np.ndarray,
    strategy: ExtractionStrategy,
    params: SupportParameters,
) -> np.ndarray:
    """Support codes (m, N, N) from ACT: SUPP(a, b) where b acts on a; node 0 is the table.

    `center_z_m` (m, N) are the nodes' centre heights (the table's entry is unused). The table
    supports every object touching it and is never supported.
    """
    m, n, _ = field.touching.shape
    kinds = np.zeros((m, n, n), dtype=np.int8)
    upper = np.triu(np.ones((n, n), dtype=bool), k=1)
    upper[0, :] = False  # table pairs below
    touching = field.touching & upper
    normal_z = field.normal[..., 2]  # > 0: the column node lies above the row node's plane

    sin_max = np.sin(strategy.vertical_angle_max_rad(params))
    vertical = touching & (np.abs(normal_z) < sin_max)
    decided = touching & ~vertical
    # Exactly vertical planes under α0: the node whose centre is higher acts (ties: row supports).
    tie = np.abs(normal_z) <= _EXACTLY_VERTICAL
    column_higher = center_z_m[:, None, :] >= center_z_m[:, :, None]
    column_above = np.where(tie, column_higher, normal_z > 0.0)

    rows_support = decided & column_above  # SUPP(row, column)
    columns_support = decided & ~column_above  # SUPP(column, row)
    kinds[rows_support] = ACT_EDGE
    kinds[np.swapaxes(columns_support, 1, 2)] = ACT_EDGE
    if strategy.vertical is VerticalPlanePolicy.ALPHA10S:
        kinds[vertical] = UNKNOWN_EDGE
        kinds[np.swapaxes(vertical, 1, 2)] = UNKNOWN_EDGE

    kinds[:, 0, 1:][field.touching[:, 0, 1:]] = ACT_EDGE
    return kinds
