"""Standard twitch / tetanus timing on an isometric force trace.

Definitions (all times in s on the trace's time base, forces in mN):

* stimulus time: the first stimulus pulse (rising edge of the stimulation channel, or given);
  force at stimulus: force linearly interpolated at that time.
* baseline: mean force over ``baseline_window_s`` before the stimulus (default: every sample
  before it). Amplitude ``A = peak force - baseline``; a set point at fraction ``p`` is the force
  ``baseline + p * A``.
* peak: the largest force after the stimulus (up to ``end_s``); its sample time is the peak time;
  time to peak = peak time - stimulus time.
* rising set points (default 10 %, 90 %): the last upward crossing of the level before the peak,
  linearly interpolated between the two samples that bracket it (robust to baseline noise that
  crosses a low level early). rise time = t(90 %) - t(10 %) for the first and last rising level.
* relaxation set points (default 90 %, 50 %, 10 %): the first downward crossing of the level
  after the peak, linearly interpolated. Half-relaxation time = t(relax 50 %) - peak time.
  A level the trace does not fall below before its end (or ``end_s``) gives NaN.

Errors (:class:`TimingError`, naming the trace): no stimulus, no samples before the stimulus
for the baseline, or a force that never rises above the baseline by more than
``min_rise_mN`` (default: 5 baseline standard deviations, at least 1e-9 mN).

workloopR-compatible mode (:func:`workloopr_timing`, ``isometric_timing()`` of the R package
workloopR 1.1.4, for labs that compare with it), on samples, without interpolation:

* stimulus sample: the first sample of the stimulation channel's maximum (``which.max(Stim)``);
  here the first sample above the TTL threshold; its force is the baseline (``force_stim``);
* peak: the first sample of the largest force of the whole trace (``which.max(Force)``);
* rising set point at ``p``: the first sample of the trace whose force is *above*
  ``force_stim + p * (peak - force_stim)``;
* relaxation set point at ``p``: the *last* sample of the trace whose force is above that level
  (the sample just before the force falls to it). workloopR reports no relaxation for tetanus
  trials; this mode computes it for both.

Times are on the trace's time base (sample / rate). workloopR's ``Time`` column starts at one
sample interval (sample ``i`` at ``(i + 1) / rate``), so its absolute times are this mode's plus
``1 / rate``; intervals (time to peak, rise and relaxation times) are the same.

:func:`animal_kinetics` makes the per-animal table (both modes, every isometric twitch and train
at rest length) that the workflow writes as ``results/kinetics/<animal>/kinetics.tsv``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Sequence

import numpy as np

from insectmodel.rawdata import STIM_THRESHOLD_V, Trace


class TimingError(ValueError):
    """Twitch/tetanus timing cannot be measured on this trace."""


@dataclass
class ContractionTiming:
    stim_time_s: float
    stim_force_mN: float
    baseline_mN: float
    peak_time_s: float
    peak_force_mN: float
    amplitude_mN: float
    time_to_peak_s: float
    rise_s: dict[float, float] = field(default_factory=dict)  # level -> time of rising set point
    relax_s: dict[float, float] = field(default_factory=dict)  # level -> time of relaxation set point
    rise_time_s: float = math.nan
    half_relaxation_time_s: float = math.nan

    def as_row(self) -> dict[str, float]:
        """Flat mapping for tables: rise_10pct_s, relax_50pct_s, ..."""
        d = {k: v for k, v in asdict(self).items() if not isinstance(v, dict)}
        for lvl, t in sorted(self.rise_s.items()):
            d[f"rise_{_pct(lvl)}pct_s"] = t
        for lvl, t in sorted(self.relax_s.items(), reverse=True):
            d[f"relax_{_pct(lvl)}pct_s"] = t
        return d


def _pct(level: float) -> str:
    return f"{level * 100:g}"


def _crossing(t: np.ndarray, f: np.ndarray, i: int, level: float) -> float:
    """Time where the segment (i-1, i) crosses ``level`` (linear interpolation)."""
    f0, f1 = f[i - 1], f[i]
    if f1 == f0:
        return float(t[i])
    return float(t[i - 1] + (level - f0) * (t[i] - t[i - 1]) / (f1 - f0))


def contraction_timing(time_s: np.ndarray, force_mN: np.ndarray, stim_time_s: float, *,
                       rise_levels: Sequence[float] = (0.1, 0.9),
                       relax_levels: Sequence[float] = (0.9, 0.5, 0.1),
                       baseline_window_s: float | None = None, end_s: float | None = None,
                       min_rise_mN: float | None = None, name: str = "trace") -> ContractionTiming:
    """Timing of one contraction in arrays ``time_s``/``force_mN`` stimulated at ``stim_time_s``."""
    t = np.asarray(time_s, dtype=float)
    f = np.asarray(force_mN, dtype=float)
    if t.shape != f.shape or t.ndim != 1:
        raise TimingError(f"{name}: time and force must be 1-D arrays of one length")
    for lvl in (*rise_levels, *relax_levels):
        if not 0.0 < lvl < 1.0:
            raise TimingError(f"{name}: set-point levels must lie strictly between 0 and 1, got {lvl}")
    if not (math.isfinite(stim_time_s) and t[0] <= stim_time_s <= t[-1]):
        raise TimingError(f"{name}: stimulus time {stim_time_s} s lies outside the trace "
                          f"({t[0]:g} .. {t[-1]:g} s)")
    before = t < stim_time_s
    if baseline_window_s is not None:
        before &= t >= stim_time_s - baseline_window_s
    if not before.any():
        raise TimingError(f"{name}: no samples before the stimulus at {stim_time_s:g} s for the baseline")
    baseline = float(np.mean(f[before]))
    noise = float(np.std(f[before]))
    after = t >= stim_time_s
    if end_s is not None:
        after &= t <= end_s
    idx = np.flatnonzero(after)
    if idx.size == 0:
        raise TimingError(f"{name}: no samples between the stimulus and end_s={end_s}")
    i0 = int(idx[0])
    i_end = int(idx[-1])
    seg = f[i0:i_end + 1]
    ip = i0 + int(np.argmax(seg))
    peak = float(f[ip])
    amp = peak - baseline
    threshold = min_rise_mN if min_rise_mN is not None else max(5.0 * noise, 1e-9)
    if not amp > threshold:
        raise TimingError(f"{name}: force never rises after the stimulus at {stim_time_s:g} s (peak "
                          f"{peak:.6g} mN vs baseline {baseline:.6g} mN; needs a rise > {threshold:.3g} mN)")
    stim_force = float(np.interp(stim_time_s, t, f))

    rise: dict[float, float] = {}
    for lvl in rise_levels:
        level = baseline + lvl * amp
        # the baseline samples average below `level`, so some sample before the peak lies below it
        below = np.flatnonzero(f[:ip + 1] < level)
        j = int(below[-1]) + 1  # first sample at/above the level after the last one below it
        rise[lvl] = _crossing(t, f, j, level)
    relax: dict[float, float] = {}
    for lvl in relax_levels:
        level = baseline + lvl * amp
        under = np.flatnonzero(f[ip:i_end + 1] <= level)
        if under.size == 0:
            relax[lvl] = math.nan
            continue
        j = ip + int(under[0])
        relax[lvl] = _crossing(t, f, j, level)
    rise_time = rise[max(rise_levels)] - rise[min(rise_levels)] if len(rise_levels) >= 2 else math.nan
    half = relax.get(0.5, math.nan)
    return ContractionTiming(
        stim_time_s=float(stim_time_s), stim_force_mN=stim_force, baseline_mN=baseline,
        peak_time_s=float(t[ip]), peak_force_mN=peak, amplitude_mN=amp,
        time_to_peak_s=float(t[ip] - stim_time_s), rise_s=rise, relax_s=relax, rise_time_s=rise_time,
        half_relaxation_time_s=half - float(t[ip]) if math.isfinite(half) else math.nan)


def trace_timing(trace: Trace, *, stim_time_s: float | None = None, threshold_V: float = STIM_THRESHOLD_V,
                 **kwargs) -> ContractionTiming:
    """:func:`contraction_timing` on a :class:`~insectmodel.rawdata.Trace` (twitch or tetanus).

    The stimulus time is the first rising edge of the trace's stimulation channel unless
    ``stim_time_s`` is given (e.g. from the trial sheet).
    """
    name = trace.source or "trace"
    if stim_time_s is None:
        pulses = trace.stim_pulse_times(threshold_V)
        if pulses.size == 0:
            raise TimingError(f"{name}: no stimulus in the trace (stimulation channel never exceeds "
                              f"{threshold_V:g} V)")
        stim_time_s = float(pulses[0])
    return contraction_timing(trace.time_s, trace.force_mN, stim_time_s, name=name, **kwargs)


# ----------------------------------------------------------------------------------------------
# workloopR-compatible mode


def workloopr_timing(trace: Trace, *, rise_levels: Sequence[float] = (0.1, 0.9),
                     relax_levels: Sequence[float] = (0.9, 0.5, 0.1),
                     threshold_V: float = STIM_THRESHOLD_V) -> ContractionTiming:
    """Twitch/tetanus timing with workloopR's ``isometric_timing()`` definitions (module docstring)."""
    name = trace.source or "trace"
    for lvl in (*rise_levels, *relax_levels):
        if not 0.0 < lvl < 1.0:
            raise TimingError(f"{name}: set-point levels must lie strictly between 0 and 1, got {lvl}")
    t = np.asarray(trace.time_s, float)
    f = np.asarray(trace.force_mN, float)
    on = np.flatnonzero(np.asarray(trace.stim_V, float) > threshold_V)
    if on.size == 0:
        raise TimingError(f"{name}: no stimulus in the trace (stimulation channel never exceeds {threshold_V:g} V)")
    i_stim = int(on[0])
    i_peak = int(np.argmax(f))
    f_stim, peak = float(f[i_stim]), float(f[i_peak])
    amp = peak - f_stim
    if not amp > 0:
        raise TimingError(f"{name}: the largest force ({peak:.6g} mN) is not above the force at the stimulus "
                          f"sample ({f_stim:.6g} mN)")

    def level_time(lvl: float, last: bool) -> float:
        above = np.flatnonzero(f > f_stim + lvl * amp)
        return float(t[above[-1] if last else above[0]])

    rise = {lvl: level_time(lvl, last=False) for lvl in rise_levels}
    relax = {lvl: level_time(lvl, last=True) for lvl in relax_levels}
    rise_time = rise[max(rise_levels)] - rise[min(rise_levels)] if len(rise_levels) >= 2 else math.nan
    half = relax.get(0.5, math.nan)
    return ContractionTiming(
        stim_time_s=float(t[i_stim]), stim_force_mN=f_stim, baseline_mN=f_stim, peak_time_s=float(t[i_peak]),
        peak_force_mN=peak, amplitude_mN=amp, time_to_peak_s=float(t[i_peak] - t[i_stim]), rise_s=rise,
        relax_s=relax, rise_time_s=rise_time,
        half_relaxation_time_s=half - float(t[i_peak]) if math.isfinite(half) else math.nan)


