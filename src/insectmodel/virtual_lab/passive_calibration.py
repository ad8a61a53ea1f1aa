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
from insectmodel.fitting.curve_fits import fit_passive, log_linear_passive
from insectmodel.reference import item, table_4_1

from .generate import fluctuating_passive_force, make_animal, seed_streams, simulate_passive
from .lever import LeverSettings
from .muscle import VirtualMuscle
from .passive_population import readout_lengths_mm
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


# ---------------------------------------------------------------------------------------------
# what the thesis's passive numbers allow, whatever the preparation (issue 13, generator 1.3.0 open item)


def readout_error_study(sds: Mapping[str, list[float]] | None = None, draws: int = 200, seed: int = 20261218,
                        settings: Mapping[str, Any] | None = None, half_spread: bool = False) -> pd.DataFrame:
    """Independent read-out errors at the four read-outs of ten muscles, without any simulation.

    For each error model (``rel``: F x exp(sd N), ``abs``: F + sd N mN, the force-space fit
    :func:`fit_passive` and its R^2; ``log``: the same relative error, fitted and scored as a log-linear
    regression) and size, ``draws`` sets of ten fits, for two populations: the generating curves of
    Table 4.1 (what the virtual lab does) and ten *identical* muscles (the curve through the geometric
    mean of the Table 4.1 curves at the read-out lengths: all of the printed k1 spread would be
    estimation error); with ``half_spread`` also muscles halfway between the two (half the printed spread in
    ln F at every length).  Per row: medians over the draws of the k1 fold, the mean and sd of the ten
    R^2, and the fraction of draws meeting both of issue 13's criteria (k1 fold within 2 x of the thesis's,
    mean R^2 within the thesis's sd of its mean, the calibration's criteria in :func:`main`)."""
    sds = sds or {"rel": [0.0, 0.1, 0.15, 0.2, 0.25, 0.3], "abs": [0.12, 0.2, 0.3, 0.4, 0.5],
                  "log": [0.1, 0.15, 0.2, 0.22, 0.25]}
    th = thesis_passive()
    t41 = table_4_1()
    K1 = t41["k1"].to_numpy(float) * 1e-3  # uN -> mN
    K2 = t41["k2"].to_numpy(float)
    L = readout_lengths_mm(settings)
    lnF = np.log(K1[:, None]) + K2[:, None] * L[None, :]
    k2_same, lnk1_same = np.polyfit(L, lnF.mean(axis=0), 1)
    pops = {"table_4_1": (K1, K2), "identical": (np.full(K1.size, math.exp(lnk1_same)), np.full(K2.size, k2_same))}
    if half_spread:  # curves halfway (in ln F at every read-out length) between each Table 4.1 curve and the mean
        k2_h = (K2 + k2_same) / 2.0
        pops["half_spread"] = (np.exp((np.log(K1) + lnk1_same) / 2.0), k2_h)
    rng = np.random.default_rng(seed)
    rows = []
    for kind, values in sds.items():
        for sd in values:
            for pop, (k1, k2) in pops.items():
                folds, means, sds_r2 = [], [], []
                for _ in range(draws):
                    F = k1[:, None] * np.exp(k2[:, None] * L[None, :])
                    e = rng.standard_normal(F.shape)
                    G = F + sd * e if kind == "abs" else F * np.exp(sd * e)
                    G = np.maximum(G, 1e-3)  # a read-out at or below zero: kept at 1 uN (fit needs F > 0)
                    ks, r2s = [], []
                    for i in range(G.shape[0]):
                        if kind == "log":
                            k, _, r2 = log_linear_passive(L, G[i])
                        else:
                            res = fit_passive(L, G[i], method="force")
                            if not res.ok:
                                continue
                            k, r2 = res.params["k1"] * 1e-3, res.r2
                        ks.append(k)
                        r2s.append(r2)
                    ks, r2s = np.asarray(ks), np.asarray(r2s)
                    folds.append(ks.max() / ks.min())
                    means.append(r2s.mean())
                    sds_r2.append(r2s.std(ddof=1))
                folds, means = np.asarray(folds), np.asarray(means)
                both = ((folds >= th["k1_fold"] / 2) & (folds <= th["k1_fold"] * 2)
                        & (np.abs(means - th["r2_mean"]) <= th["r2_sd"]))
                rows.append({"error": kind, "sd": sd, "population": pop, "k1_fold": float(np.median(folds)),
                             "r2_mean": float(np.median(means)), "r2_sd": float(np.median(sds_r2)),
                             "both": float(both.mean())})
    return pd.DataFrame(rows)


