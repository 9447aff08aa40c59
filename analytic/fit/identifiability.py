"""What the runs of a fit can tell apart: the rank and condition of its Jacobian, the
parameter correlations, and the combinations of parameters the runs cannot separate, named.

The Jacobian J (residuals x unknowns) is first freed of the runs' initial poses, which are
unknowns too: its parameter columns are projected onto the orthogonal complement of the
pose columns (the Schur complement of the information matrix J^T J), so a parameter whose
effect an initial pose can mimic counts as unseen. The projected columns are scaled to unit
length (the condition then measures only the geometry of the problem, not the units) and
decomposed, A = U S V^T. A singular value below :data:`RANK_TOLERANCE` of the largest is a
direction the data does not see: its right singular vector, turned back into relative
parameter changes, is the combination reported.
"""

from __future__ import annotations

import dataclasses

import numpy as np

RANK_TOLERANCE = 1e-6
"""Relative singular value below which a direction of the scaled, pose-free Jacobian counts
as unseen. An exact degeneracy (mass and wheel inertia in a translation, yaw inertia in a
run that does not turn) leaves only the forward-difference error there, about 1e-10
relative (:data:`analytic.fit.problem.DIFFERENCE_STEP`); the weakest direction of a fit that
identifies its parameters from 2 s runs is above 1e-3. 1e-6 is between, with three decades
to either side."""

MEMBER_WEIGHT = 0.1
"""A parameter belongs to an unseen combination when its weight in the unit combination
vector (in column-scaled units) is above this: 1 % of the direction's squared length."""


@dataclasses.dataclass(frozen=True)
class Combination:
    """A combination of parameters the runs cannot separate.

    Attributes:
      weights: Parameter name -> relative change dp / s (s: the parameter's scale), for a
        unit step along the combination; only the members (:data:`MEMBER_WEIGHT`).
      singular_value: The direction's singular value relative to the largest.
    """

    weights: dict[str, float]
    singular_value: float

    def describe(self) -> str:
        """E.g. ``"+0.71 m_b -0.71 I_w (relative changes)"``: moving the parameters by these
        fractions of their size together leaves every residual unchanged."""
        terms = " ".join(f"{w:+.2f} {name}" for name, w in self.weights.items())
        return f"{terms} (relative changes)"


@dataclasses.dataclass(frozen=True)
class Identifiability:
    """What the runs identify.

    Attributes:
      names: The fitted parameters, in order.
      singular_values: Of the scaled, pose-free Jacobian, relative to the largest, (P,).
      rank: Directions seen (singular values above :data:`RANK_TOLERANCE`).
      condition: Condition number of the scaled information matrix A^T A,
        (s_max / s_min)^2; inf when a parameter has no effect at all.
      correlation: Parameter correlation matrix from the pseudo-inverse of A^T A, (P, P).
      combinations: The unseen combinations (one per direction below the tolerance).
      identified: Per parameter, whether it is outside every unseen combination.
    """

    names: tuple[str, ...]
    singular_values: np.ndarray
    rank: int
    condition: float
    correlation: np.ndarray
    combinations: tuple[Combination, ...]
    identified: tuple[bool, ...]

    @property
    def full_rank(self) -> bool:
        """Whether every parameter is identified."""
        return self.rank == len(self.names)

    def unidentified(self) -> tuple[str, ...]:
        """The names of the parameters in some unseen combination."""
        return tuple(n for n, ok in zip(self.names, self.identified, strict=True) if not ok)


def pose_free_columns(jac: np.ndarray, n_global: int) -> np.ndarray:
    """The parameter columns of ``jac`` (residuals, n_global + poses) projected onto the
    orthogonal complement of its pose columns, shape (residuals, n_global)."""
    jg, jn = jac[:, :n_global], jac[:, n_global:]
    if jn.shape[1] == 0:
        return jg.copy()
    q, _ = np.linalg.qr(jn)
    return jg - q @ (q.T @ jg)


def analyse(jac: np.ndarray, names: tuple[str, ...]) -> Identifiability:
    """The identifiability of a fit from its Jacobian.

    Args:
      jac: d residuals / d unknowns, shape (residuals, P + 3 runs): the P parameter columns
        first (in scaled units), then the runs' initial poses
        (:meth:`analytic.fit.problem.FitProblem.jacobian`).
      names: The P parameter names.
    """
    P = len(names)
    a = pose_free_columns(jac, P)
    norms = np.linalg.norm(a, axis=0)
    seen = norms > 0
    a_scaled = np.where(seen, a / np.where(seen, norms, 1.0), 0.0)
    _, s, vt = np.linalg.svd(a_scaled, full_matrices=False)
    rel = s / s[0] if s[0] > 0 else np.zeros_like(s)
    rank = int(np.sum(rel > RANK_TOLERANCE))
    condition = float((s[0] / s[-1]) ** 2) if s[-1] > 0 else float("inf")
    info_inv = np.linalg.pinv(a_scaled.T @ a_scaled, rcond=RANK_TOLERANCE**2, hermitian=True)
    d = np.sqrt(np.clip(np.diag(info_inv), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = info_inv / np.outer(d, d)
    corr = np.where(np.outer(d, d) > 0, corr, np.nan)
    np.fill_diagonal(corr, 1.0)
    combos = []
    member = np.zeros(P, dtype=bool)
    for i in range(rank, P):
        v = vt[i]
        # Back to relative parameter changes: z = v / column norm (an unseen parameter's
        # own column has no norm and is its own direction).
        dz = np.where(seen, v / np.where(seen, norms, 1.0), v)
        dz = dz / np.linalg.norm(dz)
        inside = np.abs(v) > MEMBER_WEIGHT
        member |= inside
        sign = 1.0 if dz[np.argmax(np.abs(dz))] > 0 else -1.0
        combos.append(Combination(
            weights={names[j]: float(sign * dz[j]) for j in range(P) if inside[j]},
            singular_value=float(rel[i])))
    return Identifiability(names=tuple(names), singular_values=rel, rank=rank,
                           condition=condition, correlation=corr,
                           combinations=tuple(combos),
                           identified=tuple(bool(not m) for m in member))
