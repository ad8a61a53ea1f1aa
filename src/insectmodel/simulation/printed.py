"""Chapter-5 numbers the thesis prints in its text (issue 13), computed from the chapter-5 outputs.

Each function returns a ``quantity, value, note`` table; the report compares ``value`` with the item of
src/insectmodel/data/thesis_reference.yaml that the registry names (keyed comparison), so the quantity
names here are the reference's field paths.  Definitions follow the text quoted in each reference item;
where the text's wording and its own numbers disagree, docs/errata.md says which reading is used.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

MS = "muscle_specific"
_AVERAGED = ("fmax_specific", "all_averaged")  # the two configurations with the averaged Hill model


def _row(quantity: str, value, note: str = "") -> dict:
    if isinstance(value, float):  # six significant digits, as every other table (the column mixes text and numbers)
        value = float(f"{value:.6g}")
    return {"quantity": quantity, "value": value, "note": note}


def activation_ttests(tt: pd.DataFrame) -> pd.DataFrame:
    """Section 5.3.2.2: the ranges of the per-muscle p values of the paired t-tests (isotonic vs isometric
    activation-dynamics parameters; ``tables/activation_ttests.tsv``, one row per muscle and quantity)."""
    rows = []
    for q in ("filter", "scaling"):
        d = tt[(tt["quantity"] == q) & tt["p"].notna()].sort_values("p")
        if d.empty:  # e.g. fewer than two patterns per paradigm: nothing to summarise, said so
            rows += [_row(f"{q}.{k}", math.nan, "no finite p value (fewer than two pattern pairs)")
                     for k in ("p_min", "p_max", "p_max_muscle", "p_max_others", "p_mean", "n_p_le_0_005",
                               "p_above_0_005")]
            continue
        p = d["p"].to_numpy(float)
        top = d.iloc[-1]
        rows += [_row(f"{q}.p_min", float(p.min()), f"muscle {d.iloc[0]['animal']}"),
                 _row(f"{q}.p_max", float(p.max()), f"muscle {top['animal']}"),
                 _row(f"{q}.p_max_muscle", str(top["animal"]), "muscle with the largest p"),
                 _row(f"{q}.p_max_others", float(p[-2]) if p.size > 1 else math.nan,
                      "largest p of the muscles other than the one with the largest"),
                 _row(f"{q}.p_mean", float(p.mean()), f"{p.size} muscles")]
        small = d[d["p"] <= 0.005]
        rows += [_row(f"{q}.n_p_le_0_005", int(len(small)), f"of {p.size} muscles"),
                 _row(f"{q}.p_above_0_005", ", ".join(sorted(d.loc[d["p"] > 0.005, "animal"].astype(str))),
                      "muscles with p > 0.005")]
    return pd.DataFrame(rows)


def _trial_error(err: pd.DataFrame, animal: str, paradigm: str, label: str, configuration: str = MS) -> float:
    d = err[(err["animal"] == animal) & (err["configuration"] == configuration) & (err["paradigm"] == paradigm)
            & (err["label"] == label)]
    return float(d["nrmsd_pct"].mean()) if len(d) else math.nan


def errors_fig_5_5(err: pd.DataFrame, table_5_1: pd.DataFrame, muscle: str, pattern: int | str) -> pd.DataFrame:
    """Section 5.3.4 / Fig 5.5: the muscle whose overall error is closest to the mean of all muscles, and the
    errors of the printed muscle's physiological pattern (isometric and isotonic, muscle-specific model)."""
    t = table_5_1[table_5_1["animal"] != "Avg"]
    avg = float(t["overall_pct"].mean())
    closest = str(t.iloc[int(np.argmin(np.abs(t["overall_pct"].to_numpy(float) - avg)))]["animal"])
    lab = f"pattern {pattern}"
    return pd.DataFrame([
        _row("muscle", closest, f"Table 5.1 overall error closest to the mean of all muscles ({avg:.2f} %)"),
        _row(f"IM_phys_pattern_{pattern}", _trial_error(err, muscle, "IM_phys", lab),
             f"muscle {muscle}, isometric, physiological {lab}, NRMSD %"),
        _row(f"IT_phys_pattern_{pattern}", _trial_error(err, muscle, "IT_phys", lab),
             f"muscle {muscle}, isotonic, physiological {lab}, NRMSD %")])


