"""Run the virtual session for one animal and write the animal folder (docs/raw-data-format.md).

``generate_animal(params, seed, out_dir, noise=True)`` is the entry point.  The seed drives two
independent random streams: the draws of the non-Hill muscle properties and the sensor noise (one
sub-stream per trial, keyed by its session order).  ``noise=False`` switches off sensor noise,
offsets and drift only: the muscle (its draws and every phenomenon) and the rig are unchanged, and
the result is deterministic - the "ideal" recording used to compute the ideal-fit ground truth.
"""

from __future__ import annotations

import datetime as _dt
import logging
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np
import pandas as pd
import yaml

from insectmodel import rawdata
from insectmodel.muscle import HillParameters
from insectmodel.reference import item, table_4_1

from . import GENERATOR_NAME
from .activation import exponential_trace, population_activations
from .engine import Lane, resting_state, simulate
from .filters import lfilter
from .lever import LeverSettings, piecewise_linear, servo_response
from .muscle import VirtualMuscle
from .params import VirtualAnimal, draw_animal
from .patterns import all_patterns
from .protocols import TrialPlan, build_session
from .sensors import SensorSettings, record
from .settings import load_settings

log = logging.getLogger(__name__)

SPECIES = "Carausius morosus"
LEG = "right middle"
DECIMALS = {"time_s": 6, "length_mm": 5, "force_mN": 4, "stim_V": 2}


@dataclass
class SimulatedTrial:
    plan: TrialPlan
    t: np.ndarray
    length_mm: np.ndarray  # true lever position
    force_mN: np.ndarray  # true force at the hook
    recorded: dict[str, np.ndarray] | None = None


# ----------------------------------------------------------------------------------------------
# animals and seeds


def seed_streams(seed: int) -> tuple[np.random.SeedSequence, np.random.SeedSequence]:
    """(parameter draws, sensor noise) streams of one seed."""
    draws, noise = np.random.SeedSequence(int(seed)).spawn(2)
    return draws, noise


def preparation_stream(seed: int) -> np.random.SeedSequence:
    """Third stream of a seed: the preparation's own slow fluctuations (independent of the first two, so
    adding it left the parameter draws and the sensor noise of every trial unchanged)."""
    return np.random.SeedSequence(int(seed)).spawn(3)[2]


def passive_fluctuation(t: np.ndarray, rel_sd: float, correlation_time_s: float,
                        rng: np.random.Generator) -> np.ndarray:
    """Slow relative fluctuation of the passive tension on the uniform grid ``t``: a stationary
    Ornstein-Uhlenbeck process (sd ``rel_sd``, correlation time ``correlation_time_s``), exact recursion."""
    t = np.asarray(t, float)
    if rel_sd <= 0.0 or t.size == 0:
        return np.zeros_like(t)
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    a = float(np.exp(-dt / correlation_time_s))
    z = rng.standard_normal(t.size)
    z[0] *= rel_sd / (rel_sd * np.sqrt(1.0 - a * a))  # stationary start: e[0] ~ N(0, rel_sd^2)
    return lfilter([rel_sd * np.sqrt(1.0 - a * a)], [1.0, -a], z)


def fluctuating_passive_force(t: np.ndarray, force_mN: np.ndarray, pf: Mapping[str, Any], seed: int) -> np.ndarray:
    """The passive trial's hook force with the preparation's slow fluctuations (docs/virtual-lab.md): a
    relative one, ``rel_sd`` (generator <= 1.2.1: 13 %), and an additive one, ``abs_sd_mN`` (generator 1.3:
    the baseline tension of the preparation), both Ornstein-Uhlenbeck with ``correlation_time_s``, drawn in
    this order from the seed's preparation stream (an sd of 0 draws nothing)."""
    rng = np.random.default_rng(preparation_stream(seed))
    tau = float(pf["correlation_time_s"])
    f = force_mN * (1.0 + passive_fluctuation(t, float(pf.get("rel_sd", 0.0)), tau, rng))
    return f + passive_fluctuation(t, float(pf.get("abs_sd_mN", 0.0)), tau, rng)


