"""Chapter-5 stage: what the workflow scripts call (importable without Snakemake).

* :func:`run_activation` - per animal: optimise the activation dynamics of every chapter-5 trial;
* :func:`run_own_models` - per animal, own files only: the muscle-specific and SE-compensated models,
  the animal's figures;
* :func:`write_population_models` - pooled: every animal's own model in one file (the means need all);
* :func:`run_configuration_models` - per animal, after the pooled file: the averaged and leave-one-out
  configurations, the animal's NRMSD and trace tables (:func:`run_models` = both per-animal steps);
* :func:`run_summary` - pooled: Table 5.1, the configuration comparison, Figs 5.3-5.10, t-tests,
  leave-one-out table.
"""

from __future__ import annotations

import json

import math
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from insectmodel import reference
from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.muscle import HillParameters
from insectmodel.simulation.batch import run_batch
from insectmodel.simulation.configurations import (
    CONFIGURATIONS,
    LOO_CONFIGURATIONS,
    ActivationDynamics,
    MuscleModel,
    configuration_models,
)
from insectmodel.simulation.experiments import ISOMETRIC_PARADIGMS, SimTrial, load_trials
from insectmodel.simulation.model import ALL_FIELDS, Damping, ModelParams
from insectmodel.simulation.optimise import SearchSettings, optimise_trials, paired_tests, paradigm_summary

TSV = dict(sep="\t", index=False, float_format="%.6g", lineterminator="\n")


def settings(config: dict) -> dict[str, Any]:
    """The ``simulation`` config section completed with the thesis-prescribed protocol values."""
    s = dict(config["simulation"])
    proto = reference.item("experiment_protocol")
    ch5 = reference.item("simulation_chapter_5")
    s.setdefault("pulse_width_s", float(proto["simulation_pulse_ms"]["value"]) * 1e-3)
    s.setdefault("counter_force_mN", float(proto["isotonic_counter_force_mN"]["value"]))
    s.setdefault("fixed_frequencies_hz", [float(f) for f in ch5["fixed_frequencies_hz"]["value"]])
    s.setdefault("default_rest_length_mm", ExtractionSettings.from_config(config["extraction"]).default_rest_length_mm)
    # the validation verdicts (<animal>.status.json): trials they reject are not simulated (issue 11)
    s.setdefault("validation_dir", str(Path(config.get("results_dir", "results")) / "validation"))
    return s


def rejected_trials_of(folder: Path | str, s: dict) -> set[str]:
    """Trials of the animal in ``folder`` that its validation rejected (none if not validated)."""
    status = Path(s.get("validation_dir", "")) / f"{Path(folder).name}.status.json"
    if not status.is_file():
        return set()
    return set(json.loads(status.read_text()).get("rejected_trials", []))


def damping_of(s: dict) -> Damping:
    return Damping(float(s["passive_damping_mN_s_per_mm"]), float(s["shortening_damping_factor"]))


def write_tsv(df: pd.DataFrame, path: Path | str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, **TSV)


def load_parameter_table(path):
    from insectmodel.fitting.parameter_table import load_parameter_table as _load  # pandas only, no scipy

    return _load(path)


def load_parameters(path):
    from insectmodel.fitting.parameter_table import load_parameters as _load

    return _load(path)


def load_models_with_fallback(params_paths: dict[str, str], log=None) -> tuple[dict[str, HillParameters], pd.DataFrame]:
    """Every animal's fitted parameters; a parameter whose chapter-3 fit failed (no value in
    ``parameters.tsv``) is replaced by the mean of the animals where it was fitted.

    Returns the parameters and a table of the substitutions (animal, parameter, value, source), so
    that nothing is silently filled in.  A parameter that no animal has is an error.
    """
    tables = {}
    for a, p in sorted(params_paths.items()):
        df = load_parameter_table(p)
        if not {"parameter", "value"} <= set(df.columns):
            raise ValueError(f"{p}: missing column(s) parameter/value")
        tables[a] = dict(zip(df["parameter"].astype(str), pd.to_numeric(df["value"], errors="coerce")))
    names = [f for f in ALL_FIELDS]
    rows = []
    out = {}
    for a, vals in tables.items():
        d = {}
        for f in names:
            v = vals.get(f, float("nan"))
            if f == "c_pos" and not np.isfinite(v):
                v = HillParameters.from_table_4_1("A").c_pos  # fixed constant (section 3.3.5)
            if not np.isfinite(v):
                donors = [b for b, o in tables.items() if np.isfinite(o.get(f, float("nan")))]
                if not donors:
                    raise ValueError(f"{params_paths[a]}: parameter {f} has no value for any animal")
                v = float(np.mean([tables[b][f] for b in donors]))
                rows.append({"animal": a, "parameter": f, "value": v,
                             "source": "mean of " + ",".join(donors) + " (own fit failed, see quality.tsv)"})
                if log:
                    log.warning("%s: %s not fitted; using the mean of %s = %g", a, f, ",".join(donors), v)
            d[f] = float(v)
        out[a] = HillParameters(**d)
    return out, pd.DataFrame(rows, columns=["animal", "parameter", "value", "source"])


