"""The implicit Coulomb axle-friction update (M) of :mod:`analytic.core.friction` for one
finite-roller vehicle, compiled: the same solver (slip guess, all stuck, one guessed active
set, then the 80 others) on the configuration-dependent J and M_e of the contact rows."""

from __future__ import annotations

import itertools

import numpy as np

from analytic.core.friction import _ACCEPT, _SINGULAR, _SUBSETS
from analytic.core.params import NUM_WHEELS
from analytic.finite_rollers.dynamics import copy_into, nanmax, nanmin, solve3
from analytic.finite_rollers.jit import internal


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


JACOBI_SWEEPS = 12
"""Cap on the cyclic Jacobi sweeps of :func:`_eigh` (a 3 x 3 converges in 4 to 5)."""

PINV_RCOND = 1e-15
"""Eigenvalues below this times the largest count as zero in the pseudo-inverse (numpy's
``pinv`` default)."""


@internal
def _det3(J: np.ndarray, skip: int) -> float:
    """Determinant of J (4, 3) without row ``skip``."""
    a = J[1] if skip == 0 else J[0]
    b = J[2] if skip <= 1 else J[1]
    c = J[3] if skip <= 2 else J[2]
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))


@internal
def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """a . b, summed left to right."""
    acc = 0.0
    for i in range(a.size):
        acc += a[i] * b[i]
    return acc


@internal
def _mv(mat: np.ndarray, x: np.ndarray) -> np.ndarray:
    """mat @ x, (m, n) by (n,), each row summed left to right."""
    out = np.empty(mat.shape[0])
    for i in range(mat.shape[0]):
        out[i] = _dot(mat[i], x)
    return out


@internal
def _mv_t(J: np.ndarray) -> np.ndarray:
    """J^T J, (n, n) of J (m, n)."""
    n = J.shape[1]
    out = np.empty((n, n))
    for a in range(n):
        for b in range(n):
            acc = 0.0
            for i in range(J.shape[0]):
                acc += J[i, a] * J[i, b]
            out[a, b] = acc
    return out


@internal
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
    omega_f = _mv(J, nu_free)
    lam = np.empty(NUM_WHEELS)
    for i in range(NUM_WHEELS):
        lam[i] = -c[i] * np.sign(omega_f[i])
    trial = _mv(G, lam)
    for a in range(3):
        trial[a] += nu_free[a]
    omega = _mv(J, trial)
    ok = True
    for i in range(NUM_WHEELS):
        if not (c[i] == 0.0 or np.sign(omega_f[i]) * omega[i] > 0.0):
            ok = False
    if ok:
        copy_into(nu, trial)
        return FRICTION_OK, 0.0
    # All wheels stuck: nu+ = 0 iff lambda_0 + t n fits the box for some t.
    gram = _mv_t(J)
    P = np.empty((NUM_WHEELS, 3))  # J (J^T J)^-1
    row = np.empty(3)
    for i in range(NUM_WHEELS):
        solve3(gram, J[i].copy(), row)
        P[i] = row
    null = np.empty(NUM_WHEELS)
    for j in range(NUM_WHEELS):
        null[j] = (-1.0) ** j * _det3(J, j)
    norm = np.sqrt(_dot(null, null))
    for j in range(NUM_WHEELS):
        null[j] /= norm
    lam0 = -_mv(P, _mv(M, nu_free))
    lo, hi = -np.inf, np.inf
    for i in range(NUM_WHEELS):
        e0 = (-c[i] - lam0[i]) / null[i]
        e1 = (c[i] - lam0[i]) / null[i]
        lo = nanmax(lo, nanmin(e0, e1))
        hi = nanmin(hi, nanmax(e0, e1))
    if lo <= hi:
        for a in range(3):
            nu[a] = 0.0
        return FRICTION_OK, 0.0
    JG = np.empty((NUM_WHEELS, NUM_WHEELS))
    for i in range(NUM_WHEELS):
        for j in range(NUM_WHEELS):
            JG[i, j] = J[i, 0] * G[0, j] + J[i, 1] * G[1, j] + J[i, 2] * G[2, j]
    A = np.empty((NUM_WHEELS, NUM_WHEELS))
    c_max, w_max, a_max = 0.0, 0.0, 0.0
    for i in range(NUM_WHEELS):
        for j in range(NUM_WHEELS):
            A[i, j] = 0.5 * (JG[i, j] + JG[j, i])
            a_max = max(a_max, abs(A[i, j]))
        c_max = max(c_max, c[i])
        w_max = max(w_max, abs(omega_f[i]))
    c_scale = max(c_max, 1e-300)
    w_scale = max(w_max + a_max * c_scale, 1e-300)
    best = np.inf
    best_lam = np.zeros(NUM_WHEELS)
    # First guess: the wheels whose slip guess changed sign stuck, the others slipping as
    # they turned.
    for i in range(NUM_WHEELS):
        lam[i] = -c[i] * np.sign(omega_f[i])
    slip = _mv(A, lam)
    for i in range(NUM_WHEELS):
        slip[i] += omega_f[i]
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
            copy_into(best_lam, cand)
    if best > _ACCEPT:
        for k in range(active_sets.shape[0]):
            viol = _candidate(A, omega_f, c, active_sets[k], c_scale, w_scale, cand)
            if viol < best:
                best = viol
                copy_into(best_lam, cand)
    if best > _ACCEPT:
        return FRICTION_FAILED, best
    step = _mv(G, best_lam)
    for a in range(3):
        nu[a] = nu_free[a] + step[a]
    return FRICTION_OK, 0.0