# ----------------------------------------------------------------------------------------------
# per-animal table

KINETICS_PROTOCOLS = ("isometric_twitch", "isometric_train")
KINETICS_METHODS = ("interpolated", "workloopR")
KINETICS_COLUMNS = (
    "animal", "trial_id", "order", "protocol", "stim_frequency_hz", "method", "stim_time_s", "stim_force_mN",
    "baseline_mN", "peak_time_s", "peak_force_mN", "amplitude_mN", "time_to_peak_s", "rise_10pct_s",
    "rise_90pct_s", "rise_time_s", "relax_90pct_s", "relax_50pct_s", "relax_10pct_s", "half_relaxation_time_s",
    "note",
)


def animal_kinetics(folder, rejected_trials: Sequence[str] = ()) -> "pd.DataFrame":
    """Twitch and tetanus kinetics of one animal folder: one row per isometric twitch/train trial and method.

    ``interpolated``: :func:`trace_timing` with the trial sheet's stimulus onset (baseline = mean
    force before it, set points interpolated); ``workloopR``: :func:`workloopr_timing`. Trials
    rejected by validation, or whose timing cannot be measured, keep a row with the reason in
    ``note``.
    """
    import pandas as pd

    from insectmodel.rawdata import RawDataError, read_animal

    animal = read_animal(folder)
    rows = []
    trials = animal.trials[animal.trials["protocol"].isin(KINETICS_PROTOCOLS)].sort_values("order")
    for _, row in trials.iterrows():
        base = {"animal": animal.animal_id, "trial_id": row["trial_id"], "order": int(row["order"]),
                "protocol": row["protocol"], "stim_frequency_hz": row["stim_frequency_hz"]}
        if row["trial_id"] in set(rejected_trials):
            for m in KINETICS_METHODS:
                rows.append({**base, "method": m, "note": "trial rejected by validation"})
            continue
        try:
            tr = animal.trace(row["trial_id"])
        except RawDataError as exc:
            for m in KINETICS_METHODS:
                rows.append({**base, "method": m, "note": f"trace not read: {exc}"})
            continue
        for m in KINETICS_METHODS:
            try:
                if m == "interpolated":
                    r = trace_timing(tr, stim_time_s=float(row["stim_onset_s"]))
                else:
                    r = workloopr_timing(tr)
            except TimingError as exc:
                rows.append({**base, "method": m, "note": str(exc)})
                continue
            rows.append({**base, "method": m, **r.as_row(), "note": ""})
    df = pd.DataFrame(rows, columns=list(KINETICS_COLUMNS))
    return df.sort_values(["order", "method"], kind="mergesort").reset_index(drop=True)


def write_kinetics(table: "pd.DataFrame", path) -> None:
    from pathlib import Path

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(path, sep="\t", index=False, float_format="%.6g", lineterminator="\n")
