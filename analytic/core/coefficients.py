"""Per-vehicle coefficients of a batch: one float when the batch shares it, else an array.

Arithmetic with a float and with an array of equal values gives the same numbers, so a batch
may use floats wherever its vehicles agree and still match each vehicle run alone; shared
coefficients make the batch cheaper, and coefficients that are 0 for every vehicle can be
skipped altogether.
"""

from __future__ import annotations

from typing import Any

import numpy as np

Row = Any
"""One per-vehicle quantity: a Python float (shared or one vehicle) or an array (B,)."""


def column(values: np.ndarray) -> Row:
    """A per-vehicle coefficient (B,): a float when equal for all vehicles, else the array."""
    if np.all(values == values[0]):
        return float(values[0])
    return np.ascontiguousarray(values)


def nonzero_terms(coef: np.ndarray) -> list[list[tuple[Row, int]]]:
    """For coefficients (B, J, K), per output row j the (coefficient, k) pairs that are
    not 0 for every vehicle."""
    rows = []
    for j in range(coef.shape[1]):
        terms = []
        for k in range(coef.shape[2]):
            col = column(coef[:, j, k])
            if not (isinstance(col, float) and col == 0.0):
                terms.append((col, k))
        rows.append(terms)
    return rows
