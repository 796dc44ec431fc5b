"""Rotation helpers for averaging orientations (batched, NumPy/SciPy).

Rotation matrices are 3x3 with the body axes as columns; batches have shape (H, 3, 3).
"""

import itertools

import numpy as np


def _proper_signed_permutations() -> tuple[np.ndarray, np.ndarray]:
    perms, signs = [], []
    for perm in itertools.permutations(range(3)):
        for sign in itertools.product((1.0, -1.0), repeat=3):
            matrix = np.zeros((3, 3))
            matrix[list(perm), range(3)] = sign
            if np.linalg.det(matrix) > 0.0:
                perms.append(perm)
                signs.append(sign)
    return np.array(perms), np.array(signs)


BOX_SYMMETRY_PERMUTATIONS, BOX_SYMMETRY_SIGNS = _proper_signed_permutations()
"""The 24 rotations mapping a box's axis lines onto themselves: new local axis k is
old axis `PERMUTATIONS[s, k]` times `SIGNS[s, k]`; shapes (24, 3)."""


def align_box_axes(
    rotations: np.ndarray, extents_m: np.ndarray, reference: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Re-label box axes so each rotation is closest to `reference` (3, 3).

    rotations (H, 3, 3), extents_m (H, 3) describe the same boxes before and after:
    columns are permuted and flipped (keeping det = +1), extents permuted alike.
    """
    relative = np.einsum("ji,hjk->hik", reference, rotations)  # reference^T R, (H, 3, 3)
    rows = np.arange(3)
    # trace(reference^T R P) for each of the 24 symmetries, (H, 24).
    scores = np.einsum(
        "hsk,sk->hs", relative[:, rows[None, :], BOX_SYMMETRY_PERMUTATIONS], BOX_SYMMETRY_SIGNS
    )
    best = np.argmax(scores, axis=1)
    perm = BOX_SYMMETRY_PERMUTATIONS[best]  # (H, 3)
    sign = BOX_SYMMETRY_SIGNS[best]
    aligned = np.take_along_axis(rotations, perm[:, None, :], axis=2) * sign[:, None, :]
    return aligned, np.take_along_axis(extents_m, perm, axis=1)


def canonical_box_frame(
    rotation: np.ndarray, extents_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The world-frame convention of one box's axes, rotation (3, 3), extents_m (3,).

    Local z is the axis closest to world z, pointing up; local x is the longer of the
    other two, pointing toward +x (or +y when perpendicular to x); y completes the frame.
    """
    z_index = int(np.argmax(np.abs(rotation[2])))
    others = [i for i in range(3) if i != z_index]
    x_index, y_index = sorted(others, key=lambda i: -extents_m[i])
    z = rotation[:, z_index] * (1.0 if rotation[2, z_index] >= 0.0 else -1.0)
    x = rotation[:, x_index]
    lead = x[0] if abs(x[0]) > 1e-9 else x[1]
    x = x if lead >= 0.0 else -x
    y = np.cross(z, x)
    frame = np.column_stack([x, y, z])
    return frame, extents_m[[x_index, y_index, z_index]]
