"""Matching segments to ground-truth labels, for evaluation only: majority label, IoU,
over- and under-segmentation (point sets of one cloud)."""

from dataclasses import dataclass

import numpy as np

from perception.errors import InputError


@dataclass(frozen=True)
class SegmentMatch:
    """How S segments overlap O ground-truth objects."""

    overlap: np.ndarray
    """(S, O) points of segment s labelled object o."""
    segment_sizes: np.ndarray
    """(S,) points of each segment (any label, table and background included)."""
    object_sizes: np.ndarray
    """(O,) points of each object."""

    def majority(self) -> np.ndarray:
        """(S,) object holding most of each segment's points, −1 when objects hold fewer than
        half of them (a segment of table or background points)."""
        if self.overlap.shape[1] == 0:
            return np.full(len(self.segment_sizes), -1, dtype=np.int64)
        best = np.argmax(self.overlap, axis=1)
        share = self.overlap[np.arange(len(best)), best] / np.maximum(self.segment_sizes, 1)
        return np.where(share > 0.5, best, -1)

    def iou(self) -> np.ndarray:
        """(S, O) intersection over union of segment and object point sets."""
        union = self.segment_sizes[:, None] + self.object_sizes[None, :] - self.overlap
        return self.overlap / np.maximum(union, 1)

    def best_iou(self) -> np.ndarray:
        """(O,) IoU of each object with its best segment (0 without segments)."""
        return self.iou().max(axis=0) if len(self.segment_sizes) else np.zeros(
            len(self.object_sizes))

    def best_segment(self) -> np.ndarray:
        """(O,) segment holding most of each object's points (−1 without segments)."""
        if len(self.segment_sizes) == 0:
            return np.full(len(self.object_sizes), -1, dtype=np.int64)
        return np.where(self.overlap.max(axis=0) > 0, np.argmax(self.overlap, axis=0), -1)

    def over_segmented(self, fraction: float = 0.2) -> np.ndarray:
        """(O,) objects whose points are split: a segment other than the best one holds at
        least `fraction` of them."""
        shares = self.overlap / np.maximum(self.object_sizes, 1)[None, :]
        return np.sum(shares >= fraction, axis=0) >= 2

    def under_segmented(self, fraction: float = 0.2) -> np.ndarray:
        """(O,) objects merged with another: their best segment also holds at least
        `fraction` of another object's points."""
        best = self.best_segment()
        shares = self.overlap / np.maximum(self.object_sizes, 1)[None, :]
        merged = np.zeros(len(best), dtype=bool)
        for o, s in enumerate(best):
            if s >= 0:
                others = np.delete(shares[s], o)
                merged[o] = bool(np.any(others >= fraction))
        return merged


def match_segments(
    segment_labels: np.ndarray, truth_labels: np.ndarray, object_labels: np.ndarray
) -> SegmentMatch:
    """Overlap of segments (N,) (−1: none) with the ground truth (N,) of the same points,
    for the truth labels listed in `object_labels` (O,) (the table and background left out)."""
    segments = np.asarray(segment_labels, dtype=np.int64)
    truth = np.asarray(truth_labels, dtype=np.int64)
    objects = np.asarray(object_labels, dtype=np.int64)
    if segments.shape != truth.shape or segments.ndim != 1:
        raise InputError(f"match_segments: need equal 1-D label arrays, got {segments.shape} "
                         f"and {truth.shape}")
    count = int(segments.max()) + 1 if len(segments) and segments.max() >= 0 else 0
    column = np.full(int(max(truth.max(initial=-1), objects.max(initial=-1))) + 2, -1)
    column[objects] = np.arange(len(objects))
    object_column = column[truth]  # -1 (truth -1 wraps to the last, unused slot)
    in_segment = segments >= 0
    overlap = np.zeros((count, len(objects)), dtype=np.int64)
    both = in_segment & (object_column >= 0)
    np.add.at(overlap, (segments[both], object_column[both]), 1)
    return SegmentMatch(
        overlap=overlap,
        segment_sizes=np.bincount(segments[in_segment], minlength=count),
        object_sizes=np.bincount(object_column[object_column >= 0], minlength=len(objects)),
    )
