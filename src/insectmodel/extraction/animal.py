"""Extraction of one animal: every trial of the trial sheet -> the tidy points table of
:mod:`insectmodel.fitting.points`, a fatigue table and the marks for the diagnostic plots.

Uses only the traces and the trial sheet (settings the experimenter wrote down). Activation of a
fixed-frequency train = frequency / 200 Hz (thesis section 3.3.3); a twitch gets
``extraction.twitch_activation``. Trials that the validation step rejected are skipped.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.extraction.steps import ExtractionError, analyse_release, isometric_peak, passive_readouts
from insectmodel.fitting.points import normalise_points
from insectmodel.muscle.curves import activation_from_frequency
from insectmodel.rawdata import Animal, RawDataError, read_animal

MEASURE_BEFORE_RELEASE = "isometric force before the release"
MEASURE_AT_RELEASE_TIME = "isometric force at the release time"
FATIGUE_COLUMNS = ("frequency_hz", "trial_id", "order", "protocol", "measure", "force_mN", "fraction_of_max", "ok")


@dataclass
class Extraction:
    animal: str
    rest_length_mm: float
    rest_length_source: str
    points: pd.DataFrame
    fatigue: pd.DataFrame
    log: list[str] = field(default_factory=list)
    marks: dict[str, list[dict]] = field(default_factory=dict)  # step -> [{trial, trace, marks...}]

    @property
    def fatigue_flagged(self) -> bool:
        return bool(len(self.fatigue)) and not bool(self.fatigue["ok"].all())

    def summary(self) -> dict:
        return {"animal": self.animal, "rest_length_mm": self.rest_length_mm,
                "rest_length_source": self.rest_length_source,
                "n_points": int(len(self.points)), "n_used": int(self.points["used"].sum()),
                "fatigue_flagged": self.fatigue_flagged,
                "fatigue_min_fraction": float(self.fatigue["fraction_of_max"].min()) if len(self.fatigue) else math.nan}


def _f(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def rejected_trials(status_path: Path | str | None) -> set[str]:
    if status_path is None:
        return set()
    with open(status_path) as fh:
        return set(json.load(fh).get("rejected_trials", []))


def extract_animal(folder: Path | str, settings: ExtractionSettings | None = None,
                   status_path: Path | str | None = None, keep_traces: bool = True) -> Extraction:
    s = settings or ExtractionSettings()
    animal = read_animal(folder)
    rest, rest_src = animal.rest_length_or(s.default_rest_length_mm,
                                           "not measured: extraction.default_rest_length_mm")
    skip = rejected_trials(status_path)
    log = [f"animal {animal.animal_id}: rest length {rest:g} mm ({rest_src})",
           f"activation = stimulation frequency / 200 Hz; twitch activation = {s.twitch_activation:g} (assumed)"]
    if skip:
        log.append(f"trials rejected by validation, skipped: {', '.join(sorted(skip))}")
    rows: list[dict] = []
    marks: dict[str, list[dict]] = {"passive": [], "isometric": [], "force_length": [], "quick_release": []}
    trials = animal.trials.sort_values("order")

    def trace_of(row):
        return animal.trace(row["trial_id"])

    def bad(row, step, exc):
        log.append(f"{step} {row['trial_id']}: {exc}")

    # passive stretch --------------------------------------------------------------------
    for _, row in trials[trials.protocol == "passive_stretch"].iterrows():
        if row.trial_id in skip:
            continue
        try:
            tr = trace_of(row)
            pulses = tr.stim_pulse_times()
            slack = float(pulses[0]) if pulses.size else (_f(row.stim_onset_s) if row.stim_kind != "none" else None)
            if slack is not None and math.isnan(slack):
                slack = None
            reads = passive_readouts(tr, slack, s)
        except (ExtractionError, RawDataError) as exc:
            bad(row, "passive", exc)
            continue
        for r in reads:
            if "hold_start_s" not in r:
                log.append(f"passive {row.trial_id}: {r['note']}")
                continue
            rows.append(dict(curve="passive", trial_id=row.trial_id, order=row.order,
                             length_mm=rest + r["length_rel_mm"], force_mN=r.get("force_mN", math.nan),
                             used=r["used"], note=r["note"]))
        if keep_traces:
            marks["passive"].append(dict(trial=row.trial_id, trace=tr, reads=reads, slack_s=slack))

    # isometric twitch / trains at rest length -> force-activation ---------------------------
    iso_rows = []
    # the fatigue criterion compares like with like (issue 13): the isometric force just before a quick
    # release (read at the release time, e.g. 0.7 s into a train) with the isometric trains' force at the same
    # time after onset, not with their full-train peak (at 40 Hz the force 0.7 s in is ~80 % of the peak of a
    # fresh muscle); release time after onset per frequency, from the trial sheet
    qr_rows = trials[trials.protocol == "quick_release"]
    release_offset = {}
    for freq, g in qr_rows.groupby("stim_frequency_hz"):
        d = (g["release_time_s"].astype(float) - g["stim_onset_s"].astype(float)).dropna()
        if len(d):
            release_offset[float(freq)] = float(d.median())

    def force_at_release_time(row, tr, onset, pk):
        off = release_offset.get(_f(row.stim_frequency_hz))
        if off is None or not math.isfinite(onset):
            return None
        t1 = onset + off
        m = (tr.time_s >= t1 - s.quick_release.f1_instant_s) & (tr.time_s < t1)
        if not m.any():
            return None
        return dict(frequency_hz=_f(row.stim_frequency_hz), trial_id=row.trial_id, order=row.order,
                    protocol=row.protocol, measure=MEASURE_AT_RELEASE_TIME,
                    force_mN=float(np.asarray(tr.force_mN)[m].mean()) - pk["baseline_mN"])
    for _, row in trials[trials.protocol.isin(["isometric_twitch", "isometric_train"])].iterrows():
        if row.trial_id in skip:
            continue
        try:
            tr = trace_of(row)
            onset = _f(row.stim_onset_s)
            dur = _f(row.stim_duration_s) if row.stim_kind == "train" else 0.0
            pk = isometric_peak(tr, onset, onset + dur + 0.5, s)
        except (ExtractionError, RawDataError) as exc:
            bad(row, "isometric", exc)
            continue
        if row.stim_kind == "single_pulse":
            freq, act, note = math.nan, s.twitch_activation, "twitch: assumed activation"
        else:
            freq = _f(row.stim_frequency_hz)
            act, note = float(activation_from_frequency(freq)), "peak - passive before stimulation"
        rows.append(dict(curve="force_activation", trial_id=row.trial_id, order=row.order, frequency_hz=freq,
                         activation=act, length_mm=rest + pk["length_rel_mm"], force_mN=pk["active_mN"],
                         passive_mN=pk["baseline_mN"], used=1, note=note))
        iso_rows.append(dict(frequency_hz=freq, trial_id=row.trial_id, order=row.order, protocol=row.protocol,
                             measure="isometric peak", force_mN=pk["active_mN"]))
        if row.stim_kind != "single_pulse" and (at := force_at_release_time(row, tr, onset, pk)):
            iso_rows.append(at)
        if keep_traces:
            marks["isometric"].append(dict(trial=row.trial_id, trace=tr, onset=onset, peak=pk, frequency_hz=freq))

    # force-length ---------------------------------------------------------------------------
    for _, row in trials[trials.protocol == "force_length"].iterrows():
        if row.trial_id in skip:
            continue
        try:
            tr = trace_of(row)
            onset = _f(row.stim_onset_s)
            pk = isometric_peak(tr, onset, onset + _f(row.stim_duration_s) + 0.5, s)
        except (ExtractionError, RawDataError) as exc:
            bad(row, "force_length", exc)
            continue
        freq = _f(row.stim_frequency_hz)
        rows.append(dict(curve="force_length", trial_id=row.trial_id, order=row.order, frequency_hz=freq,
                         activation=float(activation_from_frequency(freq)), length_mm=rest + pk["length_rel_mm"],
                         force_mN=pk["active_mN"], passive_mN=pk["baseline_mN"], used=1,
                         note="total peak - passive just before stimulation"))
        if abs(_f(row.length_offset_mm)) < 1e-9:
            iso_rows.append(dict(frequency_hz=freq, trial_id=row.trial_id, order=row.order, protocol=row.protocol,
                                 measure="isometric peak at rest length", force_mN=pk["active_mN"]))
            if (at := force_at_release_time(row, tr, onset, pk)):
                iso_rows.append(at)
        if keep_traces:
            marks["force_length"].append(dict(trial=row.trial_id, trace=tr, onset=onset, peak=pk, frequency_hz=freq,
                                              offset=_f(row.length_offset_mm)))

    # quick releases -------------------------------------------------------------------------
    q = s.quick_release
    qr = {}
    for _, row in trials[trials.protocol == "quick_release"].iterrows():
        if row.trial_id in skip:
            continue
        try:
            tr = trace_of(row)
            # shortening: the slow phase is searched from settle_search_shortening_s, before the first ripple
            # of the unfused 40 Hz tetanus; lengthening releases (80 Hz) keep settle_search_s, on which
            # the yield and timing-rule decisions of section 3.2.4 rest
            shortening = _f(row.counter_force_rel) < 1.0
            res = analyse_release(tr, _f(row.release_time_s), q,
                                  search_s=q.settle_search_shortening_s if shortening else q.settle_search_s)
        except (ExtractionError, RawDataError) as exc:
            bad(row, "quick_release", exc)
            continue
        qr[row.trial_id] = (row, tr, res)
    ref = [v for v in qr.values()
           if abs(_f(v[0].counter_force_rel) - q.reference_counter_force_rel) < 0.02
           and abs(_f(v[0].stim_frequency_hz) - q.reference_frequency_hz) < 1e-6]
    ref_dt = ref[0][2]["settle_dt_s"] if ref else None
    for tid, (row, tr, res) in qr.items():
        rel = _f(row.counter_force_rel)
        lengthening = rel > 1.0
        used, notes, yielding, timing_rule = 1, [], False, False
        pre_base = isometric_peak(tr, _f(row.stim_onset_s), _f(row.stim_onset_s) + 1e-3, s)["baseline_mN"] \
            if math.isfinite(_f(row.stim_onset_s)) else 0.0
        if lengthening and (res["steady_within_window"] or not res["meets_step"]):
            why = ("steady state within the slope window" if res["steady_within_window"] else
                   "no straight slow phase that meets the rapid step (the muscle keeps yielding)")
            yielding = not res["meets_step"] and not res["steady_within_window"]
            if ref_dt is None:
                used = 0
                notes.append(f"{why}, and no 1/4-force 80 Hz release for the timing rule")
            else:
                timing_rule = True
                res = analyse_release(tr, res["release_s"], q, settle_dt_s=ref_dt)
                notes.append(f"{why}: length read and slope started at the 1/4-force 80 Hz release's "
                             f"discontinuity time ({ref_dt * 1e3:.1f} ms, section 3.2.4)")
        if lengthening and not timing_rule and ref_dt is not None and res["settle_dt_s"] < ref_dt:
            # the slow phase of a lengthening release cannot start before the rapid step and its oscillation have
            # ended; where the detection fires earlier than the 1/4-force 80 Hz release's discontinuity (the
            # clearest one of the session, the thesis's timing reference), the oscillation is below the noise:
            # the slope is started at the reference time (section 3.2.4)
            early = res["settle_dt_s"]
            res = analyse_release(tr, res["release_s"], q, settle_dt_s=ref_dt)
            notes.append(f"slow phase detected {early * 1e3:.1f} ms after the release, before the 1/4-force 80 Hz "
                         f"release's discontinuity: started at {ref_dt * 1e3:.1f} ms (section 3.2.4)")
        if res["slope_ratio"] < q.min_slope_ratio and not timing_rule:
            if lengthening:
                used = 0
                notes.append(f"no slope discontinuity (rapid/slow speed {res['slope_ratio']:.2g} < "
                             f"{q.min_slope_ratio:g}): excluded (section 3.2.4)")
            else:
                notes.append(f"weak slope discontinuity (rapid/slow speed {res['slope_ratio']:.2g})")
        sign_ok = (res["se_step_mm"] > 0) if not lengthening else (res["se_step_mm"] < 0)
        if not sign_ok:
            notes.append("series-elastic step has the wrong sign for the force change")
        se_step = res["se_step_mm"]
        if timing_rule and not res["meets_step"]:
            yielding = True  # the length read at the reference time is not a series-elastic step
        if yielding and timing_rule:
            # the timing rule gives a length, not a step: the series-elastic step of a yielding release is
            # not identifiable, so the release feeds the force-velocity fit only
            se_step = math.nan
            notes.append("series-elastic step not identifiable: left out of the k3 fits")
        freq = _f(row.stim_frequency_hz)
        rows.append(dict(curve="quick_release", trial_id=tid, order=row.order, frequency_hz=freq,
                         activation=float(activation_from_frequency(freq)), length_mm=rest + res["L1_rel_mm"],
                         force_mN=res["F2_mN"], f1_mN=res["F1_mN"], f2_mN=res["F2_mN"],
                         se_step_mm=se_step, velocity_mm_s=res["velocity_mm_s"],
                         velocity_se_mm_s=res["velocity_se_mm_s"], counter_force_rel=rel, used=used,
                         note="; ".join(notes) or f"slow phase from {res['settle_dt_s'] * 1e3:.1f} ms after the release"))
        iso_rows.append(dict(frequency_hz=freq, trial_id=tid, order=row.order, protocol=row.protocol,
                             measure=MEASURE_BEFORE_RELEASE, force_mN=res["F1_mN"] - pre_base))
        if keep_traces:
            marks["quick_release"].append(dict(trial=tid, trace=tr, res=res, rel=rel, frequency_hz=freq, used=used))

    # fatigue --------------------------------------------------------------------------------
    fat = pd.DataFrame(iso_rows, columns=[c for c in FATIGUE_COLUMNS if c not in ("fraction_of_max", "ok")])
    if len(fat):
        # peaks are compared with peaks, forces at the release time with forces at the release time
        same_time = fat["measure"].isin([MEASURE_BEFORE_RELEASE, MEASURE_AT_RELEASE_TIME])
        key = [fat["frequency_hz"].fillna(-1.0), same_time]
        fat["fraction_of_max"] = fat["force_mN"] / fat.groupby(key)["force_mN"].transform("max")
        fat["ok"] = fat["fraction_of_max"] >= s.fatigue_min_fraction
    else:
        fat["fraction_of_max"] = []
        fat["ok"] = []
    fat = fat[list(FATIGUE_COLUMNS)].sort_values(["frequency_hz", "order"], kind="mergesort").reset_index(drop=True)
    pts = normalise_points(pd.DataFrame(rows)) if rows else normalise_points(pd.DataFrame(columns=["curve"]))
    if len(fat) and not fat["ok"].all():
        low = fat[~fat["ok"]]
        log.append(f"FATIGUE: {len(low)} isometric measure(s) below {s.fatigue_min_fraction:.0%} of their maximum: "
                   + ", ".join(f"{r.trial_id} ({r.fraction_of_max:.0%})" for r in low.itertuples()))
        if s.exclude_fatigued_trials:
            pts.loc[pts["trial_id"].isin(set(low["trial_id"])), ["used", "note"]] = [0, "fatigue criterion"]
    return Extraction(animal.animal_id, rest, rest_src, pts, fat, log, marks)


def write_extraction(ex: Extraction, folder: Path | str) -> dict[str, Path]:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    from insectmodel.fitting.points import write_points

    out = {"points": folder / "points.tsv", "fatigue": folder / "fatigue.tsv", "summary": folder / "summary.json"}
    write_points(ex.points, out["points"])
    ex.fatigue.to_csv(out["fatigue"], sep="\t", index=False, float_format="%.6g", lineterminator="\n")
    out["summary"].write_text(json.dumps(ex.summary(), indent=1, sort_keys=True) + "\n")
    return out
