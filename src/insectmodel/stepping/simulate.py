"""Simulation loop and recording of one stepping run (section 2.2.2, 2.4).

One leg (the right leg of the condition's leg type) is driven by the controller and slides
without friction; the five other legs hold their resting posture by strong co-contraction of all
their muscles.  The run starts with ``settle_s`` of all legs held, then the controller runs for
``duration_s`` (time 0 of the record = controller start).

Noise for the robustness analysis (section 2.4.3.1) is relative and Gaussian, drawn afresh at
every control update from a NumPy generator seeded explicitly:

* angle noise: the controller senses theta * (1 + s_a * N(0,1)) for alpha, beta, gamma (and the
  FT velocity with the same relative error),
* activation noise: the muscles receive a * (1 + s_m * N(0,1)), clipped at 0.

N(0,1) is white (redrawn at every update, the default) or, with ``angle_noise_correlation_s`` /
``activation_noise_correlation_s`` > 0 in the model, an Ornstein-Uhlenbeck process of that correlation time
(:class:`SensorNoise`; why: :mod:`insectmodel.stepping.noise_sampling`).

The FT angular velocity the controller receives is the joint velocity passed through a first-order
low-pass of time constant ``fco_velocity_tau_s`` (the femoral chordotonal organ's velocity
response; updated at every control update, so independent of the physics time step).  The filter's
state belongs to the sense organ; the controller itself stays memoryless (Table 2.4).
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np
import pandas as pd

from insectmodel.stepping import body
from insectmodel.stepping.controller import CONDITION_LEG, MIRROR_DEG, StepController
from insectmodel.stepping.muscles import MUSCLE_NAMES

DEG = 180.0 / math.pi

# The stepping physics this process has run, per kind of loop ("nv<degrees of freedom>", "+hill" with
# the plug-in Hill extensor): [MuJoCo steps, CPU-s of the loops that took them (mj_step, controller,
# extensor muscle), and the same two for the calls that did not first load the compiled loop from
# numba's cache].  Read at exit by benchmarks/bench_reproduction.py (issue 16): the part of a run's
# CPU that the simulated time sets.
PHYSICS_TALLY: dict[str, list] = {}


def _tally(model: mujoco.MjModel, steps: int, cpu0: float, hill: bool = False, warm: bool = True) -> None:
    cpu = time.process_time() - cpu0
    row = PHYSICS_TALLY.setdefault(f"nv{model.nv}" + ("+hill" if hill else ""), [0, 0.0, 0, 0.0])
    row[0] += int(steps)
    row[1] += cpu
    if warm:
        row[2] += int(steps)
        row[3] += cpu


@dataclass(frozen=True)
class RunConfig:
    condition: str
    duration_s: float = 30.0
    timestep_s: float = 5e-4
    record_interval_s: float = 5e-3
    control_interval_s: float = 5e-4  # controller update period (a multiple of timestep_s)
    angle_noise_rel: float = 0.0
    activation_noise_rel: float = 0.0
    seed: int = 0
    model_overrides: dict = field(default_factory=dict)
    threshold_overrides: dict = field(default_factory=dict)
    # plug-in FT extensor (issue 15): an object with attach(setup, cfg) -> command/step/record/finish,
    # e.g. stepping.hill_extensor.HillExtensorSpec; None = the linear extensor of section 2.2.2
    extensor: object = None

    def __post_init__(self):
        for name in ("duration_s", "timestep_s", "record_interval_s", "control_interval_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"stepping run {name} must be > 0, got {getattr(self, name)!r}")
        if self.record_interval_s < self.timestep_s:
            raise ValueError("stepping run record_interval_s must be >= timestep_s")
        ratio = self.control_interval_s / self.timestep_s
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"stepping run control_interval_s ({self.control_interval_s}) must be a whole multiple "
                             f"of timestep_s ({self.timestep_s})")
        for name in ("angle_noise_rel", "activation_noise_rel"):
            if getattr(self, name) < 0:
                raise ValueError(f"stepping run {name} must be >= 0")


@dataclass
class Setup:
    """A compiled model ready to step, with the indices the loop needs."""

    model: mujoco.MjModel
    data: mujoco.MjData
    controller: StepController
    params: dict
    leg: str
    ctrl_slice: slice  # the stepping leg's six actuators, MUSCLE_NAMES order
    hold_ctrl: np.ndarray  # co-contraction of the supporting legs (equal force of each antagonist pair)


def stepping_leg(condition: str) -> str:
    return body.leg_name("R", CONDITION_LEG[condition])


def hold_trunk_where_it_stands(params: dict, leg: str, timestep_s: float) -> dict:
    """``params`` with ``trunk.held_pose`` = the pose the free trunk takes on its six held legs.

    The free model (same legs, ground and contacts) is held for ``settle_s`` with every leg at the
    supporting co-contraction, then the trunk's pose is read: the holder takes the animal where it
    stands, so the held legs carry no preload from it (docs/stepping.md, "Holder").
    """
    free = copy.deepcopy(params)
    free["trunk"] = {**(free.get("trunk") or {}), "held": False}
    m = body.build_model(body.BodySpec(stepping_leg=leg), free, timestep_s)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.ctrl[:] = hold_controls(m, free)
    n = int(round(free["settle_s"] / m.opt.timestep))
    cpu0 = time.process_time()
    for _ in range(n):
        mujoco.mj_step(m, d)
    _tally(m, n, cpu0)
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "trunk")
    out = copy.deepcopy(params)
    out["trunk"] = {**(out.get("trunk") or {}), "held_pose": [float(x) for x in (*d.xpos[bid], *d.xquat[bid])]}
    return out


def setup(cfg: RunConfig) -> Setup:
    params = body.model_params(cfg.model_overrides, cfg.condition)
    leg = stepping_leg(cfg.condition)
    if body.trunk_held_pose(params) is not None and (params.get("trunk") or {}).get("held_pose") is None:
        params = hold_trunk_where_it_stands(params, leg, cfg.timestep_s)
    model = body.build_model(body.BodySpec(stepping_leg=leg), params, cfg.timestep_s)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    names = [f"{leg}_{m}" for m in MUSCLE_NAMES]
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
    if ids != list(range(ids[0], ids[0] + 6)):
        raise RuntimeError(f"actuators of {leg} are not contiguous: {ids}")
    ctl = StepController.for_condition(cfg.condition, params["ar_flexion_velocity_deg_s"], cfg.threshold_overrides,
                                       mirror_magnitude=params["hind_mirror_magnitude"])
    return Setup(model, data, ctl, params, leg, slice(ids[0], ids[0] + 6), hold_controls(model, params))


def hold_controls(model: mujoco.MjModel, params: dict) -> np.ndarray:
    """Supporting legs' activations: hold / fmax_scale, so both muscles of a pair pull equally at rest."""
    hold = np.empty(model.nu)
    scale = {}  # leg type -> fmax_scale (one leg_params merge per leg type, not per actuator)
    for i in range(model.nu):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i)
        leg_name, muscle = name.split("_")
        lt = body.LEG_TYPES[int(leg_name[1]) - 1]
        if lt not in scale:
            scale[lt] = body.leg_params(params, lt)["fmax_scale"]
        hold[i] = params["hold_activation"] / scale[lt][muscle]
    return hold


