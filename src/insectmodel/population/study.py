"""Pooled statistics of the population study (issue 17; docs/population-study.md).

Inputs are what the analysis side made from the synthetic animals' raw recordings (fitted parameters, the
chapter-5 NRMSD of the four configurations) and, for scoring only, the population model (the generating
rank correlations: which pairs are "true"). Nothing here reads the drawn parameters or any other ground truth
of the virtual lab.

Per replicate r and subsample size N (the first N animals of the replicate's population):

* ``detections``: the chapter-4 Spearman test (:func:`insectmodel.population.tables.spearman_pairs`, the
  thesis's alpha) of every pair over the N animals' fitted parameters;
* ``power``: per N and pair, the share of replicates in which the pair is significant, and per N the share of
  replicates in which at least one null pair (generating |rho| <= ``null_max_abs_rho``) is (family-wise false
  positives);
* ``spread``: per N and parameter, the SD of log|x| over the N animals and the fold-variation (Table 4.1's
  last row), summarised over replicates;
* ``nrmsd_order``: per replicate and N, the configurations ranked by their mean overall NRMSD (mean over
  muscles of each muscle's mean over trials, as Fig 5.6) and whether the ranking equals the thesis's.
"""

from __future__ import annotations

import itertools
import math
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy.stats import beta

from insectmodel.muscle.parameters import TABLE_4_1_COLUMNS
from insectmodel.population.synthetic import PopulationModel
from insectmodel.population.tables import fold_variation, spearman_alpha, spearman_pairs

PAIR_CLASSES = ("true", "null", "weak")


def pair_classes(model: PopulationModel, true_min_abs_rho: float, null_max_abs_rho: float) -> pd.DataFrame:
    """The model's pairs with their generating rank correlation and class: ``true`` (|rho| >= true_min),
    ``null`` (|rho| <= null_max: a finding is a false positive) or ``weak`` (in between: reported, not
    scored)."""
    if not 0.0 <= null_max_abs_rho < true_min_abs_rho <= 1.0:
        raise ValueError(f"population_study: need 0 <= null_max_abs_rho < true_min_abs_rho <= 1, got "
                         f"{null_max_abs_rho!r}, {true_min_abs_rho!r}")
    t = model.pair_table()
    a = t["generating_rho"].abs()
    t["pair_class"] = np.where(a >= true_min_abs_rho, "true", np.where(a <= null_max_abs_rho, "null", "weak"))
    return t


