"""The paper's binary chromosome (§IV.3, eq 47): 7 variables of ``bits`` bits, MSB first.

Symbols
=======
=========  ===============================================================================
x_i        design variable i of Table 1 (``kcdi.VARIABLES``), m
a_i, b_i   its bounds (Table 1), m
n_i        bits per variable (``bits``, the same for every variable)
=========  ===============================================================================

References: eq (47).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kcdi import table1_bounds


def decode(
    chromosomes: ArrayLike,
    bits: int,
    lower: ArrayLike | None = None,
    upper: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Design variables (M, 7) in m from binary chromosomes (M, 7·bits), MSB first per variable:
    x_i = a_i + dec(bits_i)(b_i − a_i)/(2^n_i − 1).

    References: eq (47).
    """
    if bits < 1 or bits > 52:
        raise ValueError(f"bits must be in 1..52 (exact in float64), got {bits}")
    bounds = table1_bounds() if lower is None or upper is None else (lower, upper)
    lo, hi = np.asarray(bounds[0], dtype=float), np.asarray(bounds[1], dtype=float)
    c = np.atleast_2d(np.asarray(chromosomes)).astype(bool)
    n = len(lo)
    if c.shape[1] != n * bits:
        raise ValueError(f"chromosomes must have {n}·{bits} = {n * bits} bits, got {c.shape[1]}")
    weights = 2.0 ** np.arange(bits - 1, -1, -1)
    dec = c.reshape(len(c), n, bits).astype(float) @ weights
    return np.asarray(lo + dec * (hi - lo) / (2.0**bits - 1.0), dtype=np.float64)


def encode(
    x: ArrayLike, bits: int, lower: ArrayLike | None = None, upper: ArrayLike | None = None
) -> NDArray[np.bool_]:
    """The chromosome (M, 7·bits) whose eq (47) decoding is nearest to ``x`` (M, 7), m."""
    bounds = table1_bounds() if lower is None or upper is None else (lower, upper)
    lo, hi = np.asarray(bounds[0], dtype=float), np.asarray(bounds[1], dtype=float)
    xs = np.atleast_2d(np.asarray(x, dtype=float))
    k = np.rint((xs - lo) / (hi - lo) * (2**bits - 1)).astype(np.int64).clip(0, 2**bits - 1)
    shifts = np.arange(bits - 1, -1, -1)
    return ((k[..., None] >> shifts) & 1).astype(bool).reshape(len(xs), -1)