@dataclass
class RunResult:
    table: pd.DataFrame  # time series (record_interval_s)
    transitions: pd.DataFrame  # every state change: time, from, to, signal
    config: RunConfig
    leg: str
    n_steps: int
    wall_s: float


RECORD_COLUMNS = (
    ["time_s", "alpha_deg", "beta_deg", "gamma_deg"]
    + [f"act_{m}" for m in MUSCLE_NAMES]
    + ["state", "ground_contact", "tarsus_x_mm", "tarsus_y_mm", "tarsus_z_mm", "trunk_z_mm", "contact_force_mN"]
)


def lowpass_gain(interval_s: float, tau_s: float) -> float:
    """Update gain k of the first-order low-pass y += k (x - y) sampled every interval_s.

    k = 1 - exp(-interval/tau) is the exact discretisation of tau dy/dt = x - y for x held over the
    interval (so the filter's response is independent of the physics time step); tau = 0 passes x.
    """
    tau_s = float(tau_s)
    if tau_s < 0:
        raise ValueError(f"stepping model fco_velocity_tau_s must be >= 0, got {tau_s!r}")
    return 1.0 - math.exp(-interval_s / tau_s) if tau_s > 0 else 1.0


class SensorNoise:
    """Unit-variance Gaussian noise sampled every control update: white (tau 0) or an Ornstein-Uhlenbeck
    process of correlation time tau, exactly discretised (x <- x e^(-h/tau) + sqrt(1 - e^(-2h/tau)) N(0,1)),
    so its statistics do not depend on the update interval h."""

    def __init__(self, rng, width: int, interval_s: float, tau_s: float):
        self.rng, self.width = rng, width
        tau_s = float(tau_s)
        if tau_s < 0:
            raise ValueError(f"stepping noise correlation time must be >= 0, got {tau_s!r}")
        self.phi = math.exp(-interval_s / tau_s) if tau_s > 0 else 0.0
        self.x = None

    def block(self, n: int) -> np.ndarray:
        if self.phi == 0.0:
            return self.rng.standard_normal((n, self.width))
        from scipy.signal import lfilter

        # the process starts in its stationary distribution; later blocks continue from the last value
        x0 = self.rng.standard_normal(self.width) if self.x is None else self.x
        z = self.rng.standard_normal((n, self.width))
        c = math.sqrt(1.0 - self.phi * self.phi)
        out, _ = lfilter([c], [1.0, -self.phi], z, axis=0, zi=(self.phi * x0)[None, :])
        self.x = out[-1].copy()
        return out


