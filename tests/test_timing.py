"""Twitch/tetanus timing (insectmodel.timing) on analytic traces and on .ddf fixtures."""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from insectmodel.ddf import read_ddf
from insectmodel.rawdata import Trace
from insectmodel.timing import TimingError, contraction_timing, trace_timing

FIX = Path(__file__).parent / "fixtures" / "ddf"
TAU_SLOW, TAU_FAST, T_STIM, AMP, BASE = 0.05, 0.01, 0.1, 30.0, 4.0
DT = 1e-4


def biexp(t):
    """Twitch as a difference of exponentials starting at T_STIM (peak normalised to AMP)."""
    x = np.clip(np.asarray(t, float) - T_STIM, 0, None)
    g = np.exp(-x / TAU_SLOW) - np.exp(-x / TAU_FAST)
    tp = math.log(TAU_SLOW / TAU_FAST) / (1 / TAU_FAST - 1 / TAU_SLOW)
    gp = math.exp(-tp / TAU_SLOW) - math.exp(-tp / TAU_FAST)
    return BASE + AMP * g / gp, T_STIM + tp


def analytic_points(levels_rise, levels_relax):
    _, t_peak = biexp(0.0)
    f = lambda t, p: float(biexp(t)[0]) - (BASE + p * AMP)  # noqa: E731
    rise = {p: brentq(f, T_STIM + 1e-12, t_peak, args=(p,), xtol=1e-14) for p in levels_rise}
    relax = {p: brentq(f, t_peak, 2.0, args=(p,), xtol=1e-14) for p in levels_relax}
    return t_peak, rise, relax


def analytic_trace(n_s=1.0):
    t = np.arange(0, n_s, DT)
    f, _ = biexp(t)
    stim = np.where(np.abs(t - T_STIM) < DT / 2, 5.0, 0.0)
    return Trace(t, np.zeros_like(t), f, stim, "analytic")


def test_biexponential_set_points_match_analytic_roots():
    tr = analytic_trace()
    r = trace_timing(tr)
    t_peak, rise, relax = analytic_points((0.1, 0.9), (0.9, 0.5, 0.1))
    assert r.stim_time_s == pytest.approx(T_STIM)
    assert r.baseline_mN == pytest.approx(BASE)
    assert r.stim_force_mN == pytest.approx(BASE)
    assert r.peak_force_mN == pytest.approx(BASE + AMP, abs=1e-3)
    assert abs(r.peak_time_s - t_peak) <= DT / 2 + 1e-12  # peak is a sample
    assert r.time_to_peak_s == pytest.approx(r.peak_time_s - T_STIM)
    # linear interpolation between samples: errors far below one sample interval (1e-4 s)
    for p in rise:
        assert r.rise_s[p] == pytest.approx(rise[p], abs=2e-6)
    for p in relax:
        # set points relative to the sampled peak (off the true peak by < 1e-5 of AMP)
        assert r.relax_s[p] == pytest.approx(relax[p], abs=2e-6)
    assert r.rise_time_s == pytest.approx(rise[0.9] - rise[0.1], abs=4e-6)
    assert r.half_relaxation_time_s == pytest.approx(relax[0.5] - r.peak_time_s, abs=2e-6)
    row = r.as_row()
    assert list(row)[-5:] == ["rise_10pct_s", "rise_90pct_s", "relax_90pct_s", "relax_50pct_s", "relax_10pct_s"]


def test_configurable_levels():
    r = trace_timing(analytic_trace(), rise_levels=(0.2, 0.5, 0.8), relax_levels=(0.75, 0.25))
    _, rise, relax = analytic_points((0.2, 0.5, 0.8), (0.75, 0.25))
    assert set(r.rise_s) == {0.2, 0.5, 0.8} and set(r.relax_s) == {0.75, 0.25}
    assert r.rise_time_s == pytest.approx(rise[0.8] - rise[0.2], abs=4e-6)
    assert r.relax_s[0.25] == pytest.approx(relax[0.25], abs=2e-6)
    assert math.isnan(r.half_relaxation_time_s)  # no 50 % relaxation level requested
    with pytest.raises(TimingError, match="strictly between 0 and 1"):
        trace_timing(analytic_trace(), rise_levels=(0.0, 0.9))


