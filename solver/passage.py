"""One passage of the train at constant speed: contact forces, right-hand side, recording.

Wheel positions are the same for every sample at one speed, so the running-surface mode
shapes at the axles are shared by the batch; for the rail they are advanced by a complex
phase rotation (sin(kπ(x + vΔt)/L) from sin, cos at x) instead of new sines every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .case import Case
from .integrate import check_time_step, zhai
from .irregularity import Profile, profile_from_points, sample_profile
from .system import CoupledSystem

_RENORMALISE_EVERY = 2000  # steps between exact recomputations of the rotated rail shapes


def build_profile(case: Case, system: CoupledSystem) -> Profile | None:
    """The irregularity sample along the whole line, faded in over the first half of the approach."""
    irr = case.irregularity
    if irr.kind == "none":
        return None
    lay = system.layout
    length = lay.first_axle_start + lay.travel + 1.0
    if irr.kind == "spectrum":
        prof = sample_profile(irr.spectrum, length, wavelength_min=irr.wavelength_min, wavelength_max=irr.wavelength_max,
                              n_components=irr.n_components, seed=irr.seed, dx=min(0.05, irr.wavelength_min / 4))
    else:
        prof = profile_from_points(np.asarray(irr.x), np.asarray(irr.z))
    start = lay.first_axle_start
    return prof.ramped(start, start + 0.5 * case.settings.approach_length)


@dataclass
class Records:
    """Decimated histories (…, n_out) and per-step running maxima (…)."""

    t: np.ndarray
    midspan_displacement: np.ndarray  # (n_spans, S, n_out)
    midspan_acceleration: np.ndarray
    carbody_acceleration: np.ndarray  # (n_cars, S, n_out) signed, end with the larger |a| (eq. 32)
    wheel_force: np.ndarray  # (n_axles, S, n_out) F_wrz per wheel
    max_abs_displacement: np.ndarray  # (n_spans, S)
    max_abs_acceleration: np.ndarray
    max_carbody: np.ndarray  # (n_cars, S)
    min_wheel_force: np.ndarray  # (n_axles, S)
    max_wheel_force: np.ndarray


class Passage:
    """Right-hand side and recorder of one batch at one speed (paper §2.5–2.6)."""

    def __init__(self, system: CoupledSystem, profile: Profile | None):
        self.sys = system
        self.profile = profile
        s = system.case.settings
        self.dt = s.dt
        self.n_steps = int(math.ceil(system.duration / self.dt))
        self.decimation = s.output_decimation
        sysm = system
        self.surface = sysm.rail_dofs if sysm.has_track else sysm.span_dofs
        self.surface_scale = sysm.surface_force_scale()
        n_modes = self.surface.stop - self.surface.start
        if sysm.has_track:
            k = np.arange(1, n_modes + 1)
            self._kl = np.pi * k / sysm.layout.rail_length
            self._rot = np.exp(1j * self._kl * sysm.speed * self.dt)
            self._phase = self._exact_phase(0)
        self.shapes = self._shapes(0)
        self.wheel_force = np.zeros((sysm.n_axles, sysm.S))
        self._alloc_records()

    # -------------------------------------------------------------- kinematics
    def _exact_phase(self, step: int) -> np.ndarray:
        x = self.sys.axle_x(step * self.dt)
        return np.exp(1j * np.outer(x, self._kl))

    def _shapes(self, step: int) -> np.ndarray:
        if not self.sys.has_track:
            return self.sys.support_shapes(self.sys.axle_x(step * self.dt))
        if step % _RENORMALISE_EVERY == 0:
            self._phase = self._exact_phase(step)
        x = self.sys.axle_x(step * self.dt)
        inside = (x > 0) & (x < self.sys.layout.rail_length)
        return np.where(inside[:, None], self._phase.imag, 0.0)

    def _advance(self, step: int) -> None:
        if self.sys.has_track and step % _RENORMALISE_EVERY != 0:
            self._phase *= self._rot
        self.shapes = self._shapes(step)

    def irregularity(self, step: int) -> tuple[np.ndarray, np.ndarray]:
        """Z_0 and dZ_0/dt at the axles (n_axles, 1)."""
        x = self.sys.axle_x(step * self.dt)
        if self.profile is None:
            z = np.zeros_like(x)
            return z[:, None], z[:, None]
        return self.profile.at(x)[:, None], (self.sys.speed * self.profile.slope(x))[:, None]

    # -------------------------------------------------------------- dynamics
    def accelerations(self, step: int, y: np.ndarray, out: np.ndarray) -> None:
        sysm = self.sys
        if step > 0:
            self._advance(step)
        shapes = self.shapes
        z0, z0dot = self.irregularity(step)
        surface = shapes @ y[self.surface, 0] + z0  # running surface under each axle (n_axles, S)
        f = self.wheel_force
        if sysm.wheeled.size:
            w = sysm.wheeled
            delta = y[sysm.wheel_dof[w], 0] - surface[w]  # eq. (12)
            f[w] = sysm.contact.force(delta, w)
        if sysm.moving is not None:
            f[sysm.moving.axle_ids] = 0.5 * sysm.moving.axle_load
        if sysm.sprung is not None and sysm.sprung.massless:
            ids = sysm.sprung.axle_ids
            sdot = (shapes[ids] @ y[self.surface, 1] + sysm.speed * (self._slopes(step)[ids] @ y[self.surface, 0])
                    + z0dot[ids])
            xs = y[sysm.sprung_dofs].reshape(len(ids), 1, 2, -1)
            f[ids] = sysm.sprung.massless_wheel_force(xs[:, :, 0], xs[:, :, 1], surface[ids][:, None], sdot[:, None])[:, 0]
            self._sprung_contact = (surface[ids], sdot)
        sysm.structure_accelerations(y, f * self.surface_scale, shapes, out)
        if sysm.ten is not None:
            g = sysm.ten
            yv = y[sysm.ten_dofs].reshape(len(g.vehicle_ids), 10, 2, -1)
            g.accelerations(yv[:, :, 0], yv[:, :, 1], f[g.axle_ids], out[sysm.ten_dofs].reshape(len(g.vehicle_ids), 10, -1))
        if sysm.sprung is not None:
            g = sysm.sprung
            nd = g.dofs_per_vehicle
            yv = y[sysm.sprung_dofs].reshape(len(g.vehicle_ids), nd, 2, -1)
            ov = out[sysm.sprung_dofs].reshape(len(g.vehicle_ids), nd, -1)
            if g.massless:
                cz, cv = self._sprung_contact
                g.accelerations(yv[:, :, 0], yv[:, :, 1], None, ov, cz, cv)
            else:
                g.accelerations(yv[:, :, 0], yv[:, :, 1], f[g.axle_ids], ov)

    def _slopes(self, step: int) -> np.ndarray:
        return self.sys.support_shapes(self.sys.axle_x(step * self.dt), slopes=True)

    # -------------------------------------------------------------- recording
    def _alloc_records(self) -> None:
        sysm = self.sys
        n_out = self.n_steps // self.decimation + 1
        n_sp, S = len(sysm.case.bridges), sysm.S
        n_cars = len(sysm.ten.vehicle_ids) if sysm.ten is not None else 0
        self.rec = Records(
            t=np.arange(n_out) * self.decimation * self.dt,
            midspan_displacement=np.zeros((n_sp, S, n_out)),
            midspan_acceleration=np.zeros((n_sp, S, n_out)),
            carbody_acceleration=np.zeros((n_cars, S, n_out)),
            wheel_force=np.zeros((sysm.n_axles, S, n_out)),
            max_abs_displacement=np.zeros((n_sp, S)),
            max_abs_acceleration=np.zeros((n_sp, S)),
            max_carbody=np.zeros((n_cars, S)),
            min_wheel_force=np.full((sysm.n_axles, S), np.inf),
            max_wheel_force=np.full((sysm.n_axles, S), -np.inf),
        )

    def observe(self, step: int, y: np.ndarray, a: np.ndarray) -> None:
        sysm, r = self.sys, self.rec
        b = sysm.span_dofs
        disp = sysm.midspan @ y[b, 0]
        acc = sysm.midspan @ a[b]
        np.maximum(r.max_abs_displacement, np.abs(disp), out=r.max_abs_displacement)
        np.maximum(r.max_abs_acceleration, np.abs(acc), out=r.max_abs_acceleration)
        np.minimum(r.min_wheel_force, self.wheel_force, out=r.min_wheel_force)
        np.maximum(r.max_wheel_force, self.wheel_force, out=r.max_wheel_force)
        car = None
        if sysm.ten is not None:
            av = a[sysm.ten_dofs].reshape(len(sysm.ten.vehicle_ids), 10, -1)
            car = sysm.ten.carbody_signed(av)
            np.maximum(r.max_carbody, np.abs(car), out=r.max_carbody)
        if step % self.decimation == 0:
            i = step // self.decimation
            r.midspan_displacement[:, :, i] = disp
            r.midspan_acceleration[:, :, i] = acc
            r.wheel_force[:, :, i] = self.wheel_force
            if car is not None:
                r.carbody_acceleration[:, :, i] = car

    # -------------------------------------------------------------- start and run
    def initial_state(self) -> np.ndarray:
        """Static equilibrium of the coupled system at t = 0 (wheel forces exactly P0/2)."""
        sysm = self.sys
        y = np.zeros((sysm.blocks.n, 2, sysm.S))
        n_struct = sysm.span_dofs.stop
        y[:n_struct, 0] = sysm.static_structure(self.shapes)
        z0, _ = self.irregularity(0)
        surface = self.shapes @ y[self.surface, 0] + z0
        half = sysm.static_axle_load / 2
        if sysm.ten is not None:
            g = sysm.ten
            wz = surface[g.axle_ids] + sysm.contact.static_compression(half[g.axle_ids].reshape(-1, sysm.S)
                                                                       ).reshape(len(g.vehicle_ids), 4, -1) \
                if sysm.contact.model != "rigid" else surface[g.axle_ids]
            y[sysm.ten_dofs, 0] = g.static_state(wz).reshape(-1, sysm.S)
        if sysm.sprung is not None:
            g = sysm.sprung
            base = surface[g.axle_ids]
            if g.massless:
                y[sysm.sprung_dofs, 0] = base
            else:
                wz = base + sysm.contact.static_compression(half[g.axle_ids])
                y[sysm.sprung_dofs, 0] = np.stack([wz, wz], axis=1).reshape(-1, sysm.S)
        return y

    def highest_frequency(self, y0: np.ndarray, iterations: int = 60) -> float:
        """ω_max [rad/s] of the system linearised about the static state (power iteration, all samples)."""
        rng = np.random.default_rng(12345)
        probe = np.zeros_like(y0)
        probe[:, 0] = rng.standard_normal(probe[:, 0].shape)
        base = np.empty_like(y0[:, 0])
        moved = np.empty_like(base)
        saved_force = self.wheel_force.copy()
        self.accelerations(0, y0, base)
        lam = np.zeros(self.sys.S)
        eps = 1e-7
        for _ in range(iterations):
            norm = np.linalg.norm(probe[:, 0], axis=0)
            probe[:, 0] /= norm
            self.accelerations(0, y0 + eps * probe, moved)
            jac = (moved - base) / eps
            lam = np.linalg.norm(jac, axis=0)
            probe[:, 0] = jac
        self.wheel_force[...] = saved_force
        return float(np.sqrt(lam.max()) * 1.02)

    def run(self, should_stop=None):
        y = self.initial_state()
        s = self.sys.case.settings
        omega = self.highest_frequency(y)
        self.max_stable_dt = check_time_step(self.dt, omega, s.psi, s.phi)
        if self.sys.has_track:
            self._phase = self._exact_phase(0)
        self.shapes = self._shapes(0)
        result = zhai(y, self.n_steps, self.dt, self.accelerations, self.observe, psi=s.psi, phi=s.phi,
                      blowup_limit=s.blowup_displacement, should_stop=should_stop)
        return result, y

