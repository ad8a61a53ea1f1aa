"""Chapter 4 pooled tables."""

import numpy as np
import pandas as pd
import pytest

from insectmodel.fitting import FitSettings, fit_animal
from insectmodel.fitting.synthetic import points_from_parameters
from insectmodel.muscle import HillParameters
from insectmodel.population import tables as T
from insectmodel.population.figures import force_difference_fa, force_difference_fl, power_law_fit
from insectmodel.reference import item, table_4_1


def test_spearman_on_printed_table_4_1_finds_exactly_the_thesis_pairs():
    sp = T.spearman_pairs(table_4_1())
    assert len(sp) == 45
    found = {tuple(sorted((r.parameter_a, r.parameter_b))) for r in sp[sp.significant].itertuples()}
    published = {tuple(sorted(p)) for p in item("spearman_chapter_4")["significant_pairs"]}
    assert found == published
    # a looser alpha admits more pairs: the threshold is what selects them
    assert T.spearman_pairs(table_4_1(), alpha=0.05).significant.sum() > 2
    # pairs of one fit are named (k1-k2 share eq 3.1; B and curv_hyp come from different fits)
    by_pair = sp.set_index(["parameter_a", "parameter_b"])["same_fit"]
    assert by_pair[("k1", "k2")] == "passive force (eq 3.1)"
    assert by_pair[("v0", "c_neg")].startswith("lengthening")
    assert by_pair[("B", "curv_hyp")] == ""


def test_spearman_alpha_is_derived_from_the_nominal_alpha_and_45_pairs():
    a = T.spearman_alpha()
    assert a == pytest.approx(1 - 0.95 ** (1 / 45), rel=1e-12)
    printed = float(item("spearman_chapter_4")["alpha"])
    assert round(a, 5) == printed  # 0.0011392 rounds to the printed 0.00114
    assert T.spearman_alpha(0.05, 1) == pytest.approx(0.05)  # one test: no correction
    t = T.spearman_alpha_table()
    assert list(t.quantity) == ["alpha"] and int(t.n_pairs.iloc[0]) == 45
    with pytest.raises(ValueError, match="nominal"):
        T.spearman_alpha(1.5, 45)


def test_fold_variation_row_reproduces_the_printed_row():
    t = T.table_4_1(table_4_1())
    fold = t.set_index("animal").loc[T.FOLD_LABEL]
    printed = item("table_4_1")["fold_variation"]
    for k, v in zip(item("table_4_1")["columns"], printed):
        # printed to one decimal; Fmax 197/54 = 3.648 is printed 3.7
        assert fold[k] == pytest.approx(v, abs=0.06), k


def test_r2_summary_and_recovery_table():
    rec, ideal, truth, qual = {}, {}, {}, {}
    for i, a in enumerate("ACE"):
        p = HillParameters.from_table_4_1(a)
        truth[a] = p.to_dict()
        f0 = fit_animal(points_from_parameters(p), a, FitSettings(bootstrap_replicates=0))
        f1 = fit_animal(points_from_parameters(p, noise_rel=0.01, seed=i), a,
                        FitSettings(bootstrap_replicates=30, bootstrap_seed=3))
        ideal[a], rec[a], qual[a] = f0.parameters, f1.parameters, f1.quality
    r2 = T.r2_summary(qual).set_index("curve")
    assert r2.loc["passive", "n"] == 3 and 0.9 < r2.loc["passive", "mean"] <= 1.0
    tab = T.recovery_table(rec, ideal, truth)
    assert len(tab) == 30
    row = tab[(tab.animal == "C") & (tab.parameter == "Fmax")].iloc[0]
    assert row.ideal_value == pytest.approx(truth["C"]["Fmax"], rel=1e-6)
    assert row.rel_error_vs_ideal == pytest.approx((row.recovered_value - row.ideal_value) / row.ideal_value)
    s = T.recovery_summary(tab).set_index("parameter")
    assert list(s.index)[-1] == "all" and 0 <= s.loc["all", "coverage_ideal"] <= 1
    assert s.loc["Fmax", "median_abs_rel_error"] < 0.05