def groups_fig_5_6(conf: pd.DataFrame) -> pd.DataFrame:
    """Section 5.3.5: the F_max-averaged configuration's excess over the muscle-specific one in the three
    groups (overall, IM, IT), and the IM / IT errors of the two averaged-Hill configurations."""
    c = conf.set_index("configuration")
    rows = []
    for g in ("overall", "IM", "IT"):
        rows.append(_row(f"fmax_averaged_minus_muscle_specific.{g}",
                         float(c.loc["fmax_averaged", f"{g}_pct"] - c.loc[MS, f"{g}_pct"]), "percentage points"))
    for name in _AVERAGED:
        for g in ("IM", "IT"):
            rows.append(_row(f"{name}.{g}", float(c.loc[name, f"{g}_pct"]), "NRMSD %"))
    return pd.DataFrame(rows)


def configuration_improvement(conf: pd.DataFrame) -> pd.DataFrame:
    """Sections 5.3.5 / 5.4.5: the error reduction of the muscle-specific configuration relative to the
    averaged ones, (E_conf - E_ms) / E_conf (overall errors; the reading the printed numbers support,
    docs/errata.md), beside the literal 'increase compared to the muscle-specific error' (E_conf - E_ms) / E_ms."""
    c = conf.set_index("configuration")["overall_pct"]
    ms = float(c[MS])
    avg = float(np.mean([c[n] for n in _AVERAGED]))
    fa = float(c["fmax_averaged"])
    return pd.DataFrame([
        _row("averaged_to_specific", (avg - ms) / avg,
             "(mean of F_max-specific and all-averaged - muscle-specific) / that mean"),
        _row("fmax_averaged_to_specific", (fa - ms) / fa, "(F_max-averaged - muscle-specific) / F_max-averaged"),
        _row("averaged_increase_over_specific", (avg - ms) / ms, "literal reading: relative to the muscle-specific error"),
        _row("fmax_averaged_increase_over_specific", (fa - ms) / ms, "literal reading")])


def deltas_fig_5_10(err: pd.DataFrame, muscle: str) -> pd.DataFrame:
    """Section 5.4.4 / Fig 5.10: |error(SE-compensated) - error(uncompensated)| per simulation condition of
    the reference muscle (percentage points); conditions as the figure labels them (IM 40 Hz, IM pattern 1,
    IT pattern 2, ...), trials of one condition averaged."""
    d = err[(err["animal"] == muscle) & err["configuration"].isin([MS, "se_compensated"])]
    if d.empty:
        raise ValueError(f"Fig 5.10: no muscle-specific / SE-compensated errors for muscle {muscle}")
    short = {"IM_fixed": "IM", "IM_phys": "IM", "IT_phys": "IT"}
    d = d.assign(condition_label=[f"{short.get(p, p)} {lab}" for p, lab in zip(d["paradigm"], d["label"])])
    piv = d.pivot_table(index="condition_label", columns="configuration", values="nrmsd_pct", aggfunc="mean")
    delta = (piv["se_compensated"] - piv[MS]).abs().sort_values(ascending=False)
    others = delta.drop(index="IM 40 Hz", errors="ignore")
    rows = [_row("largest_condition", str(delta.index[0]), f"|delta| {delta.iloc[0]:.2f} pp"),
            _row("delta_40Hz", float(delta.get("IM 40 Hz", math.nan)), "IM 40 Hz, percentage points"),
            _row("others_max", float(others.max()), f"largest of the other {len(others)} conditions"),
            _row("others_median", float(others.median()), "median of the other conditions (not printed)")]
    rows += [_row(f"delta.{k}", float(v), "percentage points") for k, v in delta.items()]
    return pd.DataFrame(rows)


def k1_k2_power_law(params: pd.DataFrame) -> pd.DataFrame:
    """Fig 4.7a: k1 = a k2^b by a straight line through (ln k2, ln k1) over the animals (the text gives only
    'a negative power function', so only the sign of b is compared); R of the log-log line beside it."""
    d = params[["k1", "k2"]].apply(pd.to_numeric, errors="coerce").dropna()
    d = d[(d["k1"] > 0) & (d["k2"] > 0)]
    if len(d) < 3:  # a line through fewer points says nothing; written as missing, with the reason
        why = f"needs >= 3 animals with positive k1 and k2, got {len(d)}"
        return pd.DataFrame([_row(q, math.nan, why) for q in ("exponent_sign", "exponent", "prefactor_uN", "R")])
    x, y = np.log(d["k2"].to_numpy(float)), np.log(d["k1"].to_numpy(float))
    b, ln_a = np.polyfit(x, y, 1)
    r = float(np.corrcoef(x, y)[0, 1])
    return pd.DataFrame([_row("exponent_sign", int(np.sign(b)), "sign of b in k1 = a k2^b"),
                         _row("exponent", float(b), "b (not printed in the text)"),
                         _row("prefactor_uN", float(math.exp(ln_a)), "a, k1 in uN (not printed)"),
                         _row("R", r, f"correlation of ln k1 and ln k2 over {len(d)} animals (not printed)")])
