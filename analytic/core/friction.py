"""Wheel-axle Coulomb friction with stiction: an implicit (Moreau) velocity update.

Each time step first advances the smooth dynamics (RK4, no friction) to a free velocity
nu_f, then applies friction impulses lambda_i (wheel-axle torque times h) so that::

    nu+ = nu_f + M^-1 J^T lambda,   |lambda_i| <= c_i = h r f_i,
    lambda_i = -c_i sgn(phidot+_i)  where phidot+_i = J_i nu+ != 0.                    (M)

nu+ is the unique minimiser of the strictly convex 1/2 |nu - nu_f|_M^2 + sum c_i |J_i nu|,
and lambda solves the box QP min 1/2 lambda^T A lambda + lambda^T J nu_f, A = J M^-1 J^T
(4 x 4, rank 3: the wheel pattern n = (1, -1, 1, -1)/2 produces no generalized force).
Why this and not a smoothed sgn: a vehicle at rest under torques below friction must stay
exactly at rest, which no smoothing gives, and (M) dissipates exactly:
KE(nu+) - KE(nu_f) = lambda . (phidot_f + phidot+)/2 <= 0. The splitting is first order in h
while friction acts (the smooth part stays RK4).

Why an exact active set and not projected Gauss-Seidel: PGS converges only to a tolerance,
so a stuck vehicle would creep at the tolerance; with four wheels and three velocities the
exact solution is cheap. The solver, vectorised over vehicles:

1. Slip guess: lambda = -c sgn(J nu_f); accepted if every wheel with c_i > 0 keeps its sign.
   This is the exact solution whenever no wheel stops or reverses within the step.
2. All stuck: nu+ = 0 is optimal iff some lambda = lambda_0 + t n lies in the box, with
   lambda_0 = -P M nu_f (P = J (J^T J)^-1) the least-norm solution of J^T lambda = -M nu_f:
   an interval test in t, exact, so a vehicle held by friction is exactly at rest.
3. Otherwise try one active set per vehicle first (the wheels whose slip guess changed
   sign are stuck, the rest slip as they turned), and only where it fails enumerate the 80
   other active sets (stuck wheels S with |S| <= 3, the others
   slipping either way), solve A_SS lambda_S = -(J_S nu_f + A_SF lambda_F) for each, and keep
   the one that satisfies the box and sign conditions (the optimum is unique in nu).
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from analytic.core.errors import SimulationError
from analytic.core.params import NUM_WHEELS

_ACCEPT = 1e-9
"""Largest normalised KKT violation accepted from the enumeration (rounding is ~1e-15)."""

_SUBSETS = tuple(s for k in range(NUM_WHEELS) for s in itertools.combinations(range(4), k))
"""The stuck-wheel sets tried by the enumeration: all with at most 3 wheels."""


@dataclasses.dataclass(frozen=True, eq=False)
class FrictionSystem:
    """Per-vehicle data of the friction update, each with a leading batch axis B.

    Attributes:
      J: Wheel Jacobians, (B, 4, 3).
      M: Generalized masses, (B, 3, 3).
      G: M^-1 J^T, (B, 3, 4).
      A: J M^-1 J^T, (B, 4, 4).
      P: J (J^T J)^-1, (B, 4, 3).
      null: Null vector of J^T, (B, 4).
      limit: Axle friction torques r f_i, (B, 4) [N m].
    """

    J: np.ndarray
    M: np.ndarray
    G: np.ndarray
    A: np.ndarray
    P: np.ndarray
    null: np.ndarray
    limit: np.ndarray

    def take(self, idx: np.ndarray) -> FrictionSystem:
        """The vehicles ``idx`` only."""
        return FrictionSystem(**{f.name: getattr(self, f.name)[idx]
                                 for f in dataclasses.fields(self)})


def _mv(mat: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched mat @ x, (B, m, n) by (B, n) -> (B, m), summed in a fixed order per vehicle.

    A reduction over a last axis this short (n <= 4, below numpy's pairwise-summation block
    of 8) adds the terms left to right for every row alike, so each vehicle's result does not
    depend on the batch around it (batch and loop agree bit for bit), which a BLAS matmul
    does not promise.
    """
    return np.add.reduce(mat * x[..., None, :], axis=-1)


