"""Compiled (numba) step of the chapter-5 extensor model inside the stepping loop (issue 15).

One call advances the fitted Hill-type extensor (chapter 3 curves, chapter 5 activation dynamics and
mechanics) by one physics time step ``h`` of the MuJoCo loop:

1. activation dynamics (eqs 5.1-5.3 as resolved in docs/errata.md, the continuous-time form of
   :mod:`insectmodel.simulation.activation`): ``tau act' = drive - act`` with the drive held over the
   step, integrated exactly (``act(t + c h) = drive + (act(t) - drive) exp(-c h / tau)``), at the
   first-stage time and at the step end;
2. the muscle-tendon length from the FT joint (linear in the joint angle, docs/hill-stepping.md) at
   the stage time and the step end, extrapolated from the joint angle and velocity at the step start;
3. the CE length by one step of the chapter-5 integrator: the *same* SDIRK2 stages solved by the
   *same* compiled Newton/bisection stage solver (:func:`insectmodel.simulation.kernels.solve_stage`),
   with the total length of the isometric case replaced by the muscle-tendon length of the leg;
4. the muscle force is the SE force (eq 3.11) at the step end; the returned joint torque is
   ``-moment_arm * force`` (the extensor extends, gamma + = flexion).

The curve formulas are the compiled versions of :mod:`insectmodel.muscle.formulas` (no third copy of
the curve math).  State and scratch live in one float array (``WS_*`` indices), the parameters in
another (``P_*``), so that one call from Python unboxes only a few arguments.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from insectmodel import jit as _j
from insectmodel.simulation import kernels as _k

# workspace (state + scratch) indices
WS_LCE, WS_V, WS_ACT, WS_FORCE, WS_LMT, WS_DRIVE, WS_FAILED = 0, 1, 2, 3, 4, 5, 6
WS_BASE, WS_Y, WS_LO, WS_HI, WS_REST = 8, 9, 10, 11, 12
WS_SIZE = 16
# parameter indices
(P_FMAX, P_K1, P_K2, P_KS, P_CPOS, P_CL, P_CWL, P_C1WL, P_LSEC, P_DS, P_DL, P_L0, P_CURV, P_VMAXINF, P_TAU,
 P_FREQ_OFF, P_ACT_OFF, P_AMP_INT, P_AMP_SLOPE, P_VMAX_CONST, P_GAMMA, P_TOL, P_MAXNEWTON, P_BISECT, P_H,
 P_ARM, P_LREF, P_GREF, P_SENS_Q, P_SENS_V, P_DOF, P_VJ, P_FJ, P_WJ, P_FLMAX) = range(35)
P_SIZE = 36


def _build(tag):
    @njit(cache=True, error_model="numpy")
    def set_factors_(F, P, act):
        """Activation-dependent factors of one stage into F[:, 0, 0] (as StageModel.activation_factors):
        freq_act (eq 3.28), A_act (eq 3.27, limited to [0, 1]), c_pos vmax, c_pos (1 + c_pos) vmax (eq 3.35)."""
        tag  # noqa: B018  (formulas hash: part of numba's cache key)
        freq = _j.fl_frequency(act, P[P_CURV], P[P_FREQ_OFF], P[P_ACT_OFF])  # eq 3.28
        amp = _j.fl_amplitude(freq, P[P_AMP_INT], P[P_AMP_SLOPE])  # eq 3.27
        vm = np.maximum(_j.vmax_of_activation(act, P[P_VMAXINF], P[P_VMAX_CONST]), 1e-9)  # eq 3.35
        F[0, 0, 0] = freq
        F[1, 0, 0] = amp
        F[2, 0, 0] = P[P_CPOS] * vm
        F[3, 0, 0] = P[P_CPOS] * (1.0 + P[P_CPOS]) * vm

    @njit(cache=True, error_model="numpy")
    def solve_stage_(base, hg, Y, F, P, rest, lo, hi, mn, ba, tol):
        """One implicit SDIRK stage of the chapter-5 stage solver for the single element whose
        parameters are the P vector (one-element views of P, as kernels.solve_stage takes them)."""
        tag  # noqa: B018
        return _k.solve_stage(base, hg, Y, F, 0, P[P_FMAX:P_FMAX + 1], P[P_K1:P_K1 + 1], P[P_K2:P_K2 + 1],
                              P[P_KS:P_KS + 1], P[P_CPOS:P_CPOS + 1], P[P_CL:P_CL + 1], P[P_CWL:P_CWL + 1],
                              P[P_C1WL:P_C1WL + 1], P[P_VJ:P_VJ + 1], P[P_FJ:P_FJ + 1], P[P_WJ:P_WJ + 1],
                              P[P_FLMAX], rest, P[P_LSEC:P_LSEC + 1], P[P_DS], P[P_DL], P[P_L0],
                              lo, hi, mn, ba, tol)

    @njit(cache=True, error_model="numpy")
    def sdirk_step_(ws, F, P, h, act_stage, act_end, rest_stage, rest_end):
        """One SDIRK2 step of the CE length (the loop body of kernels.integrate for one element) with
        the total (muscle-tendon) length ``rest_stage`` / ``rest_end`` at the two stage times.
        Returns 0, or 1 if a stage did not converge (the state is then left unchanged)."""
        tag  # noqa: B018
        g = P[P_GAMMA]
        hg = g * h
        tol = P[P_TOL]
        mn = int(P[P_MAXNEWTON])
        ba = int(P[P_BISECT])
        L = ws[WS_LCE]
        v = ws[WS_V]
        base = ws[WS_BASE:WS_BASE + 1]
        Y = ws[WS_Y:WS_Y + 1]
        lo = ws[WS_LO:WS_LO + 1]
        hi = ws[WS_HI:WS_HI + 1]
        rest = ws[WS_REST:WS_REST + 1]
        base[0] = L
        Y[0] = L - hg * v
        set_factors(F, P, act_stage)
        rest[0] = rest_stage
        s = solve_stage(base, hg, Y, F, P, rest, lo, hi, mn, ba, tol)
        if not s < tol:
            return 1
        v1 = (base[0] - Y[0]) / hg
        base[0] = L - (1.0 - g) * h * v1
        Y[0] = Y[0] - (1.0 - g) * h * v1
        set_factors(F, P, act_end)
        rest[0] = rest_end
        s = solve_stage(base, hg, Y, F, P, rest, lo, hi, mn, ba, tol)
        if not s < tol:
            return 1
        ws[WS_LCE] = Y[0]
        ws[WS_V] = (base[0] - Y[0]) / hg
        x = np.minimum(rest_end - Y[0], P[P_LSEC])
        ws[WS_FORCE] = _j.se_force(x, P[P_KS])  # eq 3.11
        ws[WS_LMT] = rest_end
        return 0

    @njit(cache=True, error_model="numpy")
    def muscle_step_(ws, F, P, h, lmt0, lmt_dot):
        """Activation dynamics + one mechanical step from muscle-tendon length ``lmt0`` moving at
        ``lmt_dot`` (mm/s, + = lengthening); the drive is ``ws[WS_DRIVE]``.  Returns the SE force (mN)."""
        tag  # noqa: B018
        g = P[P_GAMMA]
        tau = P[P_TAU]
        a0 = ws[WS_ACT]
        u = ws[WS_DRIVE]
        a_stage = u + (a0 - u) * np.exp(-g * h / tau)  # exact first-order response, eqs 5.1-5.3
        a_end = u + (a0 - u) * np.exp(-h / tau)
        failed = sdirk_step(ws, F, P, h, a_stage, a_end, lmt0 + g * h * lmt_dot, lmt0 + h * lmt_dot)
        if failed:
            ws[WS_FAILED] += 1.0
        ws[WS_ACT] = a_end
        return ws[WS_FORCE]

    @njit(cache=True, error_model="numpy")
    def loop_step_(ws, F, P, sens, qfrc):
        """The stepping loop's call: FT angle/velocity from the sensor array, torque into qfrc_applied."""
        tag  # noqa: B018
        arm = P[P_ARM]
        gamma = sens[int(P[P_SENS_Q])]
        omega = sens[int(P[P_SENS_V])]
        lmt0 = P[P_LREF] + arm * (gamma - P[P_GREF])  # extensor lengthens with flexion (gamma +)
        f = muscle_step(ws, F, P, P[P_H], lmt0, arm * omega)
        qfrc[int(P[P_DOF])] = -arm * f
        return f

    return set_factors_, solve_stage_, sdirk_step_, muscle_step_, loop_step_


set_factors, solve_stage, sdirk_step, muscle_step, loop_step = _build(_j.FORMULAS_HASH)
