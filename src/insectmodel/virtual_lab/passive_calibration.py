"""Calibration of the passive trial against all of the thesis's passive evidence at once (issue 13).

The passive trial (T01) is the only trial that the preparation's slow passive-tension fluctuation and the
passive read-outs depend on, so the calibration simulates the noise-free hook force of T01 once per animal
(the compiled engine, deterministic) and then records it again under candidate settings of the fluctuation
and of the force sensor, with the committed seeds (realisation 0: exactly what ``--regenerate`` writes) and
with further seeds (realisations 1..n: other preparations of the same muscles), reads the four steady-state
forces out with the extraction stage's own procedure (``extraction.steps.passive_readouts``) and fits eq 3.1
with the fits stage's own fit (``fitting.curve_fits.fit_passive``).

Per candidate it reports what the thesis states about the passive fits (src/insectmodel/data/
thesis_reference.yaml, read via insectmodel.reference; nothing typed in here): passive R^2 mean +- sd
(r2_summary_chapter_3.passive), the k1 and k2 fold variations across A-J (table_4_1.fold_variation) and the
passive-force ranges at 1.2 and 1.6 mm (hill_curve_checks_chapter_4).  Nothing in the generator reads these
results; docs/virtual-lab.md records the choice.

    python -m insectmodel.virtual_lab.passive_calibration [--realisations 20] [--variant NAME ...]
"""

from __future__ import annotations

import argparse
import copy
import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
import yaml

from insectmodel import rawdata
from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.extraction.steps import ExtractionError, passive_readouts
from insectmodel.fitting.curve_fits import fit_passive
from insectmodel.reference import item, table_4_1

from .generate import fluctuating_passive_force, make_animal, seed_streams, simulate_passive
from .lever import LeverSettings
from .muscle import VirtualMuscle
from .patterns import all_patterns
from .protocols import build_session
from .sensors import SensorSettings, record
from .settings import load_settings

def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict:
    out = copy.deepcopy(dict(base))
    for k, v in over.items():
        out[k] = _merge(out.get(k, {}), v) if isinstance(v, Mapping) else v
    return out


# candidate settings: overrides of config/virtual_lab.yaml (session.passive.slack_reset_s, muscle.passive_fluctuation,
# sensors.force_drift_mN_per_sqrt_s). "1.2.1": the settings before this calibration; the scan of docs/virtual-lab.md.
_V121 = {"session": {"passive": {"slack_reset_s": None}}, "sensors": {"force_drift_mN_per_sqrt_s": 0.025},
         "muscle": {"passive_fluctuation": {"rel_sd": 0.13, "abs_sd_mN": 0.0, "correlation_time_s": 30.0}}}


def _v(reset, drift, rel, abs_, tau=30.0):
    return {"session": {"passive": {"slack_reset_s": reset}}, "sensors": {"force_drift_mN_per_sqrt_s": drift},
            "muscle": {"passive_fluctuation": {"rel_sd": rel, "abs_sd_mN": abs_, "correlation_time_s": tau}}}


_QUIET = {"force_noise_mN": 0.0, "force_offset_mN": 0.0, "length_noise_mm": 0.0, "length_drift_mm_per_sqrt_s": 0.0,
          "length_offset_mm": 0.0}  # with drift 0 and no fluctuation: the noise-free recording of the preparation

VARIANTS: dict[str, dict[str, Any]] = {
    "1.2.1": _V121,
    "noise_free_no_reset": _merge(_v(None, 0.0, 0.0, 0.0), {"sensors": _QUIET}),
    "noise_free_reset": _merge(_v(4.0, 0.0, 0.0, 0.0), {"sensors": _QUIET}),
    "no_reset_drift_0.006_abs_0.15": _v(None, 0.006, 0.0, 0.15),
    "no_reset_drift_0.003_abs_0.18_tau_10": _v(None, 0.003, 0.0, 0.18, 10.0),
    "no_reset_drift_0.003_abs_0.15_tau_10": _v(None, 0.003, 0.0, 0.15, 10.0),
    "no_reset_drift_0.006_rel_0.13": _v(None, 0.006, 0.13, 0.0),
    "reset_drift_0.006_none": _v(4.0, 0.006, 0.0, 0.0),
    "reset_drift_0.006_rel_0.06": _v(4.0, 0.006, 0.06, 0.0),
    "reset_drift_0.006_rel_0.13": _v(4.0, 0.006, 0.13, 0.0),
    "reset_drift_0.006_abs_0.12": _v(4.0, 0.006, 0.0, 0.12),
    "reset_drift_0.006_abs_0.15": _v(4.0, 0.006, 0.0, 0.15),
    "reset_drift_0.006_abs_0.18": _v(4.0, 0.006, 0.0, 0.18),
    "reset_drift_0.006_abs_0.25": _v(4.0, 0.006, 0.0, 0.25),
    "reset_drift_0.025_none": _v(4.0, 0.025, 0.0, 0.0),
}


