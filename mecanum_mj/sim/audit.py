"""Energy audit of a MuJoCo run: motor work, kinetic and potential energy, dissipation.

For the Euler integrator without implicit joint damping, one step of size h from state k
(q_k, v_k) is

    M_k (v_{k+1} - v_k) = h (qfrc_actuator + qfrc_passive - qfrc_bias + J_k^T f_k)

with M_k the joint-space inertia (armature included), qfrc_bias the Coriolis, centrifugal
and gravity forces, J_k the constraint Jacobian (``efc_J``) and f_k the constraint forces
(``efc_force``), all evaluated at state k. Multiplying by the mean velocity
vbar = (v_k + v_{k+1}) / 2 gives, exactly,

    1/2 v_{k+1}^T M_k v_{k+1} - 1/2 v_k^T M_k v_k
        = h vbar . qfrc_actuator + h vbar . qfrc_passive - h vbar . qfrc_bias
          + sum_rows h f_k,i (J_k vbar)_i.

So every force's work over the step is taken as h (force at k) . vbar [J]:

- **motor work** W_m = sum_k h vbar . qfrc_actuator;
- **constraint work** per ``efc`` row, h f_i (J vbar)_i; its negative is the dissipation,
  split by row type: dof friction (``frictionloss``, the wheels' Coulomb friction) and
  contacts. A contact's rows are split into a normal and a tangential part:
  - elliptic cone: row 0 is the normal, the rest tangential (and torsional/rolling);
  - pyramidal cone: rows come in pairs n +- mu t_j, so (J vbar)_n = ((J vbar)_0 +
    (J vbar)_1) / 2 and the normal force is the sum of the row forces f_n = sum_i f_i; the
    normal part is h f_n (J vbar)_n and the tangential part the rest of the contact's work.
- **kinetic energy** T = 1/2 v^T M v from each body's spatial velocity and inertia
  (``cvel``, ``cinert``, both about the tree's centre of mass): T_b = 1/2 cvel_b^T I_b cvel_b,
  plus 1/2 armature v^2 of every dof, both summed by body group (chassis, wheel hubs,
  rollers, other);
- **potential energy** V from ``mj_energyPos`` (gravity and springs).

The remaining terms (1/2 v_{k+1}^T (M_{k+1} - M_k) v_{k+1} against the Coriolis power,
and V_{k+1} - V_k against h vbar . gravity) agree to O(h^2) per step, so the residual

    residual = W_m + W_passive - Delta T - Delta V - D_contact - D_friction - D_other

is O(h) over a run and shrinks with the step. Other integrators (RK4, implicit) are
audited with the same rule: their residual then also holds their own discretisation.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable

import mujoco
import numpy as np

from mecanum_mj.model import names

GROUPS = ("chassis", "wheels", "rollers", "other")
"""Body groups of the kinetic energy split: the chassis, the wheel hubs, the rollers, the
rest (any other body but the world)."""



def body_groups(model: mujoco.MjModel) -> np.ndarray:
    """Group index (into :data:`GROUPS`) of every body, -1 for the world.

    Bodies are grouped by name: ``names.CHASSIS``, the ``*_wheel`` hub bodies and the
    ``*_roller_*`` bodies; everything else is ``"other"``.
    """
    group = np.full(model.nbody, GROUPS.index("other"), dtype=int)
    group[0] = -1
    for b in range(1, model.nbody):
        name = model.body(b).name
        if name == names.CHASSIS:
            group[b] = GROUPS.index("chassis")
        elif "_roller_" in name:
            group[b] = GROUPS.index("rollers")
        elif name.endswith("_wheel"):
            group[b] = GROUPS.index("wheels")
    return group


def body_kinetic_energy(data: mujoco.MjData) -> np.ndarray:
    """Kinetic energy of every body, (nbody,) [J], from ``cvel`` and ``cinert``.

    T_b = 1/2 cvel_b . (I_b cvel_b), with I_b the 6x6 spatial inertia encoded in
    ``cinert`` = (I_xx, I_yy, I_zz, I_xy, I_xz, I_yz, m c_x, m c_y, m c_z, m) about the
    tree's centre of mass (the product ``mju_mulInertVec`` vectorised over bodies).
    Needs the position and velocity stages (``mj_comPos``, ``mj_comVel``) at the state.
    """
    i = np.asarray(data.cinert)
    v = np.asarray(data.cvel)
    w0, w1, w2, l0, l1, l2 = (v[:, j] for j in range(6))
    r0 = i[:, 0] * w0 + i[:, 3] * w1 + i[:, 4] * w2 - i[:, 8] * l1 + i[:, 7] * l2
    r1 = i[:, 3] * w0 + i[:, 1] * w1 + i[:, 5] * w2 + i[:, 8] * l0 - i[:, 6] * l2
    r2 = i[:, 4] * w0 + i[:, 5] * w1 + i[:, 2] * w2 - i[:, 7] * l0 + i[:, 6] * l1
    r3 = i[:, 8] * w1 - i[:, 7] * w2 + i[:, 9] * l0
    r4 = i[:, 6] * w2 - i[:, 8] * w0 + i[:, 9] * l1
    r5 = i[:, 7] * w0 - i[:, 6] * w1 + i[:, 9] * l2
    return np.asarray(0.5 * (w0 * r0 + w1 * r1 + w2 * r2 + l0 * r3 + l1 * r4 + l2 * r5))


@dataclasses.dataclass
class ContactBooks:
    """Accumulated energy terms of one audited run [J].

    Attributes:
      steps: Steps audited.
      motor_work: Work of the actuators, sum h vbar . qfrc_actuator.
      passive_work: Work of passive joint forces (springs, damping), sum h vbar . qfrc_passive.
      kinetic_start, kinetic_end: Kinetic energy by :data:`GROUPS` at the first and the
        last audited state.
      potential_start, potential_end: ``mj_energyPos`` at the first and the last state.
      contact_normal, contact_tangential: Dissipation in contacts (positive = removed),
        normal and tangential parts (module docstring).
      wheel_friction: Dissipation in dof friction rows (``frictionloss``).
      other_constraint: Dissipation in any other constraint rows (limits, equalities).
      normal_by_geom, tangential_by_geom: Contact dissipation by geom (ngeom,) [J]; each
        contact's share goes to its second geom (``contact.geom[1]``, the roller of a
        floor-roller pair).
    """

    steps: int = 0
    motor_work: float = 0.0
    passive_work: float = 0.0
    kinetic_start: dict[str, float] = dataclasses.field(default_factory=dict)
    kinetic_end: dict[str, float] = dataclasses.field(default_factory=dict)
    potential_start: float = 0.0
    potential_end: float = 0.0
    contact_normal: float = 0.0
    contact_tangential: float = 0.0
    wheel_friction: float = 0.0
    other_constraint: float = 0.0
    normal_by_geom: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    tangential_by_geom: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))

    @property
    def kinetic_change(self) -> dict[str, float]:
        """Change of kinetic energy by group, and ``"total"`` [J]."""
        out = {g: self.kinetic_end.get(g, 0.0) - self.kinetic_start.get(g, 0.0)
               for g in GROUPS}
        out["total"] = sum(out.values())
        return out

    @property
    def potential_change(self) -> float:
        """Change of potential energy [J]."""
        return self.potential_end - self.potential_start

    @property
    def contact_dissipation(self) -> float:
        """Total contact dissipation, normal + tangential [J]."""
        return self.contact_normal + self.contact_tangential

    @property
    def residual(self) -> float:
        """W_m + W_passive - Delta T - Delta V - all dissipation [J]; 0 when the books close."""
        return (self.motor_work + self.passive_work - self.kinetic_change["total"]
                - self.potential_change - self.contact_dissipation - self.wheel_friction
                - self.other_constraint)


SERIES_FIELDS: tuple[tuple[str, str], ...] = (
    ("motor_work", "Work of the wheel motors since t = 0 [J]"),
    ("kinetic_energy", "Kinetic energy of the vehicle (chassis, wheels, rollers) [J]"),
    ("kinetic_energy_change", "Kinetic energy minus its value at t = 0 [J]"),
    ("contact_normal", "Dissipated in the roller-floor contacts' normal rows since t = 0 [J]"),
    ("contact_tangential", "Dissipated in the roller-floor contacts' friction rows "
                           "since t = 0 [J]"),
    ("wheel_friction", "Dissipated by the wheels' Coulomb friction since t = 0 [J]"),
    ("residual", "Motor work minus the change of kinetic and potential energy and all "
                 "dissipation, since t = 0 [J]"),
)
"""The columns of :meth:`EnergyAudit.sample`, cumulative from the first audited state: the
fields of the MCAP channel ``/contact/energy`` (:mod:`mecanum_mj.outputs`). The contact
rows' work also holds the change of the elastic energy stored in the soft contacts
(MuJoCo's ``solref`` stiffness), which no energy term books: the contact dissipation dips
briefly where a hand-over releases it (below 1 % of the motor work) and returns over a run."""


@dataclasses.dataclass(frozen=True)
class StepPower:
    """Mean powers over one audited step [W] (energy of the step divided by h).

    Attributes:
      time: Time at the start of the step [s].
      motor: Actuator power.
      contact_normal, contact_tangential: Contact dissipation rates (positive = removed).
      wheel_friction: Dof-friction dissipation rate.
    """

    time: float
    motor: float
    contact_normal: float
    contact_tangential: float
    wheel_friction: float


class EnergyAudit:
    """Accumulates :class:`ContactBooks` over the steps of one model.

    Use :meth:`step` in place of ``mujoco.mj_step`` (Euler or implicit integrators: it
    runs ``mj_step1`` and ``mj_step2``), or :meth:`replay` on states recorded by
    ``mujoco.rollout``. :meth:`finish` records the final energies.

    Args:
      model: The compiled model.
      on_step: Optional callback given each step's :class:`StepPower`.
      by_geom: Also book the contact dissipation by geom
        (:attr:`ContactBooks.normal_by_geom`); without it those stay empty and an elliptic
        cone's split costs two dot products per step.
    """

    def __init__(self, model: mujoco.MjModel,
                 on_step: Callable[[StepPower], None] | None = None, *,
                 by_geom: bool = True) -> None:
        self.model = model
        size = model.ngeom if by_geom else 0
        self.books = ContactBooks(normal_by_geom=np.zeros(size),
                                 tangential_by_geom=np.zeros(size))
        self.on_step = on_step
        self._by_geom = by_geom
        self._elliptic = model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        self._h = float(model.opt.timestep)
        self._vbar = np.zeros(model.nv)
        self._v0 = np.zeros(model.nv)
        condim = set(np.asarray(model.geom_condim).tolist())
        # efc rows of each contact under the elliptic cone when all geoms share one condim
        # (a contact's condim is the larger of its two geoms'); 0: contacts may differ
        self._contact_rows = condim.pop() if len(condim) == 1 else 0
        self._group = body_groups(model)
        dof_group = self._group[np.asarray(model.dof_bodyid)]
        self._armature = np.asarray(model.dof_armature, dtype=float)
        self._dof_group = dof_group
        self._jv = np.zeros(0)
        self._started = False

    def _kinetic(self, data: mujoco.MjData) -> dict[str, float]:
        per_body = body_kinetic_energy(data)
        v = np.asarray(data.qvel)
        arm = 0.5 * self._armature * v * v
        out = {}
        for gi, g in enumerate(GROUPS):
            out[g] = float(per_body[self._group == gi].sum() + arm[self._dof_group == gi].sum())
        return out

    def _potential(self, data: mujoco.MjData) -> float:
        mujoco.mj_energyPos(self.model, data)
        return float(data.energy[0])

    def _begin(self, data: mujoco.MjData) -> None:
        if not self._started:
            self.books.kinetic_start = self._kinetic(data)
            self.books.potential_start = self._potential(data)
            self._started = True

    def _accumulate(self, data: mujoco.MjData, v0: np.ndarray, v1: np.ndarray,
                    time: float) -> None:
        """Add the step from velocity v0 to v1, forces and Jacobian in ``data`` at state k.

        The rows of ``efc`` come in MuJoCo's order: equalities (``ne``), dof friction
        (``nf``), limits (``nl``), then contacts; each block's work is one dot product.
        """
        m = self.model
        h = self._h
        vbar = self._vbar
        np.add(v0, v1, out=vbar)
        vbar *= 0.5
        motor = h * float(data.qfrc_actuator.dot(vbar))
        passive = h * float(data.qfrc_passive.dot(vbar))
        nefc = int(data.nefc)
        normal = tangential = friction = other = 0.0
        if nefc:
            if self._jv.size != nefc:
                self._jv = np.zeros(nefc)
            jv = self._jv
            mujoco.mj_mulJacVec(m, data, jv, vbar)
            force = data.efc_force
            f0 = int(data.ne)
            l0 = f0 + int(data.nf)
            c0 = l0 + int(data.nl)
            if l0 > f0:
                friction = -h * float(force[f0:l0].dot(jv[f0:l0]))
            if c0 > l0 or f0:
                other = -h * float(force[:f0].dot(jv[:f0]) + force[l0:c0].dot(jv[l0:c0]))
            if c0 < nefc:
                total = -h * float(force[c0:].dot(jv[c0:]))
                if self._elliptic and not self._by_geom:
                    adr = data.contact.efc_address
                    adr = adr[adr >= 0]
                    normal = -h * float(force[adr].dot(jv[adr]))
                else:
                    normal = self._split_by_contact(data, force, jv, h)
                tangential = total - normal
        b = self.books
        b.steps += 1
        b.motor_work += motor
        b.passive_work += passive
        b.contact_normal += normal
        b.contact_tangential += tangential
        b.wheel_friction += friction
        b.other_constraint += other
        if self.on_step is not None:
            self.on_step(StepPower(time, motor / h, normal / h, tangential / h, friction / h))

    def _split_by_contact(self, data: mujoco.MjData, force: np.ndarray, jv: np.ndarray,
                          h: float) -> float:
        """Each contact's normal and tangential dissipation (module docstring), added to the
        by-geom books when they are kept; returns the total normal part [J]."""
        nefc = int(data.nefc)
        ncon = int(data.ncon)
        etype = np.asarray(data.efc_type[:nefc])
        adr = np.asarray(data.contact.efc_address[:ncon])
        dim = np.asarray(data.contact.dim[:ncon])
        live = adr >= 0
        adr, dim = adr[live], dim[live]
        if adr.size == 0:
            return 0.0
        geom = np.asarray(data.contact.geom[:ncon, 1])[live]
        pyr = etype[adr] == int(mujoco.mjtConstraint.mjCNSTR_CONTACT_PYRAMIDAL)
        rows = np.where(pyr, 2 * (dim - 1), dim)
        starts = np.zeros(len(adr) + 1, dtype=int)
        starts[1:] = np.cumsum(rows)
        order = np.repeat(adr - starts[:-1], rows) + np.arange(starts[-1])
        work = h * force[order] * jv[order]
        per_total = -np.add.reduceat(work, starts[:-1])
        fsum = np.add.reduceat(force[order], starts[:-1])
        # pyramidal: f_n = sum of the rows' forces, (J v)_n = mean of rows 0 and 1;
        # elliptic and frictionless: row 0 is the normal
        vn = np.where(pyr, 0.5 * (jv[adr] + jv[np.minimum(adr + 1, nefc - 1)]), jv[adr])
        fn = np.where(pyr, fsum, force[adr])
        per_normal = -h * fn * vn
        if self._by_geom:
            ng = self.model.ngeom
            self.books.normal_by_geom += np.bincount(geom, per_normal, minlength=ng)
            self.books.tangential_by_geom += np.bincount(geom, per_total - per_normal,
                                                         minlength=ng)
        return float(per_normal.sum())

    def step(self, data: mujoco.MjData, nstep: int = 1) -> None:
        """Advance ``data`` by ``nstep`` steps, auditing each (replaces ``mj_step``)."""
        m = self.model
        if self._elliptic and not self._by_geom and self.on_step is None:
            self._step_lean(data, nstep)
            return
        for _ in range(nstep):
            mujoco.mj_step1(m, data)
            self._begin(data)
            v0 = self._v0
            np.copyto(v0, data.qvel)
            time = float(data.time)
            mujoco.mj_step2(m, data)
            self._accumulate(data, v0, data.qvel, time)

    def _step_lean(self, data: mujoco.MjData, nstep: int) -> None:
        """:meth:`step` for an elliptic cone without by-geom books or callback: the terms of
        :meth:`_accumulate`, summed over the ``nstep`` steps in locals and booked once.

        With s = v_k + v_{k+1} = 2 vbar, every work term is h/2 (force . J s); the normal
        rows of an elliptic cone are the contacts' first rows (``efc_address``).
        """
        m = self.model
        step1, step2, mul_jac = mujoco.mj_step1, mujoco.mj_step2, mujoco.mj_mulJacVec
        qvel, actuator, passive = data.qvel, data.qfrc_actuator, data.qfrc_passive
        s = self._vbar
        rows = self._contact_rows
        w_motor = w_passive = w_normal = w_contact = w_friction = w_other = 0.0
        for _ in range(nstep):
            step1(m, data)
            if not self._started:
                self._begin(data)
            np.copyto(s, qvel)
            step2(m, data)
            s += qvel
            w_motor += actuator.dot(s)
            w_passive += passive.dot(s)
            nefc = data.nefc
            if not nefc:
                continue
            if self._jv.size != nefc:
                self._jv = np.zeros(nefc)
            jv = self._jv
            mul_jac(m, data, jv, s)
            force = data.efc_force
            f0 = data.ne
            l0 = f0 + data.nf
            c0 = l0 + data.nl
            if c0:
                w_friction += force[f0:l0].dot(jv[f0:l0])
                w_other += force[:f0].dot(jv[:f0]) + force[l0:c0].dot(jv[l0:c0])
            if c0 < nefc:
                if c0:
                    w_contact += force[c0:].dot(jv[c0:])
                else:
                    w_contact += force.dot(jv)
                if rows and nefc - c0 == rows * data.ncon:
                    # every contact active with the same row count: normal rows are strided
                    w_normal += force[c0::rows].dot(jv[c0::rows])
                else:
                    adr = data.contact.efc_address
                    adr = adr[adr >= 0]
                    w_normal += force[adr].dot(jv[adr])
        half = 0.5 * self._h
        b = self.books
        b.steps += nstep
        b.motor_work += half * float(w_motor)
        b.passive_work += half * float(w_passive)
        b.contact_normal -= half * float(w_normal)
        b.contact_tangential -= half * float(w_contact - w_normal)
        b.wheel_friction -= half * float(w_friction)
        b.other_constraint -= half * float(w_other)

    def replay(self, data: mujoco.MjData, states: np.ndarray, controls: Iterable[np.ndarray],
               spec: int = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)) -> None:
        """Audit recorded steps: ``states`` (N + 1, nstate) of ``spec``, the start first,
        and the N control vectors (nu,) applied in them.

        Each state k is loaded and ``mj_forward`` recomputes its forces (the solver warm
        started from the previous step's accelerations, as ``mj_step`` does); v_{k+1} is
        read from state k + 1. Forces agree with the recorded run to the solver tolerance.
        """
        m = self.model
        nv = m.nv
        vadr = mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_TIME
                                   | mujoco.mjtState.mjSTATE_QPOS)
        if not spec & int(mujoco.mjtState.mjSTATE_QVEL):
            raise ValueError("states must hold qvel")
        for k, ctrl in enumerate(controls):
            mujoco.mj_setState(m, data, states[k], spec)
            data.ctrl[:] = ctrl
            mujoco.mj_forward(m, data)
            self._begin(data)
            v0 = np.array(data.qvel)
            self._accumulate(data, v0, np.asarray(states[k + 1, vadr:vadr + nv]),
                             float(data.time))
            data.qacc_warmstart[:] = data.qacc
        mujoco.mj_setState(m, data, states[-1], spec)

    def sample(self, data: mujoco.MjData) -> tuple[float, ...]:
        """The books so far at the state in ``data``, in :data:`SERIES_FIELDS` order [J].

        Recomputes the position and velocity kinematics of the state (as :meth:`finish`;
        the next ``mj_step1`` does so again), so it may be called between steps.
        """
        m = self.model
        mujoco.mj_kinematics(m, data)
        mujoco.mj_comPos(m, data)
        mujoco.mj_comVel(m, data)
        self._begin(data)
        b = self.books
        kinetic = sum(self._kinetic(data).values())
        kinetic0 = sum(b.kinetic_start.values())
        potential = self._potential(data) - b.potential_start
        residual = (b.motor_work + b.passive_work - (kinetic - kinetic0) - potential
                    - b.contact_dissipation - b.wheel_friction - b.other_constraint)
        return (b.motor_work, kinetic, kinetic - kinetic0, b.contact_normal,
                b.contact_tangential, b.wheel_friction, residual)

    def finish(self, data: mujoco.MjData) -> ContactBooks:
        """Record the final state's energies (position and velocity kinematics only: the
        state, warm start and forces in ``data`` are left as they are) and return the books."""
        m = self.model
        mujoco.mj_kinematics(m, data)
        mujoco.mj_comPos(m, data)
        mujoco.mj_comVel(m, data)
        if not self._started:
            self._begin(data)
        self.books.kinetic_end = self._kinetic(data)
        self.books.potential_end = self._potential(data)
        return self.books
