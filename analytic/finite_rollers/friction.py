"""The implicit Coulomb axle-friction update (M) of :mod:`analytic.core.friction` for one
finite-roller vehicle, compiled: the same solver (slip guess, all stuck, one guessed active
set, then the 80 others) on the configuration-dependent J and M_e of the contact rows."""

from __future__ import annotations

import itertools

import numpy as np

from analytic.core.friction import _ACCEPT, _SINGULAR, _SUBSETS
from analytic.core.params import NUM_WHEELS
from analytic.finite_rollers.dynamics import compiled, nanmax, nanmin, solve3


def _active_sets() -> np.ndarray:
    """The enumeration's active sets in its order, (80, 4): 0 a stuck wheel, +-1 the slip
    direction of a slipping one (stuck sets S by size, then every sign pattern)."""
    out = []
    for S in _SUBSETS:
        F = [i for i in range(NUM_WHEELS) if i not in S]
        for pattern in itertools.product((-1.0, 1.0), repeat=len(F)):
            code = np.zeros(NUM_WHEELS)
            code[F] = pattern
            out.append(code)
    return np.array(out)


ACTIVE_SETS = _active_sets()
"""See :func:`_active_sets`."""

FRICTION_OK = 0
"""Status of :func:`friction_vehicle`: a consistent stick/slip state was found."""
FRICTION_FAILED = 1
"""Status of :func:`friction_vehicle`: none was (its KKT violation is returned)."""


@compiled
def _det3(J: np.ndarray, skip: int) -> float:
    """Determinant of J (4, 3) without row ``skip``."""
    r = [i for i in range(NUM_WHEELS) if i != skip]
    a, b, c = J[r[0]], J[r[1]], J[r[2]]
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))


@compiled
def friction_vehicle(J: np.ndarray, M: np.ndarray, c: np.ndarray, nu_free: np.ndarray,
                     nu: np.ndarray, active_sets: np.ndarray) -> tuple[int, float]:
    """nu+ (3,) of (M) for one vehicle: wheel rows J (4, 3), mass M (3, 3), impulse limits
    c = h r f (4,) [N m s], the free velocity nu_free (3,).

    Returns (status, KKT violation): :data:`FRICTION_OK` with nu filled, or
    :data:`FRICTION_FAILED`.
    """
    G = np.empty((3, NUM_WHEELS))  # M^-1 J^T
    col = np.empty(3)
    for i in range(NUM_WHEELS):
        solve3(M, J[i].copy(), col)
        G[:, i] = col
    omega_f = J @ nu_free
    lam = np.empty(NUM_WHEELS)
    for i in range(NUM_WHEELS):
        lam[i] = -c[i] * np.sign(omega_f[i])
    trial = nu_free + G @ lam
    omega = J @ trial
    ok = True
    for i in range(NUM_WHEELS):
        if not (c[i] == 0.0 or np.sign(omega_f[i]) * omega[i] > 0.0):
            ok = False
    if ok:
        nu[:] = trial
        return FRICTION_OK, 0.0
    # All wheels stuck: nu+ = 0 iff lambda_0 + t n fits the box for some t.
    gram = J.T @ J
    P = np.empty((NUM_WHEELS, 3))  # J (J^T J)^-1
    row = np.empty(3)
    for i in range(NUM_WHEELS):
        solve3(gram, J[i].copy(), row)
        P[i] = row
    null = np.empty(NUM_WHEELS)
    for j in range(NUM_WHEELS):
        null[j] = (-1.0) ** j * _det3(J, j)
    null /= np.sqrt(np.sum(null * null))
    lam0 = -(P @ (M @ nu_free))
    lo, hi = -np.inf, np.inf
    for i in range(NUM_WHEELS):
        e0 = (-c[i] - lam0[i]) / null[i]
        e1 = (c[i] - lam0[i]) / null[i]
        lo = nanmax(lo, nanmin(e0, e1))
        hi = nanmin(hi, nanmax(e0, e1))
    if lo <= hi:
        nu[:] = 0.0
        return FRICTION_OK, 0.0
    A = J @ G
    A = 0.5 * (A + A.T)
    c_scale = max(np.max(c), 1e-300)
    w_scale = max(np.max(np.abs(omega_f)) + np.max(np.abs(A)) * c_scale, 1e-300)
    best = np.inf
    best_lam = np.zeros(NUM_WHEELS)
    # First guess: the wheels whose slip guess changed sign stuck, the others slipping as
    # they turned.
    slip = omega_f + A @ (-c * np.sign(omega_f))
    code = np.empty(NUM_WHEELS)
    n_stuck = 0
    for i in range(NUM_WHEELS):
        if c[i] > 0.0 and np.sign(omega_f[i]) * slip[i] <= 0.0:
            code[i] = 0.0
            n_stuck += 1
        else:
            code[i] = -1.0 if omega_f[i] < 0.0 else 1.0
    cand = np.empty(NUM_WHEELS)
    if n_stuck < NUM_WHEELS:
        viol = _candidate(A, omega_f, c, code, c_scale, w_scale, cand)
        if viol <= _ACCEPT:
            best = viol
            best_lam[:] = cand
    if best > _ACCEPT:
        for k in range(active_sets.shape[0]):
            viol = _candidate(A, omega_f, c, active_sets[k], c_scale, w_scale, cand)
            if viol < best:
                best = viol
                best_lam[:] = cand
    if best > _ACCEPT:
        return FRICTION_FAILED, best
    nu[:] = nu_free + G @ best_lam
    return FRICTION_OK, 0.0


@compiled
def _candidate(A: np.ndarray, omega_f: np.ndarray, c: np.ndarray, code: np.ndarray,
               c_scale: float, w_scale: float, lam: np.ndarray) -> float:
    """Impulses lam (4,) and normalised KKT violation of one active set ``code`` (4,)
    (0 stuck, +-1 slipping that way): 0 violation is the optimum."""
    S = np.array([i for i in range(NUM_WHEELS) if code[i] == 0.0], dtype=np.int64)
    F = np.array([i for i in range(NUM_WHEELS) if code[i] != 0.0], dtype=np.int64)
    lam[:] = 0.0
    for i in F:
        lam[i] = -c[i] * code[i]
    if S.size:
        rhs = np.empty(S.size)
        A_SS = np.empty((S.size, S.size))
        for a in range(S.size):
            acc = 0.0
            for f in F:
                acc += A[S[a], f] * lam[f]
            rhs[a] = -(omega_f[S[a]] + acc)
            for b in range(S.size):
                A_SS[a, b] = A[S[a], S[b]]
        # Dependent stuck rows (a mixed layout): redundant constraints, least-norm lambda.
        if np.linalg.cond(A_SS) > _SINGULAR:
            lam_S = np.linalg.pinv(A_SS) @ rhs
        else:
            lam_S = np.linalg.solve(A_SS, rhs)
        for a in range(S.size):
            lam[S[a]] = lam_S[a]
    omega = omega_f + A @ lam
    viol = 0.0
    for i in S:
        viol = nanmax(viol, (abs(lam[i]) - c[i]) / c_scale)
    for i in F:
        viol = nanmax(viol, -(code[i] * omega[i]) / w_scale)
    return viol