def clopper_pearson(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Exact binomial interval of a proportion k/n."""
    if n == 0:
        return math.nan, math.nan
    a = (1.0 - level) / 2.0
    lo = 0.0 if k == 0 else float(beta.ppf(a, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1.0 - a, k + 1, n - k))
    return lo, hi


def detections(fitted: Mapping[int, pd.DataFrame], sizes: Sequence[int], classes: pd.DataFrame,
               alpha: float | None = None) -> pd.DataFrame:
    """Spearman test of every pair per replicate and size. ``fitted``: replicate -> animals x parameters
    matrix of that replicate's population in animal order (the nested subsample N = its first N rows)."""
    alpha = spearman_alpha() if alpha is None else float(alpha)
    cls = classes.set_index(["parameter_a", "parameter_b"])
    rows = []
    for rep in sorted(fitted):
        m = fitted[rep]
        for n in sizes:
            if n > len(m):
                raise ValueError(f"replicate {rep}: size {n} > the {len(m)} animals of its population")
            sp = spearman_pairs(m.iloc[:n], alpha)
            for r in sp.itertuples():
                c = cls.loc[(r.parameter_a, r.parameter_b)]
                rows.append(dict(replicate=rep, N=n, parameter_a=r.parameter_a, parameter_b=r.parameter_b,
                                 n_animals=r.n, rho=r.rho, p=r.p, significant=bool(r.significant),
                                 generating_rho=float(c["generating_rho"]), pair_class=str(c["pair_class"])))
    return pd.DataFrame(rows)


def power(det: pd.DataFrame, level: float = 0.95) -> pd.DataFrame:
    """Per N: detection probability of every true pair (and of every other pair, for the record) and the
    family-wise false-positive probability (any null pair significant), with exact binomial intervals over the
    replicates."""
    rows = []
    for n, d in det.groupby("N", sort=True):
        n_rep = int(d["replicate"].nunique())
        for (a, b), g in d.groupby(["parameter_a", "parameter_b"], sort=False):
            k = int(g["significant"].sum())
            lo, hi = clopper_pearson(k, n_rep, level)
            rows.append(dict(N=int(n), quantity="detect_pair", pair=f"{a}-{b}", pair_class=g["pair_class"].iloc[0],
                             generating_rho=float(g["generating_rho"].iloc[0]), n_replicates=n_rep, n_hits=k,
                             probability=k / n_rep, ci_low=lo, ci_high=hi,
                             median_rho=float(g["rho"].median())))
        null = d[d["pair_class"] == "null"]
        if len(null):
            k = int(null.groupby("replicate")["significant"].any().sum())
            lo, hi = clopper_pearson(k, n_rep, level)
            rows.append(dict(N=int(n), quantity="any_false_pair", pair="any null pair", pair_class="null",
                             generating_rho=0.0, n_replicates=n_rep, n_hits=k, probability=k / n_rep, ci_low=lo,
                             ci_high=hi, median_rho=math.nan))
        true = d[d["pair_class"] == "true"]
        if len(true):
            k = int(true.groupby("replicate")["significant"].all().sum())
            lo, hi = clopper_pearson(k, n_rep, level)
            rows.append(dict(N=int(n), quantity="all_true_pairs", pair="every true pair", pair_class="true",
                             generating_rho=math.nan, n_replicates=n_rep, n_hits=k, probability=k / n_rep, ci_low=lo,
                             ci_high=hi, median_rho=math.nan))
    return pd.DataFrame(rows)


def spread(fitted: Mapping[int, pd.DataFrame], sizes: Sequence[int], model: PopulationModel | None = None,
           parameters: Sequence[str] = TABLE_4_1_COLUMNS) -> pd.DataFrame:
    """Per N and parameter: the spread of the fitted values over the N animals (SD of log|x|, fold-variation,
    median), as mean and 5-95 % range over replicates; ``model_log_sd`` is the generating marginal's."""
    per = []
    for rep in sorted(fitted):
        m = fitted[rep]
        for n in sizes:
            sub = m.iloc[:n][list(parameters)].astype(float)
            fold = fold_variation(sub)
            for p in parameters:
                x = sub[p].to_numpy(float)
                x = x[np.isfinite(x)]
                lx = np.log(np.abs(x)) if x.size else np.array([])
                per.append(dict(replicate=rep, N=n, parameter=p, n_fitted=int(x.size),
                                log_sd=float(lx.std(ddof=1)) if x.size > 1 else math.nan,
                                fold=float(fold[p]), median=float(np.median(x)) if x.size else math.nan))
    per = pd.DataFrame(per)
    sd_of = dict(zip(model.parameters, model.log_sd)) if model is not None else {}
    rows = []
    for (n, p), g in per.groupby(["N", "parameter"], sort=False):
        r = dict(N=int(n), parameter=p, n_replicates=int(len(g)), model_log_sd=sd_of.get(p, math.nan))
        for col in ("log_sd", "fold", "median"):
            v = g[col].dropna().to_numpy(float)
            r[f"{col}_mean"] = float(v.mean()) if v.size else math.nan
            r[f"{col}_p05"] = float(np.quantile(v, 0.05)) if v.size else math.nan
            r[f"{col}_p95"] = float(np.quantile(v, 0.95)) if v.size else math.nan
        r["n_fitted_min"] = int(g["n_fitted"].min())
        rows.append(r)
    out = pd.DataFrame(rows)
    order = {p: i for i, p in enumerate(parameters)}
    return out.sort_values(["N", "parameter"], key=lambda s: s.map(order) if s.name == "parameter" else s,
                           kind="mergesort").reset_index(drop=True)


def thesis_order(reference_rows: Mapping[str, Sequence[float]], configurations: Sequence[str]) -> list[str]:
    """The configurations ranked by the thesis's overall NRMSD (reference item ``fig_5_6``), best first."""
    missing = [c for c in configurations if c not in reference_rows]
    if missing:
        raise ValueError(f"reference fig_5_6 has no row for {', '.join(missing)}")
    return sorted(configurations, key=lambda c: float(reference_rows[c][0]))


def nrmsd_order(nrmsd: pd.DataFrame, order: Sequence[str]) -> pd.DataFrame:
    """Per replicate and N: each configuration's mean overall NRMSD (mean over muscles of each muscle's mean
    over its trials), the ranking, and whether it keeps the thesis's ``order`` exactly and whether the thesis's
    best configuration is best. ``nrmsd``: columns replicate, N, animal, configuration, nrmsd_pct."""
    need = {"replicate", "N", "animal", "configuration", "nrmsd_pct"}
    if not need <= set(nrmsd.columns):
        raise ValueError(f"NRMSD table lacks column(s) {', '.join(sorted(need - set(nrmsd.columns)))}")
    order = list(order)
    per_muscle = nrmsd.groupby(["replicate", "N", "configuration", "animal"], sort=True)["nrmsd_pct"].mean()
    means = per_muscle.groupby(["replicate", "N", "configuration"]).mean().unstack("configuration")
    n_muscles = per_muscle.groupby(["replicate", "N", "configuration"]).size().unstack("configuration")
    rows = []
    for (rep, n), r in means.iterrows():
        vals = {c: float(r.get(c, math.nan)) for c in order}
        complete = all(math.isfinite(v) for v in vals.values())
        ranked = sorted(order, key=lambda c: vals[c]) if complete else []
        rows.append(dict(replicate=int(rep), N=int(n), n_muscles=int(n_muscles.loc[(rep, n)].min()),
                         **{f"{c}_pct": vals[c] for c in order},
                         ranking=" < ".join(ranked), thesis_ranking=" < ".join(order),
                         keeps_order=bool(complete and ranked == order),
                         best_is_thesis_best=bool(complete and ranked[0] == order[0]),
                         keeps_first_two=bool(complete and ranked[:2] == order[:2])))
    return pd.DataFrame(rows)


def order_summary(orders: pd.DataFrame, level: float = 0.95) -> pd.DataFrame:
    """Per N: share of replicates keeping the thesis's NRMSD order (exactly; the first two; the best)."""
    rows = []
    for n, g in orders.groupby("N", sort=True):
        k_rep = int(len(g))
        for q in ("keeps_order", "keeps_first_two", "best_is_thesis_best"):
            k = int(g[q].sum())
            lo, hi = clopper_pearson(k, k_rep, level)
            rows.append(dict(N=int(n), quantity=q, n_replicates=k_rep, n_hits=k, probability=k / k_rep,
                             ci_low=lo, ci_high=hi))
    return pd.DataFrame(rows)


def all_pairs(parameters: Sequence[str] = TABLE_4_1_COLUMNS) -> list[tuple[str, str]]:
    return list(itertools.combinations(parameters, 2))