def trials_of(folder: Path | str, s: dict) -> list[SimTrial]:
    trials = load_trials(folder, s, s["default_rest_length_mm"], rejected_trials_of(folder, s))
    if not trials:
        raise ValueError(f"{folder}: no chapter-5 trials (fixed-frequency trains at rest length or physiological "
                         "patterns) in the trial sheet")
    return trials


# ----------------------------------------------------------------------------------------------
# per animal: activation dynamics


def run_activation(folder, params_path, config: dict, out_trials, out_paradigms, log=None,
                   all_params: dict[str, str] | None = None) -> pd.DataFrame:
    """``all_params`` (animal -> parameters.tsv, including this one) supplies means for parameters
    whose fit failed (:func:`load_models_with_fallback`); without it a missing value is an error."""
    s = settings(config)
    trials = trials_of(folder, s)
    if all_params:
        animal = next(a for a, p in all_params.items() if Path(p) == Path(params_path))
        hill = load_models_with_fallback(all_params, log)[0][animal]
    else:
        hill = load_parameters(params_path)
    per_trial = optimise_trials(trials, ModelParams.from_hill(hill), damping_of(s), SearchSettings.from_config(s), log)
    per_trial = per_trial.sort_values(["paradigm", "order"]).reset_index(drop=True)
    write_tsv(per_trial, out_trials)
    write_tsv(paradigm_summary(per_trial), out_paradigms)
    return per_trial


def activation_of(paradigms_path) -> ActivationDynamics:
    d = pd.read_csv(paradigms_path, sep="\t").set_index("paradigm")
    for need in ("IM_all", "IT_phys"):
        if need not in d.index:
            raise ValueError(f"{paradigms_path}: no {need} activation dynamics (the animal lacks "
                             f"{'isometric' if need == 'IM_all' else 'isotonic'} chapter-5 trials)")
    return ActivationDynamics(float(d.loc["IM_all", "tau_s"]), float(d.loc["IM_all", "scaling"]),
                              float(d.loc["IT_phys", "tau_s"]), float(d.loc["IT_phys", "scaling"]))


# ----------------------------------------------------------------------------------------------
# per animal: configurations, leave-one-out, SE compensation


def simulate_models(trials: list[SimTrial], models: dict[str, MuscleModel], damping: Damping, s: dict):
    """Every trial in every model; returns (long NRMSD table, {model: [simulated traces]}), steps."""
    names = list(models)
    nT = len(trials)
    tri = np.tile(np.arange(nT), len(names))
    plist, taus, scs = [], [], []
    for name in names:
        m = models[name]
        for tr in trials:
            tau, sc = m.ad.for_condition(tr.isotonic)
            plist.append(ModelParams.from_hill(m.hill))
            taus.append(tau)
            scs.append(sc)
    res = run_batch(trials, tri, ModelParams.stack(plist), np.array(taus), np.array(scs), damping, float(s["dt_s"]),
                    align_pulses=bool(s["align_pulses"]))
    rows, sims = [], {}
    for k, name in enumerate(names):
        sims[name] = res.simulated[k * nT:(k + 1) * nT]
        for j, tr in enumerate(trials):
            rows.append({"animal": tr.animal, "configuration": name, "trial_id": tr.trial_id, "paradigm": tr.paradigm,
                         "label": tr.label, "order": tr.order, "condition": "IT" if tr.isotonic else "IM",
                         "nrmsd_pct": float(res.nrmsd[k * nT + j])})
    return pd.DataFrame(rows), sims, res.steps


def own_models(params_paths: dict[str, str], paradigm_paths: dict[str, str], log=None):
    hills, subst = load_models_with_fallback(params_paths, log)
    return {a: MuscleModel(hills[a], activation_of(paradigm_paths[a])) for a in sorted(params_paths)}, subst


