"""The virtual lab's true passive curves (generator 1.4, issue 13): Table 4.1's four-point estimates with the
read-out scatter removed (insectmodel.virtual_lab.passive_population), and the log-linear eq 3.1 fit that the
printed Table 4.1 shows the thesis used (fitting.curve_fits.fit_passive)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from insectmodel.fitting.curve_fits import FitFailed, fit_passive
from insectmodel.muscle import HillParameters
from insectmodel.reference import table_4_1
from insectmodel.virtual_lab.generate import make_animal, true_table_4_1_parameters
from insectmodel.virtual_lab.passive_calibration import readout_lengths_mm
from insectmodel.virtual_lab.passive_population import deconvolve, table_4_1_true_passive
from insectmodel.virtual_lab.settings import load_settings

L4 = np.array([1.21, 1.31, 1.41, 1.56])


def test_log_linear_fit_is_exact_on_eq_3_1_and_scores_ln_f():
    F = 2.5e-3 * np.exp(5.2 * L4)
    r = fit_passive(L4, F)
    assert r.params["k1"] == pytest.approx(2.5, rel=1e-9) and r.params["k2"] == pytest.approx(5.2, rel=1e-9)
    assert r.r2 == pytest.approx(1.0) and r.extra["method"] == "log_linear"
    G = F * np.exp([0.2, -0.1, -0.15, 0.1])
    y = np.log(G)
    yhat = np.polyval(np.polyfit(L4, y, 1), L4)
    assert fit_passive(L4, G).r2 == pytest.approx(1 - np.sum((y - yhat) ** 2) / np.sum((y - y.mean()) ** 2))
    assert fit_passive(L4, G, method="force").r2 != pytest.approx(fit_passive(L4, G).r2, abs=1e-6)


def test_log_linear_fit_names_a_non_positive_read_out():
    with pytest.raises(FitFailed, match=r"forces > 0.*-0.01 mN at 1.210 mm"):
        fit_passive(L4, [-0.01, 1.0, 1.5, 3.0])
    with pytest.raises(ValueError, match="log_linear, force"):
        fit_passive(L4, [0.5, 1.0, 1.5, 3.0], method="excel")


def test_no_scatter_gives_the_printed_curves_back():
    t = table_4_1()
    true, d = table_4_1_true_passive(L4, 0.0)
    assert np.allclose(true["k1"], t["k1"], rtol=1e-12) and np.allclose(true["k2"], t["k2"], rtol=1e-12)
    assert d.level_factor == pytest.approx(1.0) and d.k2_factor == pytest.approx(1.0)


def test_deconvolution_recovers_the_true_spread_of_a_population_fitted_from_noisy_read_outs():
    """An independent check of the moment algebra: a large population with a known true spread of level and k2,
    read out at the four lengths with log-normal scatter and fitted log-linearly; the deconvolved spread of the
    fits is the true one, the printed (fitted) one is wider."""
    rng = np.random.default_rng(5)
    n, sigma, Lbar = 4000, 0.15, L4.mean()
    level = math.log(1.4) + 0.25 * rng.standard_normal(n)  # ln F(Lbar), mN
    k2 = 5.0 + 0.4 * rng.standard_normal(n)
    lnF = level[:, None] + k2[:, None] * (L4[None, :] - Lbar) + sigma * rng.standard_normal((n, 4))
    fits = [fit_passive(L4, np.exp(row)) for row in lnF]
    k1_hat = np.array([f.params["k1"] for f in fits])
    k2_hat = np.array([f.params["k2"] for f in fits])
    true, d = deconvolve(k1_hat, k2_hat, L4, sigma)
    assert np.std(k2_hat, ddof=1) > 1.3 * 0.4  # the fits' spread includes the estimation scatter
    assert math.sqrt(d.k2_var_true) == pytest.approx(0.4, rel=0.06)
    assert math.sqrt(d.level_var_true) == pytest.approx(0.25, rel=0.04)
    assert np.std(true["k2"], ddof=1) == pytest.approx(0.4, rel=0.06)
    level_t = np.log(true["k1"].to_numpy() * 1e-3) + true["k2"].to_numpy() * Lbar
    assert np.std(level_t, ddof=1) == pytest.approx(0.25, rel=0.04)
    # each curve keeps its place: the ranks of level and k2 are unchanged
    assert (np.argsort(level_t) == np.argsort(np.log(k1_hat) + k2_hat * Lbar)).all()
    assert (np.argsort(true["k2"].to_numpy()) == np.argsort(k2_hat)).all()


def test_a_spread_no_larger_than_the_estimation_scatter_leaves_one_k2():
    t = table_4_1()
    big = math.sqrt(np.var(t["k2"], ddof=1) * np.sum((L4 - L4.mean()) ** 2)) * 1.01
    true, d = table_4_1_true_passive(L4, big)
    assert d.k2_var_true == 0.0 and d.k2_factor == 0.0
    assert np.allclose(true["k2"], t["k2"].mean())
    assert 0 < d.level_factor < 1 and true["k1"].max() / true["k1"].min() < t["k1"].max() / t["k1"].min()


def test_the_lab_generates_the_deconvolved_curves_and_only_the_passive_ones_change():
    st = load_settings()
    pp = st["muscle"]["passive_population"]
    assert pp["model"] == "deconvolved"
    true, _ = table_4_1_true_passive(readout_lengths_mm(st), float(pp["readout_sd_ln"]))
    for a in ("A", "H"):
        h = true_table_4_1_parameters(a, st)
        printed = HillParameters.from_table_4_1(a)
        assert h.k1 == pytest.approx(true.loc[a, "k1"]) and h.k2 == pytest.approx(true.loc[a, "k2"])
        assert (h.k1, h.k2) != (printed.k1, printed.k2)
        assert {k: v for k, v in h.to_dict().items() if k not in ("k1", "k2")} == \
            {k: v for k, v in printed.to_dict().items() if k not in ("k1", "k2")}
        assert make_animal(a, 7, st).hill == h
    old = {**st, "muscle": {**st["muscle"], "passive_population": {"model": "printed"}}}
    assert true_table_4_1_parameters("A", old) == HillParameters.from_table_4_1("A")
    bad = {**st, "muscle": {**st["muscle"], "passive_population": {"model": "shrunk"}}}
    with pytest.raises(ValueError, match="printed or deconvolved"):
        true_table_4_1_parameters("A", bad)