def settle(s: Setup):
    """Hold all legs (stepping leg included) for settle_s."""
    m, d = s.model, s.data
    d.ctrl[:] = s.hold_ctrl
    n = int(round(s.params["settle_s"] / m.opt.timestep))
    cpu0 = time.process_time()
    for _ in range(n):
        mujoco.mj_step(m, d)
    _tally(m, n, cpu0)


ENGINES = ("compiled", "python")


def run(cfg: RunConfig, s: Setup | None = None, callback=None, callback_interval_s: float = 1 / 30,
        engine: str | None = None) -> RunResult:
    """Simulate one condition; returns the record and the transitions that occurred.

    ``callback(model, data)`` (rendering, viewer) is called every ``callback_interval_s`` of
    simulated time after the settling phase.

    ``engine``: ``"compiled"`` (:mod:`insectmodel.stepping.loop_kernel`, the default without a callback)
    or ``"python"`` (the reference loop below, the default with a callback); both give identical results.
    """
    engine = engine or ("python" if callback else "compiled")
    if engine not in ENGINES:
        raise ValueError(f"stepping engine must be one of {ENGINES}, got {engine!r}")
    if engine == "compiled" and callback:
        raise ValueError("stepping engine 'compiled' takes no callback (use engine='python')")
    s = s or setup(cfg)
    gc_mode = s.params.get("ground_contact_signal", "force")
    if gc_mode not in ("force", "collision"):
        raise ValueError(f"stepping model ground_contact_signal must be 'force' or 'collision', got {gc_mode!r}")
    m, d = s.model, s.data
    settle(s)
    ext = cfg.extensor.attach(s, cfg) if cfg.extensor is not None else None
    dt = m.opt.timestep
    n = int(round(cfg.duration_s / dt))
    every = max(1, int(round(cfg.record_interval_s / dt)))
    ctrl_every = int(round(cfg.control_interval_s / dt))
    # noise factors of every control update (u), drawn before the loop: the same numbers for both engines
    noisy_a, noisy_m, na, nm = _noise_blocks(cfg, s, len(range(0, n, ctrl_every)))
    if engine == "compiled":
        return _run_compiled(cfg, s, ext, n, every, ctrl_every, gc_mode == "collision", noisy_a, noisy_m, na, nm)
    step = s.controller.fast_step()
    cb_every = max(1, int(round(callback_interval_s / dt))) if callback else 0
    u = 0  # control-update counter (noise is drawn per update, independent of dt)
    contact = False
    n_rec = n // every + 1
    rec_f = np.empty((n_rec, 17))
    rec_state = []
    trans = []
    sens = d.sensordata
    gc_thr = s.params["ground_contact_force_mN"]
    gc_collision = gc_mode == "collision"
    ctrl = d.ctrl
    sl = s.ctrl_slice
    lo = sl.start
    t0 = d.time
    prev_state = s.controller.state
    # FT velocity as the fCO senses it: first-order low-pass (state of the sense organ, not of
    # the memoryless controller; docs/stepping.md "Sensed FT velocity")
    kf = lowpass_gain(cfg.control_interval_s, s.params["fco_velocity_tau_s"])
    gvf = None
    mj_step = mujoco.mj_step
    ext_step = ext.step if ext is not None else None
    w0, cpu0 = time.perf_counter(), time.process_time()
    j = 0
    for k in range(n):
        if k % ctrl_every == 0:
            sv = sens.tolist()  # one conversion instead of one numpy scalar per signal
            a_ = sv[0] * DEG
            b_ = sv[1] * DEG
            g_ = sv[2] * DEG
            gv = sv[5] * DEG
            gvf = gv if gvf is None else gvf + kf * (gv - gvf)
            gv = gvf
            # GC: the tarsus collides with the ground (contacts found, sensor 13) or its normal force
            # exceeds the threshold (sensor 6)
            contact = sv[13] > 0.0 if gc_collision else sv[6] > gc_thr
            if noisy_a:
                r = na[u]
                a_, b_, g_, gv = a_ * r[0], b_ * r[1], g_ * r[2], gv * r[3]
            state, acts = step(a_, b_, g_, gv, contact)
            if noisy_m:
                r = nm[u]
                acts = [max(0.0, x * y) for x, y in zip(acts, r)]
            if ext is not None:
                acts = ext.command(acts)  # extensor level -> the plug-in muscle; its actuator gets 0
            ctrl[lo] = acts[0]
            ctrl[lo + 1] = acts[1]
            ctrl[lo + 2] = acts[2]
            ctrl[lo + 3] = acts[3]
            ctrl[lo + 4] = acts[4]
            ctrl[lo + 5] = acts[5]
            if state != prev_state:
                trans.append((d.time - t0, prev_state, state, s.controller.last_signal))
                prev_state = state
            u += 1
        if k % every == 0:
            row = rec_f[j]
            row[0] = d.time - t0
            row[1], row[2], row[3] = sens[0] * DEG, sens[1] * DEG, sens[2] * DEG
            row[4:10] = ctrl[sl]
            row[10] = contact
            row[11:14] = sens[7:10]
            row[14] = sens[12]
            row[15] = sens[6]
            rec_state.append(state)
            if ext is not None:
                ext.record()
            j += 1
        if cb_every and k % cb_every == 0:
            callback(m, d)
        if ext_step is not None:
            ext_step()  # muscle state over [t, t + dt], its torque applied during this mj_step
        mj_step(m, d)
    wall = time.perf_counter() - w0
    _tally(m, n, cpu0, hill=ext is not None)
    return _result(cfg, s, ext, rec_f[:j], rec_state, trans, n, wall)