def test_baseline_is_taken_before_the_stimulus_only():
    tr = analytic_trace()
    early = tr.time_s < 0.05
    tr.force_mN[early] += 2.0  # a disturbance long before the stimulus
    whole = trace_timing(tr)
    assert whole.baseline_mN == pytest.approx(BASE + 2.0 * early.sum() / (tr.time_s < T_STIM).sum())
    windowed = trace_timing(tr, baseline_window_s=0.04)
    assert windowed.baseline_mN == pytest.approx(BASE)
    ref = trace_timing(analytic_trace())
    assert windowed.rise_s == pytest.approx(ref.rise_s)
    assert windowed.relax_s == pytest.approx(ref.relax_s)
    with pytest.raises(TimingError, match="no samples before the stimulus"):
        contraction_timing(tr.time_s, tr.force_mN, float(tr.time_s[0]))


def test_relaxation_not_reached_is_nan():
    tr = analytic_trace().window(0.0, 0.2)
    r = trace_timing(tr)
    assert math.isfinite(r.relax_s[0.9]) and math.isfinite(r.relax_s[0.5])
    assert math.isnan(r.relax_s[0.1])
    r = trace_timing(analytic_trace(), end_s=0.2)
    assert math.isnan(r.relax_s[0.1])


def test_errors_no_stimulus_and_no_rise():
    tr = analytic_trace()
    silent = Trace(tr.time_s, tr.length_mm, tr.force_mN, np.zeros_like(tr.stim_V), "silent.ddf")
    with pytest.raises(TimingError, match=r"silent.ddf: no stimulus in the trace"):
        trace_timing(silent)
    flat = Trace(tr.time_s, tr.length_mm, np.full_like(tr.force_mN, 3.0), tr.stim_V, "flat.csv")
    with pytest.raises(TimingError, match=r"flat.csv: force never rises after the stimulus at 0.1 s"):
        trace_timing(flat)
    rng = np.random.default_rng(1)
    noisy = Trace(tr.time_s, tr.length_mm, 3.0 + 0.01 * rng.standard_normal(tr.n), tr.stim_V, "noise")
    with pytest.raises(TimingError, match="force never rises"):
        trace_timing(noisy)
    falling = Trace(tr.time_s, tr.length_mm, 10.0 - tr.time_s, tr.stim_V, "falling")
    with pytest.raises(TimingError, match="force never rises"):
        trace_timing(falling)
    with pytest.raises(TimingError, match="outside the trace"):
        trace_timing(tr, stim_time_s=5.0)


def test_twitch_ddf_fixture_hand_computed_timing():
    d = read_ddf(FIX / "twitch.ddf")
    r = trace_timing(d.trace)
    # hand computation on the fixture's forces (baseline 2 mN, peak 22 mN at sample 16)
    assert (r.stim_time_s, r.stim_force_mN, r.baseline_mN) == pytest.approx((0.010, 2.0, 2.0))
    assert (r.peak_time_s, r.peak_force_mN, r.time_to_peak_s) == pytest.approx((0.016, 22.0, 0.006))
    assert r.rise_s == pytest.approx({0.1: 0.012, 0.9: 0.015})  # levels 4 and 20 mN
    assert r.relax_s == pytest.approx({0.9: 0.017 + 1 / 3 * 1e-3, 0.5: 0.019 + 2 / 3 * 1e-3, 0.1: 0.0235})
    assert r.half_relaxation_time_s == pytest.approx(0.0036 + 2 / 3 * 1e-4)
    # the protocol's stimulus time gives the same result
    on = d.stimulation_settings()["stim_onset_s"]
    assert trace_timing(d.trace, stim_time_s=on).as_row() == pytest.approx(r.as_row())


def test_tetanus_ddf_fixture_hand_computed_timing():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # force in N, converted
        d = read_ddf(FIX / "tetanus_force_in_N.ddf")
    r = trace_timing(d.trace)
    assert (r.baseline_mN, r.peak_force_mN, r.amplitude_mN) == pytest.approx((1.0, 41.0, 40.0))
    assert r.peak_time_s == pytest.approx(0.021)  # first sample of the plateau
    assert r.rise_s == pytest.approx({0.1: 0.0115, 0.9: 0.018})  # levels 5 and 37 mN
    assert r.relax_s == pytest.approx({0.9: 0.06075, 0.5: 0.0635, 0.1: 0.0675})