def test_power_law_and_force_difference_helpers():
    k2 = np.array([4.0, 5.0, 6.0])
    a, b, r2 = power_law_fit(k2, 3.0 * k2**-2.5)
    assert a == pytest.approx(3.0) and b == pytest.approx(-2.5) and r2 == pytest.approx(1.0)
    # Fig 4.9/4.10 text: the force difference rises with A and B, falls with curv_hyp in the muscles' range
    t = table_4_1()
    assert force_difference_fa(t.A.max(), t.B.median()) > force_difference_fa(t.A.min(), t.B.median())
    assert force_difference_fa(t.A.median(), t.B.max()) > force_difference_fa(t.A.median(), t.B.min())
    d = force_difference_fl(np.linspace(t.curv_hyp.min(), t.curv_hyp.max(), 5))
    assert d[-1] < d[1]


def test_force_length_r2_per_level_as_the_thesis_reports_it():
    """Section 3.3.4 reports the R^2 of eq 3.29 fitted to each activation level alone: the quality table
    has one row per level (equal to a stand-alone one-level fit), and the R^2 summary pools them."""
    from insectmodel.fitting.curve_fits import fit_freq_one_level

    p = HillParameters.from_table_4_1("B")
    pts = points_from_parameters(p, noise_rel=0.03, seed=5)
    fit = fit_animal(pts, "B", FitSettings(bootstrap_replicates=0))
    q = fit.quality.set_index("curve")
    fl = pts[pts.curve == "force_length"]
    for act, name in ((0.2, "force_length_level_40Hz"), (0.4, "force_length_level_80Hz")):
        m = np.isclose(fl.activation, act)
        _, r2 = fit_freq_one_level(fl.length_mm[m], fl.force_mN[m] / fit.chain.params["Fmax"])
        assert q.loc[name, "r2"] == pytest.approx(r2, rel=1e-12)
        assert q.loc[name, "n_points"] == m.sum()
    # the final one-curv_hyp model over both levels is its own row, with its own number
    assert q.loc["force_length", "n_points"] == len(fl)
    assert q.loc["force_length", "r2"] not in (q.loc["force_length_level_40Hz", "r2"], q.loc["force_length_level_80Hz", "r2"])
    other = fit_animal(points_from_parameters(HillParameters.from_table_4_1("H"), noise_rel=0.03, seed=6), "H",
                       FitSettings(bootstrap_replicates=0)).quality
    s = T.r2_summary({"B": fit.quality, "H": other}).set_index("curve")
    per_level = pd.concat([qq[qq.curve.str.startswith("force_length_level_")] for qq in (fit.quality, other)])
    assert s.loc["force_length_per_level", "n"] == 4
    assert s.loc["force_length_per_level", "mean"] == pytest.approx(per_level.r2.mean())
    assert s.loc["force_length_per_level", "sd"] == pytest.approx(per_level.r2.std(ddof=1))


def test_fig_3_16_at_print_resolution_with_and_without_a_lengthening_fit(tmp_path):
    import math

    from PIL import Image

    from insectmodel.population.figures import FIGURE_DPI, fig_3_16
    p = HillParameters.from_table_4_1("D")
    pts = points_from_parameters(p)
    ok = fig_3_16("D", pts, p.to_dict(), tmp_path / "ok.png")
    failed = fig_3_16("D", pts, dict(p.to_dict(), v0=math.nan, c_neg=math.nan), tmp_path / "failed.png")
    for path in (ok, failed):
        w, h = Image.open(path).size
        assert FIGURE_DPI >= 300 and w > 2000 and h > 500  # four panels at print resolution
    assert ok.read_bytes() != failed.read_bytes()  # the failed lengthening branch is visibly different


