"""Corrected estimators of issue 13 (insectmodel.fitting.corrected) on constructed data whose right answer is
known analytically: a session-fatigue trend, a release recoil with known CE shortening, a drifting passive
baseline."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.signal import lfilter

from insectmodel.extraction.steps import deconvolve_first_order, recoil_se_stiffness
from insectmodel.fitting.animal import Design, fit_chain
from insectmodel.fitting.corrected import (
    Corrections,
    CorrectionSettings,
    FatigueTrend,
    corrected_design,
    drift_robust_passive,
    fatigue_trend,
    parameter_file,
    session_dose,
)
from insectmodel.fitting.curve_fits import series_elastic_m
from insectmodel.fitting.points import normalise_points
from insectmodel.rawdata import Trace


# ---- fatigue ---------------------------------------------------------------------------------


def test_session_dose_is_the_share_of_pulses_before_the_middle_of_each_trial():
    dose = session_dose({"T2": 100, "T1": 0, "T3": 300}, {"T1": 1, "T2": 2, "T3": 3})
    assert dose == pytest.approx({"T1": 0.0, "T2": 50 / 400, "T3": 250 / 400})


def test_fatigue_trend_recovers_a_known_linear_loss_with_one_fresh_force_per_frequency():
    rng = np.random.default_rng(1)
    phi = 0.12
    fresh = {40.0: 60.0, 60.0: 110.0, 80.0: 140.0}
    g = np.array([40.0] * 5 + [60.0] * 4 + [80.0] * 7)
    x = np.sort(rng.uniform(0.0, 1.0, g.size))
    F = np.array([fresh[k] for k in g]) * (1.0 - phi * x) * (1.0 + 0.002 * rng.standard_normal(g.size))
    t = fatigue_trend(F, g, x)
    assert t.n_groups == 3 and t.n_points == 16
    assert t.phi == pytest.approx(phi, abs=4 * t.se) and abs(t.phi - phi) < 0.01
    assert 0 < t.se < 0.01
    exact = fatigue_trend(np.array([fresh[k] for k in g]) * (1.0 - phi * x), g, x)
    assert exact.phi == pytest.approx(phi, rel=1e-6)


def test_fatigue_trend_without_repeated_measurements_applies_no_correction():
    t = fatigue_trend([50.0, 80.0], [40.0, 80.0], [0.1, 0.5])
    assert t.phi == 0.0 and "no fatigue correction" in t.note


def _points(**cols) -> pd.DataFrame:
    rows = []
    for curve, trial_id, extra in cols["rows"]:
        rows.append(dict(curve=curve, trial_id=trial_id, order=len(rows) + 1, used=1, **extra))
    return normalise_points(pd.DataFrame(rows))


def test_corrected_design_divides_active_forces_by_the_fatigue_factor_but_keeps_the_springs_forces():
    pts = _points(rows=[
        ("force_activation", "T1", dict(activation=0.2, force_mN=50.0)),
        ("force_length", "T2", dict(activation=0.2, force_mN=40.0, length_mm=1.4, passive_mN=math.nan)),
        ("quick_release", "T3", dict(activation=0.4, f1_mN=100.0, f2_mN=25.0, se_step_mm=0.05,
                                     velocity_mm_s=2.0, counter_force_rel=0.25)),
    ])
    c = Corrections(FatigueTrend(0.2, 0.01, 3, 1), {"T1": 0.0, "T2": 0.5, "T3": 1.0},
                    {"k3": math.nan, "k3_sd": math.nan, "trials": []}, None, [])
    d = corrected_design(pts, c)
    assert d.fa_F[0] == pytest.approx(50.0)
    assert d.fl_F[0] == pytest.approx(40.0 / 0.9)
    assert d.qr_f1[0] == pytest.approx(125.0) and d.qr_f2[0] == pytest.approx(31.25)
    assert tuple(x[0] for x in d.se_forces()) == (100.0, 25.0)
    assert d.qr_step[0] == 0.05  # no recoil estimate: the thesis's step


# ---- recoil ----------------------------------------------------------------------------------


def _release_trace(k3: float, ce_excess_mm: float, bandwidth_hz: float = 800.0, f1=120.0, f2=40.0, v=1.5):
    """A shortening release on a 10 kHz grid: SE force F = k3 x^2 (eq 3.11), a ringing lever (force oscillating
    about F2 after the switch), a CE that shortens at v plus ``ce_excess_mm`` extra during the recoil (an
    exponential with 2 ms time constant), the force recorded through a first-order transducer."""
    dt = 1e-4
    t = np.arange(0.0, 0.12, dt)
    tr0 = 0.05
    s = np.clip(t - tr0, 0.0, None)
    F = np.where(t < tr0, f1, f2 + 0.8 * f2 * np.exp(-s / 1.5e-3) * np.cos(2 * np.pi * 1600.0 * s))
    l_ce = np.where(t < tr0, 0.0, -(v * s + ce_excess_mm * (1.0 - np.exp(-s / 2e-3))))
    x_se = np.sqrt(F / (k3 * 1e3))
    L = l_ce + x_se - x_se[0]
    a = math.exp(-2 * math.pi * bandwidth_hz * dt)
    Fr = lfilter([1 - a], [1, -a], F - F[0]) + F[0]
    trace = Trace(t, L, Fr, np.zeros_like(t))
    t_slow = tr0 + 0.012
    # the thesis's step: the slow-phase line (slope v) back-extrapolated to the step time
    t_step = tr0 + 5e-4
    L_slow = np.interp(t_slow, t, L)
    step = -(L_slow + v * (t_slow - t_step))
    res = dict(release_s=tr0, t_step_s=t_step, t_slow_s=t_slow, F1_mN=f1, F2_mN=f2, velocity_mm_s=v,
               se_step_mm=step)
    return trace, res


def test_deconvolution_inverts_the_first_order_transducer():
    rng = np.random.default_rng(3)
    x = rng.standard_normal(500).cumsum()
    a = math.exp(-2 * math.pi * 800.0 * 1e-4)
    y = lfilter([1 - a], [1, -a], x - x[0]) + x[0]
    assert np.allclose(deconvolve_first_order(y, 1e-4, 800.0)[1:], x[1:], atol=1e-9)
    assert np.array_equal(deconvolve_first_order(y, 1e-4, None), y)


def test_recoil_stiffness_removes_the_ce_shortening_that_biases_the_thesiss_step():
    k3, excess = 12.0, 0.003
    rel = [_release_trace(k3, excess, f2=f2) for f2 in (30.0, 60.0, 80.0)]
    # the thesis's step holds the CE's extra shortening (its part before t_slow) and the slow shortening
    # between the release and t_step, which the back-extrapolated line does not see; eq 3.7 on it is low
    k_thesis = [1.0 / series_elastic_m(np.array([r["se_step_mm"]]), np.array([r["F1_mN"]]),
                                       np.array([r["F2_mN"]]))[0] ** 2 / 1e3 for _, r in rel]
    true_step = [math.sqrt(r["F1_mN"] / 12e3) - math.sqrt(r["F2_mN"] / 12e3) for _, r in rel]
    expected = excess * (1 - math.exp(-12e-3 / 2e-3)) + 1.5 * 5e-4
    # (rel 2e-3: the ring left at t_slow, 0.8 F2 exp(-8), moves the spring by a few nm)
    assert [r["se_step_mm"] - s for (_, r), s in zip(rel, true_step)] == pytest.approx([expected] * 3, rel=2e-3)
    assert max(k_thesis) < 0.9 * k3
    out = recoil_se_stiffness(rel, 800.0, degree=4)
    assert out["k3"] == pytest.approx(k3, rel=0.01)
    assert out["n_releases"] == 3 and math.isfinite(out["k3_se_jackknife"])
    # without deconvolving the transducer the oscillation's phase lag biases k3: the bandwidth matters
    assert abs(recoil_se_stiffness(rel, None, degree=4)["k3"] / k3 - 1) > 0.05


def _noisy_weak_releases(seed: int, sd_mN: float):
    """Three releases of a weak muscle (F2 10-20 mN) with a stimulus pulse at 30 ms (quiet force before it) and
    white sensor noise of ``sd_mN`` added after the transducer, as the virtual lab's sensors do."""
    rng = np.random.default_rng(seed)
    rel = []
    for f2 in (10.0, 15.0, 20.0):
        tr, res = _release_trace(12.0, 0.003, f1=3 * f2, f2=f2)
        stim = np.where((tr.time_s >= 0.03) & (tr.time_s < 0.0305), 5.0, 0.0)
        rel.append((Trace(tr.time_s, tr.length_mm, tr.force_mN + sd_mN * rng.standard_normal(tr.time_s.size),
                          stim), res))
    return rel


