"""The fitted Hill-type extensor tibiae of an animal as the FT extensor of the chapter-2 leg (issue 15).

The plug-in point is :class:`insectmodel.stepping.simulate.RunConfig` ``extensor``: a
:class:`HillExtensorSpec` there replaces the linear extensor of the stepping leg (section 2.2.2) by

* the chapter-3 model of the animal (``results/fits/<animal>/parameters.tsv``: PE eq 3.1, SE eq 3.11,
  force-length eqs 3.27-3.29 - which carry the force-activation relation at rest length - and
  force-velocity eqs 3.30-3.35) in the chapter-5 arrangement CE || PE in series with SE (eq 5.6, with
  the chapter-5 passive damping), integrated by the chapter-5 integrator (SDIRK2) compiled with numba
  (:mod:`insectmodel.stepping.hill_kernels`) at the loop's time step;
* the chapter-5 activation dynamics of the animal (``tau``, ``scaling`` of the isotonic paradigm
  IT_phys: the leg's muscle shortens and lengthens under load, as in the isotonic experiments);
* a motor-neuron drive: the controller's extensor level ``a`` (Table 2.5) is a spike rate ``f(a)``
  (Hz) of 1 ms unit pulses (section 5.3.1); the activation dynamics receive the pulse train's mean,
  ``f w`` (w = 1 ms; rate coding, docs/hill-stepping.md).  ``f(a)`` is calibrated so that the Hill
  muscle's steady isometric active force at the leg's rest posture gives the torque the linear
  extensor gives at the same level there (``a Fmax_lin r_lin``); rates are limited to
  ``rate_cap_hz`` (default: 200 Hz = full activation, section 3.3.3).  The calibration is an
  agreement by construction of the *static* torque only; activation dynamics, force-length,
  force-velocity, SE compliance and passive force are what differ.
* geometry: muscle-tendon length ``L_rest + r (gamma - gamma_ref)`` (gamma in rad, + = flexion
  lengthens the extensor), ``gamma_ref`` = 90 deg (rest length = 90 deg FT angle, section 3.2.2 /
  Guschlbauer et al. 2007), constant moment arm ``r``; torque ``-r F_SE``.

The flexor keeps the linear chapter-2 model (no flexor parameter set was measured; docs/hill-stepping.md).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
import pandas as pd

from insectmodel.muscle import HillParameters, curves
from insectmodel.muscle import formulas as _f
from insectmodel.simulation import contraction
from insectmodel.simulation.model import Curves, Damping, ModelParams

DEG = math.pi / 180.0
EXT_INDEX = 5  # extensor in MUSCLE_NAMES order
HILL_COLUMNS = ("ext_level", "ext_rate_hz", "ext_activation", "ext_effective_level", "ext_force_mN",
                "ext_ce_length_mm", "ext_mt_length_mm")


def full_activation_rate_hz() -> float:
    """200 Hz: full activation (section 3.3.3), from thesis_reference.yaml via muscle.curves."""
    return float(curves.FULL_ACTIVATION_FREQUENCY_HZ)


@dataclass(frozen=True)
class Geometry:
    """FT extensor geometry: constant moment arm (mm) and the angle (deg) at which the muscle is at rest length."""

    moment_arm_mm: float
    reference_angle_deg: float
    rest_length_mm: float

    def __post_init__(self):
        for k in ("moment_arm_mm", "rest_length_mm"):
            if not getattr(self, k) > 0:
                raise ValueError(f"hill_stepping geometry: {k} must be > 0, got {getattr(self, k)!r}")

    def length(self, gamma_deg):
        """Muscle-tendon length (mm) at FT angle gamma (deg)."""
        return self.rest_length_mm + self.moment_arm_mm * (np.asarray(gamma_deg, float) - self.reference_angle_deg) * DEG


@dataclass(frozen=True)
class HillExtensorSpec:
    """Everything that defines the muscle-driven extensor of one run (immutable, picklable)."""

    hill: HillParameters
    tau_s: float
    scaling: float
    damping: Damping
    geometry: Geometry
    levels: tuple  # level grid (Table 2.5 units), uniform from 0
    rates_hz: tuple  # spike rate at each level
    pulse_width_s: float = 1e-3
    label: str = ""
    # the muscle's activation expressed as a Table 2.5 level: the level whose linear-extensor torque equals
    # the steady isometric active torque of this activation at the calibration posture (timing analysis)
    act_grid: tuple = ()
    effective_levels: tuple = ()
    info: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if not (self.tau_s > 0 and self.scaling > 0 and self.pulse_width_s > 0):
            raise ValueError(f"hill extensor {self.label}: tau, scaling and pulse width must be > 0")
        lv = np.asarray(self.levels, float)
        if lv.size < 2 or lv[0] != 0 or not np.allclose(np.diff(lv), lv[1] - lv[0]):
            raise ValueError("hill extensor: levels must be a uniform grid starting at 0")

    def drive(self, rate_hz):
        """Activation-dynamics input of a spike rate: scaling x mean of the 1 ms pulse train."""
        return self.scaling * np.asarray(rate_hz, float) * self.pulse_width_s

    def rate(self, level):
        return np.interp(level, self.levels, self.rates_hz)

    def effective_level(self, act):
        return np.interp(act, self.act_grid, self.effective_levels) if self.act_grid else np.nan

    def param_vector(self, h: float, sens_q: int, sens_v: int, dof: int) -> np.ndarray:
        from insectmodel.stepping import hill_kernels as hk

        p = self.hill
        P = np.zeros(hk.P_SIZE)
        c_l, w_l = _f.fv_lengthening_hyperbola(p.v0, p.c_neg)  # eq 3.33 as c (1 + c) / (v / w + c) - c
        P[hk.P_FMAX] = p.Fmax
        P[hk.P_K1] = p.k1 * 1e-3  # uN -> mN (eq 3.1)
        P[hk.P_K2] = p.k2
        P[hk.P_KS] = p.k3 * 1e3  # N/mm^2 -> mN/mm^2 (eq 3.11)
        P[hk.P_CPOS] = p.c_pos
        P[hk.P_CL] = c_l
        P[hk.P_CWL] = c_l * w_l
        P[hk.P_C1WL] = c_l * (1.0 + c_l) * w_l
        # beyond v_j eq 3.33 continues as the saturating hyperbola (errata "Eq 3.33 revisited"), as in StageModel
        P[hk.P_VJ], P[hk.P_FJ], P[hk.P_WJ] = curves.ForceVelocity.lengthening_cap(p.v0, p.c_neg)
        P[hk.P_FLMAX] = curves.LENGTHENING_MAX_FACTOR
        P[hk.P_LSEC] = np.inf  # no servo: the SE length is the muscle-tendon length minus the CE length
        P[hk.P_DS] = self.damping.lengthening_mN_s_per_mm * self.damping.shortening_factor
        P[hk.P_DL] = self.damping.lengthening_mN_s_per_mm
        P[hk.P_L0] = curves.FL_ZERO_LENGTH_MM
        P[hk.P_CURV] = p.curv_hyp
        P[hk.P_VMAXINF] = p.vmax_inf
        P[hk.P_TAU] = self.tau_s
        P[hk.P_FREQ_OFF] = curves.FL_FREQ_OFFSET
        P[hk.P_ACT_OFF] = curves.FL_ACTIVATION_OFFSET
        P[hk.P_AMP_INT] = curves.FL_AMPLITUDE_INTERCEPT
        P[hk.P_AMP_SLOPE] = curves.FL_AMPLITUDE_SLOPE
        P[hk.P_VMAX_CONST] = curves.VMAX_ACTIVATION_CONSTANT
        P[hk.P_GAMMA] = contraction.GAMMA_SDIRK
        P[hk.P_TOL] = contraction.NEWTON_TOL_MM
        P[hk.P_MAXNEWTON] = contraction.MAX_NEWTON
        P[hk.P_BISECT] = contraction.BISECT_AFTER
        P[hk.P_H] = h
        P[hk.P_ARM] = self.geometry.moment_arm_mm
        P[hk.P_LREF] = self.geometry.rest_length_mm
        P[hk.P_GREF] = self.geometry.reference_angle_deg * DEG
        P[hk.P_SENS_Q] = sens_q
        P[hk.P_SENS_V] = sens_v
        P[hk.P_DOF] = dof
        return P

    def attach(self, setup, cfg) -> "AttachedExtensor":
        return AttachedExtensor(self, setup, cfg)


class MuscleState:
    """Workspace + parameters of one compiled muscle (also usable without MuJoCo, e.g. in tests)."""

    def __init__(self, spec: HillExtensorSpec, h: float, lmt0_mm: float, sens_q=0, sens_v=0, dof=0):
        from insectmodel.stepping import hill_kernels as hk

        self.hk = hk
        self.spec = spec
        self.P = spec.param_vector(h, sens_q, sens_v, dof)
        self.F = np.zeros((4, 1, 1))
        self.ws = np.zeros(hk.WS_SIZE)
        c = Curves(ModelParams.from_hill(spec.hill))
        self.ws[hk.WS_LCE] = float(contraction.passive_equilibrium(c, np.array([lmt0_mm]))[0])
        self.ws[hk.WS_LMT] = lmt0_mm
        self.ws[hk.WS_FORCE] = float(np.ravel(c.se_force(lmt0_mm - self.ws[hk.WS_LCE]))[0])

    def step(self, drive: float, lmt0: float, lmt_dot: float, h: float | None = None) -> float:
        self.ws[self.hk.WS_DRIVE] = drive
        return self.hk.muscle_step(self.ws, self.F, self.P, self.P[self.hk.P_H] if h is None else h, lmt0, lmt_dot)


class AttachedExtensor:
    """The muscle of one run: called by :func:`insectmodel.stepping.simulate.run` (``command`` at every
    control update, ``step`` before every ``mj_step``, ``record`` at every record step)."""

    def __init__(self, spec: HillExtensorSpec, setup, cfg):
        from insectmodel.stepping import hill_kernels as hk

        m, d = setup.model, setup.data
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{setup.leg}_gamma")
        if jid < 0:
            raise RuntimeError(f"hill extensor: no joint {setup.leg}_gamma")
        dof = int(m.jnt_dofadr[jid])
        gamma = float(d.qpos[m.jnt_qposadr[jid]])
        self.spec = spec
        self.state = MuscleState(spec, float(m.opt.timestep), float(spec.geometry.length(gamma / DEG)),
                                 sens_q=2, sens_v=5, dof=dof)
        self.hk = hk
        self.ws, self.F, self.P = self.state.ws, self.state.F, self.state.P
        self.sens, self.qfrc = d.sensordata, d.qfrc_applied
        lv = np.asarray(spec.levels, float)
        self._inv_da = 1.0 / (lv[1] - lv[0])
        self._rates = [float(r) for r in spec.rates_hz]
        self._n = len(self._rates)
        self._drive_per_hz = spec.scaling * spec.pulse_width_s
        self.level = -1.0  # no command yet
        self.rate = 0.0
        self.rows: list[tuple] = []
        # step(): the compiled loop step with its arguments bound once (a C-level partial: no Python
        # frame per physics step; issue 16)
        self.step = functools.partial(hk.loop_step, self.ws, self.F, self.P, self.sens, self.qfrc)

    def command(self, acts):
        """Extensor level -> spike rate -> drive; the linear extensor actuator gets 0."""
        a = acts[EXT_INDEX]
        if a == self.level:  # unchanged command (no activation noise, same state): nothing to recompute
            return (acts[0], acts[1], acts[2], acts[3], acts[4], 0.0)
        x = a * self._inv_da
        i = int(x)
        r = self._rates
        if i >= self._n - 1:
            rate = r[-1]
        else:
            rate = r[i] + (x - i) * (r[i + 1] - r[i])
        self.level = a
        self.rate = rate
        self.ws[self.hk.WS_DRIVE] = rate * self._drive_per_hz
        return (acts[0], acts[1], acts[2], acts[3], acts[4], 0.0)

    def record(self):
        ws, hk = self.ws, self.hk
        self.rows.append((self.level, self.rate, ws[hk.WS_ACT], ws[hk.WS_FORCE], ws[hk.WS_LCE], ws[hk.WS_LMT]))

    def finish(self, table: pd.DataFrame) -> pd.DataFrame:
        if int(self.ws[self.hk.WS_FAILED]):
            raise FloatingPointError(f"hill extensor {self.spec.label}: {int(self.ws[self.hk.WS_FAILED])} muscle "
                                     "steps did not converge")
        arr = np.asarray(self.rows, float).reshape(-1, len(HILL_COLUMNS) - 1)[: len(table)]
        eff = np.asarray(self.spec.effective_level(arr[:, 2]), float).reshape(-1, 1) * np.ones((len(arr), 1))
        arr = np.hstack([arr[:, :3], eff, arr[:, 3:]])  # HILL_COLUMNS order
        out = table.copy()
        out["act_ext"] = arr[:, 0]  # the controller's level (the linear actuator itself got 0)
        for i, c in enumerate(HILL_COLUMNS):
            out[c] = arr[:, i]
        return out


# ----------------------------------------------------------------------------------------------
# level -> rate calibration


def isometric_active_force(hill: HillParameters, damping: Damping, tau_s: float, scaling: float,
                           lmt_mm: float, rates_hz: np.ndarray, pulse_width_s: float = 1e-3,
                           settle_s: float = 1.5, dt_s: float = 2e-3) -> np.ndarray:
    """Steady active force (mN) of the model held at muscle-tendon length ``lmt_mm`` for every rate:
    the chapter-5 integrator (compiled engine) run to steady state at the constant drive, minus the
    passive force at rate 0."""
    rates = np.asarray(rates_hz, float)
    n = rates.size + 1
    t = np.arange(0.0, settle_s + dt_s / 2, dt_s)
    ts = contraction.stage_times(t)
    drive = scaling * np.r_[0.0, rates] * pulse_width_s
    act = drive[:, None] * (1.0 - np.exp(-t[None, :] / tau_s))
    act_s = drive[:, None] * (1.0 - np.exp(-ts[None, :] / tau_s))
    res = contraction.simulate(ModelParams.from_hill(hill).broadcast(n), damping, t, act, act_s, lmt_mm)
    f_end = res.force_mN[:, -1]
    f_before = res.force_mN[:, int(0.9 * (t.size - 1))]
    if np.any(np.abs(f_end - f_before) > 1e-3 * np.maximum(np.abs(f_end), 1.0)):
        raise RuntimeError(f"isometric calibration not at steady state after {settle_s} s "
                           f"(largest change {np.max(np.abs(f_end - f_before)):.3g} mN over the last 10 %)")
    return f_end[1:] - f_end[0]


def level_rate_table(hill: HillParameters, damping: Damping, tau_s: float, scaling: float, geometry: Geometry,
                     linear_fmax_mN: float, linear_moment_arm_mm: float, posture_gamma_deg: float,
                     rate_cap_hz: float, max_level: float, n_levels: int = 401, n_rates: int = 161,
                     pulse_width_s: float = 1e-3):
    """(levels, rates, info): the rate whose steady isometric active torque at ``posture_gamma_deg``
    equals the linear extensor's torque ``level * Fmax_lin * r_lin`` there; capped at ``rate_cap_hz``."""
    rates = np.linspace(0.0, rate_cap_hz, n_rates)
    lmt = float(geometry.length(posture_gamma_deg))
    f_act = isometric_active_force(hill, damping, tau_s, scaling, lmt, rates[1:], pulse_width_s)
    f_act = np.maximum.accumulate(np.r_[0.0, np.maximum(f_act, 0.0)])  # monotone for the inversion
    levels = np.linspace(0.0, max_level, n_levels)
    demand = levels * linear_fmax_mN * linear_moment_arm_mm / geometry.moment_arm_mm
    # strictly increasing abscissa for np.interp
    keep = np.r_[True, np.diff(f_act) > 1e-12]
    rate_of = np.interp(demand, f_act[keep], rates[keep], right=rate_cap_hz)
    saturation_level = float(f_act[-1] * geometry.moment_arm_mm / (linear_fmax_mN * linear_moment_arm_mm))
    info = dict(calibration_length_mm=lmt, max_active_force_mN=float(f_act[-1]),
                saturation_level=saturation_level,
                act_grid=tuple(float(x) for x in scaling * rates * pulse_width_s),
                effective_levels=tuple(float(x) for x in f_act * geometry.moment_arm_mm
                                       / (linear_fmax_mN * linear_moment_arm_mm)))
    return tuple(float(x) for x in levels), tuple(float(x) for x in rate_of), info


def build_spec(hill: HillParameters, tau_s: float, scaling: float, damping: Damping, geometry: Geometry,
               linear_ext, posture_gamma_deg: float, rate_cap_hz: float, max_level: float,
               pulse_width_s: float = 1e-3, label: str = "") -> HillExtensorSpec:
    """Spec with the calibrated level->rate table (``linear_ext``: the leg's linear extensor MuscleSpec)."""
    levels, rates, info = level_rate_table(hill, damping, tau_s, scaling, geometry, linear_ext.fmax,
                                           linear_ext.moment_arm, posture_gamma_deg, rate_cap_hz, max_level,
                                           pulse_width_s=pulse_width_s)
    act_grid, eff = info.pop("act_grid"), info.pop("effective_levels")
    return HillExtensorSpec(hill, float(tau_s), float(scaling), damping, geometry, levels, rates,
                            pulse_width_s=pulse_width_s, label=label, info=info, act_grid=act_grid,
                            effective_levels=eff)