@internal
def _eigh(S: np.ndarray, lam: np.ndarray, vec: np.ndarray) -> None:
    """Eigenvalues lam (k,) and orthonormal eigenvectors (columns of vec, (k, k)) of a
    symmetric S (k, k), k <= 3, by cyclic Jacobi rotations."""
    k = S.shape[0]
    a = S.copy()
    for i in range(k):
        for j in range(k):
            vec[i, j] = 1.0 if i == j else 0.0
    for _ in range(JACOBI_SWEEPS):
        off = 0.0
        for p in range(k):
            for q in range(p + 1, k):
                off += a[p, q] * a[p, q]
        if off == 0.0:
            break
        for p in range(k):
            for q in range(p + 1, k):
                if a[p, q] == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * a[p, q])
                t = np.sign(theta) / (abs(theta) + np.sqrt(theta * theta + 1.0))
                if theta == 0.0:
                    t = 1.0
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                for r in range(k):
                    arp, arq = a[r, p], a[r, q]
                    a[r, p], a[r, q] = c * arp - s * arq, s * arp + c * arq
                for r in range(k):
                    apr, aqr = a[p, r], a[q, r]
                    a[p, r], a[q, r] = c * apr - s * aqr, s * apr + c * aqr
                for r in range(k):
                    vrp, vrq = vec[r, p], vec[r, q]
                    vec[r, p], vec[r, q] = c * vrp - s * vrq, s * vrp + c * vrq
    for i in range(k):
        lam[i] = a[i, i]


@internal
def _solve_stuck(A_SS: np.ndarray, rhs: np.ndarray, out: np.ndarray) -> None:
    """lambda_S = A_SS^-1 rhs for the symmetric A_SS (k, k), k <= 3.

    A_SS is singular when the stuck wheels' rows of J are dependent, which a mixed roller
    layout allows (three wheels whose rows fix only two velocities); the stuck constraints
    are then redundant and the least-norm lambda_S (pseudo-inverse) is used: the
    eigenvalues whose ratio to the largest is below 1 / :data:`_SINGULAR` (numpy's
    condition number test) decide, those below :data:`PINV_RCOND` of it are dropped.
    """
    k = A_SS.shape[0]
    lam, vec = np.empty(k), np.empty((k, k))
    _eigh(A_SS, lam, vec)
    big = 0.0
    small = np.inf
    for i in range(k):
        big = max(big, abs(lam[i]))
        small = min(small, abs(lam[i]))
    cutoff = PINV_RCOND * big if big > _SINGULAR * small else 0.0
    for r in range(k):
        out[r] = 0.0
    for i in range(k):
        if abs(lam[i]) <= cutoff or lam[i] == 0.0:
            continue
        proj = 0.0
        for r in range(k):
            proj += vec[r, i] * rhs[r]
        for r in range(k):
            out[r] += vec[r, i] * proj / lam[i]


@internal
def _candidate(A: np.ndarray, omega_f: np.ndarray, c: np.ndarray, code: np.ndarray,
               c_scale: float, w_scale: float, lam: np.ndarray) -> float:
    """Impulses lam (4,) and normalised KKT violation of one active set ``code`` (4,)
    (0 stuck, +-1 slipping that way): 0 violation is the optimum."""
    n_S = 0
    for i in range(NUM_WHEELS):
        if code[i] == 0.0:
            n_S += 1
    S = np.empty(n_S, dtype=np.int64)
    F = np.empty(NUM_WHEELS - n_S, dtype=np.int64)
    i_S = 0
    for i in range(NUM_WHEELS):
        if code[i] == 0.0:
            S[i_S] = i
            i_S += 1
        else:
            F[i - i_S] = i
    for i in range(NUM_WHEELS):
        lam[i] = 0.0
    for f_i in F:
        lam[f_i] = -c[f_i] * code[f_i]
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
        lam_S = np.empty(S.size)
        _solve_stuck(A_SS, rhs, lam_S)
        for a in range(S.size):
            lam[S[a]] = lam_S[a]
    omega = _mv(A, lam)
    for i in range(NUM_WHEELS):
        omega[i] += omega_f[i]
    viol = 0.0
    for s_i in S:
        viol = nanmax(viol, (abs(lam[s_i]) - c[s_i]) / c_scale)
    for f_i in F:
        viol = nanmax(viol, -(code[f_i] * omega[f_i]) / w_scale)
    return viol