def test_regressor_noise_variance_is_that_of_the_deconvolved_smoothed_sensor_noise():
    from insectmodel.extraction.steps import regressor_noise_variance

    (tr, _), = _noisy_weak_releases(5, 0.1)[:1]
    a = math.exp(-2 * math.pi * 800.0 * 1e-4)
    # 5-sample mean of (u_k - a u_(k-1)) / (1 - a): coefficients 1, 4 x (1 - a), -a over 5 (1 - a)
    expected = 0.1**2 * (1 + 4 * (1 - a) ** 2 + a**2) / (25 * (1 - a) ** 2)
    assert regressor_noise_variance(tr, 800.0, 5) == pytest.approx(expected, rel=0.25)  # ~230 samples
    assert math.isnan(regressor_noise_variance(Trace(tr.time_s, tr.length_mm, tr.force_mN,
                                                     np.zeros_like(tr.time_s)), 800.0))  # no stimulus: no window


def test_errors_in_variables_removes_the_noise_attenuation_of_the_recoil_k3():
    ols, eiv = [], []
    for seed in range(6):
        rel = _noisy_weak_releases(seed, 0.1)
        ols.append(recoil_se_stiffness(rel, 800.0, _jackknife=False)["k3"] / 12.0 - 1)
        eiv.append(recoil_se_stiffness(rel, 800.0, _jackknife=False, errors_in_variables=True)["k3"] / 12.0 - 1)
    assert np.mean(ols) > 0.2  # noise in sqrt F attenuates its coefficient: k3 = 1 / slope^2 comes out high
    assert abs(np.mean(eiv)) < 0.05
    # without noise the switch changes nothing (no stimulus channel here: no noise estimate, plain least squares)
    clean = [_release_trace(12.0, 0.003, f2=f2) for f2 in (30.0, 60.0, 80.0)]
    assert recoil_se_stiffness(clean, 800.0, errors_in_variables=True)["k3"] == pytest.approx(
        recoil_se_stiffness(clean, 800.0)["k3"], rel=1e-12)