def systematic_study(settings: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """Systematic (the same in every muscle) departures of the four read-outs from eq 3.1, at sizes up to
    beyond what is physically plausible, applied to the Table 4.1 curves: the force-space fit's R^2 (mean,
    sd over the ten), the log-linear R^2 and the k1 fold.  Candidates (docs/virtual-lab.md):
    a titin-like linear component beside the collagen-like exponential (share of the force at rest length,
    slack 0.3 mm below rest); the first read-out (after the shortening) on the unloading branch of the
    hysteresis loop; a QLV element with a long slow branch read at the thesis's fixed times (60, 80, 100 s
    after the stretches, each ramp 2 s after the previous read-out, only the slow branch left)."""
    t41 = table_4_1()
    K1 = t41["k1"].to_numpy(float) * 1e-3
    K2 = t41["k2"].to_numpy(float)
    L = readout_lengths_mm(settings)
    rest = float(L[2])
    steps, reads = np.array([0.0, 62.0, 144.0]), np.array([60.0, 142.0, 244.0])

    def linear_exp(share):
        def f(k1, k2):
            kl = share * k1 * math.exp(k2 * rest) / 0.3
            return kl * (L - (rest - 0.3)) + (1.0 - share) * k1 * np.exp(k2 * L)
        return f

    def unloading(h):
        return lambda k1, k2: k1 * np.exp(k2 * L) * np.array([1.0 - h, 1.0, 1.0, 1.0])

    def qlv(g, w, tau):
        def f(k1, k2):
            st = k1 * np.exp(k2 * L)
            out, d = st.copy(), np.diff(st)
            for i in range(3):
                for j in range(i + 1):
                    out[i + 1] += d[j] * ((g + (1 - g) * w * math.exp(-(reads[i] - steps[j]) / tau)) / g - 1.0)
            return out
        return f

    cands = {"pure eq 3.1": lambda k1, k2: k1 * np.exp(k2 * L)}
    cands.update({f"linear + exponential, linear share {s:g} at rest": linear_exp(s) for s in (0.3, 0.5, 0.7, 0.9)})
    cands.update({f"first read-out {h:.0%} low (unloading branch)": unloading(h) for h in (0.1, 0.3, 0.5)})
    cands.update({f"QLV g_inf {g:g}, slow branch {w:g} of 1-g_inf, {tau:g} s": qlv(g, w, tau)
                  for g, w, tau in ((0.2, 0.15, 50.0), (0.2, 0.5, 300.0), (0.15, 0.8, 1000.0))})
    rows = []
    for name, fn in cands.items():
        ks, r2s, r2l = [], [], []
        for k1, k2 in zip(K1, K2):
            F = fn(k1, k2)
            res = fit_passive(L, F, method="force")
            ks.append(res.params["k1"])
            r2s.append(res.r2)
            r2l.append(log_linear_passive(L, F)[2])
        ks = np.asarray(ks)
        rows.append({"candidate": name, "r2_mean": float(np.mean(r2s)), "r2_sd": float(np.std(r2s, ddof=1)),
                     "r2_log_mean": float(np.mean(r2l)), "k1_fold": float(ks.max() / ks.min())})
    return pd.DataFrame(rows)


def table_4_1_pivot(settings: Mapping[str, Any] | None = None) -> dict[str, float]:
    """The length at which the Table 4.1 passive curves spread least: -slope of ln k1 on k2 (Fig 4.7's
    correlation), beside the two fits' pivots (where the fitted force is uncorrelated with k2): the mean
    read-out length (log-linear fit) and the F^2-weighted mean (force-space fit, median Table 4.1 k2)."""
    t41 = table_4_1()
    k2 = t41["k2"].to_numpy(float)
    slope = float(np.polyfit(k2, np.log(t41["k1"].to_numpy(float)), 1)[0])
    L = readout_lengths_mm(settings)
    w = np.exp(2.0 * float(np.median(k2)) * L)
    return {"pivot_table_4_1_mm": -slope, "pivot_log_linear_fit_mm": float(L.mean()),
            "pivot_force_fit_mm": float(np.sum(w * L) / np.sum(w)),
            "r_lnk1_k2": float(np.corrcoef(k2, np.log(t41["k1"].to_numpy(float)))[0, 1])}


def extracted_fits(results: str | Path = "results") -> pd.DataFrame:
    """The passive fits of the extracted read-outs in ``results/extraction/<animal>/points.tsv``: the force-space
    fit's k1 and R^2 (the fits stage's up to generator 1.3) beside the log-linear regression's k1 and R^2 in ln F."""
    rows = []
    for f in sorted(Path(results, "extraction").glob("*/points.tsv")):
        p = pd.read_csv(f, sep="\t")
        p = p[(p["curve"] == "passive") & (p["used"] == 1)]
        L, F = p["length_mm"].to_numpy(float), p["force_mN"].to_numpy(float)
        if L.size < 3 or not (F > 0).all():
            continue
        res = fit_passive(L, F, method="force")
        k1_log, _, r2_log = log_linear_passive(L, F)
        rows.append({"animal": f.parent.name, "k1": res.params.get("k1", math.nan), "r2": res.r2,
                     "k1_log_linear": k1_log * 1e3, "r2_log_linear": r2_log})
    return pd.DataFrame(rows)


def deconvolved_population_study(sigmas=(0.12, 0.14, 0.16, 0.17, 0.18, 0.19, 0.2, 0.22, 0.24), draws: int = 1000,
                                  seed: int = 20261219, settings: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """The read-out scatter sigma (sd of ln F of one read-out) of a preparation whose true passive curves are
    Table 4.1's with that scatter removed (:func:`passive_population.table_4_1_true_passive`), judged against
    all of the thesis's passive numbers at once: per sigma, ``draws`` sets of ten muscles read out at the four
    lengths with independent log-normal errors and fitted log-linearly (the fits stage's ``fit_passive``);
    medians of the k1 fold, the k2 fold, the mean and sd of the ten R^2, and the fractions within issue 13's
    criteria (k1 fold within 2 x of the thesis's, mean R^2 within the thesis's sd of its mean, and both).
    No simulation, nothing of the project's recordings; the rule that picks sigma is :func:`choose_readout_sd`."""
    from .passive_population import table_4_1_true_passive

    th = thesis_passive()
    L = readout_lengths_mm(settings)
    rng = np.random.default_rng(seed)
    rows = []
    for sig in sigmas:
        tp, dec = table_4_1_true_passive(L, float(sig))
        k1 = tp["k1"].to_numpy(float) * 1e-3
        k2 = tp["k2"].to_numpy(float)
        folds, k2f, means, sds_r2 = (np.empty(draws) for _ in range(4))
        for j in range(draws):
            F = k1[:, None] * np.exp(k2[:, None] * L[None, :] + sig * rng.standard_normal((k1.size, L.size)))
            fits = [fit_passive(L, F[i]) for i in range(k1.size)]
            ks = np.array([f.params["k1"] for f in fits])
            kk = np.array([f.params["k2"] for f in fits])
            r2 = np.array([f.r2 for f in fits])
            folds[j], k2f[j], means[j], sds_r2[j] = ks.max() / ks.min(), kk.max() / kk.min(), r2.mean(), r2.std(ddof=1)
        fold_ok = (folds >= th["k1_fold"] / 2) & (folds <= th["k1_fold"] * 2)
        r2_ok = np.abs(means - th["r2_mean"]) <= th["r2_sd"]
        rows.append({"readout_sd_ln": float(sig), "level_factor": dec.level_factor, "k2_factor": dec.k2_factor,
                     "true_k1_fold": float(k1.max() / k1.min()), "k1_fold": float(np.median(folds)),
                     "k2_fold": float(np.median(k2f)), "r2_mean": float(np.median(means)),
                     "r2_sd": float(np.median(sds_r2)), "k1_fold_ok": float(fold_ok.mean()),
                     "r2_ok": float(r2_ok.mean()), "both": float((fold_ok & r2_ok).mean())})
    return pd.DataFrame(rows)


def choose_readout_sd(study: pd.DataFrame | None = None) -> float:
    """The rule (fixed before the committed seeds were recorded with it): the read-out scatter of
    :func:`deconvolved_population_study`'s grid with the largest share of draws meeting both passive criteria."""
    study = deconvolved_population_study() if study is None else study
    return float(study.loc[study["both"].idxmax(), "readout_sd_ln"])


def readout_scatter(rel_sds=(0.15, 0.16, 0.17, 0.18), realisations: int = 20, config: str = "config/config.yaml",
                    cache: str | None = None) -> pd.DataFrame:
    """The lab's read-out scatter (sd of ln F of one read-out about the noise-free read-out) for candidate sizes
    of the relative passive-tension fluctuation, the force sensor as configured (drift included): the ten
    animals' passive trials recorded noise-free (quiet sensors, no fluctuation; committed seeds) and with each
    candidate under the seeds of realisations 1..``realisations`` (never the committed ones), read out with the
    extraction stage's procedure; the sd pools every read-out of every animal and realisation.  The size whose
    scatter is ``muscle.passive_population.readout_sd_ln`` is the one the preparation uses."""
    base_sensors = load_settings()["sensors"]
    variants = {"clean": _merge(_v(4.0, 0.0, 0.0, 0.0), {"sensors": _QUIET})}
    for r in rel_sds:
        variants[f"rel_{r:g}"] = _v(4.0, float(base_sensors["force_drift_mN_per_sqrt_s"]), float(r), 0.0)
    fits, _ = run(variants, realisations, config, cache)  # the noise-free traces are simulated once
    clean = fits[(fits.variant == "clean") & (fits.realisation == 0)].set_index("animal")
    rows = []
    for name, over in variants.items():
        if name == "clean":
            continue
        f = fits[(fits.variant == name) & (fits.realisation > 0)]
        cols = [c for c in f.columns if c.startswith("F") and c[1:].isdigit()]
        d = np.concatenate([np.log(f[c].to_numpy(float) / clean.loc[f["animal"], c].to_numpy(float)) for c in cols])
        d = d[np.isfinite(d)]
        rows.append({"rel_sd": float(over["muscle"]["passive_fluctuation"]["rel_sd"]), "n_readouts": int(d.size),
                     "readout_sd_ln": float(np.std(d, ddof=1)), "mean_ln": float(np.mean(d))})
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--realisations", type=int, default=10)
    ap.add_argument("--variant", nargs="*", default=None, help=f"names of {sorted(VARIANTS)}")
    ap.add_argument("--cache", default=None, help="folder for the noise-free passive traces (npz)")
    ap.add_argument("--out", default=None, help="write the per-animal fits here (TSV)")
    ap.add_argument("--bounds", action="store_true", help="only the simulation-free study of what the thesis's "
                    "passive numbers allow (read-out error models, systematic departures, Table 4.1 pivot)")
    ap.add_argument("--draws", type=int, default=200, help="--bounds: sets of ten fits per error model and size")
    a = ap.parse_args(argv)
    if a.bounds:
        pd.set_option("display.width", 200)
        print("pivot lengths (mm):", {k: round(v, 3) for k, v in table_4_1_pivot().items()})
        print(systematic_study().round(4).to_string(index=False))
        print(readout_error_study(draws=a.draws).round(3).to_string(index=False))
        dps = deconvolved_population_study()
        print("true curves = Table 4.1 with the read-out scatter removed (log-linear fits, 1000 draws per sigma):")
        print(dps.round(3).to_string(index=False))
        print("chosen read-out scatter (sd of ln F):", choose_readout_sd(dps))
        ex = extracted_fits()
        if len(ex):
            print("extracted read-outs (results/extraction):")
            print(ex.round(4).to_string(index=False))
            print(f"R2 {ex.r2.mean():.4f} +- {ex.r2.std(ddof=1):.4f}, log-linear R2 {ex.r2_log_linear.mean():.4f} "
                  f"+- {ex.r2_log_linear.std(ddof=1):.4f}; k1 fold {ex.k1.max() / ex.k1.min():.2f}, log-linear "
                  f"{ex.k1_log_linear.max() / ex.k1_log_linear.min():.2f}")
        return 0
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
