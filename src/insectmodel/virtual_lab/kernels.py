"""Compiled (numba) twin of the virtual-lab integrator :func:`insectmodel.virtual_lab.engine.simulate`.

Same equations, same BDF2 / implicit-Euler steps, same Newton iteration (bracket, step limit,
bisection, convergence test) as the numpy loop, which stays as the reference
(``engine.simulate(..., engine="numpy")``, tests/test_virtual_lab_compiled.py).  The numpy loop
already treats every lane independently (a converged lane is frozen while the others iterate), so
here each lane runs its own time loop.  The activation-dependent curve factors are precomputed on
the whole grid (elementwise, identical to the per-step evaluation) and the curve formulas are the
compiled versions of :mod:`insectmodel.muscle.formulas`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from insectmodel import jit as _j


def _build(tag):
    # kernels refer to each other through module globals (see insectmodel.jit); ``tag`` is their only
    # closure variable (the formulas' hash, part of numba's cache key)

    @njit(cache=True, error_model="numpy")
    def fv_vmax_(v, vm, c_pos, v0, c_neg, v_j, f_j, w_j, f_max):
        """MuscleModel.velocity_factor_vmax: eq 3.30 for v >= 0, eq 3.33 for v < 0 (Hill's continuation
        and its saturating continuation beyond v_j; (v_j, f_j, w_j) from curves.ForceVelocity.lengthening_cap)."""
        tag  # noqa: B018
        if v >= 0.0:
            return _j.fv_shortening(np.maximum(v, 0.0), np.maximum(vm, 1e-300), c_pos)  # eq 3.30
        return _j.fv_lengthening(np.minimum(v, 0.0), v0, c_neg, v_j, f_j, w_j, f_max)  # eq 3.33

    @njit(cache=True, error_model="numpy")
    def lane_(t, L0, k_se, k1, k2, g_inf, gb, tb, Fmax, fl_rest, FL0, c_pos, v0, c_neg, v_j, f_j, w_j, f_max,
              d_ce, s_frac, h_l, max_newton, OM, C1, C2, CB, fat, is_rel, is_iso, t_rel, t_cl, f_cmd, t_ret, v_ret, x_max, FRF, AMF, FRS, AMS, VMF,
              VMS, XC, XDC, m, b_lev, K_st, D_st, tau_m, l0, x0, w0, u0, q, out_x, out_f, out_l):
        """One lane over the whole grid; q (branch forces) is updated in place; returns
        (l, x, w, u, number of unconverged steps)."""
        tag  # noqa: B018
        nt = t.size
        nb = gb.size
        E = np.empty(nb)
        phi = np.empty(nb)
        l_s, x_s, w_s, u_s = l0, x0, w0, u0
        F_i_prev = _j.passive_force(l_s, k1, k2) / g_inf
        Fse = _j.se_force(L0 + x_s - l_s, k_se)  # eq 3.11
        out_x[0], out_f[0], out_l[0] = x_s, Fse, l_s
        pl, px, pw = l_s, x_s, w_s
        u_prev, w_prev = u_s, w_s
        force_prev = is_iso
        F_start = f_cmd if is_iso else 0.0
        x_switch = 0.0
        switched_back = False
        unconverged = 0
        wf = fat * (1.0 - s_frac)
        ws = fat * s_frac
        for n in range(nt - 1):
            tn1 = t[n + 1]
            h = tn1 - t[n]
            force_mode = is_iso or (is_rel and (tn1 > t_rel) and (tn1 <= t_cl))
            if force_mode and not force_prev:
                F_start = Fse
            back = is_rel and (tn1 > t_cl) and not switched_back
            if back:
                x_switch = x_s
            switched_back = switched_back or back
            first = n == 0
            if first:
                restart = True
                pl, px, pw = l_s, x_s, w_s
                om = 1.0
            else:
                restart = (force_mode != force_prev) or back
                om = OM[n]  # h / h_prev
            if restart:
                c1, c2, cb = 1.0, 0.0, 1.0
            else:  # variable-step BDF2 coefficients, precomputed per step (see engine._bdf2_coefficients)
                c1, c2, cb = C1[n], C2[n], CB[n]
            bh = cb * h
            al = c1 * l_s - c2 * pl
            ax = c1 * x_s - c2 * px
            aw = c1 * w_s - c2 * pw
            xc = XC[n + 1]
            xdc = XDC[n + 1]
            if is_rel and switched_back:
                dist = np.abs(x_switch)
                frac = np.minimum(np.maximum((tn1 - t_ret) * v_ret / np.maximum(dist, 1e-12), 0.0), 1.0)
                xc = x_switch * (1.0 - frac)
                xdc = -np.sign(x_switch) * v_ret if (frac > 0 and frac < 1) else 0.0
            elapsed = np.inf if is_iso else tn1 - t_rel
            F_mot = f_cmd + (F_start - f_cmd) * np.exp(-np.maximum(elapsed, 0.0) / tau_m)
            frf, amf, frs, ams = FRF[n + 1], AMF[n + 1], FRS[n + 1], AMS[n + 1]
            vmf, vms = VMF[n + 1], VMS[n + 1]
            Gq = g_inf
            gsum = 0.0
            Q0 = 0.0
            for b in range(nb):
                E[b] = np.exp(-h / tb[b])
                phi[b] = (1.0 - E[b]) / (h / tb[b])
                if b == 0:
                    gsum = gb[b] * phi[b]
                    Q0 = E[b] * q[b] - gb[b] * phi[b] * F_i_prev
                else:
                    gsum = gsum + gb[b] * phi[b]
                    Q0 = Q0 + (E[b] * q[b] - gb[b] * phi[b] * F_i_prev)
            Gq = g_inf + gsum
            if first:
                u = u_s
                w = w_s if force_mode else xdc
            else:
                r = 0.0 if restart else om
                u = u_s + r * (u_s - u_prev)
                w = (w_s + r * (w_s - w_prev)) if force_mode else xdc
            u_prev, w_prev = u_s, w_s
            active = True
            lo = -np.inf
            hi = np.inf
            for it in range(max_newton):
                l = al + bh * u
                x = (ax + bh * w) if force_mode else xc
                ext = L0 + x - l
                ep = np.maximum(ext, 0.0)
                S = 2.0 * k_se * ep
                Fse = k_se * (ep * ep)  # as the reference's k_se * max(ext, 0) ** 2
                Fi = _j.passive_force(l, k1, k2) / g_inf
                Fpe = Gq * Fi + Q0
                isf0 = Fmax * _j.fl_shape(l, frf, amf, FL0) / fl_rest
                isf1 = Fmax * _j.fl_shape(l + h_l, frf, amf, FL0) / fl_rest
                isf2 = Fmax * _j.fl_shape(l - h_l, frf, amf, FL0) / fl_rest
                iss0 = Fmax * _j.fl_shape(l, frs, ams, FL0) / fl_rest
                iss1 = Fmax * _j.fl_shape(l + h_l, frs, ams, FL0) / fl_rest
                iss2 = Fmax * _j.fl_shape(l - h_l, frs, ams, FL0) / fl_rest
                v = -u
                hv = 1e-6 * np.maximum(1.0, np.abs(v))
                fvf0 = fv_vmax(v, vmf, c_pos, v0, c_neg, v_j, f_j, w_j, f_max)
                fvf1 = fv_vmax(v + hv, vmf, c_pos, v0, c_neg, v_j, f_j, w_j, f_max)
                fvf2 = fv_vmax(v - hv, vmf, c_pos, v0, c_neg, v_j, f_j, w_j, f_max)
                fvs0 = fv_vmax(v, vms, c_pos, v0, c_neg, v_j, f_j, w_j, f_max)
                fvs1 = fv_vmax(v + hv, vms, c_pos, v0, c_neg, v_j, f_j, w_j, f_max)
                fvs2 = fv_vmax(v - hv, vms, c_pos, v0, c_neg, v_j, f_j, w_j, f_max)
                Fce = wf * isf0 * fvf0 + ws * iss0 * fvs0 + d_ce * u
                dFce_dl = (wf * (isf1 - isf2) * fvf0 + ws * (iss1 - iss2) * fvs0) / (2 * h_l)
                dFce_dv = (wf * isf0 * (fvf1 - fvf2) + ws * iss0 * (fvs1 - fvs2)) / (2 * hv)
                dFce_du = -dFce_dv + d_ce
                R1 = Fse - Fpe - Fce
                J11 = bh * (-S - Gq * k2 * Fi - dFce_dl) - dFce_du
                if force_mode:
                    over = x > x_max
                    Fst = (K_st * (x - x_max) + D_st * w) if over else 0.0
                    R2 = m * (w - aw) / bh - (F_mot - Fse - b_lev * w - Fst)
                    J12 = S * bh
                    J21 = -S * bh
                    J22 = m / bh + S * bh + b_lev + ((K_st * bh + D_st) if over else 0.0)
                else:
                    R2, J12, J21, J22 = 0.0, 0.0, 0.0, 1.0
                    if R1 > 0.0:
                        lo = np.maximum(lo, u)
                    else:
                        hi = np.minimum(hi, u)
                det = J11 * J22 - J12 * J21
                du = -(R1 * J22 - J12 * R2) / det
                dw = -(J11 * R2 - J21 * R1) / det
                lim = 50.0 + 2.0 * np.abs(u)
                du = np.minimum(np.maximum(du, -lim), lim)
                u_new = u + du
                if (not force_mode) and np.isfinite(lo) and np.isfinite(hi) and ((u_new <= lo) or (u_new >= hi)):
                    du = 0.5 * (lo + hi) - u
                if not force_mode:
                    dw = 0.0
                u = u + du
                w = w + dw
                if (np.abs(du) <= 1e-7 * (1.0 + np.abs(u))) and (np.abs(dw) <= 1e-7 * (1.0 + np.abs(w))):
                    active = False
                    break
            if active:
                unconverged += 1
            l = al + bh * u
            x = (ax + bh * w) if force_mode else xc
            ep = np.maximum(L0 + x - l, 0.0)
            Fse = k_se * (ep * ep)
            Fi = _j.passive_force(l, k1, k2) / g_inf
            for b in range(nb):
                q[b] = E[b] * q[b] + gb[b] * phi[b] * (Fi - F_i_prev)
            F_i_prev = Fi
            pl, px, pw = l_s, x_s, w_s
            l_s, x_s, w_s, u_s = l, x, w, u
            force_prev = force_mode
            out_x[n + 1], out_f[n + 1], out_l[n + 1] = x, Fse, l
        return l_s, x_s, w_s, u_s, unconverged

    return fv_vmax_, lane_


fv_vmax, lane = _build(_j.FORMULAS_HASH)


@njit(cache=True, error_model="numpy")
def first_order_filter(b0, b1, a1, x, out):
    """scipy.signal.lfilter([b0, b1], [1, a1], x) from rest into ``out``: its direct form II transposed with one
    delay, the same operations in the same order (:func:`insectmodel.virtual_lab.filters.lfilter`)."""
    z = 0.0
    for k in range(x.shape[0]):
        xn = x[k]
        yn = z + b0 * xn
        z = xn * b1 - yn * a1
        out[k] = yn