# ---- passive drift ---------------------------------------------------------------------------


def test_drift_robust_passive_points_recover_eq_3_1_where_the_long_trial_drifted():
    k1_uN, k2 = 2.0, 5.5
    L = np.array([1.21, 1.31, 1.41, 1.56])
    true = k1_uN * 1e-3 * np.exp(k2 * L)  # eq 3.1
    drift = np.array([0.0, 0.25, 0.5, 0.8])  # random-walk drift of the minutes-long passive trial, mN
    rows = [("passive", "T01", dict(length_mm=Li, force_mN=Fi + di)) for Li, Fi, di in zip(L, true, drift)]
    for f, tid0 in ((40.0, 7), (80.0, 11)):
        for i, (Li, Fi) in enumerate(zip(L, true)):
            rows.append(("force_length", f"T{tid0 + i:02d}", dict(length_mm=Li, passive_mN=Fi, force_mN=30.0,
                                                                 activation=f / 200)))
    pts = _points(rows=rows)
    thesis = fit_chain(Design.from_points(pts))
    passive, note = drift_robust_passive(pts)
    assert note == "" and np.allclose(passive["force_mN"], true) and np.allclose(passive["length_mm"], L)
    assert np.allclose(passive["spread_mN"], 0.0)
    c = Corrections(FatigueTrend(0.0, 0.0, 0, 0), {}, {"k3": math.nan, "k3_sd": math.nan, "trials": []}, passive, [])
    corr = fit_chain(corrected_design(pts, c))
    assert corr.params["k1"] == pytest.approx(k1_uN, rel=1e-3) and corr.params["k2"] == pytest.approx(k2, rel=1e-4)
    assert abs(thesis.params["k1"] / k1_uN - 1) > 0.1  # the drift moved the thesis's k1


