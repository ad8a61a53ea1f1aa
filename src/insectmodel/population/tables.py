"""Chapter 4 pooled tables: Table 4.1 with its fold-variation row, the R^2 summary of chapter 3, the
Spearman analysis of all 45 parameter pairs (section 4.2.2), the weak correlations of section 4.4.1,
and the recovery table against the virtual lab's ground truth."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd
from insectmodel.fitting.parameter_table import FORCE_LENGTH_LEVEL_PREFIX, load_parameter_table
from insectmodel.muscle.parameters import TABLE_4_1_COLUMNS
from insectmodel.reference import item

FOLD_LABEL = "Fold-variation"


def write_table(df: pd.DataFrame, path: Path | str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, sep="\t", index=False, float_format="%.6g", lineterminator="\n")
    return path


def parameter_matrix(tables: Mapping[str, pd.DataFrame], column: str = "value") -> pd.DataFrame:
    """Animals x Table 4.1 parameters from per-animal parameter tables (``column``: value / ci_low / ci_high)."""
    rows = {}
    for animal, df in sorted(tables.items()):
        s = df.set_index("parameter")[column]
        rows[animal] = [float(s.get(k, math.nan)) for k in TABLE_4_1_COLUMNS]
    m = pd.DataFrame.from_dict(rows, orient="index", columns=list(TABLE_4_1_COLUMNS))
    m.index.name = "animal"
    return m


def read_parameter_tables(paths: Mapping[str, Path | str]) -> dict[str, pd.DataFrame]:
    return {a: load_parameter_table(p) for a, p in paths.items()}


def fold_variation(m: pd.DataFrame) -> pd.Series:
    """max |x| / min |x| per parameter across animals (Table 4.1's last row; c_neg is negative)."""
    a = m.abs()
    return a.max() / a.min()


def table_4_1(m: pd.DataFrame) -> pd.DataFrame:
    """Table 4.1: one row per animal plus the fold-variation row; first column 'animal'."""
    out = m.copy()
    out.loc[FOLD_LABEL] = fold_variation(m)
    out = out.reset_index().rename(columns={"index": "animal"})
    return out


R2_CURVES = {
    "passive": "passive",
    "force_activation": "force_activation",
    "force_length": "force_length",
    "force_length_per_level": "force_length_per_level",
    "force_velocity_40Hz": "force_velocity_40Hz",
    "force_velocity_60Hz": "force_velocity_60Hz",
    "force_velocity_80Hz": "force_velocity_80Hz",
    "series_elastic_linear": "series_elastic_linear",
    "series_elastic_analytic": "series_elastic_analytic",
    "vmax_activation": "vmax_activation",
}


def r2_summary(quality: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """Mean and SD of R^2 per curve across animals (successful fits only), with n and the range."""
    rows = []
    allq = pd.concat([q.assign(animal=a) for a, q in sorted(quality.items())], ignore_index=True)
    # force_length_per_level pools the per-level eq 3.29 fits of every animal (both activation levels):
    # the R^2 of section 3.3.4 (mean 0.96 +- 0.03); force_length is the final one-curv_hyp model
    per_level = allq["curve"].str.startswith(FORCE_LENGTH_LEVEL_PREFIX)
    pooled = {"force_length_per_level": per_level}
    curves = list(R2_CURVES) + sorted(set(allq["curve"]) - set(R2_CURVES) - {"force_velocity_lengthening"})
    for c in curves:
        sel = pooled.get(c, allq["curve"] == c)
        g = allq[sel & (allq["status"] == "ok")]
        r2 = pd.to_numeric(g["r2"], errors="coerce").dropna()
        n_failed = int((sel & (allq["status"] != "ok")).sum())
        if r2.empty and n_failed == 0:
            continue
        rows.append(dict(curve=c, mean=float(r2.mean()) if len(r2) else math.nan,
                         sd=float(r2.std(ddof=1)) if len(r2) > 1 else math.nan, n=int(len(r2)),
                         min=float(r2.min()) if len(r2) else math.nan, max=float(r2.max()) if len(r2) else math.nan,
                         n_failed=n_failed))
    return pd.DataFrame(rows, columns=["curve", "mean", "sd", "n", "min", "max", "n_failed"])


# The section 3.3 fit each parameter comes from. Two parameters of one fit share its errors (their
# estimates co-vary through the fit even where the muscles' true values do not), which is the first
# thing to check for a significant pair: column `same_fit` of the Spearman table.
FIT_OF_PARAMETER = {
    "k1": "passive force (eq 3.1)", "k2": "passive force (eq 3.1)",
    "k3": "series elasticity (eq 3.7)",
    "Fmax": "force-activation (eq 3.25)", "A": "force-activation (eq 3.25)", "B": "force-activation (eq 3.25)",
    "curv_hyp": "force-length (eq 3.28)",
    "vmax_inf": "vmax-activation (eq 3.35)",
    "v0": "lengthening force-velocity (eq 3.33, two points)", "c_neg": "lengthening force-velocity (eq 3.33, two points)",
}


def spearman_alpha(nominal: float | None = None, n_pairs: int | None = None) -> float:
    """Per-pair alpha for the multiple comparison of section 4.2.2 (Sidak): ``1 - (1 - nominal)^(1/n)``
    with the nominal 0.05 (reference file, ``spearman_chapter_4.nominal_alpha``) and n = 45 pairs of the ten
    Table 4.1 parameters; 0.0011392, which the thesis prints rounded as 0.00114."""
    if nominal is None:
        nominal = float(item("spearman_chapter_4")["nominal_alpha"])
    if n_pairs is None:
        n_pairs = len(list(itertools.combinations(TABLE_4_1_COLUMNS, 2)))
    if not (0 < nominal < 1 and n_pairs >= 1):
        raise ValueError(f"spearman_alpha: nominal must be in (0, 1) and n_pairs >= 1, got {nominal!r}, {n_pairs!r}")
    return 1.0 - (1.0 - nominal) ** (1.0 / n_pairs)


def spearman_alpha_table() -> pd.DataFrame:
    """The derived alpha with its inputs (compared with the printed 0.00114 in the report)."""
    n = len(list(itertools.combinations(TABLE_4_1_COLUMNS, 2)))
    nominal = float(item("spearman_chapter_4")["nominal_alpha"])
    return pd.DataFrame([dict(quantity="alpha", value=spearman_alpha(nominal, n), nominal_alpha=nominal, n_pairs=n,
                              method="Sidak: 1 - (1 - nominal)^(1/n_pairs)")])


def spearman_pairs(m: pd.DataFrame, alpha: float | None = None) -> pd.DataFrame:
    """Spearman rank correlation of every parameter pair across animals (section 4.2.2): rho, p
    (scipy's t-approximation, two-sided), whether p < alpha (default: derived from the nominal 0.05 over
    the 45 pairs, :func:`spearman_alpha`), and the fit both parameters come from when it is the same one
    (``same_fit``)."""
    from scipy.stats import spearmanr  # here, not at the top: most jobs that import this module need no scipy.stats

    if alpha is None:
        alpha = spearman_alpha()
    rows = []
    for a, b in itertools.combinations(TABLE_4_1_COLUMNS, 2):
        x, y = m[a].to_numpy(float), m[b].to_numpy(float)
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() >= 3:
            rho, p = spearmanr(x[ok], y[ok])
        else:
            rho, p = math.nan, math.nan
        same = FIT_OF_PARAMETER.get(a) if FIT_OF_PARAMETER.get(a) == FIT_OF_PARAMETER.get(b) else ""
        rows.append(dict(parameter_a=a, parameter_b=b, rho=float(rho), p=float(p), n=int(ok.sum()),
                         significant=bool(p < alpha) if math.isfinite(p) else False, same_fit=same or ""))
    return pd.DataFrame(rows, columns=["parameter_a", "parameter_b", "rho", "p", "n", "significant", "same_fit"])


def weak_correlations(m: pd.DataFrame) -> pd.DataFrame:
    """Section 4.4.1's weak correlations (R^2 of a linear fit) next to the thesis's values, plus A-curv_hyp."""
    from scipy.stats import spearmanr

    ref = item("weak_correlations_4_4_1")
    rows = []
    for pair in ref["pairs"]:
        a, b = pair["a"], pair["b"]
        x, y = m[a].to_numpy(float), m[b].to_numpy(float)
        ok = np.isfinite(x) & np.isfinite(y)
        r = float(np.corrcoef(x[ok], y[ok])[0, 1]) if ok.sum() >= 3 else math.nan
        rho, p = spearmanr(x[ok], y[ok]) if ok.sum() >= 3 else (math.nan, math.nan)
        rows.append(dict(pair=f"{a}-{b}", parameter_a=a, parameter_b=b, r2=r * r, thesis_r2=pair.get("r2", math.nan),
                         rho=float(rho), p=float(p)))
    return pd.DataFrame(rows)


def chapter_4_ranges(m: pd.DataFrame) -> pd.DataFrame:
    """The ranges the text of sections 4.3.1-4.3.5 derives from Table 4.1, computed from the parameter
    matrix ``m`` (column ``value``) and, as a check of the reading, from the printed Table 4.1
    (``printed_table_4_1``). ``quantity`` is the path of the thesis value in the reference item
    ``hill_curve_checks_chapter_4`` (the report compares ``value`` with it)."""
    from insectmodel.muscle.curves import ForceActivation, ForceLength, ForceVelocity, PassiveForce, SeriesElastic
    from insectmodel.reference import table_4_1 as printed_table

    def quantities(t: pd.DataFrame) -> dict[str, float]:
        ok = lambda *ks: t[list(ks)].notna().all(axis=1)  # noqa: E731
        out: dict[str, float] = {}
        q = t[ok("k1", "k2")]
        f12 = np.array([PassiveForce(r.k1, r.k2).force(1.2) for r in q.itertuples()])
        f16 = np.array([PassiveForce(r.k1, r.k2).force(1.6) for r in q.itertuples()])
        if f12.size:
            out |= {"passive_force_mN_at_1_2_mm.range.0": f12.min(), "passive_force_mN_at_1_2_mm.range.1": f12.max(),
                    "passive_force_mN_at_1_6_mm.range.0": f16.min(), "passive_force_mN_at_1_6_mm.range.1": f16.max(),
                    "passive_fold_at_1_2_mm.value": f12.max() / f12.min(),
                    "passive_fold_at_1_6_mm.value": f16.max() / f16.min()}
        q = t[ok("k3", "Fmax")]
        if len(q):
            out["series_elastic_length_at_200_mN_mm.value"] = max(
                SeriesElastic(r.k3).extension(r.Fmax) for r in q.itertuples())
        q = t[ok("Fmax", "A", "B")]
        if len(q):
            half = [ForceActivation(r.Fmax, r.A, r.B).half_max_activation() for r in q.itertuples()]
            f02 = [ForceActivation(r.Fmax, r.A, r.B).force(0.2) for r in q.itertuples()]
            out |= {"half_max_activation.range.0": min(half), "half_max_activation.range.1": max(half),
                    "force_at_activation_0_2_mN.range.0": min(f02), "force_at_activation_0_2_mN.range.1": max(f02)}
        for name, col in (("k3_N_mm2", "k3"), ("A", "A"), ("B", "B"), ("Fmax_mN", "Fmax"), ("curv_hyp", "curv_hyp"),
                          ("vmax_inf_mm_s", "vmax_inf")):
            x = t[col].dropna().to_numpy(float)
            if x.size:
                out[f"{name}.range.0"], out[f"{name}.range.1"] = float(x.min()), float(x.max())
                if name != "vmax_inf_mm_s":
                    out[f"{name}.fold"] = float(np.abs(x).max() / np.abs(x).min())
        q = t[ok("curv_hyp")]
        if len(q):
            fls = [ForceLength(r.curv_hyp) for r in q.itertuples()]
            amp = np.array([f.amplitude(0.3) for f in fls])
            peak = np.array([f.peak_length(0.3) for f in fls])
            out |= {"force_length_fig_4_4a1.max_normalised_force.0": amp.min(),
                    "force_length_fig_4_4a1.max_normalised_force.1": amp.max(),
                    "force_length_fig_4_4a1.peak_length_mm.0": peak.max(),
                    "force_length_fig_4_4a1.peak_length_mm.1": peak.min()}
        x = t["vmax_inf"].dropna().to_numpy(float)
        if x.size:
            v1 = np.array([ForceVelocity(v, 1.0, -1.5).vmax(1.0) for v in x])  # v0, c_neg do not enter vmax
            out |= {"vmax_at_activation_1_mm_s.range.0": v1.min(), "vmax_at_activation_1_mm_s.range.1": v1.max()}
        return {k: float(v) for k, v in out.items()}

    got, printed = quantities(m), quantities(printed_table())
    return pd.DataFrame([dict(quantity=k, value=got.get(k, math.nan), printed_table_4_1=v)
                         for k, v in printed.items()])


def fig_3_12_r2(quality: Mapping[str, pd.DataFrame], example_animal: str) -> pd.DataFrame:
    """R^2 of the per-level force-length fits of the example muscle (Fig 3.12a: 40 Hz, b: 80 Hz; thesis
    0.83 / 0.91, section 3.3.4)."""
    q = quality.get(example_animal)
    rows = []
    for panel, hz in (("a", 40), ("b", 80)):
        r2 = math.nan
        if q is not None:
            hit = q[q["curve"] == f"{FORCE_LENGTH_LEVEL_PREFIX}{hz}Hz"]
            if len(hit):
                r2 = float(hit["r2"].iloc[0])
        rows.append(dict(panel=panel, animal=example_animal, frequency_hz=hz, r2=r2))
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------------
# recovery against the virtual lab


# The procedure step behind each parameter's bias against the generating value (issue 13). The sizes are measured,
# per animal, in the recovery table (bias_procedure_rel = ideal fit vs input: the thesis's procedure and the
# session fatigue, which the noise-free regeneration keeps; rel_error_vs_ideal = noise) and, split further into
# procedure/model, fatigue and noise on fatigue-free twins, by benchmarks/check_corrected.py (docs/errata.md
# "Corrected estimators").
BIAS_CAUSES = {
    "k1": "passive read-outs (eq 3.1): one steady force per length read 40-100 s into the hold of a still relaxing "
          "viscoelastic element with the preparation's slow fluctuation; sub-mN forces at the short lengths carry "
          "the sensor's drift of the minutes-long trial (corrected: force-length pre-stimulus forces)",
    "k2": "passive read-outs (eq 3.1), as k1 (k1 and k2 are fitted together and strongly correlated)",
    "k3": "series elasticity read from the release step L1 - L2 (eq 3.7): the CE's shortening while the lever "
          "recoils, faster than the slow phase's back-extrapolated line assumes, is counted as SE extension, so k3 "
          "is low (corrected: k3 from the recoil oscillation)",
    "Fmax": "Gompertz (eq 3.25) on activation = frequency / 200 Hz (section 3.3.3), which a 1-s train does not reach "
            "(forces below the generating curve at every level), extrapolated from activations <= 0.5 to 1; session "
            "fatigue of the trains lowers it (corrected: forces divided by the session-order trend)",
    "A": "Gompertz shape on the assumed activations (trains below their steady force, the twitch above its assumed "
         "0.005); fatigue grows along the train order",
    "B": "Gompertz half-activation; as A",
    "curv_hyp": "force-length (eqs 3.27-3.29) normalised by the Gompertz Fmax, the virtual lab's force-activation vs "
                "force-length reconciliation, and the force-length trials' fatigue",
    "vmax_inf": "eq 3.34 with c_pos fixed and eq 3.35 over three levels; forces of fatigued releases relative to "
                "the fresh Fmax",
    "v0": "eq 3.33 from two lengthening releases (two points, two parameters), after most of the session's fatigue",
    "c_neg": "eq 3.33 from two lengthening releases: the velocity ratio barely depends on c_neg (ill-conditioned)",
}


def recovery_table(recovered: Mapping[str, pd.DataFrame], ideal: Mapping[str, pd.DataFrame],
                   truth: Mapping[str, Mapping[str, float]],
                   corrected: Mapping[str, pd.DataFrame] | None = None) -> pd.DataFrame:
    """One row per animal and parameter: the virtual lab's input value, the ideal-fit value (this
    pipeline on the noise-free regeneration), the recovered value, its relative error against the
    ideal fit, the bootstrap interval, whether it covers the ideal-fit and the input value, and its
    width relative to the value; the bias of the ideal fit against the input (the procedure's, with the
    session fatigue) and its cause; with ``corrected`` the corrected estimate, its interval and errors."""
    rows = []
    for animal in sorted(recovered):
        rec = recovered[animal].set_index("parameter")
        idl = ideal[animal].set_index("parameter") if animal in ideal else None
        tru = truth.get(animal, {})
        for k in TABLE_4_1_COLUMNS:
            v = float(rec.loc[k, "value"]) if k in rec.index else math.nan
            lo = float(rec.loc[k, "ci_low"]) if k in rec.index else math.nan
            hi = float(rec.loc[k, "ci_high"]) if k in rec.index else math.nan
            iv = float(idl.loc[k, "value"]) if idl is not None and k in idl.index else math.nan
            tv = float(tru.get(k, math.nan))
            rel = (v - iv) / abs(iv) if math.isfinite(iv) and iv != 0 else math.nan
            rows.append(dict(animal=animal, parameter=k, input_value=tv, ideal_value=iv, recovered_value=v,
                             rel_error_vs_ideal=rel,
                             rel_error_vs_input=(v - tv) / abs(tv) if math.isfinite(tv) and tv != 0 else math.nan,
                             ci_low=lo, ci_high=hi,
                             ideal_in_ci=bool(lo <= iv <= hi) if math.isfinite(iv) and math.isfinite(lo) else False,
                             input_in_ci=bool(lo <= tv <= hi) if math.isfinite(tv) and math.isfinite(lo) else False,
                             ci_width_rel=(hi - lo) / abs(v) if math.isfinite(hi) and v != 0 else math.nan,
                             bias_procedure_rel=(iv - tv) / abs(tv) if math.isfinite(tv) and tv != 0 else math.nan))
            if corrected is not None:
                cor = corrected[animal].set_index("parameter") if animal in corrected else None
                cv, clo, chi = ((float(cor.loc[k, c]) if cor is not None and k in cor.index else math.nan)
                                for c in ("value", "ci_low", "ci_high"))
                rows[-1].update(corrected_value=cv, corrected_ci_low=clo, corrected_ci_high=chi,
                                corrected_rel_error_vs_input=(cv - tv) / abs(tv)
                                if math.isfinite(tv) and tv != 0 else math.nan,
                                corrected_input_in_ci=bool(clo <= tv <= chi)
                                if math.isfinite(tv) and math.isfinite(clo) else False)
            rows[-1]["cause"] = BIAS_CAUSES.get(k, "")
    return pd.DataFrame(rows)


def recovery_summary(rec: pd.DataFrame) -> pd.DataFrame:
    """Per parameter: median and worst |relative error| vs the ideal fit, coverage (share of the pairs with
    an ideal-fit value whose bootstrap interval contains it; input coverage over the recovered pairs),
    median CI width; plus an 'all' row."""
    rows = []
    for k, g in list(rec.groupby("parameter", sort=False)) + [("all", rec)]:
        e = g["rel_error_vs_ideal"].abs()
        worst = g.loc[e.idxmax(), "animal"] if e.notna().any() else ""
        rows.append(dict(parameter=k, n=int(e.notna().sum()), median_abs_rel_error=float(e.median()),
                         max_abs_rel_error=float(e.max()), worst_animal=worst if k != "all" else "",
                         n_ideal=int(g["ideal_value"].notna().sum()),
                         coverage_ideal=float(g.loc[g["ideal_value"].notna(), "ideal_in_ci"].mean())
                         if g["ideal_value"].notna().any() else math.nan,
                         coverage_input=float(g.loc[g["recovered_value"].notna(), "input_in_ci"].mean())
                         if g["recovered_value"].notna().any() else math.nan,
                         median_ci_width_rel=float(g["ci_width_rel"].median()),
                         **({"median_bias_procedure_rel": float(g["bias_procedure_rel"].median())}
                            if "bias_procedure_rel" in g else {}),
                         **({"median_abs_corrected_error_vs_input": float(g["corrected_rel_error_vs_input"].abs().median()),
                             "coverage_input_corrected": float(g.loc[g["corrected_value"].notna(),
                                                                     "corrected_input_in_ci"].mean())
                             if g["corrected_value"].notna().any() else math.nan}
                            if "corrected_value" in g else {}),
                         cause=BIAS_CAUSES.get(k, "") if k != "all" else ""))
    order = {k: i for i, k in enumerate([*TABLE_4_1_COLUMNS, "all"])}
    return pd.DataFrame(rows).sort_values("parameter", key=lambda s: s.map(order)).reset_index(drop=True)
