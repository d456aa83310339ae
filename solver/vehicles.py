"""Vehicle dynamics with a leading sample axis: 10-DOF cars (eqs 1–2), sprung masses, moving forces.

Displacements are measured from static equilibrium on a rigid track, positive downward
(the paper's Z); pitch β is positive when the leading end rises. Parameters are arrays
(n_vehicles_of_kind, S) so every sample of a batch may carry its own values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .case import GRAVITY, Case


def _stack(cases: list[Case], vehicle_ids: list[int], field: str) -> np.ndarray:
    return np.array([[getattr(c.train.vehicles[v], field) for c in cases] for v in vehicle_ids], dtype=float)


@dataclass
class TenDofGroup:
    """All 10-DOF cars of the train; DOFs per car: Z_c β_c Z_t1 β_t1 Z_t2 β_t2 Z_w1…Z_w4 (eq. 2)."""

    vehicle_ids: list[int]
    axle_ids: np.ndarray  # (n, 4) global axle index of each wheelset
    mc: np.ndarray
    jc: np.ndarray
    mt: np.ndarray
    jt: np.ndarray
    mw: np.ndarray
    k1: np.ndarray
    c1: np.ndarray
    k2: np.ndarray
    c2: np.ndarray
    lc: np.ndarray
    lt: np.ndarray
    half_length: np.ndarray  # D_c / 2 for eq. (32)

    dofs_per_vehicle = 10

    @classmethod
    def build(cls, cases: list[Case], vehicle_ids: list[int], axle_ids: np.ndarray) -> "TenDofGroup":
        f = lambda name: _stack(cases, vehicle_ids, name)  # noqa: E731
        return cls(vehicle_ids, axle_ids, f("carbody_mass"), f("carbody_pitch_inertia"), f("bogie_mass"),
                   f("bogie_pitch_inertia"), f("wheelset_mass"), f("primary_stiffness"), f("primary_damping"),
                   f("secondary_stiffness"), f("secondary_damping"), f("half_bogie_spacing"),
                   f("half_wheelbase"), f("length") / 2)

    @property
    def static_axle_load(self) -> np.ndarray:
        """P0 = (0.25 m_c + 0.5 m_t + m_w) g, (n, S) [N]."""
        return (0.25 * self.mc + 0.5 * self.mt + self.mw) * GRAVITY

    def accelerations(self, x: np.ndarray, v: np.ndarray, wheel_force: np.ndarray, out: np.ndarray) -> None:
        """Eq. (1): x, v, out of shape (n, 10, S); wheel_force F_wrz per wheel (n, 4, S)."""
        zc, bc, zt, bt, zw = x[:, 0], x[:, 1], x[:, 2:6:2], x[:, 3:6:2], x[:, 6:10]
        vzc, vbc, vzt, vbt, vzw = v[:, 0], v[:, 1], v[:, 2:6:2], v[:, 3:6:2], v[:, 6:10]
        lc, lt = self.lc, self.lt
        sign = np.array([-1.0, 1.0])[None, :, None]
        # secondary suspension, front and rear bogie (two sides: factor 2 of eq. 2)
        d2 = zc[:, None] + sign * lc[:, None] * bc[:, None] - zt
        r2 = vzc[:, None] + sign * lc[:, None] * vbc[:, None] - vzt
        f2 = 2 * (self.k2[:, None] * d2 + self.c2[:, None] * r2)
        # primary suspension, wheelsets 1..4 (two per bogie)
        zt4 = np.repeat(zt, 2, axis=1)
        bt4 = np.repeat(bt, 2, axis=1)
        sign4 = np.array([-1.0, 1.0, -1.0, 1.0])[None, :, None]
        d1 = zt4 + sign4 * lt[:, None] * bt4 - zw
        r1 = np.repeat(vzt, 2, axis=1) + sign4 * lt[:, None] * np.repeat(vbt, 2, axis=1) - vzw
        f1 = 2 * (self.k1[:, None] * d1 + self.c1[:, None] * r1)
        out[:, 0] = -(f2[:, 0] + f2[:, 1]) / self.mc
        out[:, 1] = lc * (f2[:, 0] - f2[:, 1]) / self.jc
        f1p = f1.reshape(f1.shape[0], 2, 2, -1)
        out[:, 2:6:2] = (f2 - f1p.sum(axis=2)) / self.mt[:, None]
        out[:, 3:6:2] = lt[:, None] * (f1p[:, :, 0] - f1p[:, :, 1]) / self.jt[:, None]
        out[:, 6:10] = (f1 + self.static_axle_load[:, None] - 2 * wheel_force) / self.mw[:, None]

    def static_state(self, wheel_z: np.ndarray) -> np.ndarray:
        """Kinematic static equilibrium: suspension undeflected over the given wheel displacements (n, 4, S)."""
        x = np.empty((wheel_z.shape[0], 10, wheel_z.shape[2]))
        x[:, 6:10] = wheel_z
        zt = 0.5 * (wheel_z[:, 0::2] + wheel_z[:, 1::2])
        x[:, 2:6:2] = zt
        x[:, 3:6:2] = (wheel_z[:, 1::2] - wheel_z[:, 0::2]) / (2 * self.lt[:, None])
        x[:, 0] = zt.mean(axis=1)
        x[:, 1] = (zt[:, 1] - zt[:, 0]) / (2 * self.lc)
        return x

    def carbody_acceleration(self, a: np.ndarray) -> np.ndarray:
        """Eq. (32) before the max: the larger of |Z̈_c ± (D_c/2) β̈_c|, shape (n, S)."""
        return np.maximum(np.abs(a[:, 0] + self.half_length * a[:, 1]), np.abs(a[:, 0] - self.half_length * a[:, 1]))

    def carbody_signed(self, a: np.ndarray) -> np.ndarray:
        """Car-body acceleration at the end with the larger magnitude, sign kept (n, S)."""
        front = a[:, 0] + self.half_length * a[:, 1]
        rear = a[:, 0] - self.half_length * a[:, 1]
        return np.where(np.abs(front) >= np.abs(rear), front, rear)


@dataclass
class SprungMassGroup:
    """Sprung mass on spring + damper over one axle; DOFs Z_s (and Z_u when the unsprung mass > 0)."""

    vehicle_ids: list[int]
    axle_ids: np.ndarray  # (n,)
    ms: np.ndarray
    mu: np.ndarray
    k: np.ndarray
    c: np.ndarray
    massless: bool  # unsprung mass 0 → contact point follows the running surface

    @classmethod
    def build(cls, cases: list[Case], vehicle_ids: list[int], axle_ids: np.ndarray) -> "SprungMassGroup":
        f = lambda name: _stack(cases, vehicle_ids, name)  # noqa: E731
        mu = f("unsprung_mass")
        massless = bool(np.all(mu == 0))
        if not massless and np.any(mu == 0):
            raise ValueError("sprung-mass vehicles must all have, or all lack, an unsprung mass")
        return cls(vehicle_ids, axle_ids, f("sprung_mass"), mu, f("suspension_stiffness"),
                   f("suspension_damping"), massless)

    @property
    def dofs_per_vehicle(self) -> int:
        return 1 if self.massless else 2

    @property
    def static_axle_load(self) -> np.ndarray:
        return (self.ms + self.mu) * GRAVITY

    def suspension_force(self, zs, vzs, zu, vzu) -> np.ndarray:
        return self.k * (zs - zu) + self.c * (vzs - vzu)

    def accelerations(self, x, v, wheel_force, out, contact_z=None, contact_v=None) -> None:
        """x, v, out (n, dofs, S); wheel_force is F_wrz (half the axle force) (n, S)."""
        if self.massless:
            out[:, 0] = -self.suspension_force(x[:, 0], v[:, 0], contact_z, contact_v) / self.ms
            return
        f = self.suspension_force(x[:, 0], v[:, 0], x[:, 1], v[:, 1])
        out[:, 0] = -f / self.ms
        out[:, 1] = (f + self.static_axle_load - 2 * wheel_force) / self.mu

    def massless_wheel_force(self, x, v, contact_z, contact_v) -> np.ndarray:
        """Rigid contact: F_wrz = (P_static + suspension force) / 2 (n, S)."""
        return 0.5 * (self.static_axle_load + self.suspension_force(x[:, 0], v[:, 0], contact_z, contact_v))


@dataclass
class MovingForceGroup:
    """Constant axle forces; no DOFs."""

    axle_ids: np.ndarray
    axle_load: np.ndarray  # (n_axles_of_group, S)
