"""Compiled inner loop of a passage: Zhai steps (eqs 14–16) over the coupled system (eqs 1–12).

Everything per step runs inside one numba function: wheel–rail contact, the DST-I rail
coupling (scipy.fft inside numba via rocket-fft), sparse slab and layer products, vehicle
equations, running maxima and decimated records. `passage.py` prepares the arrays; the
reference (plain NumPy) right-hand side in `system.py`/`vehicles.py` is what the tests
compare this kernel against.

Arrays: displacement X, velocity V, accelerations A, previous A as (n_dof, S).
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.fft

STATUS_DONE, STATUS_BLOWUP = 0, -1


@nb.njit(cache=True, fastmath=True)
def _profile(prof_x0, prof_dx, prof_z, x):
    """Linear interpolation of the irregularity and its slope; zero outside the grid."""
    n = prof_z.size
    if n < 2:
        return 0.0, 0.0
    u = (x - prof_x0) / prof_dx
    if u < 0.0 or u >= n - 1:
        return 0.0, 0.0
    i = int(u)
    w = u - i
    slope = (prof_z[i + 1] - prof_z[i]) / prof_dx
    return prof_z[i] + w * (prof_z[i + 1] - prof_z[i]), slope


@nb.njit(cache=True, fastmath=True)
def _shapes(t, speed, axle_x0, has_track, rail_length, n_surf, kl, span_start, span_len, span_off, sh, sl):
    """Mode shapes and slopes of the running surface at the axles (exact sines)."""
    n_ax = axle_x0.size
    for a in range(n_ax):
        x = axle_x0[a] + speed * t
        for k in range(n_surf):
            sh[a, k] = 0.0
            sl[a, k] = 0.0
        if has_track:
            if x > 0.0 and x < rail_length:
                for k in range(n_surf):
                    sh[a, k] = np.sin(kl[k] * x)
                    sl[a, k] = kl[k] * np.cos(kl[k] * x)
        else:
            for j in range(span_start.size):
                xi = x - span_start[j]
                if xi >= 0.0 and xi <= span_len[j]:
                    for k in range(span_off[j], span_off[j + 1]):
                        kk = (k - span_off[j] + 1) * np.pi / span_len[j]
                        sh[a, k] = np.sin(kk * xi)
                        sl[a, k] = kk * np.cos(kk * xi)


@nb.njit(cache=True, fastmath=True)
def _rotate(ph_re, ph_im, rot_re, rot_im, sh, sl, kl, inside):
    """Advance the rail shapes by one step: e^{ik(x+vΔt)} = e^{ikx} e^{ikvΔt}."""
    n_ax, n = ph_re.shape
    for a in range(n_ax):
        for k in range(n):
            re = ph_re[a, k] * rot_re[k] - ph_im[a, k] * rot_im[k]
            im = ph_re[a, k] * rot_im[k] + ph_im[a, k] * rot_re[k]
            ph_re[a, k] = re
            ph_im[a, k] = im
            if inside[a]:
                sh[a, k] = im
                sl[a, k] = kl[k] * re
            else:
                sh[a, k] = 0.0
                sl[a, k] = 0.0


@nb.njit(cache=True, fastmath=True)
def rhs(t, X, V, A, P, sv, ip, fp, arr):
    """Accelerations A (n, S) and wheel forces P (n_ax, S) at time t for state X, V."""
    (surf0, n_surf, n_r, n_f, slab0, slab1, span0, span1, has_track, model, allow_sep, massless,
     n_ax) = ip[0], ip[1], ip[2], ip[3], ip[4], ip[5], ip[6], ip[7], ip[8], ip[9], ip[10], ip[11], ip[12]
    speed, k_lin, surf_scale, prof_x0, prof_dx = fp[0], fp[1], fp[2], fp[3], fp[4]
    (sh, sl, axle_x0, wheel_dof, g_hertz, prof_z, mov_axles, mov_load,
     rail_om2, rail_scale, kp, cp, f_slab, f_shape, sup_slab, sup_shape, sup_span, sup_span_off, sup_span_n,
     sup_span_shape,
     kl_sup, cl_sup, slab_om2, slab_scale, span_om2, span_2zw, span_scale,
     ten_dof0, ten_axles, ten_par, sm_dof0, sm_axles, sm_par, w_pad, w_aux) = arr
    S = X.shape[1]
    # ---- running surface under the axles and contact forces (eq. 12)
    for a in range(n_ax):
        x = axle_x0[a] + speed * t
        z0, z0s = _profile(prof_x0, prof_dx, prof_z, x)
        for s in range(S):
            u = z0
            for k in range(n_surf):
                u += sh[a, k] * X[surf0 + k, s]
            sv[a, s] = u
            d = wheel_dof[a]
            if d >= 0:
                delta = X[d, s] - u
                if model == 0:
                    if delta > 0.0:
                        P[a, s] = (delta / g_hertz[a]) ** 1.5
                    elif allow_sep:
                        P[a, s] = 0.0
                    else:
                        P[a, s] = -((-delta / g_hertz[a]) ** 1.5)
                else:
                    f = k_lin * delta
                    P[a, s] = f if (f > 0.0 or not allow_sep) else 0.0
    for m in range(mov_axles.size):
        for s in range(S):
            P[mov_axles[m], s] = 0.5 * mov_load[m, s]
    if massless:
        for m in range(sm_axles.size):
            a = sm_axles[m]
            x = axle_x0[a] + speed * t
            z0, z0s = _profile(prof_x0, prof_dx, prof_z, x)
            d = sm_dof0[m]
            for s in range(S):
                ud = speed * z0s
                for k in range(n_surf):
                    ud += sh[a, k] * V[surf0 + k, s] + speed * sl[a, k] * X[surf0 + k, s]
                fs = sm_par[2, m, s] * (X[d, s] - sv[a, s]) + sm_par[3, m, s] * (V[d, s] - ud)
                P[a, s] = 0.5 * (sm_par[4, m, s] + fs)
                A[d, s] = -fs / sm_par[0, m, s]
    # ---- structure (eqs 5, 9, 10)
    if has_track:
        # rail at the fasteners: Σ_k η_k sin(πki/(N_f+1)), weighted k_p η + c_p η̇
        for i in range(n_f):
            for s in range(S):
                w_aux[i, s] = 0.0
        for k in range(n_r):
            for s in range(S):
                w_aux[k, s] = kp[s] * X[k, s] + cp[s] * V[k, s]
        w_pad[:, :] = scipy.fft.dst(w_aux, type=1, axis=0)
        n_s = f_shape.shape[1]
        for i in range(n_f):  # F_rsz = k_p (Z_r - Z_s) + c_p (Ż_r - Ż_s) at each fastener (eq. 12)
            j0 = slab0 + f_slab[i] * n_s
            for s in range(S):
                ud = 0.0
                uv = 0.0
                for m in range(n_s):
                    ud += f_shape[i, m] * X[j0 + m, s]
                    uv += f_shape[i, m] * V[j0 + m, s]
                w_pad[i, s] = 0.5 * w_pad[i, s] - kp[s] * ud - cp[s] * uv
        w_aux[:, :] = scipy.fft.dst(w_pad, type=1, axis=0)
        for k in range(n_r):
            for s in range(S):
                A[k, s] = -0.5 * w_aux[k, s]
        for a in range(n_ax):
            for k in range(n_r):
                c = surf_scale * sh[a, k]
                for s in range(S):
                    A[k, s] += c * P[a, s]
        for k in range(n_r):
            for s in range(S):
                A[k, s] = rail_scale[s] * A[k, s] - rail_om2[k, s] * X[k, s]
        As = A[slab0:slab1]
        Ab = A[span0:span1]
        As[:, :] = 0.0
        Ab[:, :] = 0.0
        for i in range(n_f):  # two rails load each slab (eq. 6)
            j0 = f_slab[i] * n_s
            for m in range(n_s):
                c = 2.0 * f_shape[i, m]
                for s in range(S):
                    As[j0 + m, s] += c * w_pad[i, s]
        for p in range(sup_slab.size):  # F_sbz between slab and span or subgrade (eq. 12)
            j0 = sup_slab[p] * n_s
            b = sup_span[p]
            o = sup_span_off[p]
            n_b = sup_span_n[p]
            for s in range(S):
                d = 0.0
                v = 0.0
                for m in range(n_s):
                    d += sup_shape[p, m] * X[slab0 + j0 + m, s]
                    v += sup_shape[p, m] * V[slab0 + j0 + m, s]
                if b >= 0:
                    for m in range(n_b):
                        d -= sup_span_shape[p, m] * X[span0 + o + m, s]
                        v -= sup_span_shape[p, m] * V[span0 + o + m, s]
                f = kl_sup[p, s] * d + cl_sup[p, s] * v
                for m in range(n_s):
                    As[j0 + m, s] -= sup_shape[p, m] * f
                if b >= 0:
                    for m in range(n_b):
                        Ab[o + m, s] += sup_span_shape[p, m] * f
        for j in range(slab1 - slab0):
            for s in range(S):
                As[j, s] = slab_scale[s] * As[j, s] - slab_om2[j, s] * X[slab0 + j, s]
    else:
        Ab = A[span0:span1]
        for j in range(span1 - span0):
            for s in range(S):
                g = 0.0
                for a in range(n_ax):
                    g += sh[a, j] * P[a, s]
                Ab[j, s] = surf_scale * g
    for j in range(span1 - span0):
        for s in range(S):
            Ab[j, s] = span_scale[j, s] * Ab[j, s] - span_2zw[j, s] * V[span0 + j, s] - span_om2[j, s] * X[span0 + j, s]
    # ---- 10-DOF cars (eqs 1–2); ten_par rows: mc jc mt jt mw k1 c1 k2 c2 lc lt P0
    for c in range(ten_dof0.size):
        d0 = ten_dof0[c]
        for s in range(S):
            mc, jc, mt, jt, mw = ten_par[0, c, s], ten_par[1, c, s], ten_par[2, c, s], ten_par[3, c, s], ten_par[4, c, s]
            k1, c1, k2, c2 = ten_par[5, c, s], ten_par[6, c, s], ten_par[7, c, s], ten_par[8, c, s]
            lc, lt, p0 = ten_par[9, c, s], ten_par[10, c, s], ten_par[11, c, s]
            zc, bc, vzc, vbc = X[d0, s], X[d0 + 1, s], V[d0, s], V[d0 + 1, s]
            f2f = 2.0 * (k2 * (zc - lc * bc - X[d0 + 2, s]) + c2 * (vzc - lc * vbc - V[d0 + 2, s]))
            f2r = 2.0 * (k2 * (zc + lc * bc - X[d0 + 4, s]) + c2 * (vzc + lc * vbc - V[d0 + 4, s]))
            A[d0, s] = -(f2f + f2r) / mc
            A[d0 + 1, s] = lc * (f2f - f2r) / jc
            for b in range(2):
                f2 = f2f if b == 0 else f2r
                zt, bt = X[d0 + 2 + 2 * b, s], X[d0 + 3 + 2 * b, s]
                vzt, vbt = V[d0 + 2 + 2 * b, s], V[d0 + 3 + 2 * b, s]
                fsum, fmom = 0.0, 0.0
                for w in range(2):
                    sg = -1.0 if w == 0 else 1.0
                    wd = d0 + 6 + 2 * b + w
                    f1 = 2.0 * (k1 * (zt + sg * lt * bt - X[wd, s]) + c1 * (vzt + sg * lt * vbt - V[wd, s]))
                    fsum += f1
                    fmom += -sg * f1
                    A[wd, s] = (f1 + p0 - 2.0 * P[ten_axles[c, 2 * b + w], s]) / mw
                A[d0 + 2 + 2 * b, s] = (f2 - fsum) / mt
                A[d0 + 3 + 2 * b, s] = lt * fmom / jt
    # ---- sprung masses with an unsprung mass; sm_par rows: ms mu k c P_static
    if not massless:
        for m in range(sm_dof0.size):
            d = sm_dof0[m]
            for s in range(S):
                fs = sm_par[2, m, s] * (X[d, s] - X[d + 1, s]) + sm_par[3, m, s] * (V[d, s] - V[d + 1, s])
                A[d, s] = -fs / sm_par[0, m, s]
                A[d + 1, s] = (fs + sm_par[4, m, s] - 2.0 * P[sm_axles[m], s]) / sm_par[1, m, s]


@nb.njit(cache=True, fastmath=True)
def observe(step, X, A, P, ip, arr_obs, rec_d, rec_a, rec_c, rec_p, mx_d, mx_a, mx_c, mn_p, mx_p, decimation):
    """Running maxima at every step; records every `decimation` steps."""
    span0 = ip[6]
    mid, ten_dof0, half_len = arr_obs
    n_sp, n_b = mid.shape
    S = X.shape[1]
    rec = step % decimation == 0
    i = step // decimation
    for j in range(n_sp):
        for s in range(S):
            d, acc = 0.0, 0.0
            for k in range(n_b):
                d += mid[j, k] * X[span0 + k, s]
                acc += mid[j, k] * A[span0 + k, s]
            if abs(d) > mx_d[j, s]:
                mx_d[j, s] = abs(d)
            if abs(acc) > mx_a[j, s]:
                mx_a[j, s] = abs(acc)
            if rec:
                rec_d[j, s, i] = d
                rec_a[j, s, i] = acc
    for c in range(ten_dof0.size):
        d0 = ten_dof0[c]
        for s in range(S):
            front = A[d0, s] + half_len[c, s] * A[d0 + 1, s]
            rear = A[d0, s] - half_len[c, s] * A[d0 + 1, s]
            av = front if abs(front) >= abs(rear) else rear
            if abs(av) > mx_c[c, s]:
                mx_c[c, s] = abs(av)
            if rec:
                rec_c[c, s, i] = av
    for a in range(P.shape[0]):
        for s in range(S):
            if P[a, s] < mn_p[a, s]:
                mn_p[a, s] = P[a, s]
            if P[a, s] > mx_p[a, s]:
                mx_p[a, s] = P[a, s]
            if rec:
                rec_p[a, s, i] = P[a, s]


@nb.njit(cache=True, fastmath=True)
def run_steps(n0, n1, dt, psi, phi, blowup, X, V, A, Ap, P, sv, ip, fp, arr, rot, arr_obs, recs, decimation):
    """Zhai steps n0+1 … n1 (eq. 16; eq. 15 when n0 = 0). Returns (status, last step)."""
    ph_re, ph_im, rot_re, rot_im, kl, axle_x0, rail_length, span_start, span_len, span_off = rot
    sh, sl = arr[0], arr[1]
    has_track = ip[8]
    speed = fp[0]
    rec_d, rec_a, rec_c, rec_p, mx_d, mx_a, mx_c, mn_p, mx_p = recs
    n, S = X.shape
    cx0, cx1 = (0.5 + psi) * dt * dt, psi * dt * dt
    cv0, cv1 = (1.0 + phi) * dt, phi * dt
    inside = np.empty(axle_x0.size, dtype=np.bool_)
    for step in range(n0 + 1, n1 + 1):
        for j in range(n):
            for s in range(S):
                X[j, s] += dt * V[j, s] + cx0 * A[j, s] - cx1 * Ap[j, s]
                V[j, s] += cv0 * A[j, s] - cv1 * Ap[j, s]
                Ap[j, s] = A[j, s]
        t = step * dt
        if has_track and step % 2000 != 0:
            for a in range(axle_x0.size):
                x = axle_x0[a] + speed * t
                inside[a] = x > 0.0 and x < rail_length
            _rotate(ph_re, ph_im, rot_re, rot_im, sh, sl, kl, inside)
        else:
            _shapes(t, speed, axle_x0, has_track, rail_length, sh.shape[1], kl, span_start, span_len, span_off, sh, sl)
            if has_track:
                for a in range(axle_x0.size):
                    x = axle_x0[a] + speed * t
                    for k in range(kl.size):
                        ph_re[a, k] = np.cos(kl[k] * x)
                        ph_im[a, k] = np.sin(kl[k] * x)
        rhs(t, X, V, A, P, sv, ip, fp, arr)
        observe(step, X, A, P, ip, arr_obs, rec_d, rec_a, rec_c, rec_p, mx_d, mx_a, mx_c, mn_p, mx_p, decimation)
        if step % 200 == 0 or step == n1:
            peak = 0.0
            ok = True
            for j in range(n):
                for s in range(S):
                    v = X[j, s]
                    if not np.isfinite(v) or not np.isfinite(A[j, s]):
                        ok = False
                    elif abs(v) > peak:
                        peak = abs(v)
            if not ok or peak > blowup:
                return STATUS_BLOWUP, step
    return STATUS_DONE, n1