# ---- settings --------------------------------------------------------------------------------


def test_settings_and_estimator_switch_reject_what_they_do_not_know():
    assert parameter_file("thesis") == "parameters.tsv"
    assert parameter_file("corrected") == "parameters_corrected.tsv"
    with pytest.raises(ValueError, match="fits.estimator"):
        parameter_file("best")
    with pytest.raises(ValueError, match="unknown key"):
        CorrectionSettings.from_config({"fatigeu": True})
    with pytest.raises(ValueError, match="force_bandwidth_hz"):
        CorrectionSettings.from_config({"force_bandwidth_hz": -5})
    assert CorrectionSettings.from_config({"force_bandwidth_hz": None}).force_bandwidth_hz is None


def test_drift_robust_passive_points_are_refused_when_they_cover_fewer_lengths_than_the_read_outs():
    rows = [("passive", "T01", dict(length_mm=Li, force_mN=1.0)) for Li in (1.2, 1.3, 1.4, 1.5)]
    rows += [("force_length", "T07", dict(length_mm=1.2, passive_mN=0.3, force_mN=30.0, activation=0.2)),
             ("force_length", "T08", dict(length_mm=1.4, passive_mN=1.3, force_mN=30.0, activation=0.2))]
    passive, note = drift_robust_passive(_points(rows=rows))
    assert passive is None and "only 2 force-length lengths for 4 passive read-outs" in note


# ---- one recording end to end ----------------------------------------------------------------


def test_corrected_fit_of_a_recording_has_the_thesis_tables_layout_and_never_reads_ground_truth(tmp_path):
    from conftest import REPO
    from insectmodel.extraction.animal import extract_animal
    from insectmodel.fitting.animal import FitSettings, fit_animal
    from insectmodel.fitting.corrected import fit_animal_corrected, write_corrected

    import insectmodel.fitting.corrected as corrected_module

    src = open(corrected_module.__file__).read()
    assert "virtual_lab" not in src.split('"""', 2)[2] and "ground_truth" not in src.split('"""', 2)[2]
    folder = REPO / ".test" / "raw_data" / "A"
    ex = extract_animal(folder, keep_traces=False)
    fs = FitSettings(bootstrap_replicates=10)
    thesis = fit_animal(ex.points, "A", fs)
    fit, corr = fit_animal_corrected(ex.points, ex.fatigue, folder, "A", fs, cs=CorrectionSettings(passive_drift=True))
    assert list(fit.parameters.columns) == list(thesis.parameters.columns)
    assert list(fit.parameters["parameter"]) == list(thesis.parameters["parameter"])
    items = corr.set_index("item")
    phi = float(items.loc["fatigue_phi", "value"])
    assert 0.0 < phi < 0.3  # the recording's session fatigue (virtual lab draws 0.05-0.15)
    k3 = float(corr.loc[corr["item"] == "k3_recoil", "value"].iloc[0])
    # the check (not the analysis) reads the generating value: the recoil k3 is close, the step's k3 is not
    import yaml

    k3_true = yaml.safe_load((REPO / ".test" / "ground_truth" / "A.yaml").read_text())["input"]["hill"]["k3"]
    k3_thesis = float(thesis.parameters.set_index("parameter").loc["k3", "value"])
    assert abs(k3 / k3_true - 1) < 0.03 and abs(k3_thesis / k3_true - 1) > 0.1
    assert float(fit.parameters.set_index("parameter").loc["k3", "value"]) == pytest.approx(k3, rel=1e-6)
    # .test records three force-length lengths for four passive read-outs: the thesis's passive points are kept
    assert corr["note"].str.contains("force-length lengths for 4 passive read-outs").any()
    p = fit.parameters.set_index("parameter")
    assert p.loc["k1", "value"] == thesis.parameters.set_index("parameter").loc["k1", "value"]
    fin = p[p["value"].notna()]
    assert fin["ci_low"].notna().all() and (fin["ci_low"] <= fin["ci_high"]).all()
    out = write_corrected(fit, corr, tmp_path)
    assert out["parameters"].name == "parameters_corrected.tsv" and out["corrections"].is_file()
