"""The combination of sources' spread values as the engine first wrote it, kept for the
tests to compare the engine's faster paths with: ``np.unique``, then ``np.bincount`` (or
``np.maximum.at`` from 0.0) over the values in source order, then what stays at or above
the floor."""

from __future__ import annotations

import numpy as np

from semnet_cli.core.activation import SparseActivation


def combine_by_unique(nodes: np.ndarray, values: np.ndarray, floor: float, combine: str) -> SparseActivation:
    index, inverse = np.unique(nodes, return_inverse=True)
    if combine == "max":
        total = np.zeros(len(index))
        np.maximum.at(total, inverse, values)
    else:
        total = np.bincount(inverse, weights=values, minlength=len(index))
    keep = total >= floor
    return SparseActivation(index[keep], total[keep])