def needs_fallback(params_path) -> bool:
    """Whether :func:`load_models_with_fallback` would fill a parameter of this animal from the other
    animals (a failed chapter-3 fit).  When it would not, the animal's own ``parameters.tsv`` alone gives
    the same model, so its chapter-5 per-animal jobs need no other animal's files (the workflow reads this
    through the ``fit_animal`` checkpoint)."""
    df = load_parameter_table(params_path)
    if not {"parameter", "value"} <= set(df.columns):
        return True  # load_models_with_fallback names the missing column
    vals = dict(zip(df["parameter"].astype(str), pd.to_numeric(df["value"], errors="coerce")))
    return any(not np.isfinite(vals.get(f, float("nan"))) for f in ALL_FIELDS if f != "c_pos")


# Model files (the pooled population_models.json, the animal's own_models.json): MuscleModels as JSON,
# floats written with repr, so they read back bit for bit.
def _model_doc(models: dict[str, MuscleModel]) -> dict:
    return {k: {"hill": {f: float(getattr(m.hill, f)) for f in ALL_FIELDS},
                "ad": {f: float(getattr(m.ad, f)) for f in ("tau_im_s", "scaling_im", "tau_it_s", "scaling_it")}}
            for k, m in models.items()}


def write_models(models: dict[str, MuscleModel], path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_model_doc(models), indent=1, sort_keys=True) + "\n")


def read_models(path) -> dict[str, MuscleModel]:
    doc = json.loads(Path(path).read_text())
    return {k: MuscleModel(HillParameters(**d["hill"]), ActivationDynamics(**d["ad"])) for k, d in sorted(doc.items())}


def write_population_models(params_paths: dict[str, str], paradigm_paths: dict[str, str], path, log=None) -> dict:
    """Pooled: every chapter-5 animal's own model (fallback applied) in one file."""
    own, _subst = own_models(params_paths, paradigm_paths, log)
    write_models(own, path)
    return own


OWN_CONFIGURATIONS = ("muscle_specific", "se_compensated")  # need the animal's own files only
# what run_own_models writes (keys of its ``out``; "substituted" optional)
SIM_OWN_OUTPUTS = ("own", "se_points", "traces_png", "fig_5_8", "fig_5_9", "fig_5_10", "substituted")


def _traces_table(trials: list[SimTrial], sims: dict) -> pd.DataFrame:
    """Traces on the comparison grid: one row per (trial, sample), one column per model."""
    frames = []
    for j, tr in enumerate(trials):
        d = {"animal": tr.animal, "trial_id": tr.trial_id, "paradigm": tr.paradigm, "label": tr.label,
             "channel": tr.channel, "t_s": tr.compare_t_s, "recorded": tr.recorded}
        for name in sims:
            d[name] = sims[name][j]
        frames.append(pd.DataFrame(d))
    return pd.concat(frames, ignore_index=True)


def run_own_models(animal: str, folder, params_paths: dict, paradigm_path, points_path, config: dict,
                   out: dict[str, str], log=None) -> pd.DataFrame:
    """Per animal, own files only: the muscle-specific model and the SE-compensated one (section 5.3.5),
    their simulations for the animal's figures (traces, Figs 5.8-5.10), and ``out["own"]`` (both models as
    JSON) for :func:`run_configuration_models`.  ``params_paths`` holds this animal's parameters.tsv, plus
    every other chapter-5 animal's where :func:`needs_fallback` says so."""
    from insectmodel.simulation import figures
    from insectmodel.simulation.secomp import compensated_hill, read_force_length_points

    s = settings(config)
    trials = trials_of(folder, s)
    hills, subst = load_models_with_fallback(params_paths, log)
    own = MuscleModel(hills[animal], activation_of(paradigm_path))
    if "substituted" in out:
        write_tsv(subst[subst["animal"] == animal], out["substituted"])
    points = read_force_length_points(points_path)
    comp_hill, comp_table = compensated_hill(own.hill, points)
    models = {"muscle_specific": own, "se_compensated": MuscleModel(comp_hill, own.ad)}
    write_models(models, out["own"])
    err, sims, steps = simulate_models(trials, models, damping_of(s), s)
    if log:
        log.info("%s: %d trials x %d own models, %d steps per trace", animal, len(trials), len(models), steps)
    write_tsv(comp_table, out["se_points"])
    traces = _traces_table(trials, sims)
    figures.animal_traces(traces, err, out["traces_png"])
    figures.se_force_length(animal, comp_table, own.hill, comp_hill, out["fig_5_8"])
    figures.se_simulations(animal, traces, out["fig_5_9"])
    figures.se_errors(animal, err, out["fig_5_10"])
    return err


