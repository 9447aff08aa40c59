"""Eq. (3) of the seed report evaluated directly in {I}, from the printed matrices: the
reference the tests hold the reduced model's lin_shih fast path to."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from analytic import VehicleParams
from analytic.reduced.dynamics import printed_matrices


def printed_acceleration(params: VehicleParams, q: npt.ArrayLike, qdot: npt.ArrayLike,
                         tau: npt.ArrayLike) -> np.ndarray:
    """Eq. (3) evaluated directly: qddot = M^-1 ((1/r) B^T tau - C qdot - B^T S f).

    S = diag(sgn(phidot)) with phidot = (1/r) B qdot (erratum 4), the centre of mass at the
    printed (com_x, com_y). Shapes: q, qdot (..., 3), tau (..., 4) [N m]; returns (..., 3).
    """
    M, C, B = printed_matrices(params, q, qdot)
    qd = np.asarray(qdot, dtype=float)
    t = np.asarray(tau, dtype=float)
    f = np.asarray(params.f, dtype=float)
    phidot = np.einsum("...ij,...j->...i", B, qd) / params.r
    Bt = np.swapaxes(B, -1, -2)
    rhs = (np.einsum("...ij,...j->...i", Bt, t) / params.r
           - np.einsum("...ij,...j->...i", C, qd)
           - np.einsum("...ij,...j->...i", Bt, np.sign(phidot) * f))
    return np.linalg.solve(M, rhs[..., None])[..., 0]
