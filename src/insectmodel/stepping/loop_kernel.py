"""The stepping loop of :func:`insectmodel.stepping.simulate.run`, compiled with numba (issue 16).

Per physics step the Python loop spends 6-11 us on the controller, the noise, the recording and the
call overhead, beside the 14-18 us of ``mj_step`` itself.  Here the whole loop runs in one compiled
function that calls MuJoCo's C ``mj_step`` directly (through ``ctypes``, on the ``MjModel`` /
``MjData`` of the run, the same library the bindings use):

* the controller of section 2.4 is :meth:`StepController.compiled_tables`: the Table 2.4 transition of
  every (state, signals present) combination resolved once in Python, and the Table 2.5
  coefficients; the signals (Table 2.3) and the magnitude functions l, d, h are evaluated here;
* the noise of section 2.4.3.1 is drawn before the loop, in the order and block sizes the Python
  loop draws it (so the same seed gives the same numbers);
* the Hill-type extensor (issue 15) is stepped by the compiled chapter-5 step it already uses
  (:func:`insectmodel.stepping.hill_kernels.loop_step`).

It does the same floating-point operations in the same order as the Python loop, which stays the
reference (``engine="python"``, also the engine of runs with a per-frame callback); the tests assert
that both give identical tables.  The simulated time is accumulated as MuJoCo accumulates it
(``time += timestep``) and checked against ``MjData.time`` after the loop.

Compiled once per machine (``cache=True``); the closure variable ``tag`` is a hash of the sources
the kernel inlines, so a change to any of them recompiles it.
"""

from __future__ import annotations

import ctypes
import glob
import os
import sys

import mujoco
import numpy as np
from numba import njit

from insectmodel import jit as _j
from insectmodel.simulation import kernels as _k
from insectmodel.stepping import controller as _ctl
from insectmodel.stepping import hill_kernels as hk

DEG = 180.0 / np.pi  # as simulate.DEG (math.pi)

# integer flags (iflags) and float constants (fc) of one run
(I_STATE0, I_GC_COLLISION, I_NOISY_A, I_NOISY_M, I_HIND, I_HAS_AEP, I_MIRROR, I_HAS_EXT, I_LO, I_N_RATES) = range(10)
I_SIZE = 10
(F_GC_THR, F_KF, F_FLEX, F_EXT, F_PEP, F_AEP, F_AR, F_ARV, F_LD0, F_LDW, F_H0, F_HW, F_LP, F_LQ, F_DC, F_DP, F_DQ,
 F_MIRROR_DEG, F_INV_DA, F_DRIVE_PER_HZ, F_DT) = range(21)
F_SIZE = 21


def _mj_step_function():
    """``mj_step`` of the MuJoCo library the Python bindings loaded, as a ctypes function
    (pointer-sized integer arguments: the addresses of the ``mjModel`` and ``mjData``)."""
    here = os.path.dirname(mujoco.__file__)
    libs = sorted(glob.glob(os.path.join(here, "libmujoco.so*")) + glob.glob(os.path.join(here, "libmujoco*.dylib"))
                  + glob.glob(os.path.join(here, "mujoco.dll")))
    if not libs:
        raise ImportError(f"no MuJoCo shared library next to {mujoco.__file__}")
    lib = ctypes.CDLL(libs[0])
    fn = lib.mj_step
    fn.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
    fn.restype = None
    return fn


MJ_STEP = _mj_step_function()


# the controller's own source, compiled; a module global, not a closure variable of loop_: numba's cache key
# pickles the closure, and a compiled function pickles with a per-process id, so a closure holding one
# missed the cache in every new process (insectmodel.jit)
magnitudes = njit(cache=True, error_model="numpy")(_ctl.magnitudes)


