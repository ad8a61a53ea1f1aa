"""Measure the size of each phenomenon of the virtual muscle in an animal folder's raw traces.

Used by the tests (each phenomenon present at its documented size) and by
``insectmodel virtual-lab --measure raw_data/H`` for docs/virtual-lab.md.  Reads only the animal folder.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from insectmodel import rawdata


def _mean(tr: rawdata.Trace, t0: float, t1: float, col: str = "force_mN") -> float:
    m = (tr.time_s >= t0) & (tr.time_s < t1)
    return float(np.mean(getattr(tr, col)[m]))


def passive_dynamics(animal: rawdata.Animal) -> pd.DataFrame:
    """Per stretch of the passive protocol: peak force, force 2 s and 10 s later, read-out force, peak/read-out,
    and the relative decline from 2 s to 10 s after the ramp (slow relaxation, measured within 8 s so that the
    slow passive-tension fluctuation, correlation time 30 s, hardly enters)."""
    row = animal.trials_of("passive_stretch").iloc[0]
    tr = animal.trace(row["trial_id"])
    reads = [float(x.strip().rstrip(" s")) for x in str(row["notes"]).split("read-outs at")[1].split(",")]
    v = np.gradient(tr.length_mm, tr.time_s)
    moving = np.abs(np.convolve(v, np.ones(5) / 5, mode="same")) > 0.2
    ends = np.flatnonzero(moving[:-1] & ~moving[1:]) + 1  # ramp ends
    out = []
    for k, r in enumerate(reads[1:], start=1):
        e = ends[ends < np.searchsorted(tr.time_s, r)]
        te = float(tr.time_s[e[-1]])
        w = (tr.time_s >= te - 0.5) & (tr.time_s < te + 2.0)
        peak = float(np.max(tr.force_mN[w]))
        f2 = _mean(tr, te + 1.9, te + 2.1)
        f10 = _mean(tr, te + 9.9, te + 10.1)
        fr = _mean(tr, r - 0.1, r + 0.1)
        out.append({"step": k, "ramp_end_s": te, "peak_mN": peak, "after_2s_mN": f2, "after_10s_mN": f10,
                    "readout_mN": fr, "peak_over_readout": peak / fr, "relaxed_in_10s": (peak - f10) / (peak - fr),
                    "decline_2_to_10s": (f2 - f10) / f2})
    return pd.DataFrame(out)


def isometric_trains(animal: rawdata.Animal) -> pd.DataFrame:
    """Creep during the 1-s trains and the relaxation tail 0.5 s after the last pulse."""
    out = []
    for _, row in animal.trials_of("isometric_train").iterrows():
        tr = animal.trace(row["trial_id"])
        on, d = float(row["stim_onset_s"]), float(row["stim_duration_s"])
        last = on + d - 1.0 / float(row["stim_frequency_hz"])
        base = _mean(tr, on - 0.1, on - 0.005)
        # 50-ms windows: whole stimulus periods at 40/60/80/100 Hz, so the ripple averages out
        f05 = _mean(tr, on + 0.45, on + 0.5)
        f_end = _mean(tr, on + d - 0.05, on + d)
        peak = float(np.max(tr.force_mN))
        tail = _mean(tr, last + 0.49, last + 0.51)
        out.append({"trial_id": row["trial_id"], "frequency_hz": float(row["stim_frequency_hz"]), "peak_mN": peak,
                    "creep_last_half": (f_end - f05) / (f_end - base),
                    "tail_at_0_5s": (tail - base) / (peak - base)})
    return pd.DataFrame(out)


def twitch_summation(animal: rawdata.Animal) -> pd.DataFrame:
    """Train force vs the linear superposition of single twitches (mean = frequency x twitch area)."""
    tw = animal.trials_of("isometric_twitch").iloc[0]
    tr = animal.trace(tw["trial_id"])
    on = float(tw["stim_onset_s"])
    base = _mean(tr, on - 0.1, on - 0.005)
    m = tr.time_s >= on
    area = float(np.trapezoid(tr.force_mN[m] - base, tr.time_s[m]))
    peak = float(np.max(tr.force_mN[m]) - base)
    out = []
    for _, row in animal.trials_of("isometric_train").iterrows():
        t2 = animal.trace(row["trial_id"])
        on2, d = float(row["stim_onset_s"]), float(row["stim_duration_s"])
        b2 = _mean(t2, on2 - 0.1, on2 - 0.005)
        f = float(row["stim_frequency_hz"])
        plateau = _mean(t2, on2 + d - 0.2, on2 + d) - b2
        out.append({"frequency_hz": f, "twitch_peak_mN": peak, "linear_prediction_mN": f * area,
                    "plateau_mN": plateau, "ratio": plateau / (f * area)})
    return pd.DataFrame(out)


def quick_releases(animal: rawdata.Animal) -> pd.DataFrame:
    """F1, F2, the rapid length step, the oscillation and the slow shortening velocity of each release."""
    out = []
    for _, row in animal.trials_of("quick_release").iterrows():
        tr = animal.trace(row["trial_id"])
        t_rel = float(row["release_time_s"])
        f1 = _mean(tr, t_rel - 0.005, t_rel)
        f2 = _mean(tr, t_rel + 0.02, t_rel + 0.04)
        l0 = _mean(tr, t_rel - 0.005, t_rel, "length_mm")
        # slow phase: straight line over 15-40 ms, extrapolated back to the release
        m = (tr.time_s >= t_rel + 0.015) & (tr.time_s < t_rel + 0.04)
        slope, icpt = np.polyfit(tr.time_s[m] - t_rel, tr.length_mm[m], 1)
        step = float(icpt - l0)
        w = (tr.time_s >= t_rel) & (tr.time_s < t_rel + 0.015)
        resid = tr.length_mm[w] - (icpt + slope * (tr.time_s[w] - t_rel))
        first = (tr.time_s >= t_rel) & (tr.time_s < t_rel + 0.002)
        out.append({"trial_id": row["trial_id"], "frequency_hz": float(row["stim_frequency_hz"]),
                    "rel": float(row["counter_force_rel"]), "F1_mN": f1, "F2_mN": f2, "F2_over_F1": f2 / f1,
                    "step_mm": step, "length_change_first_2ms_mm": float(np.min(tr.length_mm[first]) - l0)
                    if step < 0 else float(np.max(tr.length_mm[first]) - l0),
                    "oscillation_pp_mm": float(np.ptp(resid[int(0.002 * tr.sample_rate_hz):])),
                    "slow_velocity_mm_s": float(-slope)})
    return pd.DataFrame(out)


def isotonic_overshoot(animal: rawdata.Animal) -> pd.DataFrame:
    """Physiological isotonic trials: maximal shortening and the overshoot of the return beyond rest length."""
    out = []
    for _, row in animal.trials_of("physiological_isotonic").iterrows():
        tr = animal.trace(row["trial_id"])
        on = float(row["stim_onset_s"])
        base = _mean(tr, on - 0.2, on - 0.005, "length_mm")
        x = tr.length_mm - base
        i_min = int(np.argmin(x))
        after = x[i_min:]
        out.append({"trial_id": row["trial_id"], "pattern": row["stim_pattern"], "shortening_mm": float(-x[i_min]),
                    "overshoot_mm": float(np.max(after))})
    return pd.DataFrame(out)


def fatigue(animal: rawdata.Animal) -> pd.DataFrame:
    """Isometric force before each quick release vs the isometric train of the same frequency earlier."""
    trains = animal.trials_of("isometric_train")
    out = []
    for _, row in animal.trials_of("quick_release").iterrows():
        f = float(row["stim_frequency_hz"])
        ref = trains[trains["stim_frequency_hz"] == f].iloc[0]
        dt = float(row["release_time_s"]) - float(row["stim_onset_s"])
        a = _mean(animal.trace(row["trial_id"]), float(row["release_time_s"]) - 0.01, float(row["release_time_s"]))
        r = _mean(animal.trace(ref["trial_id"]), float(ref["stim_onset_s"]) + dt - 0.01, float(ref["stim_onset_s"]) + dt)
        out.append({"trial_id": row["trial_id"], "order": int(row["order"]), "frequency_hz": f, "ratio": a / r})
    return pd.DataFrame(out)


def sensor_noise(animal: rawdata.Animal) -> dict[str, float]:
    """Noise of force and length in the 0.2 s before each isometric train (line removed), median over trials."""
    fs, ls = [], []
    for _, row in animal.trials_of("isometric_train").iterrows():
        tr = animal.trace(row["trial_id"])
        on = float(row["stim_onset_s"])
        m = (tr.time_s >= on - 0.25) & (tr.time_s < on - 0.005)
        for col, acc in (("force_mN", fs), ("length_mm", ls)):
            y = getattr(tr, col)[m]
            p = np.polyfit(tr.time_s[m], y, 1)
            acc.append(float(np.std(y - np.polyval(p, tr.time_s[m]))))
    return {"force_noise_mN": float(np.median(fs)), "length_noise_mm": float(np.median(ls))}


def summary(folder: str | Path) -> dict[str, pd.DataFrame | dict]:
    animal = rawdata.read_animal(folder)
    out = {
        "passive": passive_dynamics(animal),
        "trains": isometric_trains(animal),
        "twitch_summation": twitch_summation(animal),
        "quick_release": quick_releases(animal),
        "fatigue": fatigue(animal),
        "noise": sensor_noise(animal),
    }
    if not animal.trials_of("physiological_isotonic").empty:
        out["isotonic"] = isotonic_overshoot(animal)
    return out