def test_chapter_4_ranges_cover_the_registered_quantities_and_resolve_in_the_reference():
    from insectmodel.report import registry
    from insectmodel.report.compare import Tolerance, compare_keyed
    r = T.chapter_4_ranges(table_4_1())
    assert set(r.quantity) == set(registry.CHAPTER_4_RANGE_QUANTITIES)
    spec = next(i for i in registry.REGISTRY if i.key == "chapter_4_ranges").keyed
    cmp = compare_keyed("chapter_4_ranges", r, item("hill_curve_checks_chapter_4"), spec, Tolerance(rel=0.05, abs=0.0))
    assert cmp.n_compared == len(registry.CHAPTER_4_RANGE_QUANTITIES)
    # from the printed Table 4.1 the text's numbers come back within 5 % except the Fig 4.3b read-off
    # (force at act 0.2 'from 20 mN': 16.0 mN) and the amplitude/fold values the text rounds
    beyond = {row for row, cells in zip(cmp.rows, cmp.cells) if cells[0].beyond}
    assert "force_at_activation_0_2_mN.range.0" in beyond and len(beyond) <= 5
    # a perturbed parameter matrix moves the ranges (the table is computed, not read back)
    m = table_4_1().copy()
    m.loc["H", "k3"] = 40.0
    assert T.chapter_4_ranges(m).set_index("quantity").loc["k3_N_mm2.range.1", "value"] == 40.0


def test_recovery_table_splits_the_bias_and_shows_the_corrected_estimate_beside_the_thesiss():
    def table(vals, lo, hi):
        return pd.DataFrame({"parameter": list(vals), "value": list(vals.values()),
                             "ci_low": [vals[k] * lo for k in vals], "ci_high": [vals[k] * hi for k in vals]})

    truth = {"A": {"Fmax": 100.0, "k3": 12.0}}
    ideal = {"A": table({"Fmax": 96.0, "k3": 10.5}, 1, 1)}
    rec = {"A": table({"Fmax": 95.0, "k3": 10.4}, 0.99, 1.01)}
    cor = {"A": table({"Fmax": 99.5, "k3": 11.9}, 0.98, 1.02)}
    tab = T.recovery_table(rec, ideal, truth, cor).set_index("parameter")
    assert tab.loc["Fmax", "bias_procedure_rel"] == pytest.approx(-0.04)
    assert tab.loc["k3", "bias_procedure_rel"] == pytest.approx(-0.125)
    assert tab.loc["k3", "corrected_rel_error_vs_input"] == pytest.approx(-0.1 / 12)
    assert bool(tab.loc["k3", "corrected_input_in_ci"]) and not bool(tab.loc["k3", "input_in_ci"])
    assert "release step" in tab.loc["k3", "cause"] and "Gompertz" in tab.loc["Fmax", "cause"]
    s = T.recovery_summary(tab.reset_index()).set_index("parameter")
    assert s.loc["k3", "coverage_input_corrected"] == 1.0 and s.loc["k3", "coverage_input"] == 0.0
    assert s.loc["Fmax", "median_bias_procedure_rel"] == pytest.approx(-0.04)

def test_fig_3_11_draws_panel_a_and_figures_mark_failed_fits(tmp_path, monkeypatch):
    """Issue 13: Fig 3.11 panel a from the muscle's own per-level points (not left out); a failed fit is
    marked in the panel instead of leaving it without a curve."""
    import math

    import pandas as pd
    from PIL import Image

    from insectmodel.population import figures as FG
    p = HillParameters.from_table_4_1("A")
    pts = points_from_parameters(p)
    levels = sorted(pts[pts["curve"] == "force_length"]["activation"].dropna().unique())
    inter = pd.DataFrame([{"quantity": "freq_act", "activation": a, "value": float(p.curves().length.frequency(a)),
                           "unit": "1/mm"} for a in levels])
    ok = FG.fig_3_11("A", p.to_dict(), inter, tmp_path / "ok.png", pts)
    without_a = FG.fig_3_11("A", p.to_dict(), inter, tmp_path / "no_points.png")
    assert Image.open(ok).size[0] > 3000  # four panels at 300 dpi
    assert ok.read_bytes() != without_a.read_bytes()  # panel a shows the points and the per-level curves
    marks = []
    real = FG._failed
    monkeypatch.setattr(FG, "_failed", lambda ax, what: (marks.append(what), real(ax, what)))
    for fig in (FG.fig_3_4, FG.fig_3_9, FG.fig_3_12):
        fig("A", pts, p.to_dict(), tmp_path / f"{fig.__name__}_ok.png")
        assert not marks, f"{fig.__name__} marked a failure although every fit exists"
        fig("A", pts, {k: math.nan for k in p.to_dict()}, tmp_path / f"{fig.__name__}_failed.png")
        assert marks, f"{fig.__name__} did not mark the failed fit"
        marks.clear()
