"""Compiled (numba) integrator of chapter 5: the same equations, stages and Newton rule as
:meth:`insectmodel.simulation.contraction.Simulator._integrate` (the numpy reference, kept for the
test ``tests/test_simulation_compiled.py``), element by element in machine code.

Semantics match the reference exactly: SDIRK2 (Alexander) with two implicit stages per step; each
stage is solved by bracketed Newton with bisection fallback, and - as in the vectorised reference -
the iteration of a stage stops when the largest update over the whole batch is below the tolerance
(so an element's result does not depend on whether the compiled or the numpy path ran it).  The curve
formulas are the compiled versions of :mod:`insectmodel.muscle.formulas` (:mod:`insectmodel.jit`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from insectmodel import jit as _j


def _build(tag):
    # the kernels call each other through the module globals below (a closure over a compiled
    # function would defeat numba's disk cache); ``tag`` is their only closure variable
    @njit(cache=True, error_model="numpy")
    def stage_velocity_(L, freq, amp, cw_s, c1w_s, Fmax, k1, k2, ks, c_pos, c_l, cw_l, c1w_l, v_j, f_j, w_j,
                        f_max, rest, lse_c, ds, dl, L0):
        """Scalar twin of :meth:`StageModel.velocity`: CE shortening velocity and dv/dL."""
        tag  # noqa: B018  (formulas hash: part of numba's cache key)
        fl = _j.fl_shape(L, freq, amp, L0)  # eq 3.29
        fl_L = _j.fl_shape_slope(L, freq, amp, L0)
        P = Fmax * fl
        pf = _j.passive_force(L, k1, k2)  # eq 3.1
        x = rest - L
        held = x < lse_c  # isometric (lse_c = inf) or the held part of the isotonic servo
        lse = np.maximum(np.minimum(x, lse_c), 0.0)
        kse = _j.se_stiffness(lse, ks) if held else 0.0
        T = _j.se_force(lse, ks) - pf  # eq 3.11 minus the PE force
        lengthening = T > P
        if lengthening:
            c, cw, c1w, dd = c_l, cw_l, c1w_l, dl
        else:
            c, cw, c1w, dd = c_pos, cw_s, c1w_s, ds
        v = _j.hyperbola_balance_velocity(P, T, c, cw, dd)  # eq 5.6 on the hyperbolic part of the branch
        if lengthening and v < v_j:  # beyond v_j: the saturating continuation of eq 3.33
            v_s, fv_s, dfv_s = _j.fv_lengthening_saturated_balance(P, T, dd, v_j, f_j, w_j, f_max)
            dF_dv_s = P * dfv_s - dd
            dF_dL_s = Fmax * fl_L * fv_s + k2 * pf
            return v_s, (kse + dF_dL_s) / -dF_dv_s
        den = v + cw
        tq = c1w / den
        dF_dv = -P * tq / den - dd
        dF_dL = Fmax * fl_L * (tq - c) + k2 * pf
        return v, (kse + dF_dL) / -dF_dv

    @njit(cache=True, error_model="numpy")
    def solve_stage_(base, hg, Y, F, row, Fmax, k1, k2, ks, c_pos, c_l, cw_l, c1w_l, v_j, f_j, w_j, f_max, rest,
                     lse_c, ds, dl, L0, lo, hi, max_newton, bisect_after, tol):
        """Solve ``Y = base - hg v(Y)`` for every element in place (Newton, bracket, bisection);
        returns the last largest update (< tol: converged)."""
        tag  # noqa: B018
        n = base.size
        for e in range(n):
            lo[e] = -np.inf
            hi[e] = np.inf
        step = np.inf
        for k in range(max_newton):
            step = 0.0
            for e in range(n):
                y = Y[e]
                v, dv = stage_velocity(y, F[0, row, e], F[1, row, e], F[2, row, e], F[3, row, e], Fmax[e], k1[e],
                                       k2[e], ks[e], c_pos[e], c_l[e], cw_l[e], c1w_l[e], v_j[e], f_j[e], w_j[e],
                                       f_max, rest[e], lse_c[e], ds, dl, L0)
                G = y - base[e] + hg * v
                if G < 0:
                    lo[e] = y
                else:
                    hi[e] = y
                yn = y - G / (1.0 + hg * np.maximum(dv, 0.0))
                bad = (yn < lo[e]) or (yn > hi[e])
                fin = np.isfinite(lo[e]) and np.isfinite(hi[e])
                if k >= bisect_after:  # Newton stagnating: bisect
                    bad = bad or (fin and np.abs(yn - y) >= tol)
                if bad and fin:
                    yn = 0.5 * (lo[e] + hi[e])
                d = np.abs(yn - y)
                if not d <= step:  # max, NaN-propagating as numpy's .max()
                    step = d
                Y[e] = yn
            if step < tol:
                return step
        return step

    @njit(cache=True, error_model="numpy")
    def integrate_(t, F_stage, F_end, L, Lce, Fmax, k1, k2, ks, c_pos, c_l, cw_l, c1w_l, v_j, f_j, w_j, f_max, rest,
                   lse_c, ds, dl, L0, gamma, max_newton, bisect_after, tol):
        """SDIRK2 over the grid ``t`` from CE lengths ``L`` (modified); writes ``Lce[:, i]``.
        Returns (0, 0.0) or (failed step index + 1, its largest Newton update)."""
        tag  # noqa: B018
        n = L.size
        v = np.zeros(n)
        v1 = np.empty(n)
        base = np.empty(n)
        Y = np.empty(n)
        lo = np.empty(n)
        hi = np.empty(n)
        for i in range(t.size - 1):
            h = t[i + 1] - t[i]
            hg = gamma * h
            for e in range(n):
                base[e] = L[e]
                Y[e] = L[e] - hg * v[e]
            s = solve_stage(base, hg, Y, F_stage, i, Fmax, k1, k2, ks, c_pos, c_l, cw_l, c1w_l, v_j, f_j, w_j,
                            f_max, rest, lse_c, ds, dl, L0, lo, hi, max_newton, bisect_after, tol)
            if not s < tol:
                return i + 1, s
            for e in range(n):
                v1[e] = (base[e] - Y[e]) / hg
                base[e] = L[e] - (1.0 - gamma) * h * v1[e]
                Y[e] = Y[e] - (1.0 - gamma) * h * v1[e]
            s = solve_stage(base, hg, Y, F_end, i + 1, Fmax, k1, k2, ks, c_pos, c_l, cw_l, c1w_l, v_j, f_j, w_j,
                            f_max, rest, lse_c, ds, dl, L0, lo, hi, max_newton, bisect_after, tol)
            if not s < tol:
                return i + 1, s
            for e in range(n):
                L[e] = Y[e]
                v[e] = (base[e] - Y[e]) / hg
                Lce[e, i + 1] = L[e]
        return 0, 0.0

    return stage_velocity_, solve_stage_, integrate_


stage_velocity, solve_stage, integrate = _build(_j.FORMULAS_HASH)