def true_table_4_1_parameters(animal_id: str, settings: Mapping[str, Any]) -> HillParameters:
    """The generating muscle of a Table 4.1 animal: the printed row, with the passive curve (k1, k2) of
    ``muscle.passive_population`` (generator 1.4, issue 13): ``model: deconvolved`` = the printed curves with the
    read-out scatter ``readout_sd_ln`` removed (:mod:`insectmodel.virtual_lab.passive_population`; the printed
    k1, k2 are four-point estimates); ``model: printed`` (or no entry) = as printed (generator <= 1.3)."""
    hill = HillParameters.from_table_4_1(animal_id)
    pp = (settings.get("muscle") or {}).get("passive_population") or {"model": "printed"}
    model = pp.get("model", "printed")
    if model == "printed":
        return hill
    if model != "deconvolved":
        raise ValueError(f"virtual lab settings muscle.passive_population.model must be printed or deconvolved, "
                         f"got {model!r}")
    from .passive_population import readout_lengths_mm, table_4_1_true_passive

    true, _ = table_4_1_true_passive(readout_lengths_mm(settings), float(pp["readout_sd_ln"]))
    return replace(hill, k1=float(true.loc[animal_id, "k1"]), k2=float(true.loc[animal_id, "k2"]))


def make_animal(animal_id: str, seed: int, settings: Mapping[str, Any] | None = None,
                hill: HillParameters | None = None, overrides: Mapping[str, Any] | None = None) -> VirtualAnimal:
    """The virtual animal of ``animal_id``: Hill parameters (Table 4.1 row unless given) + seeded draws."""
    settings = settings or load_settings()
    if hill is None:
        hill = true_table_4_1_parameters(animal_id, settings)
    draws, _ = seed_streams(seed)
    return draw_animal(animal_id, hill, np.random.default_rng(draws), settings, overrides)


def default_physiological(animal_id: str) -> bool:
    """Physiological patterns for A-I as in chapter 5 (not J); for any other (user) animal: yes."""
    if animal_id in table_4_1().index:
        return animal_id in item("experiment_protocol")["physiological_animals"]["value"]
    return True


# ----------------------------------------------------------------------------------------------
# simulation pieces


def variable_grid(t_end: float, fast_windows: list[tuple[float, float]], fine: float, coarse: float) -> np.ndarray:
    """Time grid with step ``fine`` inside the windows, growing smoothly (ratio <= 1.5) to ``coarse``."""
    wins = sorted((max(0.0, a), min(t_end, b)) for a, b in fast_windows)
    ts = [0.0]
    t = 0.0
    while t < t_end - 1e-12:
        dist = min((0.0 if a - 1e-12 <= t <= b else (a - t if a > t else t - b)) for a, b in wins) if wins else np.inf
        dt = min(coarse, fine + 0.5 * dist)
        nxt = [a for a, _ in wins if a > t + 1e-12]
        if nxt and t + dt > nxt[0]:
            dt = max(nxt[0] - t, fine * 0.5)
        dt = min(dt, t_end - t)
        t = t + dt
        ts.append(t)
    return np.array(ts)


def _servo_on(t_target: np.ndarray, knots, bandwidth: float, t_end: float) -> tuple[np.ndarray, np.ndarray]:
    fine = np.arange(0.0, t_end + 2e-4, 1e-4)
    cmd = piecewise_linear(fine, *knots)
    x, v = servo_response(fine, cmd, bandwidth)
    return np.interp(t_target, fine, x), np.interp(t_target, fine, v)


