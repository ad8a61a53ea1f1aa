"""Population study (issue 17): the population model, its draws, the pooled power / spread / NRMSD-order
statistics on hand-made cases, the pooled step on prepared inputs, and the report section."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pandas as pd
import pytest
from scipy.stats import spearmanr

from insectmodel import reference
from insectmodel.muscle.parameters import TABLE_4_1_COLUMNS
from insectmodel.population import study as ST
from insectmodel.population import synthetic as S
from insectmodel.population.study_jobs import (
    CH5_CONFIGURATIONS,
    gather_activation,
    gather_fits,
    hill_with_fallback,
    replicate_seed,
    study_settings,
    summarise,
)

P = list(TABLE_4_1_COLUMNS)


@pytest.fixture(scope="module")
def fitted_like():
    """Ten animals x ten parameters in the shape of Table 4.1 (the printed table: only its values' shape is
    used, as stand-in for the fitted animals)."""
    return reference.table_4_1()[P].astype(float)


@pytest.fixture(scope="module")
def model_all(fitted_like):
    return S.fit_population_model(fitted_like, pairs="all")


def test_spearman_pearson_conversion_round_trips_and_matches_a_bivariate_normal():
    rho = np.linspace(-0.95, 0.95, 11)
    assert np.allclose(S.pearson_to_spearman(S.spearman_to_pearson(rho)), rho)
    rng = np.random.default_rng(3)
    r = float(S.spearman_to_pearson(0.6))
    z = rng.multivariate_normal([0, 0], [[1, r], [r, 1]], size=40000)
    assert spearmanr(z[:, 0], z[:, 1])[0] == pytest.approx(0.6, abs=0.01)


def test_nearest_correlation_repairs_an_indefinite_matrix_and_keeps_a_valid_one():
    bad = np.array([[1.0, 0.9, -0.9], [0.9, 1.0, 0.9], [-0.9, 0.9, 1.0]])
    assert np.linalg.eigvalsh(bad).min() < 0
    fixed = S.nearest_correlation(bad)
    assert np.allclose(np.diag(fixed), 1.0) and np.allclose(fixed, fixed.T)
    assert np.linalg.eigvalsh(fixed).min() >= 1e-6 * 0.999
    assert np.abs(fixed - bad).max() < 0.5  # near, not the identity
    np.linalg.cholesky(fixed)
    good = np.array([[1.0, 0.3], [0.3, 1.0]])
    assert np.array_equal(S.nearest_correlation(good), good)


def test_model_keeps_only_significant_pairs_or_all(fitted_like, model_all):
    sig = S.fit_population_model(fitted_like, pairs="significant")
    from insectmodel.population.tables import spearman_pairs

    found = {(r.parameter_a, r.parameter_b) for r in spearman_pairs(fitted_like).itertuples() if r.significant}
    assert found  # the printed table has significant pairs (k1-k2, B-curv_hyp)
    t = sig.pair_table()
    nonzero = {(r.parameter_a, r.parameter_b) for r in t.itertuples() if r.copula_r != 0.0}
    assert nonzero == found
    assert not sig.nearest_pd_applied
    # all 45: the rank correlations of ten animals are not a valid joint correlation without the projection
    assert model_all.nearest_pd_applied
    np.linalg.cholesky(model_all.copula)
    g = model_all.pair_table()
    assert np.abs(g["generating_rho"] - g["source_rho"]).max() < 0.05


def test_marginals_and_rank_correlations_are_recovered_from_a_large_draw(model_all):
    x = model_all.draw(20000, np.random.default_rng(11))
    assert np.all(np.sign(x) == np.asarray(model_all.sign))
    lx = np.log(np.abs(x))
    se = np.asarray(model_all.log_sd) / np.sqrt(len(x))
    assert np.all(np.abs(lx.mean(axis=0) - np.asarray(model_all.log_mean)) < 5 * se)
    assert np.allclose(lx.std(axis=0, ddof=1), model_all.log_sd, rtol=0.03)
    g = model_all.generating_spearman
    for i, j in itertools.combinations(range(len(P)), 2):
        assert spearmanr(x[:, i], x[:, j])[0] == pytest.approx(g[i, j], abs=0.025), (P[i], P[j])


def test_draws_are_reproducible_from_their_seed_and_byte_identical(model_all, tmp_path):
    a = S.draw_population(model_all, 12, 5)
    b = S.draw_population(model_all, 12, 5)
    c = S.draw_population(model_all, 12, 6)
    pd.testing.assert_frame_equal(a, b)
    assert not np.allclose(a[P].to_numpy(), c[P].to_numpy())
    assert list(a["animal"]) == S.animal_ids(12) and a["virtual_lab_seed"].nunique() == 12
    S.write_population(a, tmp_path / "a.tsv")
    S.write_population(b, tmp_path / "b.tsv")
    assert (tmp_path / "a.tsv").read_bytes() == (tmp_path / "b.tsv").read_bytes()
    back = S.read_population(tmp_path / "a.tsv")
    assert np.array_equal(back[P].to_numpy(), a[P].to_numpy())  # the virtual lab reads back the exact draw
    S.write_model(model_all, tmp_path / "m.json")
    m2 = S.read_model(tmp_path / "m.json")
    assert np.array_equal(m2.copula, model_all.copula) and m2.log_sd == model_all.log_sd
    assert replicate_seed(17017, 0) == replicate_seed(17017, 0) != replicate_seed(17017, 1)


def test_bad_fitted_matrices_are_refused_with_the_parameter_named(fitted_like):
    m = fitted_like.copy()
    m.loc[m.index[0], "v0"] = -m.loc[m.index[0], "v0"]
    with pytest.raises(ValueError, match="parameter v0 changes sign"):
        S.fit_population_model(m)
    m = fitted_like.copy()
    m.loc[m.index[:8], "k3"] = np.nan
    with pytest.raises(ValueError, match="parameter k3 is fitted for 2 animal"):
        S.fit_population_model(m)
    with pytest.raises(ValueError, match="pairs must be one of"):
        S.fit_population_model(fitted_like, pairs="some")


def _model_with(pairs: dict[tuple[str, str], float]) -> S.PopulationModel:
    r = np.eye(len(P))
    for (a, b), v in pairs.items():
        i, j = P.index(a), P.index(b)
        r[i, j] = r[j, i] = v
    return S.PopulationModel(tuple(P), (1.0,) * len(P), (0.0,) * len(P), (1.0,) * len(P), r.copy(), r, ("x",),
                             "significant", False)


def test_power_on_a_hand_made_case():
    """Two replicates of ten animals: k1-k2 is a true pair, found in replicate 0 (perfectly monotone) and not in
    replicate 1; replicate 1 has a null pair (Fmax-A) perfectly monotone: P(find k1-k2) = 0.5, P(any false) = 0.5."""
    model = _model_with({("k1", "k2"): 0.9})
    classes = ST.pair_classes(model, 0.5, 0.05)
    assert classes.set_index(["parameter_a", "parameter_b"]).loc[("k1", "k2"), "pair_class"] == "true"
    assert (classes["pair_class"] == "null").sum() == 44
    rng = np.random.default_rng(0)
    base = rng.permuted(np.tile(np.arange(10.0), (len(P), 1)), axis=1).T + 1.0  # columns: random permutations
    m0 = pd.DataFrame(base.copy(), columns=P)
    m0["k2"] = 100.0 - m0["k1"]  # rho = -1: found
    m1 = pd.DataFrame(base.copy(), columns=P)
    m1["k2"] = [5, 1, 8, 3, 10, 2, 7, 4, 9, 6]
    m1["k1"] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]  # rho(k1, k2) small: not found
    m1["A"] = m1["Fmax"] * 2.0  # null pair with rho = 1: a false positive
    # keep every other pair of both replicates clear of the test (base permutations are random)
    det = ST.detections({0: m0, 1: m1}, [10], classes, alpha=0.00114)
    sig = det[det["significant"]]
    others = sig[~sig.apply(lambda r: (r.parameter_a, r.parameter_b) in {("k1", "k2"), ("Fmax", "A")}, axis=1)]
    assert others.empty, others  # the random permutations give no further findings at this alpha
    pw = ST.power(det).set_index(["quantity", "pair"])
    assert pw.loc[("detect_pair", "k1-k2"), "probability"] == 0.5
    assert pw.loc[("any_false_pair", "any null pair"), "probability"] == 0.5
    assert pw.loc[("detect_pair", "Fmax-A"), "probability"] == 0.5
    assert pw.loc[("all_true_pairs", "every true pair"), "n_hits"] == 1
    lo, hi = pw.loc[("detect_pair", "k1-k2"), ["ci_low", "ci_high"]]
    assert lo < 0.5 < hi and (lo, hi) == pytest.approx(ST.clopper_pearson(1, 2))


def test_clopper_pearson_bounds():
    assert ST.clopper_pearson(0, 10)[0] == 0.0 and ST.clopper_pearson(10, 10)[1] == 1.0
    lo, hi = ST.clopper_pearson(5, 10)
    assert lo == pytest.approx(0.187, abs=0.001) and hi == pytest.approx(0.813, abs=0.001)


def test_spread_of_a_hand_made_population():
    m = pd.DataFrame({p: np.exp(np.arange(4.0)) for p in P})
    m["c_neg"] = -m["c_neg"]
    sp = ST.spread({0: m}, [3, 4]).set_index(["N", "parameter"])
    assert sp.loc[(3, "k1"), "log_sd_mean"] == pytest.approx(1.0)  # log values 0, 1, 2
    assert sp.loc[(4, "c_neg"), "fold_mean"] == pytest.approx(np.exp(3.0))
    assert sp.loc[(4, "k1"), "log_sd_mean"] == pytest.approx(np.std([0, 1, 2, 3], ddof=1))


def test_nrmsd_order_against_the_thesis_order():
    order = ST.thesis_order(reference.item("fig_5_6")["rows"], CH5_CONFIGURATIONS)
    rows_ref = reference.item("fig_5_6")["rows"]
    assert [float(rows_ref[c][0]) for c in order] == sorted(float(rows_ref[c][0]) for c in CH5_CONFIGURATIONS)
    assert order[0] == "muscle_specific"
    rows = []
    for rep, values in ((0, [10, 15, 18, 19]), (1, [10, 15, 19, 18]), (2, [16, 15, 18, 19])):
        for c, v in zip(order, values):
            for animal, dv in (("S001", -1.0), ("S002", 1.0)):
                rows.append(dict(replicate=rep, N=2, animal=animal, configuration=c, nrmsd_pct=v + dv))
    o = ST.nrmsd_order(pd.DataFrame(rows), order).set_index("replicate")
    assert o["keeps_order"].tolist() == [True, False, False]
    assert o["keeps_first_two"].tolist() == [True, True, False]
    assert o["best_is_thesis_best"].tolist() == [True, True, False]
    assert o.loc[0, "muscle_specific_pct"] == pytest.approx(10.0)
    s = ST.order_summary(o.reset_index()).set_index("quantity")
    assert s.loc["keeps_order", "probability"] == pytest.approx(1 / 3)


def _prepared_study(tmp_path, model):
    """Two replicates of four synthetic animals as the per-animal rules leave them (one animal failed)."""
    order = ST.thesis_order(reference.item("fig_5_6")["rows"], CH5_CONFIGURATIONS)
    animals = S.animal_ids(4)
    reps = {}
    for r in (0, 1):
        pop = S.draw_population(model, 4, 100 + r)
        d = tmp_path / f"rep_{r}"
        rep = {"animals": animals, "parameters": {}, "status": {}, "nrmsd": {}, "ch5_status": {}}
        for i, a in enumerate(animals):
            fd = d / "fits" / a
            fd.mkdir(parents=True)
            failed = r == 1 and i == 3
            vals = [np.nan] * len(P) if failed else [float(pop.loc[i, p]) * 1.1 for p in P]
            pd.DataFrame({"parameter": P, "value": vals, "unit": "1", "ci_low": np.nan, "ci_high": np.nan}).to_csv(
                fd / "parameters.tsv", sep="\t", index=False)
            (fd / "status.json").write_text(json.dumps({"animal": a, "valid": not failed, "fitted": not failed,
                                                        "reason": "failed validation: test" if failed else ""}))
            cd = d / "chapter_5" / a
            cd.mkdir(parents=True)
            (cd / "status.json").write_text(json.dumps({"animal": a, "ok": not failed,
                                                        "reason": "not fitted" if failed else ""}))
            pd.DataFrame({"animal": a, "paradigm": ["IM_all", "IT_phys"], "n_trials": 3, "tau_s": [0.04, 0.05],
                          "scaling": [5.0, 6.0]}).iloc[: 0 if failed else 2].to_csv(cd / "paradigms.tsv", sep="\t",
                                                                                  index=False)
            rows = []
            if not failed:
                for n in (3, 4):
                    if i < n:
                        for k, c in enumerate(order):
                            rows.append(dict(replicate_animal=i, N=n, animal=a, configuration=c, trial_id="T1",
                                             paradigm="IM_fixed", condition="IM", nrmsd_pct=10.0 + 3 * k + i))
            pd.DataFrame(rows, columns=["replicate_animal", "N", "animal", "configuration", "trial_id", "paradigm",
                                        "condition", "nrmsd_pct"]).to_csv(cd / "nrmsd.tsv", sep="\t", index=False)
            for key, path in (("parameters", fd / "parameters.tsv"), ("status", fd / "status.json"),
                              ("nrmsd", cd / "nrmsd.tsv"), ("ch5_status", cd / "status.json"),
                              ("paradigms", cd / "paradigms.tsv")):
                rep.setdefault(key, {})[a] = path
        fits = gather_fits(animals, rep["parameters"], rep["status"], d / "fits.tsv")
        assert fits["usable"].tolist() == [True, True, True, r == 0]
        act = gather_activation(animals, rep["paradigms"], rep["ch5_status"], d / "activation.tsv")
        assert act.loc[0, "tau_it_s"] == 0.05 and act["ok"].sum() == (4 if r == 0 else 3)
        reps[r] = {"fits": d / "fits.tsv", "activation": d / "activation.tsv", "nrmsd": list(rep["nrmsd"].values())}
    return reps


def test_the_pooled_step_on_prepared_inputs_is_complete_and_byte_identical(tmp_path, model_all):
    S.write_model(model_all, tmp_path / "model.json")
    ST.pair_classes(_model_with({("k1", "k2"): 0.9}), 0.5, 0.05).to_csv(tmp_path / "pairs.tsv", sep="\t",
                                                                         index=False)
    reps = _prepared_study(tmp_path / "in", model_all)
    outs = []
    for k in (1, 2):
        out = {q: str(tmp_path / f"out{k}" / f"{q}.tsv") for q in
               ("detections", "power", "spread", "nrmsd_order", "order_summary", "animals")}
        out["figure"] = str(tmp_path / f"out{k}" / "power.png")
        res = summarise(tmp_path / "model.json", tmp_path / "pairs.tsv", reps, [3, 4], out, protocol_note="test")
        outs.append(out)
    for q in ("detections", "power", "spread", "nrmsd_order", "order_summary", "animals"):
        assert open(outs[0][q], "rb").read() == open(outs[1][q], "rb").read(), q
    assert (tmp_path / "out1" / "power.svg").read_bytes() == (tmp_path / "out2" / "power.svg").read_bytes()
    a = res["animals"]
    assert len(a) == 8 and a["fitted"].sum() == 7
    assert "failed validation" in a.set_index(["replicate", "animal"]).loc[(1, "S004"), "reason"]
    det = res["detections"]
    assert set(det["N"]) == {3, 4} and len(det) == 2 * 2 * 45
    assert set(det["pair_class"]) == {"true", "null"}  # read back as text, not as booleans / missing values
    pw = res["power"]
    assert set(pw["quantity"]) == {"detect_pair", "any_false_pair", "all_true_pairs"}
    # the failed animal is not silently dropped: its replicate's N = 4 test ran on three animals
    assert set(det[(det["replicate"] == 1) & (det["N"] == 4)]["n_animals"]) == {3}
    o = res["nrmsd_order"]
    assert o["keeps_order"].all() and set(o["N"]) == {3, 4}
    assert set(o[o["replicate"] == 1]["n_muscles"]) == {3}


def test_study_settings_merge_the_scale_and_refuse_an_unknown_one():
    cfg = {"population_study": {"scale": "default", "seed": 1, "pairs": "all", "true_min_abs_rho": 0.5,
                                "null_max_abs_rho": 0.05, "virtual_lab_settings": "x", "bootstrap_replicates": 0,
                                "scales": {"default": {"sizes": [20, 10], "replicates": 2, "note": ""},
                                           "full": {"sizes": [10, 80], "replicates": 9, "note": ""}}}}
    s = study_settings(cfg)
    assert s["sizes"] == [10, 20] and s["n_max"] == 20 and s["replicates"] == 2
    cfg["population_study"]["scale"] = "huge"
    with pytest.raises(ValueError, match="'huge' is not one of the scales"):
        study_settings(cfg)


def test_the_index_shows_the_population_study_only_where_it_ran(tmp_path):
    import matplotlib.pyplot as plt

    from insectmodel.plotting import save_figure
    from insectmodel.report import build, registry

    results, assets = tmp_path / "results", tmp_path / "reports" / "assets"
    assert build._population_study(results, assets, "assets") is None
    fig = results / registry.POPULATION_STUDY_FIGURE
    save_figure(plt.figure(), fig, dpi=20)
    pd.DataFrame({"N": [10], "probability": [0.5]}).to_csv(fig.parent / "power.tsv", sep="\t", index=False)
    view = build._population_study(results, assets, "assets")
    assert view["figure"] == "assets/population_study_power.png" and (assets / "population_study_power.png").is_file()
    assert [t["name"] for t in view["tables"]] == ["power.tsv"]


def test_a_parameter_a_fit_did_not_give_is_the_replicate_mean_and_recorded():
    fits = pd.DataFrame({"animal": ["S001", "S002", "S003"], "usable": [True, True, False], "reason": ""})
    for k, p in enumerate(P):
        fits[p] = [1.0 + k, 3.0 + k, 100.0]
    fits["c_neg"] = [-1.0, -2.0, -100.0]
    fits.loc[0, "v0"] = np.nan
    hill, subst = hill_with_fallback(fits, "S001")
    assert hill.v0 == pytest.approx(fits.loc[1, "v0"])  # the unusable S003 is no donor
    assert [r["parameter"] for r in subst] == ["v0"]
    fits["v0"] = np.nan
    with pytest.raises(ValueError, match="parameter v0: no animal of the replicate"):
        hill_with_fallback(fits, "S002")