def true_passive(animal_id: str, seed: int, settings: Mapping[str, Any], slack_reset_s: float | None = None):
    """(plan, t, x_true, F_true) of the passive trial of one animal (noise-free, before the fluctuation)."""
    va = make_animal(animal_id, seed, settings)
    plans = build_session(settings, False, all_patterns(settings["patterns"]))
    plan = next(p for p in plans if p.protocol == "passive_stretch")
    if slack_reset_s is None:
        slack_reset_s = settings["session"]["passive"].get("slack_reset_s")
    t, x, f = simulate_passive(plan, VirtualMuscle(va), LeverSettings.from_settings(settings),
                               slack_reset_s=slack_reset_s)
    return plan, t, x, f, float(va.rest_length_mm)


def record_passive(plan, t, x, f, seed: int, settings: Mapping[str, Any], realisation: int = 0) -> rawdata.Trace:
    """The recorded passive trace as ``simulate_session`` makes it (realisation 0 = the committed seed's
    streams; realisation r > 0: the preparation and noise streams of seed ``seed + 7919 r``)."""
    s = seed if realisation == 0 else seed + 7919 * realisation
    f = fluctuating_passive_force(t, f, settings["muscle"]["passive_fluctuation"], s)
    plans_n = len(build_session(settings, False, all_patterns(settings["patterns"])))
    _, noise_seq = seed_streams(s)
    rng = np.random.default_rng(noise_seq.spawn(plans_n)[plan.order - 1])
    r = record(t, x, f, plan.pulses, plan.stim_pulse_width_ms * 1e-3, SensorSettings.from_settings(settings), rng)
    dec = {"time_s": 6, "length_mm": 5, "force_mN": 4, "stim_V": 2}  # generate.DECIMALS: the written precision
    return rawdata.Trace(*(np.round(r[c], dec[c]) for c in ("time_s", "length_mm", "force_mN", "stim_V")))


def fit_trace(tr: rawdata.Trace, rest_mm: float, ex: ExtractionSettings) -> dict[str, float]:
    pulses = tr.stim_pulse_times()
    try:
        reads = passive_readouts(tr, float(pulses[0]) if pulses.size else None, ex)
    except ExtractionError as exc:
        return {"status": f"extraction: {exc}"}
    L = np.array([rest_mm + r["length_rel_mm"] for r in reads if r.get("used") == 1])
    F = np.array([r["force_mN"] for r in reads if r.get("used") == 1])
    res = fit_passive(L, F) if L.size >= 3 else None
    out = {f"F{k}": float(v) for k, v in enumerate(F)}
    if res is None or res.status != "ok":
        out["status"] = "failed"
        return out
    k1, k2 = res.params["k1"], res.params["k2"]
    out.update(status="ok", k1=k1, k2=k2, r2=res.r2,
               F_1_2=k1 * 1e-3 * math.exp(k2 * 1.2), F_1_6=k1 * 1e-3 * math.exp(k2 * 1.6))
    return out


def summarise(fits: pd.DataFrame) -> dict[str, float]:
    """Across the animals of one realisation: what the thesis states about its ten passive fits."""
    ok = fits[fits.status == "ok"]
    return {"n_ok": len(ok), "r2_mean": ok.r2.mean(), "r2_sd": ok.r2.std(ddof=1),
            "k1_fold": ok.k1.max() / ok.k1.min(), "k2_fold": ok.k2.max() / ok.k2.min(),
            "F12_min": ok.F_1_2.min(), "F12_max": ok.F_1_2.max(), "F16_min": ok.F_1_6.min(), "F16_max": ok.F_1_6.max()}


def thesis_passive() -> dict[str, float]:
    r2 = item("r2_summary_chapter_3")["passive"]
    t41 = item("table_4_1")
    cols = list(t41["columns"])
    ch4 = item("hill_curve_checks_chapter_4")
    return {"n_ok": len(table_4_1()), "r2_mean": r2["mean"], "r2_sd": r2["sd"],
            "k1_fold": t41["fold_variation"][cols.index("k1")], "k2_fold": t41["fold_variation"][cols.index("k2")],
            "F12_min": ch4["passive_force_mN_at_1_2_mm"]["range"][0], "F12_max": ch4["passive_force_mN_at_1_2_mm"]["range"][1],
            "F16_min": ch4["passive_force_mN_at_1_6_mm"]["range"][0], "F16_max": ch4["passive_force_mN_at_1_6_mm"]["range"][1]}


