"""Implicit integration of virtual muscle + lever for a batch of trials ("lanes") in lock-step.

The series-elastic / force-velocity system is stiff: at low activation the CE offers almost no
resistance, so the time constant damping/SE-stiffness falls far below any sensible step.  The CE
is massless (equilibrium formulation, see :mod:`.muscle`), and its length, the lever position and
the lever velocity are advanced with the variable-step BDF2 formula (second order, L-stable in the
limit of infinite stiffness); each step solves the force balance(s) by Newton's method on
(CE velocity, lever velocity).  The passive branches (QLV) use an exact exponential update with
the elastic force linear over the step (second order).  Activations are precomputed exactly on the
grid (:mod:`.activation`), so pulses need no step control.  The first step, and the first step
after each change of lever mode, is an implicit Euler step.

Lever modes per lane (see :mod:`.lever`): ``length`` (position follows a command), ``release``
(length control, then force clamp at the counter force between release and clamp end, then length
control holding the reached position and returning to rest length), ``isotonic`` (force clamp for
the whole trial with the rest-length stop).

Engines: ``engine="compiled"`` (default) runs the loop in machine code (:mod:`.kernels`, numba), lane
by lane; ``engine="numpy"`` is the vectorised loop below, the reference the compiled one is tested
against (tests/test_virtual_lab_compiled.py).  Both evaluate :mod:`insectmodel.muscle.formulas`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from .lever import LeverSettings
from .muscle import VirtualMuscle

log = logging.getLogger(__name__)

_H_L = 1e-6  # mm, finite-difference step for d(force)/d(length)
_MAX_NEWTON = 60


@dataclass
class Lane:
    """One trial's inputs on the common grid (all arrays of the grid's length)."""

    act_fast: np.ndarray
    act_slow: np.ndarray
    x_cmd: np.ndarray  # length command (mm rel. rest), used in length mode
    xd_cmd: np.ndarray  # its time derivative (mm/s)
    fatigue: float = 1.0  # factor on active force
    mode: str = "length"  # length | release | isotonic
    t_release: float = np.inf
    t_clamp_end: float = np.inf
    counter_force_mN: float = 0.0
    t_return: float = np.inf  # release lanes: start of the return to rest length
    return_speed: float = 0.5
    x_max: float = np.inf  # stop: the lever does not let the muscle get longer than this in force mode


@dataclass
class State:
    """Mechanical state of all lanes."""

    l_ce: np.ndarray  # absolute CE length, mm
    x: np.ndarray  # lever position = muscle length rel. rest, mm
    w: np.ndarray  # lever velocity, mm/s
    u: np.ndarray  # CE lengthening velocity, mm/s
    q: np.ndarray  # QLV branch forces, (lanes, branches), mN

    def copy(self) -> "State":
        return State(self.l_ce.copy(), self.x.copy(), self.w.copy(), self.u.copy(), self.q.copy())


@dataclass
class Result:
    t: np.ndarray
    x: np.ndarray  # (lanes, n)
    force: np.ndarray  # SE force at the hook, mN
    l_ce: np.ndarray
    final: State = field(repr=False, default=None)
    unconverged_steps: int = 0


def resting_state(muscle: VirtualMuscle, x0: np.ndarray, force_extra: np.ndarray | None = None,
                  stop_stiffness: float = np.inf) -> State:
    """Fully relaxed passive muscle at lever position x0 (QLV branches at equilibrium).

    With ``force_extra`` (isotonic lanes: counter force against a stop of ``stop_stiffness``), the lever
    sits where counter force = muscle force + stop force.
    """
    x0 = np.asarray(x0, float).copy()
    n = x0.size
    L0 = muscle.rest
    for _ in range(3 if force_extra is not None else 1):
        L = L0 + x0
        lo, hi = L - 0.5, L.copy()  # CE between "half a mm slack" and the whole length
        for _ in range(80):  # bisection: k (L - l)^2 = F_e(l)
            mid = 0.5 * (lo + hi)
            r = muscle.series_force(L - mid) - muscle.passive_static(mid)
            lo = np.where(r > 0, mid, lo)
            hi = np.where(r > 0, hi, mid)
        l_ce = 0.5 * (lo + hi)
        if force_extra is not None:
            f = muscle.passive_static(l_ce)
            x0 = np.maximum((np.asarray(force_extra) - f) / stop_stiffness, 0.0)
    nb = muscle.tau_branch.size
    return State(l_ce, x0, np.zeros(n), np.zeros(n), np.zeros((n, nb)))


ENGINES = ("compiled", "numpy")


def simulate(muscle: VirtualMuscle, lever: LeverSettings, t: np.ndarray, lanes: list[Lane],
             state0: State, engine: str = "compiled") -> Result:
    """Integrate all lanes over the grid ``t`` from ``state0`` (state at t[0]);
    ``engine``: "compiled" (numba) or "numpy" (the reference loop)."""
    if engine == "compiled":
        return _simulate_compiled(muscle, lever, t, lanes, state0)
    if engine != "numpy":
        raise ValueError(f"unknown virtual-lab engine {engine!r}; expected one of {ENGINES}")
    t = np.asarray(t, float)
    nt, nl = t.size, len(lanes)
    L0 = muscle.rest
    k_se = muscle.curves.series.k_mN_per_mm2
    s_frac = muscle.slow_fraction
    d_ce = muscle.damping
    g_inf = muscle.g_inf
    gb = muscle.g_branch[None, :]
    tb = muscle.tau_branch[None, :]
    fat = np.array([ln.fatigue for ln in lanes])
    mode = np.array([ln.mode for ln in lanes])
    is_rel = mode == "release"
    is_iso = mode == "isotonic"
    t_rel = np.array([ln.t_release for ln in lanes])
    t_cl = np.array([ln.t_clamp_end for ln in lanes])
    f_cmd = np.array([ln.counter_force_mN for ln in lanes])
    t_ret = np.array([ln.t_return for ln in lanes])
    v_ret = np.array([ln.return_speed for ln in lanes])
    x_max = np.array([ln.x_max for ln in lanes])
    AF = np.vstack([ln.act_fast for ln in lanes])
    AS = np.vstack([ln.act_slow for ln in lanes])
    XC = np.vstack([ln.x_cmd for ln in lanes])
    XDC = np.vstack([ln.xd_cmd for ln in lanes])
    m, b_lev = lever.mass_kg, lever.damping_mN_s_per_mm
    K_st, D_st, tau_m = lever.stop_stiffness_mN_per_mm, lever.stop_damping_mN_s_per_mm, lever.motor_time_constant_s

    out_x = np.empty((nl, nt))
    out_f = np.empty((nl, nt))
    out_l = np.empty((nl, nt))
    s = state0.copy()
    F_i_prev = muscle.passive_instantaneous(s.l_ce)
    Fse = muscle.series_force(L0 + s.x - s.l_ce)
    out_x[:, 0], out_f[:, 0], out_l[:, 0] = s.x, Fse, s.l_ce
    prev = None  # (l_ce, x, w) at step n-1
    h_prev = None
    force_prev = is_iso.copy()
    F_start = np.where(is_iso, f_cmd, 0.0)
    x_switch = np.zeros(nl)
    switched_back = np.zeros(nl, bool)

    unconverged = 0  # lane-steps where Newton stopped at _MAX_NEWTON (reported, not hidden)
    for n in range(nt - 1):
        tn1 = t[n + 1]
        h = tn1 - t[n]
        force_mode = is_iso | (is_rel & (tn1 > t_rel) & (tn1 <= t_cl))
        newly_force = force_mode & ~force_prev
        F_start = np.where(newly_force, Fse, F_start)
        back = is_rel & (tn1 > t_cl) & ~switched_back
        x_switch = np.where(back, s.x, x_switch)
        switched_back |= back
        # BDF2 coefficients per lane; implicit Euler at the first step and at a lane's mode change
        if prev is None:
            restart = np.ones(nl, bool)
            pl, px, pw = s.l_ce, s.x, s.w
            om = 1.0
        else:
            restart = (force_mode != force_prev) | back
            pl, px, pw = prev
            om = h / h_prev
        c1 = np.where(restart, 1.0, (1 + om) ** 2 / (1 + 2 * om))
        c2 = np.where(restart, 0.0, om ** 2 / (1 + 2 * om))
        cb = np.where(restart, 1.0, (1 + om) / (1 + 2 * om))
        bh = cb * h
        al = c1 * s.l_ce - c2 * pl
        ax = c1 * s.x - c2 * px
        aw = c1 * s.w - c2 * pw
        # length command (length lanes, release lanes outside the clamp)
        xc = XC[:, n + 1].copy()
        xdc = XDC[:, n + 1].copy()
        after = is_rel & switched_back
        if np.any(after):
            dist = np.abs(x_switch)
            frac = np.clip((tn1 - t_ret) * v_ret / np.maximum(dist, 1e-12), 0.0, 1.0)
            xc = np.where(after, x_switch * (1.0 - frac), xc)
            moving = after & (frac > 0) & (frac < 1)
            xdc = np.where(after, np.where(moving, -np.sign(x_switch) * v_ret, 0.0), xdc)
        # motor force in force mode (first-order step response from the force at the switch)
        elapsed = np.where(is_iso, np.inf, tn1 - t_rel)
        F_mot = f_cmd + (F_start - f_cmd) * np.exp(-np.maximum(elapsed, 0.0) / tau_m)
        # activation-dependent quantities at t_{n+1}
        af, as_ = AF[:, n + 1], AS[:, n + 1]
        frf, amf = muscle.fl_parameters(af)
        frs, ams = muscle.fl_parameters(as_)
        fr2, am2 = np.concatenate([frf, frs]), np.concatenate([amf, ams])
        vm2 = np.concatenate([muscle.vmax(af), muscle.vmax(as_)])
        # QLV: F_pe(l) = Gq * F_i(l) + Q0
        E = np.exp(-h / tb)
        phi = (1.0 - E) / (h / tb)
        Gq = g_inf + np.sum(gb * phi, axis=1)
        Q0 = np.sum(E * s.q - gb * phi * F_i_prev[:, None], axis=1)

        # predictor: linear extrapolation of the velocities (Newton then usually needs one step)
        if prev is None:
            u = s.u.copy()
            w = np.where(force_mode, s.w, xdc)
        else:
            r = np.where(restart, 0.0, om)
            u = s.u + r * (s.u - u_prev)
            w = np.where(force_mode, s.w + r * (s.w - w_prev), xdc)
        u_prev, w_prev = s.u, s.w
        active = np.ones(nl, bool)  # lanes still iterating (each lane's result is independent of the batch)
        # bracket of the CE velocity for length-controlled lanes: R1 decreases strictly with u there, so
        # a Newton step leaving the bracket is replaced by bisection (the force-velocity curve has a kink at
        # v = 0, where plain Newton can cycle)
        lo = np.full(nl, -np.inf)
        hi = np.full(nl, np.inf)
        for it in range(_MAX_NEWTON):
            l = al + bh * u
            x = np.where(force_mode, ax + bh * w, xc)
            ext = L0 + x - l
            S = 2.0 * k_se * np.maximum(ext, 0.0)
            Fse = k_se * np.maximum(ext, 0.0) ** 2
            Fi = muscle.passive_instantaneous(l)
            Fpe = Gq * Fi + Q0
            # both fibre populations in one call: columns [fast lanes | slow lanes]
            l2 = np.concatenate([l, l])
            lens = np.stack([l2, l2 + _H_L, l2 - _H_L])
            iso = muscle.isometric_force(lens, fr2, am2)
            v = -u
            hv = 1e-6 * np.maximum(1.0, np.abs(v))
            v2 = np.concatenate([v, v])
            hv2 = np.concatenate([hv, hv])
            fv2 = muscle.velocity_factor_vmax(np.stack([v2, v2 + hv2, v2 - hv2]), vm2)
            iso_f, iso_s = iso[:, :nl], iso[:, nl:]
            fvf, fvs = fv2[:, :nl], fv2[:, nl:]
            wf, ws = fat * (1.0 - s_frac), fat * s_frac
            Fce = wf * iso_f[0] * fvf[0] + ws * iso_s[0] * fvs[0] + d_ce * u
            dFce_dl = (wf * (iso_f[1] - iso_f[2]) * fvf[0] + ws * (iso_s[1] - iso_s[2]) * fvs[0]) / (2 * _H_L)
            dFce_dv = (wf * iso_f[0] * (fvf[1] - fvf[2]) + ws * iso_s[0] * (fvs[1] - fvs[2])) / (2 * hv)
            dFce_du = -dFce_dv + d_ce
            R1 = Fse - Fpe - Fce
            J11 = bh * (-S - Gq * muscle.animal.hill.k2 * Fi - dFce_dl) - dFce_du
            # lever (force mode)
            over = x > x_max
            Fst = np.where(over, K_st * (x - x_max) + D_st * w, 0.0)
            R2 = m * (w - aw) / bh - (F_mot - Fse - b_lev * w - Fst)
            J12 = S * bh
            J21 = -S * bh
            J22 = m / bh + S * bh + b_lev + np.where(over, K_st * bh + D_st, 0.0)
            R2 = np.where(force_mode, R2, 0.0)
            J12 = np.where(force_mode, J12, 0.0)
            J21 = np.where(force_mode, J21, 0.0)
            J22 = np.where(force_mode, J22, 1.0)
            pos = R1 > 0.0
            lo = np.where(~force_mode & pos, np.maximum(lo, u), lo)
            hi = np.where(~force_mode & ~pos, np.minimum(hi, u), hi)
            det = J11 * J22 - J12 * J21
            du = -(R1 * J22 - J12 * R2) / det
            dw = -(J11 * R2 - J21 * R1) / det
            # keep Newton steps moderate (piecewise-smooth residual: slack, stops, fv branches)
            lim = 50.0 + 2.0 * np.abs(u)
            du = np.clip(du, -lim, lim)
            u_new = u + du
            outside = ~force_mode & np.isfinite(lo) & np.isfinite(hi) & ((u_new <= lo) | (u_new >= hi))
            with np.errstate(invalid="ignore"):
                mid = 0.5 * (lo + hi)
            du = np.where(outside, mid - u, du)
            du = np.where(active, du, 0.0)
            dw = np.where(active & force_mode, dw, 0.0)
            u = u + du
            w = w + dw
            # quadratic convergence: after an update below 1e-7 the remaining error is ~1e-14
            active &= ~((np.abs(du) <= 1e-7 * (1.0 + np.abs(u))) & (np.abs(dw) <= 1e-7 * (1.0 + np.abs(w))))
            if not active.any():
                break
        if active.any():
            unconverged += int(active.sum())
        l = al + bh * u
        x = np.where(force_mode, ax + bh * w, xc)
        ext = L0 + x - l
        Fse = k_se * np.maximum(ext, 0.0) ** 2
        Fi = muscle.passive_instantaneous(l)
        s.q = E * s.q + gb * phi * (Fi - F_i_prev)[:, None]
        F_i_prev = Fi
        prev = (s.l_ce, s.x, s.w)
        h_prev = h
        s = State(l, x, w, u, s.q)
        force_prev = force_mode
        out_x[:, n + 1], out_f[:, n + 1], out_l[:, n + 1] = x, Fse, l
    if unconverged:
        log.warning("virtual lab engine: Newton did not converge in %d of %d lane-steps (non-smooth stop contact); "
                    "the last iterate was used", unconverged, nl * (nt - 1))
    return Result(t, out_x, out_f, out_l, s, unconverged)


def _bdf2_coefficients(t: np.ndarray):
    """Per step n >= 1: om = h_n / h_{n-1} and the variable-step BDF2 coefficients c1, c2, cb of
    :func:`simulate`, computed with the numpy scalar arithmetic of the reference loop (``x ** 2`` of a
    numpy scalar is libm's pow(), which can differ from x * x in the last bit; np.power with an array
    exponent calls the same pow())."""
    h = np.diff(t)
    om = np.ones(t.size)
    if h.size > 1:
        om[1:h.size] = h[1:] / h[:-1]
    two = np.full(om.size, 2.0)
    c1 = np.power(1 + om, two) / (1 + 2 * om)
    c2 = np.power(om, two) / (1 + 2 * om)
    cb = (1 + om) / (1 + 2 * om)
    return om, c1, c2, cb


def _simulate_compiled(muscle: VirtualMuscle, lever: LeverSettings, t: np.ndarray, lanes: list[Lane],
                       state0: State) -> Result:
    """:func:`simulate` with the per-step loop in machine code (:mod:`.kernels`); same result."""
    from . import kernels  # imports numba: only where the compiled path runs

    t = np.ascontiguousarray(t, float)
    nt, nl = t.size, len(lanes)
    c = muscle.curves
    hill = muscle.animal.hill
    AF = np.vstack([ln.act_fast for ln in lanes])
    AS = np.vstack([ln.act_slow for ln in lanes])
    # activation-dependent factors on the whole grid (elementwise: the same values as per step)
    FRF, AMF = (np.ascontiguousarray(a) for a in muscle.fl_parameters(AF))
    FRS, AMS = (np.ascontiguousarray(a) for a in muscle.fl_parameters(AS))
    VMF = np.ascontiguousarray(muscle.vmax(AF))
    VMS = np.ascontiguousarray(muscle.vmax(AS))
    from insectmodel.muscle.curves import FL_ZERO_LENGTH_MM, LENGTHENING_MAX_FACTOR, _UN_TO_MN

    out_x = np.empty((nl, nt))
    out_f = np.empty((nl, nt))
    out_l = np.empty((nl, nt))
    s = state0.copy()
    fin = np.empty((4, nl))
    unconverged = 0
    OM, C1, C2, CB = _bdf2_coefficients(t)
    gb = np.ascontiguousarray(muscle.g_branch, float)
    tb = np.ascontiguousarray(muscle.tau_branch, float)
    # the lengthening branch's continuation constants, computed as the numpy path computes them
    v_j, f_j, w_j = (float(x) for x in c.velocity.lengthening_cap(c.velocity.v0, c.velocity.c_neg))
    f_max = float(LENGTHENING_MAX_FACTOR)
    for j, ln in enumerate(lanes):
        q = np.ascontiguousarray(s.q[j], float).copy()
        *end, unc = kernels.lane(
            t, float(muscle.rest), float(c.series.k_mN_per_mm2), float(hill.k1 * _UN_TO_MN), float(hill.k2),
            float(muscle.g_inf), gb, tb, float(muscle.Fmax), float(muscle.fl_rest_full), float(FL_ZERO_LENGTH_MM),
            float(c.velocity.c_pos), float(c.velocity.v0), float(c.velocity.c_neg), v_j, f_j, w_j, f_max,
            float(muscle.damping),
            float(muscle.slow_fraction), _H_L, _MAX_NEWTON, OM, C1, C2, CB, float(ln.fatigue), ln.mode == "release",
            ln.mode == "isotonic", float(ln.t_release), float(ln.t_clamp_end), float(ln.counter_force_mN),
            float(ln.t_return), float(ln.return_speed), float(ln.x_max), FRF[j], AMF[j], FRS[j], AMS[j], VMF[j],
            VMS[j], np.ascontiguousarray(ln.x_cmd, float), np.ascontiguousarray(ln.xd_cmd, float),
            float(lever.mass_kg), float(lever.damping_mN_s_per_mm), float(lever.stop_stiffness_mN_per_mm),
            float(lever.stop_damping_mN_s_per_mm), float(lever.motor_time_constant_s),
            float(s.l_ce[j]), float(s.x[j]), float(s.w[j]), float(s.u[j]), q, out_x[j], out_f[j], out_l[j])
        fin[:, j] = end
        s.q[j] = q
        unconverged += unc
    final = State(fin[0].copy(), fin[1].copy(), fin[2].copy(), fin[3].copy(), s.q)
    if unconverged:
        log.warning("virtual lab engine: Newton did not converge in %d of %d lane-steps (non-smooth stop contact); "
                    "the last iterate was used", unconverged, nl * (nt - 1))
    return Result(t, out_x, out_f, out_l, final, unconverged)