def friction_update(system: FrictionSystem, nu_free: np.ndarray, h: float,
                    *, time: float = float("nan")) -> tuple[np.ndarray, np.ndarray]:
    """Apply the implicit Coulomb update (M) of the module doc to every vehicle.

    Args:
      system: Per-vehicle matrices, batch B.
      nu_free: Velocities after the smooth step, (B, 3).
      h: Time step [s].
      time: Simulated time, for error messages [s].

    Returns:
      (nu+, lambda): (B, 3) velocities and (B, 4) friction impulses [N m s].
    """
    c = h * system.limit
    omega_f = _mv(system.J, nu_free)
    sign = np.sign(omega_f)
    lam = -c * sign
    nu = nu_free + _mv(system.G, lam)
    omega = _mv(system.J, nu)
    ok = np.all((c == 0.0) | (sign * omega > 0.0), axis=1)
    if not np.all(ok):
        idx = np.flatnonzero(~ok)
        nu_h, lam_h = _solve_exact(system.take(idx), nu_free[idx], c[idx], time, idx)
        nu[idx] = nu_h
        lam[idx] = lam_h
    return nu, lam


def _solve_exact(system: FrictionSystem, nu_free: np.ndarray, c: np.ndarray, time: float,
                 vehicles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    K = nu_free.shape[0]
    nu = np.empty((K, 3))
    lam = np.empty((K, NUM_WHEELS))
    # 2. All wheels stuck.
    lam0 = -_mv(system.P, _mv(system.M, nu_free))
    n = system.null
    with np.errstate(divide="ignore", invalid="ignore"):
        ends = np.stack([(-c - lam0) / n, (c - lam0) / n])
    lo = np.min(ends, axis=0).max(axis=1)
    hi = np.max(ends, axis=0).min(axis=1)
    stuck = lo <= hi
    if np.any(stuck):
        t = np.clip(0.0, lo[stuck], hi[stuck])
        nu[stuck] = 0.0
        lam[stuck] = lam0[stuck] + t[:, None] * n[stuck]
    rest = np.flatnonzero(~stuck)
    if rest.size:
        sub = system.take(rest)
        nu_r, lam_r = _enumerate(sub, nu_free[rest], c[rest], time, vehicles[rest])
        nu[rest] = nu_r
        lam[rest] = lam_r
    return nu, lam


_SINGULAR = 1e12
"""Condition number of A_SS above which its stuck wheels' rows of J are dependent."""


def _solve_stuck(A_SS: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """lambda_S from A_SS lambda_S = rhs, A_SS (K, s, s), rhs (K, P, s): (K, P, s).

    A_SS is singular when the stuck wheels' rows of J are dependent, which a mixed roller
    layout allows (three wheels whose rows fix only two velocities); the stuck constraints
    are then redundant and the least-norm lambda_S (pseudo-inverse) is used. Each vehicle's
    own A_SS decides, so a vehicle's result does not depend on the others in its batch.
    """
    out = np.empty(rhs.shape)
    singular = np.linalg.cond(A_SS) > _SINGULAR
    regular = ~singular
    if np.any(regular):
        out[regular] = np.linalg.solve(A_SS[regular][:, None], rhs[regular][..., None])[..., 0]
    if np.any(singular):
        out[singular] = np.einsum("kij,kpj->kpi", np.linalg.pinv(A_SS[singular]),
                                  rhs[singular])
    return out


def _candidates(A: np.ndarray, omega_f: np.ndarray, c: np.ndarray, S: tuple[int, ...],
                signs: np.ndarray, c_scale: np.ndarray, w_scale: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """Impulses and normalised KKT violations of active sets with stuck wheels ``S``.

    ``signs`` (K, P, |F|) are the slip directions of the other wheels F, P patterns per
    vehicle. Returns lambda (K, P, 4) and violation (K, P); 0 violation is the optimum.
    """
    K, n_pat = signs.shape[:2]
    F = [i for i in range(NUM_WHEELS) if i not in S]
    lam = np.zeros((K, n_pat, NUM_WHEELS))
    lam[:, :, F] = -c[:, None, F] * signs
    if S:
        Si = list(S)
        rhs = -(omega_f[:, None, Si]
                + np.einsum("kij,kpj->kpi", A[:, Si][:, :, F], lam[:, :, F]))
        A_SS = A[:, Si][:, :, Si]
        lam[:, :, Si] = _solve_stuck(A_SS, rhs)
    omega = omega_f[:, None, :] + np.einsum("kij,kpj->kpi", A, lam)
    viol = np.zeros((K, n_pat))
    if S:
        over = np.abs(lam[:, :, list(S)]) - c[:, None, list(S)]
        viol = np.maximum(viol, over.max(axis=2) / c_scale[:, None])
    if F:
        wrong = -(signs * omega[:, :, F])
        viol = np.maximum(viol, wrong.max(axis=2) / w_scale[:, None])
    return lam, viol


def _enumerate(system: FrictionSystem, nu_free: np.ndarray, c: np.ndarray, time: float,
               vehicles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    K = nu_free.shape[0]
    A = system.A
    omega_f = _mv(system.J, nu_free)
    c_scale = np.maximum(c.max(axis=1), 1e-300)
    w_scale = np.maximum(np.abs(omega_f).max(axis=1)
                         + np.abs(A).max(axis=(1, 2)) * c_scale, 1e-300)
    best = np.full(K, np.inf)
    best_lam = np.zeros((K, NUM_WHEELS))
    # First guess, one active set per vehicle: the wheels whose slip guess changed sign are
    # stuck, the others slip the way they were turning. It is the answer in the common case
    # of wheels that a motion does not turn (the undriven wheels of a diagonal mode), so the
    # enumeration below runs only for the vehicles it fails.
    slip = omega_f + _mv(A, -c * np.sign(omega_f))
    guess = (c > 0.0) & (np.sign(omega_f) * slip <= 0.0)
    keys = guess @ (1 << np.arange(NUM_WHEELS))
    for key in np.unique(keys):
        S = tuple(i for i in range(NUM_WHEELS) if int(key) >> i & 1)
        if len(S) == NUM_WHEELS:
            continue
        rows = np.flatnonzero(keys == key)
        F = [i for i in range(NUM_WHEELS) if i not in S]
        signs = np.where(omega_f[rows][:, F] < 0.0, -1.0, 1.0)[:, None, :]
        lam, viol = _candidates(A[rows], omega_f[rows], c[rows], S, signs, c_scale[rows],
                                w_scale[rows])
        ok = viol[:, 0] <= _ACCEPT
        best[rows[ok]] = viol[ok, 0]
        best_lam[rows[ok]] = lam[ok, 0]
    todo = np.flatnonzero(best > _ACCEPT)
    if todo.size:
        sub_A, sub_w, sub_c = A[todo], omega_f[todo], c[todo]
        for S in _SUBSETS:
            n_free = NUM_WHEELS - len(S)
            pats = np.array(list(itertools.product((-1.0, 1.0), repeat=n_free)))
            signs = np.broadcast_to(pats, (todo.size, *pats.shape))
            lam, viol = _candidates(sub_A, sub_w, sub_c, S, signs, c_scale[todo],
                                    w_scale[todo])
            k_best = np.argmin(viol, axis=1)
            v_best = viol[np.arange(todo.size), k_best]
            better = v_best < best[todo]
            best[todo[better]] = v_best[better]
            best_lam[todo[better]] = lam[np.flatnonzero(better), k_best[better]]
    if np.any(best > _ACCEPT):
        bad = int(np.argmax(best))
        raise SimulationError(
            f"friction update found no consistent stick/slip state at t = {time:.6g} s for "
            f"vehicle {int(vehicles[bad])} (KKT violation {best[bad]:.3g})")
    return nu_free + _mv(system.G, best_lam), best_lam