def _noise_blocks(cfg: RunConfig, s: Setup, n_updates: int, chunk: int = 8192):
    """(noisy_a, noisy_m, angle factors, activation factors) of every control update: one generator seeded
    with ``cfg.seed``, a block of ``chunk`` updates at a time, the angle block before the activation block
    (the order in which the run loop drew them when it drew them as it went, so seeds keep their runs)."""
    noisy_a = cfg.angle_noise_rel > 0
    noisy_m = cfg.activation_noise_rel > 0
    rng = np.random.default_rng(cfg.seed)
    noise_a = SensorNoise(rng, 4, cfg.control_interval_s, s.params.get("angle_noise_correlation_s", 0.0))
    noise_m = SensorNoise(rng, 6, cfg.control_interval_s, s.params.get("activation_noise_correlation_s", 0.0))
    na, nm = [], []
    for _ in range(0, n_updates, chunk):
        if noisy_a:
            na.append(1.0 + cfg.angle_noise_rel * noise_a.block(chunk))
        if noisy_m:
            nm.append(1.0 + cfg.activation_noise_rel * noise_m.block(chunk))
    na = np.concatenate(na) if na else np.ones((1, 4))
    nm = np.concatenate(nm) if nm else np.ones((1, 6))
    return noisy_a, noisy_m, na, nm