def run(variants: Mapping[str, Mapping[str, Any]], realisations: int = 10, config: str = "config/config.yaml",
        cache: str | None = None, base_overrides: Mapping[str, Any] | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per variant (overrides of the settings' noise entries) and realisation: the ten passive fits.
    ``base_overrides``: changes of the settings that alter the noise-free passive trace itself."""
    cfg = yaml.safe_load(Path(config).read_text(encoding="utf-8"))
    base = _merge(load_settings(cfg["virtual_lab"]["settings"]), base_overrides or {})
    seeds = {a: int(s) for a, s in sorted(cfg["virtual_lab"]["seeds"].items())}
    ex = ExtractionSettings.from_config(cfg.get("extraction", {}))
    plan = next(p for p in build_session(base, False, all_patterns(base["patterns"])) if p.protocol == "passive_stretch")
    truths: dict[Any, dict] = {}

    def truth_for(st):  # the noise-free trace depends on the slack reset only
        reset = st["session"]["passive"].get("slack_reset_s")
        if reset not in truths:
            truths[reset] = {}
            for a, seed in seeds.items():
                f_npz = Path(cache) / f"reset_{reset}" / f"{a}.npz" if cache else None
                if f_npz is not None and f_npz.is_file():
                    d = np.load(f_npz)
                    truths[reset][a] = (plan, d["t"], d["x"], d["f"], float(d["rest"]))
                    continue
                truths[reset][a] = true_passive(a, seed, st)
                if f_npz is not None:
                    f_npz.parent.mkdir(parents=True, exist_ok=True)
                    _, t, x, f, rest = truths[reset][a]
                    np.savez(f_npz, t=t, x=x, f=f, rest=rest)
        return truths[reset]

    rows, summ = [], []
    for name, over in variants.items():
        st = _merge(base, over)
        truth = truth_for(st)
        for r in range(realisations + 1):
            fr = []
            for a, seed in seeds.items():
                plan, t, x, f, rest = truth[a]
                d = fit_trace(record_passive(plan, t, x, f, seed, st, r), rest, ex)
                d.update(variant=name, realisation=r, animal=a)
                fr.append(d)
            fr = pd.DataFrame(fr)
            rows.append(fr)
            summ.append({"variant": name, "realisation": r, **summarise(fr)})
    return pd.concat(rows, ignore_index=True), pd.DataFrame(summ)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--realisations", type=int, default=10)
    ap.add_argument("--variant", nargs="*", default=None, help=f"names of {sorted(VARIANTS)}")
    ap.add_argument("--cache", default=None, help="folder for the noise-free passive traces (npz)")
    ap.add_argument("--out", default=None, help="write the per-animal fits here (TSV)")
    a = ap.parse_args(argv)
    vs = {k: VARIANTS[k] for k in (a.variant or VARIANTS)}
    fits, summ = run(vs, a.realisations, cache=a.cache)
    if a.out:
        fits.to_csv(a.out, sep="\t", index=False)
    pd.set_option("display.width", 200)
    th = thesis_passive()
    print("thesis:", {k: round(v, 3) for k, v in th.items()})
    print("committed seeds (realisation 0):")
    print(summ[summ.realisation == 0].drop(columns="realisation").round(3).to_string(index=False))
    if a.realisations:
        g = summ[summ.realisation > 0].groupby("variant")
        med = g.median(numeric_only=True).drop(columns="realisation")
        inside = g.apply(lambda d: pd.Series({
            "k1_fold_within_2x": np.mean((d.k1_fold >= th["k1_fold"] / 2) & (d.k1_fold <= th["k1_fold"] * 2)),
            "r2_mean_in_0.94+-0.04": np.mean(np.abs(d.r2_mean - th["r2_mean"]) <= th["r2_sd"]),
            "both": np.mean((d.k1_fold >= th["k1_fold"] / 2) & (d.k1_fold <= th["k1_fold"] * 2)
                            & (np.abs(d.r2_mean - th["r2_mean"]) <= th["r2_sd"]))}))
        print(f"realisations 1..{a.realisations}: median, and fraction meeting the issue's criteria")
        print(pd.concat([med, inside], axis=1).round(3).to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