def _build(tag):
    @njit(cache=True, error_model="numpy")
    def loop_(mj_step, m_ptr, d_ptr, n, ctrl_every, every, t0, sens, ctrl, qfrc, iflags, fc,
              trans_next, trans_sig, coef, na, nm, ws, F, P, rates,
              rec_f, rec_state, ext_rows, tr_time, tr_from, tr_to, tr_sig):
        """Run ``n`` physics steps; returns (records, transitions, updates, state, last signal, time,
        extensor level, extensor rate)."""
        tag  # noqa: B018  (sources hash: part of numba's cache key)
        state = iflags[I_STATE0]
        prev_state = state
        last_sig = -1
        gc_collision = iflags[I_GC_COLLISION] != 0
        noisy_a = iflags[I_NOISY_A] != 0
        noisy_m = iflags[I_NOISY_M] != 0
        hind = iflags[I_HIND] != 0
        has_aep = iflags[I_HAS_AEP] != 0
        mirror = iflags[I_MIRROR] != 0
        has_ext = iflags[I_HAS_EXT] != 0
        lo = iflags[I_LO]
        n_rates = iflags[I_N_RATES]
        gc_thr, kf = fc[F_GC_THR], fc[F_KF]
        flex_thr, ext_thr, pep_thr, aep_thr = fc[F_FLEX], fc[F_EXT], fc[F_PEP], fc[F_AEP]
        ar_thr, arv_thr = fc[F_AR], fc[F_ARV]
        ld0, ldw, h0, hw = fc[F_LD0], fc[F_LDW], fc[F_H0], fc[F_HW]
        lp, lq, dc, dp, dq = fc[F_LP], fc[F_LQ], fc[F_DC], fc[F_DP], fc[F_DQ]
        mirror_deg, inv_da, drive_per_hz, dt = fc[F_MIRROR_DEG], fc[F_INV_DA], fc[F_DRIVE_PER_HZ], fc[F_DT]
        acts = np.empty(6)
        contact = False
        gvf = 0.0
        first = True
        level = -1.0
        rate = 0.0
        u = 0
        j = 0
        nt = 0
        t = t0
        for k in range(n):
            if k % ctrl_every == 0:
                a_ = sens[0] * DEG
                b_ = sens[1] * DEG
                g_ = sens[2] * DEG
                gv = sens[5] * DEG
                if first:
                    gvf = gv
                    first = False
                else:
                    gvf = gvf + kf * (gv - gvf)
                gv = gvf
                if gc_collision:
                    contact = sens[13] > 0.0
                else:
                    contact = sens[6] > gc_thr
                if noisy_a:
                    a_ = a_ * na[u, 0]
                    b_ = b_ * na[u, 1]
                    g_ = g_ * na[u, 2]
                    gv = gv * na[u, 3]
                # Table 2.3 signals -> Table 2.4 transition (resolved in Python, controller.resolve)
                if hind:
                    c = 0 if contact else 1
                elif contact:
                    c = 2 if (g_ < ar_thr and -arv_thr < gv and gv < arv_thr) else 3
                else:
                    c = 1
                fl = 1 if g_ > flex_thr else 0
                ex = 1 if g_ < ext_thr else 0
                pe = 1 if a_ < pep_thr else 0
                ae = 1 if (has_aep and a_ > aep_thr) else 0
                sg = trans_sig[state, fl, ex, c, pe, ae]
                state = trans_next[state, fl, ex, c, pe, ae]
                if sg >= 0:
                    last_sig = sg
                lv, dv, hv = magnitudes(g_, b_, mirror, mirror_deg, ld0, ldw, h0, hw, lp, lq, dc, dp, dq)  # Table 2.5
                for i in range(6):
                    cf = coef[state, i]
                    acts[i] = cf[0] + cf[1] * lv + cf[2] * dv + cf[3] * hv  # Table 2.5
                if noisy_m:
                    for i in range(6):
                        x = acts[i] * nm[u, i]
                        acts[i] = x if x > 0.0 else 0.0
                if has_ext:  # hill_extensor.AttachedExtensor.command
                    a = acts[5]
                    if a != level:
                        x = a * inv_da
                        ii = int(x)
                        if ii >= n_rates - 1:
                            rate = rates[n_rates - 1]
                        else:
                            rate = rates[ii] + (x - ii) * (rates[ii + 1] - rates[ii])
                        level = a
                        ws[hk.WS_DRIVE] = rate * drive_per_hz
                    acts[5] = 0.0
                for i in range(6):
                    ctrl[lo + i] = acts[i]
                if state != prev_state:
                    tr_time[nt] = t - t0
                    tr_from[nt] = prev_state
                    tr_to[nt] = state
                    tr_sig[nt] = last_sig
                    nt += 1
                    prev_state = state
                u += 1
            if k % every == 0:
                rec_f[j, 0] = t - t0
                rec_f[j, 1] = sens[0] * DEG
                rec_f[j, 2] = sens[1] * DEG
                rec_f[j, 3] = sens[2] * DEG
                for i in range(6):
                    rec_f[j, 4 + i] = ctrl[lo + i]
                rec_f[j, 10] = 1.0 if contact else 0.0
                rec_f[j, 11] = sens[7]
                rec_f[j, 12] = sens[8]
                rec_f[j, 13] = sens[9]
                rec_f[j, 14] = sens[12]
                rec_f[j, 15] = sens[6]
                rec_state[j] = state
                if has_ext:
                    ext_rows[j, 0] = level
                    ext_rows[j, 1] = rate
                    ext_rows[j, 2] = ws[hk.WS_ACT]
                    ext_rows[j, 3] = ws[hk.WS_FORCE]
                    ext_rows[j, 4] = ws[hk.WS_LCE]
                    ext_rows[j, 5] = ws[hk.WS_LMT]
                j += 1
            if has_ext:
                hk.loop_step(ws, F, P, sens, qfrc)
            mj_step(m_ptr, d_ptr)
            t = t + dt  # as mj_advance: d->time += m->opt.timestep
        return j, nt, u, state, last_sig, t, level, rate

    return loop_


TAG = _j.source_hash(_j, _j._f, _k, hk, _ctl, sys.modules[__name__])
loop = _build(TAG)