def simulate_passive(plan: TrialPlan, vm: VirtualMuscle, lever: LeverSettings,
                     engine: str = "compiled", slack_reset_s: float | None = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The long passive-stretch trial on a variable grid; returns (t_out, x_true, F_true) at the sample rate.

    ``slack_reset_s``: the slack-removing stimulation removes the slack (section 3.2.4, Proske and Morgan
    1999): from ``slack_reset_s`` after its last pulse (when the twitch has relaxed) the passive element has
    no memory of the preceding shortening - the integration restarts there from the fully relaxed state at
    the held length (docs/virtual-lab.md).  ``None``: no reset (generator <= 1.2.1)."""
    T = plan.duration_s
    kt = plan.length_knots[0]
    fine = 1.0 / plan.sample_rate_hz / 16.0
    wins = [(kt[i] - 0.02, kt[i + 1] + 0.3) for i in range(len(kt) - 1) if plan.length_knots[1][i] != plan.length_knots[1][i + 1]]
    if plan.n_pulses:
        wins.append((plan.pulses[0] - 0.02, plan.pulses[-1] + 0.6))
    grid = variable_grid(T, wins, fine, 0.04)
    x_cmd, xd_cmd = _servo_on(grid, plan.length_knots, lever.length_servo_hz, T)
    af, as_ = population_activations(grid, plan.pulses, vm.animal.activation)
    if slack_reset_s is None or not plan.n_pulses:
        lane = Lane(af, as_, x_cmd, xd_cmd, fatigue=1.0)
        force = simulate(vm, lever, grid, [lane], resting_state(vm, np.zeros(1)), engine).force[0]
    else:
        t_reset = float(plan.pulses[-1]) + float(slack_reset_s)
        k = int(np.searchsorted(grid, t_reset))
        if k >= grid.size or abs(xd_cmd[k]) > 1e-9:
            raise ValueError(f"passive trial: the slack reset at {t_reset:.2f} s is not inside a length hold")
        f1 = simulate(vm, lever, grid[:k + 1], [Lane(af[:k + 1], as_[:k + 1], x_cmd[:k + 1], xd_cmd[:k + 1])],
                      resting_state(vm, np.zeros(1)), engine).force[0]
        f2 = simulate(vm, lever, grid[k:], [Lane(af[k:], as_[k:], x_cmd[k:], xd_cmd[k:])],
                      resting_state(vm, x_cmd[k:k + 1]), engine).force[0]
        force = np.concatenate([f1[:-1], f2])
    n_out = int(round(T * plan.sample_rate_hz)) + 1
    t_out = np.arange(n_out) / plan.sample_rate_hz
    x_out, _ = _servo_on(t_out, plan.length_knots, lever.length_servo_hz, T)
    f_out = np.interp(t_out, grid, force)
    return t_out, x_out, f_out


def precondition(vm: VirtualMuscle, lever: LeverSettings, offsets: np.ndarray, speed: float, hold: float,
                 engine: str = "compiled"):
    """State of muscles moved from rest length to ``offsets`` at ``speed`` and held ``hold`` s (passive)."""
    offsets = np.asarray(offsets, float)
    t_ramp = float(np.max(np.abs(offsets))) / speed
    T = t_ramp + hold
    grid = variable_grid(T, [(0.0, t_ramp + 0.3)], 5e-4, 0.05)
    lanes = []
    for off in offsets:
        knots = ((0.0, abs(off) / speed), (0.0, off))
        x, xd = _servo_on(grid, knots, lever.length_servo_hz, T)
        z = np.zeros_like(grid)
        lanes.append(Lane(z, z, x, xd))
    res = simulate(vm, lever, grid, lanes, resting_state(vm, np.zeros(offsets.size)), engine)
    return res.final


def fatigue_factors(plans: list[TrialPlan], session_fatigue: float) -> dict[str, float]:
    """Active-force factor per trial: declines linearly with the stimulus pulses delivered so far."""
    counts = np.array([p.n_pulses for p in plans], float)
    total = counts.sum()
    before = np.cumsum(counts) - counts
    mid = (before + 0.5 * counts) / total if total > 0 else np.zeros_like(counts)
    return {p.trial_id: float(1.0 - session_fatigue * m) for p, m in zip(plans, mid)}


def simulate_batch(plans: list[TrialPlan], vm: VirtualMuscle, lever: LeverSettings, settings: Mapping[str, Any],
                   fatigue: Mapping[str, float], substeps: int, engine: str = "compiled") -> dict[str, SimulatedTrial]:
    """Trials with one sample rate, integrated together in lock-step on a common grid."""
    if not plans:
        return {}
    fs = plans[0].sample_rate_hz
    if any(p.sample_rate_hz != fs for p in plans):
        raise ValueError("simulate_batch: all trials of a batch need the same sample rate")
    dt = 1.0 / (fs * substeps)
    T = max(p.duration_s for p in plans)
    n = int(round(T / dt)) + 1
    t = np.arange(n) * dt
    ss = settings["session"]
    lanes, x0 = [], np.zeros(len(plans))
    for i, p in enumerate(plans):
        af, as_ = population_activations(t, p.pulses, vm.animal.activation)
        off = p.precondition_offset_mm
        xc = np.full(n, off)
        lane = Lane(af, as_, xc, np.zeros(n), fatigue=fatigue[p.trial_id], mode=p.lever_mode)
        if p.lever_mode == "release":
            lane.t_release, lane.t_clamp_end = p.release_time_s, p.clamp_end_s
            lane.counter_force_mN = p.counter_force_mN
            lane.t_return, lane.return_speed = p.return_start_s, float(ss["quick_release"]["return_speed_mm_s"])
            lane.x_max = lever.excursion_limit_mm
        elif p.lever_mode == "isotonic":
            lane.counter_force_mN = p.counter_force_mN
            lane.x_max = 0.0
        lanes.append(lane)
        x0[i] = off
    state = resting_state(vm, x0)
    iso = np.array([p.lever_mode == "isotonic" for p in plans])
    if iso.any():
        st_iso = resting_state(vm, np.zeros(int(iso.sum())),
                               force_extra=np.array([p.counter_force_mN for p in plans if p.lever_mode == "isotonic"]),
                               stop_stiffness=lever.stop_stiffness_mN_per_mm)
        for name in ("l_ce", "x"):
            getattr(state, name)[iso] = getattr(st_iso, name)
    pre = np.array([p.precondition_offset_mm != 0.0 for p in plans])
    if pre.any():
        speed = float(min(item("experiment_protocol")["passive_ramp_speed_mm_s"]["range"]))
        st = precondition(vm, lever, x0[pre], speed, float(ss["precondition_hold_s"]), engine)
        for name in ("l_ce", "x", "q"):
            getattr(state, name)[pre] = getattr(st, name)
    res = simulate(vm, lever, t, lanes, state, engine)
    out = {}
    for i, p in enumerate(plans):
        m = int(round(p.duration_s * fs)) + 1
        idx = np.arange(m) * substeps
        out[p.trial_id] = SimulatedTrial(p, idx * dt, res.x[i, idx], res.force[i, idx])
    return out


# ----------------------------------------------------------------------------------------------
# the whole session


def simulate_session(va: VirtualAnimal, seed: int, noise: bool = True, settings: Mapping[str, Any] | None = None,
                     physiological: bool | None = None, trial_filter: Iterable[str] | None = None,
                     substeps: Mapping[str, int] | None = None,
                     engine: str = "compiled") -> tuple[list[TrialPlan], dict[str, SimulatedTrial]]:
    """Simulate and record the session; ``trial_filter`` = protocols to keep (all if None); ``engine``:
    the integrator (:func:`insectmodel.virtual_lab.engine.simulate`)."""
    settings = settings or load_settings()
    if physiological is None:
        physiological = default_physiological(va.animal_id)
    patterns = all_patterns(settings["patterns"])
    plans = build_session(settings, physiological, patterns)
    keep = set(trial_filter) if trial_filter is not None else None
    vm = VirtualMuscle(va)
    lever = LeverSettings.from_settings(settings)
    sensors = SensorSettings.from_settings(settings)
    fat = fatigue_factors(plans, va.session_fatigue)
    sub = {"contraction": 1, "quick_release": 1, **dict(settings["session"].get("integration_substeps", {})),
           **dict(substeps or {})}
    _, noise_seq = seed_streams(seed)
    trial_seqs = noise_seq.spawn(len(plans))

    def rng_for(p: TrialPlan):
        return np.random.default_rng(trial_seqs[p.order - 1]) if noise else None

    wanted = [p for p in plans if keep is None or p.protocol in keep]
    qr = [p for p in wanted if p.protocol == "quick_release"]
    qr_freqs = {p.stim_frequency_hz for p in qr}
    ref = [p for p in plans if p.protocol == "isometric_train" and p.stim_frequency_hz in qr_freqs]
    sims: dict[str, SimulatedTrial] = {}
    for p in wanted:
        if p.protocol == "passive_stretch":
            t, x, f = simulate_passive(p, vm, lever, engine, settings["session"]["passive"].get("slack_reset_s"))
            # slow fluctuation of the passive tension (a property of the preparation, so also in the
            # noise-free recording): scatter of the quasi-steady read-outs (docs/virtual-lab.md)
            f = fluctuating_passive_force(t, f, settings["muscle"]["passive_fluctuation"], seed)
            sims[p.trial_id] = SimulatedTrial(p, t, x, f)
    batch1 = [p for p in plans if p.protocol not in ("passive_stretch", "quick_release")
              and (p in wanted or p in ref)]
    sims.update(simulate_batch(batch1, vm, lever, settings, fat, int(sub["contraction"]), engine))
    for s in sims.values():
        s.recorded = record(s.t, s.length_mm, s.force_mN, s.plan.pulses, s.plan.stim_pulse_width_ms * 1e-3,
                            sensors, rng_for(s.plan))
    # the experimenter sets each quick release's counter-force from the isometric trial at that frequency
    if qr:
        qs = settings["session"]["quick_release"]
        for p in qr:
            r = next(s for s in sims.values() if s.plan.protocol == "isometric_train"
                     and s.plan.stim_frequency_hz == p.stim_frequency_hz)
            t_read = r.plan.stim_onset_s + float(qs["release_after_onset_s"])
            w = (r.recorded["time_s"] >= t_read - 0.01) & (r.recorded["time_s"] < t_read)
            p.counter_force_mN = round(float(p.counter_force_rel * np.mean(r.recorded["force_mN"][w])), 2)
        qsims = simulate_batch(qr, vm, lever, settings, fat, int(sub["quick_release"]), engine)
        for s in qsims.values():
            s.recorded = record(s.t, s.length_mm, s.force_mN, s.plan.pulses, s.plan.stim_pulse_width_ms * 1e-3,
                                sensors, rng_for(s.plan))
        sims.update(qsims)
    sims = {k: v for k, v in sims.items() if v.plan in wanted}
    return wanted, sims


def recording_date(seed: int) -> str:
    return (_dt.date(2009, 3, 2) + _dt.timedelta(days=int(seed) % 240)).isoformat()


def write_animal_folder(va: VirtualAnimal, seed: int, out_dir: str | Path, plans: list[TrialPlan],
                        sims: Mapping[str, SimulatedTrial], settings: Mapping[str, Any], noise: bool,
                        compresslevel: int = 9) -> Path:
    out = Path(out_dir)
    (out / "traces").mkdir(parents=True, exist_ok=True)
    gen = settings["generator"]
    meta = {
        "animal_id": va.animal_id,
        "species": SPECIES,
        "leg": LEG,
        "muscle": "extensor tibiae",
        "date": recording_date(seed),
        "experimenter": "virtual lab",
        "rest_length_mm": float(va.rest_length_mm),
        "source": {"kind": "synthetic", "generator": str(gen.get("name", GENERATOR_NAME)),
                   "version": str(gen["version"]), "seed": int(seed)},
        "notes": ("Synthetic recording of the thesis's session (section 3.2.4) made by the virtual lab; "
                  + ("with sensor noise and drift." if noise else "noise-free (ideal) recording: no sensor noise, offsets or drift.")),
    }
    rawdata.write_metadata(meta, out / "metadata.yaml")
    rows = [p.sheet_row() for p in sorted(plans, key=lambda p: p.order) if p.trial_id in sims]
    rawdata.write_trials(pd.DataFrame(rows), out / "trials.csv")
    for p in plans:
        if p.trial_id not in sims:
            continue
        r = sims[p.trial_id].recorded
        tr = rawdata.Trace(r["time_s"], r["length_mm"], r["force_mN"], r["stim_V"])
        rawdata.write_trace(tr, out / "traces" / f"{p.trial_id}.csv.gz", DECIMALS, compresslevel=compresslevel)
    names = sorted({p.stim_pattern for p in plans if p.stim_pattern and p.trial_id in sims})
    if names:
        pats = all_patterns(settings["patterns"])
        for name in names:
            rawdata.write_pattern(pats[name], out / "patterns" / f"{name}.csv")
    return out


def _as_animal(params, seed: int, settings, animal_id: str | None) -> VirtualAnimal:
    if isinstance(params, VirtualAnimal):
        return params
    if isinstance(params, HillParameters):
        return make_animal(animal_id or "X", seed, settings, hill=params)
    if isinstance(params, Mapping):
        hill = HillParameters.from_dict(params["hill"] if "hill" in params else params, source="params")
        return make_animal(animal_id or str(params.get("animal_id", "X")), seed, settings, hill=hill,
                           overrides=params.get("virtual_muscle") if "hill" in params else None)
    if isinstance(params, str):
        return make_animal(params, seed, settings)
    raise TypeError(f"generate_animal: params must be a VirtualAnimal, HillParameters, mapping or animal id, got {type(params)}")


def generate_animal(params, seed: int, out_dir: str | Path, noise: bool = True,
                    settings: Mapping[str, Any] | None = None, animal_id: str | None = None,
                    physiological: bool | None = None, protocols: Iterable[str] | None = None,
                    substeps: Mapping[str, int] | None = None, ddf_dir: str | Path | None = None,
                    lever: Mapping[str, Any] | None = None, engine: str = "compiled",
                    compresslevel: int = 9) -> VirtualAnimal:
    """Simulate one animal's session and write ``out_dir`` (its folder name should be the animal id).

    ``params``: a :class:`VirtualAnimal`, :class:`HillParameters` (+ draws from ``seed``), a mapping
    (``hill:`` and optional ``virtual_muscle:``) or a Table 4.1 animal id.  Returns the animal's
    input values (write them with :func:`ground_truth`).

    ``ddf_dir``: also write the same recordings as Aurora DMC files there, one per trial, with no
    trial sheet (:mod:`insectmodel.virtual_lab.dmc`), in the lever frame ``lever``
    (``rest_position_mm``, ``invert_position``, ``gear_ratio``; default a zeroed, upright 1:1 lever).
    ``compresslevel``: gzip level of the trace files (9 for recordings; the workflow's noise-free
    regenerations use 1: the same decompressed bytes at a fraction of the CPU, issue 16).
    """
    settings = settings or load_settings()
    out_dir = Path(out_dir)
    va = _as_animal(params, seed, settings, animal_id or out_dir.name)
    if va.animal_id != out_dir.name:
        raise ValueError(f"generate_animal: the folder name {out_dir.name!r} must equal the animal id {va.animal_id!r}")
    plans, sims = simulate_session(va, seed, noise, settings, physiological, protocols, substeps, engine)
    write_animal_folder(va, seed, out_dir, plans, sims, settings, noise, compresslevel)
    if ddf_dir is not None:
        from .dmc import write_session_ddf

        write_session_ddf([p for p in plans if p.trial_id in sims], out_dir, ddf_dir,
                          lever or {"rest_position_mm": 0.0})
    return va


def ground_truth(va: VirtualAnimal, seed: int, settings: Mapping[str, Any]) -> dict[str, Any]:
    """The input-values ground truth of one animal (the ideal fit is computed by the fits stage)."""
    gen = settings["generator"]
    return {
        "animal_id": va.animal_id,
        "generator": {"name": str(gen.get("name", GENERATOR_NAME)), "version": str(gen["version"]), "seed": int(seed)},
        "input": va.to_dict(),
        "ideal_fit": {
            "how": ("not stored here: the fits stage runs the thesis's procedures on a noise-free regeneration "
                    "(insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares recovered "
                    "parameters with those values"),
        },
    }


def write_ground_truth(va: VirtualAnimal, seed: int, settings: Mapping[str, Any], path: str | Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(ground_truth(va, seed, settings), sort_keys=False), encoding="utf-8")
