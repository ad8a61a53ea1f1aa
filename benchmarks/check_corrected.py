"""Measure the corrected estimators against the noise-free, fatigue-free values (issue 13, "Done when").

For every animal with a clean twin in the scratch folder (``benchmarks/corrected_recordings.py``): the thesis's
procedure and the corrected estimators on the noisy, fatigued recording (raw_data/<animal>, or <scratch>/noisy/<X>
for the extra test animals), and the thesis's procedure on the clean twin (noise-free, fatigue-free). Reference
values: the clean twin's thesis fit for Fmax, A, B, curv_hyp and vmax_inf (what the procedure gives without noise and
fatigue); for k3 the generating series-elastic constant (the clean twin's step still holds the recoil's CE
shortening, which the corrected step removes; ground truth is read here, by the check, never by the analysis).
With <scratch>/ideal/<animal> (noise-free, with the session fatigue) the thesis's fit of it is listed too, which
splits the thesis's error into procedure/model (clean - generating), fatigue (ideal - clean) and noise
(noisy - ideal). Writes <scratch>/check/{estimates,summary}.tsv and prints the summary:
median / worst |relative error| and the share of 95 % intervals containing the reference, per parameter and
estimator.

    python benchmarks/check_corrected.py --scratch /tmp/corr_scratch [--replicates 200] [--animals A X1]
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import pandas as pd
import yaml

from insectmodel.extraction.animal import extract_animal, write_extraction
from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.fitting.animal import FitSettings, fit_animal
from insectmodel.fitting.corrected import CorrectionSettings, fit_animal_corrected
from insectmodel.fitting.points import read_points

PARAMS = ("Fmax", "A", "B", "k3", "curv_hyp", "vmax_inf", "k1", "k2")
CHECKED = ("Fmax", "A", "B", "k3", "curv_hyp", "vmax_inf")


def _cfg():
    return yaml.safe_load(Path("config/config.yaml").read_text())


def _extract(raw: Path, out: Path, ext: ExtractionSettings):
    if not (out / "points.tsv").is_file():
        write_extraction(extract_animal(raw, ext, keep_traces=False), out)
    return read_points(out / "points.tsv"), pd.read_csv(out / "fatigue.tsv", sep="\t")


def truth_of(name: str, scratch: Path) -> dict:
    p = scratch / "truth" / f"{name}.yaml"
    if not p.is_file():
        p = Path("src/insectmodel/virtual_lab/ground_truth") / f"{name}.yaml"
    return yaml.safe_load(p.read_text())["input"]["hill"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scratch", required=True)
    ap.add_argument("--animals", nargs="*", default=None)
    ap.add_argument("--replicates", type=int, default=200)
    ap.add_argument("--summarise-only", action="store_true",
                    help="no fits: summarise <scratch>/check/estimates.tsv of an earlier run")
    a = ap.parse_args(argv)
    if a.summarise_only:
        return summarise(pd.read_csv(Path(a.scratch) / "check" / "estimates.tsv", sep="\t"), Path(a.scratch) / "check")
    cfg = _cfg()
    scratch = Path(a.scratch)
    ext = ExtractionSettings.from_config(cfg["extraction"])
    fs = FitSettings.from_config({**cfg["fits"], "bootstrap_replicates": a.replicates})
    cs = CorrectionSettings.from_config(cfg["fits"].get("corrected"))
    names = a.animals or sorted(p.name for p in (scratch / "clean").iterdir() if (p / "trials.csv").is_file())
    rows = []
    for name in names:
        t0 = time.process_time()
        noisy_raw = scratch / "noisy" / name if (scratch / "noisy" / name).is_dir() else Path("raw_data") / name
        pts, fat = _extract(noisy_raw, scratch / "extraction" / "noisy" / name, ext)
        cpts, _ = _extract(scratch / "clean" / name, scratch / "extraction" / "clean" / name, ext)
        nob = FitSettings.from_config({**cfg["fits"], "bootstrap_replicates": 0})
        clean = fit_animal(cpts, name, nob)
        ideal = None
        if (scratch / "ideal" / name / "trials.csv").is_file():  # noise-free with the session fatigue
            ipts, _ = _extract(scratch / "ideal" / name, scratch / "extraction" / "ideal" / name, ext)
            ideal = fit_animal(ipts, name, nob).parameters.set_index("parameter")
        thesis = fit_animal(pts, name, fs)
        corr, ctab = fit_animal_corrected(pts, fat, noisy_raw, name, fs, ext, cs)
        ctab.to_csv(scratch / "extraction" / "noisy" / name / "corrections.tsv", sep="\t", index=False)
        truth = truth_of(name, scratch)
        cp = clean.parameters.set_index("parameter")
        for est, fit in (("thesis", thesis), ("corrected", corr)):
            p = fit.parameters.set_index("parameter")
            for k in PARAMS:
                ref = float(truth[k]) if k == "k3" else float(cp.loc[k, "value"])
                v, lo, hi = (float(p.loc[k, c]) for c in ("value", "ci_low", "ci_high"))
                rows.append(dict(animal=name, estimator=est, parameter=k, value=v, ci_low=lo, ci_high=hi,
                                 reference=ref, clean_thesis=float(cp.loc[k, "value"]), generating=float(truth[k]),
                                 ideal_thesis=float(ideal.loc[k, "value"]) if ideal is not None else math.nan,
                                 rel_error=(v - ref) / abs(ref), covered=bool(lo <= ref <= hi)))
        print(f"{name}: {time.process_time() - t0:.0f} CPU-s", file=sys.stderr, flush=True)
    df = pd.DataFrame(rows)
    out = scratch / "check"
    out.mkdir(parents=True, exist_ok=True)
    df.to_csv(out / "estimates.tsv", sep="\t", index=False, float_format="%.6g")
    return summarise(df, out)


def decomposition(df: pd.DataFrame) -> pd.DataFrame:
    """Per parameter (median and range over the animals) the thesis's error against the generating value split into
    procedure/model (clean twin's fit vs generating), session fatigue (ideal vs clean) and noise (noisy vs ideal),
    and the corrected estimate's error and interval coverage against the generating value."""
    t = df[df.estimator == "thesis"].set_index(["animal", "parameter"])
    c = df[df.estimator == "corrected"].set_index(["animal", "parameter"])
    parts = pd.DataFrame({
        "procedure_model": (t.clean_thesis - t.generating) / t.generating.abs(),
        "fatigue": (t.ideal_thesis - t.clean_thesis) / t.clean_thesis.abs(),
        "noise": (t.value - t.ideal_thesis) / t.ideal_thesis.abs(),
        "thesis_vs_generating": (t.value - t.generating) / t.generating.abs(),
        "corrected_vs_generating": (c.value - c.generating) / c.generating.abs(),
        "thesis_covers_generating": ((t.ci_low <= t.generating) & (t.generating <= t.ci_high)).astype(float),
        "corrected_covers_generating": ((c.ci_low <= c.generating) & (c.generating <= c.ci_high)).astype(float),
    })
    rows = []
    for k, g in parts.groupby(level="parameter", sort=False):
        r = {"parameter": k, "n": len(g)}
        for col in parts.columns:
            if col.endswith("generating") and "covers" in col:
                r[col] = g[col].mean()
            else:
                r[f"{col}_median"] = g[col].median()
                r[f"{col}_min"] = g[col].min()
                r[f"{col}_max"] = g[col].max()
        rows.append(r)
    return pd.DataFrame(rows)


def summarise(df: pd.DataFrame, out: Path) -> int:
    if df["ideal_thesis"].notna().any():
        dec = decomposition(df)
        dec.to_csv(out / "decomposition.tsv", sep="\t", index=False, float_format="%.4g")
        cols = ["parameter", "procedure_model_median", "fatigue_median", "noise_median", "thesis_vs_generating_median",
                "corrected_vs_generating_median", "thesis_covers_generating", "corrected_covers_generating"]
        with pd.option_context("display.width", 250):
            print(dec[cols].to_string(index=False, float_format=lambda x: f"{x:+.4f}"))
    summ = []
    for (est, k), g in df.groupby(["estimator", "parameter"], sort=False):
        e = g["rel_error"].abs()
        summ.append(dict(estimator=est, parameter=k, n=len(g), median_abs_rel_error=e.median(),
                         max_abs_rel_error=e.max(), worst_animal=g.loc[e.idxmax(), "animal"],
                         coverage=g["covered"].mean()))
    six = df[df.parameter.isin(CHECKED)]
    for label, sel in (("checked six", six), ("checked six, A-J", six[~six.animal.str.startswith("X")]),
                       ("checked six, extra X", six[six.animal.str.startswith("X")])):
        for est, g in sel.groupby("estimator", sort=False):
            e = g["rel_error"].abs()
            summ.append(dict(estimator=est, parameter=label, n=len(g), median_abs_rel_error=e.median(),
                             max_abs_rel_error=e.max(), worst_animal=g.loc[e.idxmax(), "animal"],
                             coverage=g["covered"].mean()))
    s = pd.DataFrame(summ)
    s.to_csv(out / "summary.tsv", sep="\t", index=False, float_format="%.4g")
    with pd.option_context("display.width", 200):
        print(s.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    ok = s[(s.estimator == "corrected") & (s.parameter.isin(CHECKED))]
    met = bool((ok.median_abs_rel_error <= 0.02).all() and (ok.max_abs_rel_error <= 0.05).all()
               and (df[(df.estimator == "corrected") & df.parameter.isin(CHECKED)]["covered"].mean() >= 0.9))
    print("done-when criterion (corrected, six parameters):", "MET" if met else "NOT MET")
    return 0 if not math.isnan(s.median_abs_rel_error.iloc[0]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