def _run_compiled(cfg: RunConfig, s: Setup, ext, n: int, every: int, ctrl_every: int, gc_collision: bool,
                  noisy_a: bool, noisy_m: bool, na: np.ndarray, nm: np.ndarray) -> RunResult:
    """:func:`run`'s loop in :mod:`insectmodel.stepping.loop_kernel` (same operations, same order)."""
    from insectmodel.stepping import hill_kernels as hk
    from insectmodel.stepping import loop_kernel as lk

    m, d = s.model, s.data
    dt = m.opt.timestep
    n_updates = len(range(0, n, ctrl_every))
    n_rec = len(range(0, n, every))
    ctl = s.controller
    states, signals, nxt, sig, coef, consts, flags = ctl.compiled_tables()
    iflags = np.zeros(lk.I_SIZE, dtype=np.int64)
    iflags[lk.I_STATE0] = states.index(ctl.state)
    iflags[lk.I_GC_COLLISION] = gc_collision
    iflags[lk.I_NOISY_A], iflags[lk.I_NOISY_M] = noisy_a, noisy_m
    iflags[lk.I_HIND], iflags[lk.I_HAS_AEP], iflags[lk.I_MIRROR] = flags["hind"], flags["has_aep"], flags["mirror"]
    iflags[lk.I_HAS_EXT] = ext is not None
    iflags[lk.I_LO] = s.ctrl_slice.start
    fc = np.zeros(lk.F_SIZE)
    fc[lk.F_GC_THR] = s.params["ground_contact_force_mN"]
    fc[lk.F_KF] = lowpass_gain(cfg.control_interval_s, s.params["fco_velocity_tau_s"])
    for key, idx in (("flex_thr", lk.F_FLEX), ("ext_thr", lk.F_EXT), ("pep_thr", lk.F_PEP), ("aep_thr", lk.F_AEP),
                     ("ar_thr", lk.F_AR), ("arv_thr", lk.F_ARV), ("ld0", lk.F_LD0), ("ldw", lk.F_LDW),
                     ("h0", lk.F_H0), ("hw", lk.F_HW), ("lp", lk.F_LP), ("lq", lk.F_LQ), ("dc", lk.F_DC),
                     ("dp", lk.F_DP), ("dq", lk.F_DQ)):
        fc[idx] = consts[key]
    fc[lk.F_MIRROR_DEG] = MIRROR_DEG
    fc[lk.F_DT] = dt
    if ext is not None:
        ws, F, P = ext.ws, ext.F, ext.P
        rates = np.asarray(ext._rates, float)
        fc[lk.F_INV_DA], fc[lk.F_DRIVE_PER_HZ] = ext._inv_da, ext._drive_per_hz
        iflags[lk.I_N_RATES] = rates.size
    else:
        ws, F, P, rates = np.zeros(hk.WS_SIZE), np.zeros((4, 1, 1)), np.zeros(hk.P_SIZE), np.zeros(1)
    rec_f = np.empty((n_rec, 17))
    rec_state = np.empty(n_rec, dtype=np.int64)
    ext_rows = np.empty((n_rec if ext is not None else 1, 6))
    tr_time = np.empty(n_updates)
    tr_from, tr_to, tr_sig = (np.empty(n_updates, dtype=np.int64) for _ in range(3))
    t0 = d.time
    warm = bool(lk.loop.signatures)  # else this call loads the loop from numba's cache first
    w0, cpu0 = time.perf_counter(), time.process_time()
    j, nt, u, state, last_sig, t_end, level, rate = lk.loop(
        lk.MJ_STEP, m._address, d._address, n, ctrl_every, every, t0, d.sensordata, d.ctrl, d.qfrc_applied,
        iflags, fc, nxt, sig, coef, na, nm, ws, F, P, rates, rec_f, rec_state, ext_rows, tr_time, tr_from, tr_to,
        tr_sig)
    wall = time.perf_counter() - w0
    _tally(m, n, cpu0, hill=ext is not None, warm=warm)
    if t_end != d.time:  # MuJoCo reset the data (an unstable step) or advanced time otherwise
        raise RuntimeError(f"stepping {cfg.condition}: compiled loop time {t_end!r} != MjData.time {d.time!r}")
    ctl.state = states[state]
    if last_sig >= 0:
        ctl.last_signal = signals[last_sig]
    if ext is not None:
        ext.level, ext.rate = level, rate
        ext.rows = [tuple(r) for r in ext_rows[:j].tolist()]
    trans = [(tr_time[i], states[tr_from[i]], states[tr_to[i]], signals[tr_sig[i]]) for i in range(nt)]
    return _result(cfg, s, ext, rec_f[:j], [states[i] for i in rec_state[:j]], trans, n, wall)


def _result(cfg: RunConfig, s: Setup, ext, rec_f: np.ndarray, rec_state: list, trans: list, n: int,
            wall: float) -> RunResult:
    table = pd.DataFrame(
        {
            "time_s": rec_f[:, 0],
            "alpha_deg": rec_f[:, 1],
            "beta_deg": rec_f[:, 2],
            "gamma_deg": rec_f[:, 3],
            **{f"act_{mn}": rec_f[:, 4 + i] for i, mn in enumerate(MUSCLE_NAMES)},
            "state": rec_state,
            "ground_contact": rec_f[:, 10].astype(int),
            "tarsus_x_mm": rec_f[:, 11],
            "tarsus_y_mm": rec_f[:, 12],
            "tarsus_z_mm": rec_f[:, 13],
            "trunk_z_mm": rec_f[:, 14],
            "contact_force_mN": rec_f[:, 15],
        }
    )
    if ext is not None:
        table = ext.finish(table)
    transitions = pd.DataFrame(trans, columns=["time_s", "from_state", "to_state", "signal"])
    return RunResult(table, transitions, cfg, s.leg, n, wall)