def run_configuration_models(animal: str, folder, population_models, own_path, config: dict, out: dict[str, str],
                             log=None) -> pd.DataFrame:
    """Per animal, after the pooled model file: every configuration of Fig 5.1 (averaged, leave-one-out,
    and the animal's own two models from ``own_path``) in one batch, written to ``nrmsd.tsv`` and
    ``traces.tsv``.  One batch as before the split: the integrator's Newton stopping test is batch-wide
    (simulation/kernels.py), so splitting the batch would move the last digits of some traces; the own
    models' second simulation costs 2 of the 8 models of this job."""
    s = settings(config)
    trials = trials_of(folder, s)
    pop = read_models(population_models) if not isinstance(population_models, dict) else population_models
    mine = read_models(own_path)
    if _model_doc({"m": pop[animal]}) != _model_doc({"m": mine["muscle_specific"]}):
        raise ValueError(f"{own_path}: the muscle-specific model differs from {animal}'s in {population_models} "
                         "(made from different parameter files?)")
    models = configuration_models(pop, animal, include_loo=True)
    models["se_compensated"] = mine["se_compensated"]
    err, sims, steps = simulate_models(trials, models, damping_of(s), s)
    if log:
        log.info("%s: %d trials x %d models, %d steps per trace", animal, len(trials), len(models), steps)
    write_tsv(err.sort_values(["configuration", "paradigm", "order"]), out["nrmsd"])
    write_tsv(_traces_table(trials, sims), out["traces"])
    return err


def run_models(animal: str, folder, params_paths: dict, paradigm_paths: dict, points_path, config: dict,
               out: dict[str, str], log=None) -> pd.DataFrame:
    """Both per-animal chapter-5 steps in one call (tests, benchmarks): :func:`run_own_models` then
    :func:`run_configuration_models` with every animal's own models."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        own_out = {**out, "own": str(Path(tmp) / "own_models.json")}
        run_own_models(animal, folder, params_paths, paradigm_paths[animal], points_path, config, own_out, log)
        own, _ = own_models(params_paths, paradigm_paths)
        return run_configuration_models(animal, folder, own, own_out["own"], config, out, log)


# ----------------------------------------------------------------------------------------------
# pooled


def _group_means(err: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Mean NRMSD over trials: overall (all trials), IM and IT (section 5.3.3: overall = all trials)."""
    rows = []
    for key, d in err.groupby(by, sort=True):
        key = key if isinstance(key, tuple) else (key,)
        r = dict(zip(by, key))
        r["overall_pct"] = float(d["nrmsd_pct"].mean())
        r["IM_pct"] = float(d.loc[d["condition"] == "IM", "nrmsd_pct"].mean())
        r["IT_pct"] = float(d.loc[d["condition"] == "IT", "nrmsd_pct"].mean())
        r["n_IM"] = int((d["condition"] == "IM").sum())
        r["n_IT"] = int((d["condition"] == "IT").sum())
        rows.append(r)
    return pd.DataFrame(rows)


