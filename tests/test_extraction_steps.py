"""Extraction read-outs on hand-made traces with known answers."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest
from _extraction_traces import (
    STEP_OSC_MM,
    TRAIN_TAU_S,
    passive_trace,
    release_trace,
    train_trace,
    write_animal,
)

from insectmodel.extraction.animal import extract_animal
from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.extraction.steps import ExtractionError, analyse_release, isometric_peak, passive_readouts
from insectmodel.fitting import FitSettings, fit_animal
from insectmodel.muscle import HillParameters
from insectmodel.rawdata import Trace

S = ExtractionSettings()
P = HillParameters.from_table_4_1("F")


@pytest.fixture(scope="module")
def animal_F(tmp_path_factory):
    """One animal folder written once (writing traces is the slow part); tests copy it."""
    return write_animal(tmp_path_factory.mktemp("animal") / "F", P)


def _copy(src, tmp_path):
    return shutil.copytree(src, tmp_path / "F")


def test_passive_readout_times_follow_the_protocol():
    tr, slack, expected, holds = passive_trace(P, 1.41)
    reads = passive_readouts(tr, slack, S)
    assert len(reads) == 4
    for r, (L_abs, t_read) in zip(reads, expected):
        assert r["used"] == 1
        assert r["t_read_s"] == pytest.approx(t_read, abs=0.05)  # hold start found within a few samples
        m = (tr.time_s >= r["t_read_s"] - 1.0) & (tr.time_s < r["t_read_s"] + 1e-9)
        assert r["force_mN"] == pytest.approx(tr.force_mN[m].mean(), rel=1e-9)
        assert r["length_rel_mm"] + 1.41 == pytest.approx(L_abs, abs=1e-6)
    # the first read-out counts from the slack stimulation, not from the hold start
    assert reads[0]["anchor_s"] == pytest.approx(slack)


def test_passive_hold_too_short_is_reported():
    tr, slack, _, _ = passive_trace(P, 1.41, readout=(40, 60, 80, 100))
    s = ExtractionSettings(passive_readout_s=(40, 60, 200, 100))
    reads = passive_readouts(tr, slack, s)
    assert reads[2]["used"] == 0 and "before the read-out time" in reads[2]["note"]
    assert reads[1]["used"] == 1


def test_isometric_peak_is_active_force_above_passive_baseline():
    tr = train_trace(100.0, 2.0, noise=0.05, seed=1)
    pk = isometric_peak(tr, 0.3, 1.8, S)
    assert pk["baseline_mN"] == pytest.approx(2.0, abs=0.02)
    assert pk["active_mN"] == pytest.approx(100.0 * (1 - np.exp(-1.0 / TRAIN_TAU_S)), rel=2e-3)
    with pytest.raises(ExtractionError, match="outside the trace"):
        isometric_peak(tr, 99.0, 100.0, S)


@pytest.mark.parametrize("noise", [0.0, 1.0])
def test_quick_release_shortening_step_and_velocity(noise):
    tr = release_trace(150.0, 40.0, 0.05, 2.0, noise=noise, seed=3)
    r = analyse_release(tr, 0.9, S.quick_release)
    assert r["F1_mN"] == pytest.approx(150.0, abs=0.05) and r["F2_mN"] == pytest.approx(40.0, abs=0.05)
    assert r["velocity_mm_s"] == pytest.approx(2.0, rel=0.02)
    # L2 is the slow-phase line at the rapid step (within the 0.3 ms step duration)
    assert r["se_step_mm"] == pytest.approx(0.05, abs=2.0 * 0.3e-3 + 5e-4)
    assert r["settle_dt_s"] > 0.003  # the oscillation is not taken as slow phase
    assert r["slope_ratio"] > 10 and not r["steady_within_window"]


def test_quick_release_lengthening_without_discontinuity_is_excluded(tmp_path, animal_F):
    folder = _copy(animal_F, tmp_path)
    # replace the 1.2 release by a smooth lengthening with no rapid step
    trials = pd.read_csv(folder / "trials.csv")
    row = trials[trials.trial_id == "Q80_1.2"].iloc[0]
    t = np.arange(0, 1.1, 1e-4)
    x = np.clip(t - 0.9, 0, None)
    L = -(-0.8) * x  # lengthens at 0.8 mm/s from the switch, no step
    F = np.where(t < 0.9, 150.0, 180.0)
    from _extraction_traces import pulses_channel

    from insectmodel.rawdata import write_trace

    write_trace(Trace(t, L, F, pulses_channel(t, 0.2 + np.arange(70) / 80)), folder / row.file)
    ex = extract_animal(folder, S)
    q = ex.points.set_index("trial_id")
    assert q.loc["Q80_1.2", "used"] == 0 and "no slope discontinuity" in q.loc["Q80_1.2", "note"]
    assert q.loc["Q80_1.1", "used"] == 1


def test_lengthening_steady_state_uses_reference_timing(tmp_path, animal_F):
    folder = _copy(animal_F, tmp_path)
    trials = pd.read_csv(folder / "trials.csv")
    row = trials[trials.trial_id == "Q80_1.2"].iloc[0]
    t = np.arange(0, 1.1, 1e-4)
    x = t - 0.9
    # rapid step +0.01 mm, then lengthening that stops within ~8 ms (steady state well inside 25 ms)
    L = np.where(x < 0, 0.0, 0.01 * np.clip(x / 3e-4, 0, 1) + 0.004 * (1 - np.exp(-np.clip(x, 0, None) / 0.003)))
    F = np.where(t < 0.9, 150.0, 180.0)
    from _extraction_traces import pulses_channel

    from insectmodel.rawdata import write_trace

    write_trace(Trace(t, L, F, pulses_channel(t, 0.2 + np.arange(70) / 80)), folder / row.file)
    ex = extract_animal(folder, S)
    q = ex.points.set_index("trial_id")
    assert "1/4-force 80 Hz release" in q.loc["Q80_1.2", "note"]
    ref = next(m for m in ex.marks["quick_release"] if m["trial"] == "Q80_0.25")["res"]["settle_dt_s"]
    got = next(m for m in ex.marks["quick_release"] if m["trial"] == "Q80_1.2")["res"]["settle_dt_s"]
    assert got == pytest.approx(ref)


def test_fatigue_criterion_flags_weak_repeat(tmp_path, animal_F):
    folder = _copy(animal_F, tmp_path)
    trials = pd.read_csv(folder / "trials.csv")
    from insectmodel.rawdata import read_trace, write_trace

    row = trials[trials.trial_id == "Q60_0.5"].iloc[0]
    tr = read_trace(folder / row.file)
    tr.force_mN = tr.force_mN * 0.7
    write_trace(tr, folder / row.file)
    ex = extract_animal(folder, S)
    f = ex.fatigue.set_index("trial_id")
    assert not f.loc["Q60_0.5", "ok"] and f.loc["Q60_0.5", "fraction_of_max"] == pytest.approx(0.7, abs=0.02)
    assert ex.fatigue_flagged and any("FATIGUE" in line for line in ex.log)
    ex2 = extract_animal(folder, ExtractionSettings(exclude_fatigued_trials=True))
    assert ex2.points.set_index("trial_id").loc["Q60_0.5", "used"] == 0


def test_rejected_trials_are_skipped(tmp_path, animal_F):
    folder = _copy(animal_F, tmp_path)
    status = tmp_path / "F.status.json"
    status.write_text(json.dumps({"animal": "F", "valid": True, "rejected_trials": ["I60"]}))
    ex = extract_animal(folder, S, status_path=status)
    assert "I60" not in set(ex.points.trial_id)
    assert "I80" in set(ex.points.trial_id)


def test_traces_to_parameters_end_to_end(animal_F):
    p = P
    ex = extract_animal(animal_F, S)
    fit = fit_animal(ex.points, "F", FitSettings(bootstrap_replicates=0))
    assert (fit.quality.status == "ok").all(), fit.quality
    est = fit.hill_parameters()
    for k, tol in dict(Fmax=0.01, A=0.05, B=0.02, curv_hyp=0.01, vmax_inf=0.01, k3=0.03, k1=0.05, k2=0.01).items():
        assert getattr(est, k) == pytest.approx(getattr(p, k), rel=tol), k
    assert STEP_OSC_MM > 0


def test_yielding_lengthening_uses_timing_rule_and_no_se_step(tmp_path, animal_F):
    # a counter-force the muscle cannot hold: rapid step, then continuous decelerating yield (no straight
    # slow phase that meets the step)
    folder = _copy(animal_F, tmp_path)
    trials = pd.read_csv(folder / "trials.csv")
    row = trials[trials.trial_id == "Q80_1.2"].iloc[0]
    t = np.arange(0, 1.1, 1e-4)
    x = np.clip(t - 0.9, 0, None)
    L = np.where(t < 0.9, 0.0, 0.01 * np.clip(x / 3e-4, 0, 1) + 0.3 * (1 - np.exp(-x / 0.02)))
    F = np.where(t < 0.9, 150.0, 270.0)
    from _extraction_traces import pulses_channel

    from insectmodel.rawdata import write_trace

    write_trace(Trace(t, L, F, pulses_channel(t, 0.2 + np.arange(70) / 80)), folder / row.file)
    ex = extract_animal(folder, S)
    q = ex.points.set_index("trial_id")
    assert q.loc["Q80_1.2", "used"] == 1 and "keeps yielding" in q.loc["Q80_1.2", "note"]
    assert np.isnan(q.loc["Q80_1.2", "se_step_mm"]) and q.loc["Q80_1.2", "velocity_mm_s"] < -1.0
    assert np.isfinite(q.loc["Q80_1.1", "se_step_mm"])


@pytest.fixture(scope="module")
def ideal_quick_releases(tmp_path_factory):
    """A noise-free virtual-lab animal A, quick releases only (the unfused 40 Hz tetanus ripples)."""
    from insectmodel.virtual_lab.generate import generate_animal

    folder = tmp_path_factory.mktemp("ideal") / "A"
    va = generate_animal("A", seed=1, out_dir=folder, noise=False, protocols=["quick_release"])
    return folder, va


def test_quick_release_se_step_matches_the_generator_spring_on_clean_data(ideal_quick_releases):
    # eq 3.4 spring F = k dL^2 of the generator: the step implied by F1 -> F2 is (sqrt F1 - sqrt F2) / sqrt k.
    # Before the fix the 40 Hz 1/2 release read F1 as the 20-ms ripple mean and started the slow phase one
    # stimulus period late (27 ms): its step came out 24 % short (k 1.75x); all others within 8 %.
    folder, va = ideal_quick_releases
    ex = extract_animal(folder, S)
    q = ex.points[(ex.points.curve == "quick_release") & (ex.points.counter_force_rel < 1)]
    k = va.hill.k3 * 1000.0  # N/mm^2 -> mN/mm^2
    implied = (np.sqrt(q.f1_mN) - np.sqrt(q.f2_mN)) / np.sqrt(k)
    ratio = (q.se_step_mm / implied).to_numpy()
    # the 40 Hz 2/3 step (~4 um) is left out: the CE moves about as much during the oscillation
    small = ((q.frequency_hz == 40) & (q.counter_force_rel > 0.6)).to_numpy()
    assert len(ratio) == 9 and np.all(np.abs(ratio[~small] - 1) < 0.12), ratio


def test_fatigue_compares_release_forces_with_the_trains_at_the_same_time(animal_F):
    """Issue 13: the force before a release (read ~0.7 s into the train) is compared with the isometric
    trains' force at that time after onset, not with their full-train peak."""
    ex = extract_animal(animal_F, S)
    f = ex.fatigue
    at = f[f.measure == "isometric force at the release time"]
    before = f[f.measure == "isometric force before the release"]
    assert len(at) and len(before)
    assert set(before.frequency_hz) <= set(at.frequency_hz)
    # each group has its own maximum: a release force is never divided by a peak
    for freq, g in f.groupby("frequency_hz"):
        same = g[g.measure.isin(["isometric force at the release time", "isometric force before the release"])]
        if len(same):
            assert same.fraction_of_max.max() == pytest.approx(1.0)
        peaks = g[~g.index.isin(same.index)]
        if len(peaks):
            assert peaks.fraction_of_max.max() == pytest.approx(1.0)