def test_workloopr_mode_on_the_hand_written_twitch():
    """workloopR's isometric_timing() definitions, computed by hand on the fixture's forces."""
    from insectmodel.timing import workloopr_timing

    d = read_ddf(FIX / "twitch.ddf")
    r = workloopr_timing(d.trace)
    # force at the stimulus sample (10) is the baseline: 2 mN; peak 22 mN at sample 16; levels 4/20 mN (rise),
    # 20/12/4 mN (relaxation)
    assert (r.stim_time_s, r.stim_force_mN, r.baseline_mN) == pytest.approx((0.010, 2.0, 2.0))
    assert (r.peak_time_s, r.peak_force_mN, r.time_to_peak_s) == pytest.approx((0.016, 22.0, 0.006))
    # first sample *above* the level: 4 mN at sample 12 is not above 4, so the 10 % point is sample 13
    assert r.rise_s == pytest.approx({0.1: 0.013, 0.9: 0.016})
    # last sample above the level: 21 (s17) > 20, 14 (s19) > 12, 4.5 (s23) > 4
    assert r.relax_s == pytest.approx({0.9: 0.017, 0.5: 0.019, 0.1: 0.023})
    assert r.half_relaxation_time_s == pytest.approx(0.003)
    # the interpolated mode differs on the same trace (test_twitch_ddf_fixture_hand_computed_timing)
    assert trace_timing(d.trace).rise_s[0.1] == pytest.approx(0.012)


def test_workloopr_mode_baseline_is_the_stimulus_sample_and_peak_is_global():
    from insectmodel.timing import workloopr_timing

    tr = analytic_trace()
    tr.force_mN[tr.time_s < T_STIM] += 1.0  # the mean force before the stimulus is not workloopR's baseline
    i_stim = int(np.flatnonzero(tr.stim_V > 0.5)[0])
    tr.force_mN[i_stim] = BASE - 2.0  # a dip at the stimulus sample itself
    r = workloopr_timing(tr)
    assert r.stim_force_mN == pytest.approx(BASE - 2.0) and r.baseline_mN == r.stim_force_mN
    assert r.amplitude_mN == pytest.approx(AMP + 2.0, abs=1e-3)
    tr.force_mN[5] = 1e3  # an artefact before the stimulus is the "peak" for workloopR
    assert workloopr_timing(tr).peak_time_s == pytest.approx(tr.time_s[5])
    with pytest.raises(TimingError, match="strictly between 0 and 1"):
        workloopr_timing(tr, rise_levels=(10, 90))
    silent = Trace(tr.time_s, tr.length_mm, tr.force_mN, np.zeros_like(tr.stim_V), "silent")
    with pytest.raises(TimingError, match="silent: no stimulus"):
        workloopr_timing(silent)


def test_animal_kinetics_table_rows_per_trial_and_method(tmp_path):
    import pandas as pd

    from insectmodel.rawdata import write_metadata, write_trials
    from insectmodel.timing import KINETICS_COLUMNS, animal_kinetics, write_kinetics

    folder = tmp_path / "Z"
    (folder / "traces").mkdir(parents=True)
    write_metadata({"animal_id": "Z", "species": "Carausius morosus", "leg": "right middle", "date": "2010-01-01",
                    "experimenter": "test", "rest_length_mm": None, "source": {"kind": "recorded"}},
                   folder / "metadata.yaml")
    for name in ("T01", "T02"):
        (folder / "traces" / f"{name}.ddf").write_bytes((FIX / "twitch.ddf").read_bytes())
    sheet = [{"trial_id": t, "order": i + 1, "file": f"traces/{t}.ddf", "protocol": "isometric_twitch",
              "stim_kind": "single_pulse", "stim_onset_s": 0.01, "stim_pulse_width_ms": 0.5}
             for i, t in enumerate(("T01", "T02"))]
    write_trials(pd.DataFrame(sheet), folder / "trials.csv")
    table = animal_kinetics(folder, rejected_trials=["T02"])
    assert list(table.columns) == list(KINETICS_COLUMNS)
    assert list(zip(table.trial_id, table.method)) == [("T01", "interpolated"), ("T01", "workloopR"),
                                                       ("T02", "interpolated"), ("T02", "workloopR")]
    t01 = table.set_index(["trial_id", "method"])
    assert t01.loc[("T01", "interpolated"), "rise_10pct_s"] == pytest.approx(0.012)
    assert t01.loc[("T01", "workloopR"), "rise_10pct_s"] == pytest.approx(0.013)
    assert t01.loc[("T01", "workloopR"), "relax_50pct_s"] == pytest.approx(0.019)
    assert (table[table.trial_id == "T02"].note == "trial rejected by validation").all()
    assert table[table.trial_id == "T02"].peak_force_mN.isna().all()
    p1, p2 = tmp_path / "a.tsv", tmp_path / "b.tsv"
    write_kinetics(table, p1)
    write_kinetics(animal_kinetics(folder, rejected_trials=["T02"]), p2)
    assert p1.read_bytes() == p2.read_bytes()