def run_summary(nrmsd_paths: list[str], activation_paths: list[str], traces_paths: dict[str, str], out: dict[str, str],
                sim_dir: str | Path | None = None, log=None) -> dict[str, pd.DataFrame]:
    """Pooled chapter-5 outputs; Figs 5.8-5.10 are copied from the reference muscle's folder under
    ``sim_dir`` (muscle H, section 5.4.4; the mean-performance muscle if H was not simulated)."""
    from insectmodel.simulation import figures

    err = pd.concat([pd.read_csv(p, sep="\t") for p in nrmsd_paths], ignore_index=True)
    act = pd.concat([pd.read_csv(p, sep="\t") for p in activation_paths], ignore_index=True)
    animals = sorted(err["animal"].unique())
    ch5 = reference.item("simulation_chapter_5")
    # Table 5.1: muscle-specific configuration
    per_muscle = _group_means(err, ["configuration", "animal"])
    ms = per_muscle[per_muscle["configuration"] == "muscle_specific"].drop(columns="configuration")
    t51 = ms[["animal", "overall_pct", "IM_pct", "IT_pct"]].copy()
    avg = {"animal": "Avg", **{c: float(t51[c].mean()) for c in ("overall_pct", "IM_pct", "IT_pct")}}
    t51 = pd.concat([t51.sort_values("animal"), pd.DataFrame([avg])], ignore_index=True)
    write_tsv(t51, out["table_5_1"])
    # configuration comparison (Fig 5.6): mean over muscles of the per-muscle means
    conf = []
    ref56 = reference.item("fig_5_6")["rows"]
    for name in CONFIGURATIONS + LOO_CONFIGURATIONS + ("se_compensated",):
        d = per_muscle[per_muscle["configuration"] == name]
        if d.empty:
            continue
        r = {"configuration": name, "overall_pct": float(d["overall_pct"].mean()), "IM_pct": float(d["IM_pct"].mean()),
             "IT_pct": float(d["IT_pct"].mean()), "n_muscles": len(d)}
        th = ref56.get(name)
        r["thesis_overall_pct"] = float(th[0]) if th else float("nan")
        r["difference_pct"] = r["overall_pct"] - r["thesis_overall_pct"] if th else float("nan")
        conf.append(r)
    conf = pd.DataFrame(conf)
    write_tsv(conf, out["configurations"])
    write_tsv(conf[conf["configuration"].isin(CONFIGURATIONS)][["configuration", "overall_pct", "IM_pct", "IT_pct"]],
              out["fig_5_6_tsv"])
    write_tsv(per_muscle.sort_values(["configuration", "animal"]), out["per_muscle"])
    # leave-one-out table: each LOO configuration next to its in-sample counterpart
    loo_rows = []
    for a in animals:
        pm = per_muscle[per_muscle["animal"] == a].set_index("configuration")
        for name in LOO_CONFIGURATIONS:
            base = name.replace("loo_", "")
            if name in pm.index:
                loo_rows.append({"animal": a, "configuration": base, "in_sample_pct": float(pm.loc[base, "overall_pct"]),
                                 "leave_one_out_pct": float(pm.loc[name, "overall_pct"]),
                                 "muscle_specific_pct": float(pm.loc["muscle_specific", "overall_pct"]),
                                 "difference_pct": float(pm.loc[name, "overall_pct"] - pm.loc[base, "overall_pct"])})
    loo = pd.DataFrame(loo_rows)
    write_tsv(loo, out["leave_one_out"])
    # activation dynamics: per trial, per paradigm, t-tests
    act = act.sort_values(["animal", "paradigm", "order"]).reset_index(drop=True)
    write_tsv(act, out["activation"])
    par = pd.concat([paradigm_summary(d) for _, d in act.groupby("animal", sort=True)], ignore_index=True)
    write_tsv(par, out["activation_paradigms"])
    tt = paired_tests(act)
    write_tsv(tt, out["ttests"])
    # figures
    figures.fig_5_3(act, out["fig_5_3"])
    figures.fig_5_4(act, par, out["fig_5_4"])
    mean_muscle = str(t51.iloc[(t51.iloc[:-1]["overall_pct"] - avg["overall_pct"]).abs().argsort().iloc[0]]["animal"])
    pattern_mean = str(ch5["mean_performance_pattern"]["value"])
    figures.fig_5_5(pd.read_csv(traces_paths[mean_muscle], sep="\t"), err, mean_muscle, pattern_mean, out["fig_5_5"])
    figures.fig_5_6(conf, out["fig_5_6"])
    pattern_bmw = str(ch5["best_mean_worst_pattern"]["value"])
    figures.fig_5_7(err, {a: traces_paths[a] for a in animals}, pattern_bmw, out["fig_5_7"])
    ref_muscle = str(ch5["reference_muscle"]["value"])
    if ref_muscle not in animals:
        ref_muscle = mean_muscle
    if sim_dir is not None:
        for n in (8, 9, 10):
            key = f"fig_5_{n}"
            if key in out:
                Path(out[key]).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(Path(sim_dir) / ref_muscle / f"{key}.png", out[key])
                shutil.copyfile(Path(sim_dir) / ref_muscle / f"{key}.svg", Path(out[key]).with_suffix(".svg"))  # vector twin
    if log:
        log.info("mean-performance muscle %s; reference muscle for Figs 5.8-5.10: %s", mean_muscle, ref_muscle)
    return {"table_5_1": t51, "configurations": conf, "leave_one_out": loo, "ttests": tt}
