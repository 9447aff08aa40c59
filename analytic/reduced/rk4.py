"""One classic RK4 step of the reduced model's state, generated for its coefficient pattern.

The state of a vehicle is (u, v, w, z_x, z_y, x, y, theta, s_u, s_v) and its right-hand
side (:mod:`analytic.reduced.integrate`)::

    nudot_j = a_F,j(t) + sum_m Q_jm mono_m(nu),   mono = (uu, uv, uw, vv, vw, ww)
    zdot = w (-z_y, z_x),   (xdot, ydot) = (z_x u - z_y v, z_y u + z_x v),
    thetadot = w,   sdot = (u, v),

with a_F the torques' acceleration (tabulated per time, not computed here) and Q the
quadratic (rotating-frame) coefficients. The integrals theta and s, whose derivatives are
stage states, use RK4's weights rewritten with the stage relations
(nu_1 + 2 nu_2 + 2 nu_3 + nu_4) h/6 = h nu + (h^2/6)(a_1 + a_2 + a_3), which skips work when
the accelerations are shared by the batch. Most entries of Q are exactly zero (no centre-of-mass
offset, isotropic M_rot, ...), and the step is a few hundred elementwise operations on
batch-long arrays, so the step function is written out as straight-line code for the
nonzero pattern of Q: no zero products, no loops or calls inside a step. The same code runs
on Python floats (one vehicle) and on arrays (a batch), in the same order of operations, so
a vehicle's result does not depend on the batch it is in.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

MONOMIALS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
"""The quadratic basis uu, uv, uw, vv, vw, ww as index pairs into (u, v, w)."""

Stepper = Callable[[tuple[Any, ...], Sequence[Any], Sequence[Any], Sequence[Any]],
                   tuple[Any, ...]]
"""step(state, f_start, f_mid, f_end) -> new state; state = (u, v, w, z_x, z_y, x, y, theta,
s_u, s_v), each f the three rows of a_F at t, t + h/2, t + h."""

_STAGE_NAMES = (("u", "v", "w", "zx", "zy"), ("u2", "v2", "w2", "zx2", "zy2"),
                ("u3", "v3", "w3", "zx3", "zy3"), ("u4", "v4", "w4", "zx4", "zy4"))


def _accel_lines(stage: int, force: str, pattern: Sequence[Sequence[int]]) -> list[str]:
    nu = _STAGE_NAMES[stage - 1][:3]
    used = sorted({m for row in pattern for m in row})
    lines = [f"m{m}_{stage} = {nu[MONOMIALS[m][0]]} * {nu[MONOMIALS[m][1]]}" for m in used]
    for j, comp in enumerate("uvw"):
        expr = f"{force}[{j}]" + "".join(f" + q{j}_{m} * m{m}_{stage}" for m in pattern[j])
        lines.append(f"a{comp}{stage} = {expr}")
    return lines


def step_source(pattern: Sequence[Sequence[int]]) -> str:
    """Python source of the step for a pattern: per row j of nudot, the monomials m with a
    nonzero coefficient (named ``q{j}_{m}`` in the step's namespace)."""
    body: list[str] = ["u, v, w, zx, zy, x, y, th, su, sv = state"]
    forces = ("f1", "fm", "fm", "f2")
    for k in (1, 2, 3, 4):
        u, v, w, zx, zy = _STAGE_NAMES[k - 1]
        body += _accel_lines(k, forces[k - 1], pattern)
        body += [f"wzy{k} = {w} * {zy}", f"wzx{k} = {w} * {zx}",
                 f"dx{k} = {zx} * {u} - {zy} * {v}", f"dy{k} = {zy} * {u} + {zx} * {v}"]
        if k < 4:
            c = "h2" if k < 3 else "h"
            nu2, nv2, nw2, nzx2, nzy2 = _STAGE_NAMES[k]
            body += [f"{nu2} = u + {c} * au{k}", f"{nv2} = v + {c} * av{k}",
                     f"{nw2} = w + {c} * aw{k}", f"{nzx2} = zx - {c} * wzy{k}",
                     f"{nzy2} = zy + {c} * wzx{k}"]

    def combo(name: str) -> str:
        return f"({name}1 + 2.0 * ({name}2 + {name}3) + {name}4)"

    body += [
        "return (u + h6 * " + combo("au") + ",",
        "        v + h6 * " + combo("av") + ",",
        "        w + h6 * " + combo("aw") + ",",
        "        zx - h6 * " + combo("wzy") + ",",
        "        zy + h6 * " + combo("wzx") + ",",
        "        x + h6 * " + combo("dx") + ",",
        "        y + h6 * " + combo("dy") + ",",
        "        th + h * w + hh6 * (aw1 + aw2 + aw3),",
        "        su + h * u + hh6 * (au1 + au2 + au3),",
        "        sv + h * v + hh6 * (av1 + av2 + av3))",
    ]
    return "def step(state, f1, fm, f2):\n" + "".join(f"    {line}\n" for line in body)


def make_stepper(h: float, coefficients: Sequence[Sequence[tuple[Any, int]]]) -> Stepper:
    """An RK4 step of size h for the given quadratic coefficients.

    Args:
      h: Time step [s].
      coefficients: Per row j of nudot, the (coefficient, monomial index) pairs to include;
        each coefficient a float (shared) or an array (B,) (one per vehicle).
    """
    pattern = [[m for _, m in row] for row in coefficients]
    namespace: dict[str, Any] = {"h": h, "h2": 0.5 * h, "h6": h / 6.0, "hh6": h * h / 6.0}
    for j, row in enumerate(coefficients):
        for cf, m in row:
            namespace[f"q{j}_{m}"] = cf
    exec(compile(step_source(pattern), "<analytic.reduced.rk4 step>", "exec"), namespace)
    step: Stepper = namespace["step"]
    return step
