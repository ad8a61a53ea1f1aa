"""What the population-study rules run (workflow/rules/population_study.smk; docs/population-study.md).

Generator side: :func:`make_model` (the population model of the fitted animals), :func:`draw_replicate` and
:func:`record_animal` (one synthetic animal through the virtual lab). Analysis side, which reads nothing but
the raw recordings of an animal folder: :func:`analyse_animal` (validation, extraction, fits),
:func:`chapter_5_activation` and :func:`chapter_5_models`. Pooled: :func:`summarise`.

One bad animal never stops the others: a synthetic animal that fails validation, extraction or a fit gets a
status file saying why, empty (NaN) parameters, and is listed in the pooled ``animals`` table; the Spearman
test then runs on the animals that have the parameter (column ``n_animals``).
"""

from __future__ import annotations

import copy
import json
import logging
import math
import traceback
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from insectmodel.muscle.parameters import TABLE_4_1_COLUMNS
from insectmodel.population import synthetic as S

log = logging.getLogger(__name__)
TSV = dict(sep="\t", index=False, float_format="%.6g", lineterminator="\n")
CH5_CONFIGURATIONS = ("muscle_specific", "all_averaged", "fmax_specific", "fmax_averaged")


def _write(df: pd.DataFrame, path: Path | str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, **TSV)
    return path


def _write_json(d: Mapping, path: Path | str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return path


def study_settings(config: Mapping[str, Any]) -> dict[str, Any]:
    """The ``population_study`` section with the chosen scale's entries merged in (``scale``: a key of
    ``scales``)."""
    ps = dict(config["population_study"])
    scale = ps["scale"]
    if scale not in ps["scales"]:
        raise ValueError(f"config population_study.scale: {scale!r} is not one of the scales "
                         f"{', '.join(sorted(ps['scales']))}")
    out = {k: v for k, v in ps.items() if k != "scales"}
    out.update(copy.deepcopy(ps["scales"][scale]))
    out["sizes"] = S.subsample_sizes(out["sizes"])
    out["n_max"] = out["sizes"][-1]
    return out


def replicate_seed(base_seed: int, replicate: int) -> int:
    """Seed of replicate ``replicate`` (0-based): the first word of SeedSequence(base_seed, spawn_key=(r,))."""
    return int(np.random.SeedSequence(int(base_seed), spawn_key=(int(replicate),)).generate_state(1)[0])


def study_config(config: Mapping[str, Any], results_dir: Path | str) -> dict[str, Any]:
    """The workflow config as the analysis of the synthetic animals sees it: the study's fits and chapter-5
    search settings, and its own validation folder (trials its validation rejects are not simulated)."""
    ps = study_settings(config)
    cfg = copy.deepcopy(dict(config))
    cfg["fits"] = dict(cfg["fits"], bootstrap_replicates=int(ps["bootstrap_replicates"]))
    sim = dict(cfg["simulation"])
    if ps.get("activation_search"):
        sim["activation_search"] = copy.deepcopy(ps["activation_search"])
    sim["validation_dir"] = str(Path(results_dir) / "validation")
    cfg["simulation"] = sim
    return cfg


# ------------------------------------------------------------------------------------------ generator side
def make_model(parameter_paths: Mapping[str, str], pairs: str, out_json: Path | str, out_marginals: Path | str,
               out_pairs: Path | str, true_min_abs_rho: float, null_max_abs_rho: float) -> S.PopulationModel:
    from insectmodel.population import tables as T
    from insectmodel.population.study import pair_classes

    m = T.parameter_matrix(T.read_parameter_tables(parameter_paths))
    model = S.fit_population_model(m, pairs=pairs)
    S.write_model(model, out_json)
    _write(model.marginal_table(), out_marginals)
    _write(pair_classes(model, true_min_abs_rho, null_max_abs_rho), out_pairs)
    return model


def draw_replicate(model_json: Path | str, n: int, seed: int, out_tsv: Path | str) -> pd.DataFrame:
    df = S.draw_population(S.read_model(model_json), n, seed)
    S.write_population(df, out_tsv)
    return df


def record_animal(population_tsv: Path | str, animal: str, settings_path: Path | str, out_dir: Path | str):
    """The virtual lab's session of one drawn animal (its Table 4.1 parameters from the drawn population, its
    non-Hill properties drawn by the virtual lab from its own seed as for A-J; physiological patterns for all)."""
    from insectmodel.muscle import HillParameters
    from insectmodel.virtual_lab.generate import generate_animal, make_animal
    from insectmodel.virtual_lab.settings import load_settings

    pop = S.read_population(population_tsv).set_index("animal")
    if animal not in pop.index:
        raise KeyError(f"{population_tsv}: no animal {animal!r}")
    row = pop.loc[animal]
    hill = HillParameters(**{k: float(row[k]) for k in TABLE_4_1_COLUMNS})
    seed = int(row["virtual_lab_seed"])
    settings = load_settings(settings_path)
    va = make_animal(animal, seed, settings, hill=hill)
    generate_animal(va, seed, out_dir, settings=settings, physiological=True)
    return va


# ------------------------------------------------------------------------------------------- analysis side
def analyse_animal(folder: Path | str, config: Mapping[str, Any], out: Mapping[str, str]) -> dict:
    """Validation, extraction and the section 3.3 fits of one synthetic animal folder. Writes ``out``:
    validation (table), status (json: valid, fitted, reason), points, parameters, quality. Never raises for
    bad data: the status says what went wrong and the parameters are NaN."""
    from insectmodel.extraction.animal import extract_animal
    from insectmodel.extraction.settings import ExtractionSettings
    from insectmodel.fitting import FitSettings, fit_animal
    from insectmodel.fitting.animal import UNITS
    from insectmodel.validation import ValidationSettings, validate_animal_guarded, write_outputs

    folder = Path(folder)
    animal = folder.name
    status = {"animal": animal, "valid": False, "fitted": False, "reason": ""}
    params = pd.DataFrame({"parameter": list(TABLE_4_1_COLUMNS), "value": math.nan,
                           "unit": [UNITS[k] for k in TABLE_4_1_COLUMNS], "ci_low": math.nan, "ci_high": math.nan})
    points = pd.DataFrame()
    quality = pd.DataFrame(columns=["curve", "status", "reason", "n_points", "r2"])
    Path(out["validation"]).parent.mkdir(parents=True, exist_ok=True)
    result = validate_animal_guarded(folder, ValidationSettings.from_config(config["validation"]))
    write_outputs(result, out["validation"], out["validation_status"])
    status["valid"] = bool(result.valid)
    if not result.valid:
        status["reason"] = "failed validation: " + "; ".join(result.status().get("reasons", []))[:2000]
    else:
        try:
            ex = extract_animal(folder, ExtractionSettings.from_config(config["extraction"]),
                                status_path=out["validation_status"])
            points = ex.points
            fit = fit_animal(ex.points, animal, FitSettings.from_config(config["fits"]))
            params, quality = fit.parameters, fit.quality
            missing = [k for k in TABLE_4_1_COLUMNS
                       if not math.isfinite(float(params.set_index("parameter").loc[k, "value"]))]
            status["fitted"] = True
            status["missing_parameters"] = missing
            if missing:
                status["reason"] = "fit gave no value for " + ", ".join(missing) + " (see quality.tsv)"
        except Exception as exc:  # one bad synthetic animal must not stop the study
            status["reason"] = f"extraction/fits failed: {type(exc).__name__}: {exc}"
            log.error("%s: %s", animal, traceback.format_exc())
    _write(points, out["points"])
    _write(params, out["parameters"])
    _write(quality, out["quality"])
    _write_json(status, out["status"])
    return status


def _usable(status_path: Path | str) -> bool:
    s = json.loads(Path(status_path).read_text())
    return bool(s.get("fitted")) and bool(s.get("valid"))


def gather_fits(animals: Sequence[str], params: Mapping[str, str], status: Mapping[str, str],
                out_tsv: Path | str) -> pd.DataFrame:
    """One replicate's fitted parameters in animal order (one row per animal, NaN where a fit gave no value),
    with the analysis status: the single file the chapter-5 jobs read (linear, not quadratic, in N)."""
    from insectmodel.fitting import load_parameter_table

    rows = []
    for a in animals:
        st = json.loads(Path(status[a]).read_text())
        t = load_parameter_table(params[a]).set_index("parameter")["value"]
        rows.append(dict(animal=a, usable=bool(st.get("valid")) and bool(st.get("fitted")),
                         reason=str(st.get("reason", "")), **{k: float(t.get(k, math.nan)) for k in TABLE_4_1_COLUMNS}))
    df = pd.DataFrame(rows, columns=["animal", "usable", "reason", *TABLE_4_1_COLUMNS])
    df.to_csv(out_tsv, sep="\t", index=False, float_format="%.10g", lineterminator="\n")
    return df


def hill_with_fallback(fits: pd.DataFrame, animal: str):
    """The animal's HillParameters; a parameter its fit did not give is the mean over the usable animals of the
    replicate that have it (returned as substitution rows: nothing is filled in silently)."""
    from insectmodel.muscle import HillParameters

    f = fits.set_index("animal")
    donors = f[f["usable"].astype(bool)]
    vals, subst = {}, []
    for k in TABLE_4_1_COLUMNS:
        v = float(f.loc[animal, k])
        if not math.isfinite(v):
            d = donors[k].dropna()
            if d.empty:
                raise ValueError(f"parameter {k}: no animal of the replicate has a fitted value")
            v = float(d.mean())
            subst.append(dict(animal=animal, parameter=k, value=v, source=f"mean of {len(d)} animals of the replicate"))
        vals[k] = v
    return HillParameters(**vals), subst


def chapter_5_activation(folder: Path | str, animal: str, fits_tsv: Path | str, config: Mapping[str, Any],
                         out_trials: Path | str, out_paradigms: Path | str, out_status: Path | str) -> dict:
    """Chapter-5 activation dynamics of one synthetic animal: the project's per-trial optimisation
    (:func:`insectmodel.simulation.optimise.optimise_trials`, as :func:`insectmodel.simulation.pipeline.run_activation`)
    with the animal's fitted Hill model."""
    from insectmodel.simulation.model import ModelParams
    from insectmodel.simulation.optimise import SearchSettings, optimise_trials, paradigm_summary
    from insectmodel.simulation.pipeline import damping_of, settings, trials_of

    fits = pd.read_csv(fits_tsv, sep="\t", dtype={"animal": str})
    row = fits.set_index("animal").loc[animal]
    status = {"animal": animal, "ok": False, "reason": "", "substituted": []}
    empty_t = pd.DataFrame(columns=["animal", "paradigm"])
    empty_p = pd.DataFrame(columns=["animal", "paradigm", "n_trials", "tau_s", "scaling"])
    if not bool(row["usable"]):
        status["reason"] = "not fitted: " + str(row["reason"])
        _write(empty_t, out_trials)
        _write(empty_p, out_paradigms)
    else:
        try:
            hill, subst = hill_with_fallback(fits, animal)
            status["substituted"] = subst
            for r in subst:
                log.warning("%s: %s not fitted; using the %s = %g", animal, r["parameter"], r["source"], r["value"])
            s = settings(config)
            per_trial = optimise_trials(trials_of(folder, s), ModelParams.from_hill(hill), damping_of(s),
                                        SearchSettings.from_config(s), log)
            per_trial = per_trial.sort_values(["paradigm", "order"]).reset_index(drop=True)
            _write(per_trial, out_trials)
            par = paradigm_summary(per_trial)
            _write(par, out_paradigms)
            need = {"IM_all", "IT_phys"} - set(par["paradigm"])
            if need:
                status["reason"] = "no " + ", ".join(sorted(need)) + " activation dynamics (chapter-5 trials missing)"
            else:
                status["ok"] = True
        except (ValueError, KeyError) as exc:
            status["reason"] = f"chapter-5 activation failed: {type(exc).__name__}: {exc}"
            log.error("%s: %s", animal, traceback.format_exc())
            _write(empty_t, out_trials)
            _write(empty_p, out_paradigms)
    _write_json(status, out_status)
    return status


AD_COLUMNS = ("tau_im_s", "scaling_im", "tau_it_s", "scaling_it")


def gather_activation(animals: Sequence[str], paradigms: Mapping[str, str], status: Mapping[str, str],
                      out_tsv: Path | str) -> pd.DataFrame:
    """One replicate's chapter-5 activation dynamics (IM_all and IT_phys tau and scaling) per animal."""
    rows = []
    for a in animals:
        st = json.loads(Path(status[a]).read_text())
        r = dict(animal=a, ok=bool(st.get("ok")), reason=str(st.get("reason", "")),
                 **{c: math.nan for c in AD_COLUMNS})
        if r["ok"]:
            d = pd.read_csv(paradigms[a], sep="\t").set_index("paradigm")
            r.update(tau_im_s=float(d.loc["IM_all", "tau_s"]), scaling_im=float(d.loc["IM_all", "scaling"]),
                     tau_it_s=float(d.loc["IT_phys", "tau_s"]), scaling_it=float(d.loc["IT_phys", "scaling"]))
        rows.append(r)
    df = pd.DataFrame(rows, columns=["animal", "ok", "reason", *AD_COLUMNS])
    df.to_csv(out_tsv, sep="\t", index=False, float_format="%.10g", lineterminator="\n")
    return df


def chapter_5_models(folder: Path | str, animal: str, sizes: Sequence[int], fits_tsv: Path | str,
                     activation_tsv: Path | str, config: Mapping[str, Any], out_nrmsd: Path | str) -> pd.DataFrame:
    """One synthetic animal's chapter-5 trials in the four configurations (Fig 5.1) for every subsample size
    N it belongs to (it is animal i of the replicate: sizes N > i); the averages are over those of the first N
    animals that have chapter-5 models. Writes one row per (N, configuration, trial)."""
    from insectmodel.simulation.configurations import ActivationDynamics, MuscleModel, configuration_models
    from insectmodel.simulation.pipeline import damping_of, settings, simulate_models, trials_of

    cols = ["replicate_animal", "N", "animal", "configuration", "trial_id", "paradigm", "condition", "nrmsd_pct"]
    fits = pd.read_csv(fits_tsv, sep="\t", dtype={"animal": str})
    act = pd.read_csv(activation_tsv, sep="\t", dtype={"animal": str}).set_index("animal")
    animals = list(fits["animal"])
    ok = [a for a in animals if bool(act.loc[a, "ok"])]
    idx = animals.index(animal)
    if animal not in ok:
        df = pd.DataFrame(columns=cols)
        _write(df, out_nrmsd)
        return df
    own = {a: MuscleModel(hill_with_fallback(fits, a)[0],
                          ActivationDynamics(*(float(act.loc[a, c]) for c in AD_COLUMNS))) for a in ok}
    s = settings(config)
    trials = trials_of(folder, s)
    models = {"muscle_specific": own[animal]}
    member_of = [n for n in sizes if idx < n]
    for n in member_of:
        sub = {a: own[a] for a in animals[:n] if a in own}
        cm = configuration_models(sub, animal, include_loo=False)
        for c in CH5_CONFIGURATIONS[1:]:
            models[f"{c}@{n}"] = cm[c]
    err, _, steps = simulate_models(trials, models, damping_of(s), s)
    log.info("%s: %d trials x %d models (sizes %s), %d steps per trace", animal, len(trials), len(models),
             member_of, steps)
    rows = []
    for n in member_of:
        for c in CH5_CONFIGURATIONS:
            name = c if c == "muscle_specific" else f"{c}@{n}"
            d = err[err["configuration"] == name]
            for r in d.itertuples():
                rows.append(dict(replicate_animal=idx, N=n, animal=animal, configuration=c, trial_id=r.trial_id,
                                 paradigm=r.paradigm, condition=r.condition, nrmsd_pct=r.nrmsd_pct))
    df = pd.DataFrame(rows, columns=cols)
    _write(df, out_nrmsd)
    return df


# --------------------------------------------------------------------------------------------------- pooled
def summarise(model_json: Path | str, pair_classes_tsv: Path | str, replicates: Mapping[int, Mapping[str, Any]],
              sizes: Sequence[int], out: Mapping[str, str], protocol_note: str = "") -> dict[str, pd.DataFrame]:
    """Pooled tables and the power figure. ``replicates``: r -> {"fits": gathered fits table,
    "activation": gathered activation table, "nrmsd": [per-animal NRMSD tables]}."""
    from insectmodel import reference
    from insectmodel.population import study as ST
    from insectmodel.population.figures_study import power_figure

    model = S.read_model(model_json)
    classes = read_pair_classes(pair_classes_tsv)
    fitted, nrmsd, animal_rows = {}, [], []
    for r in sorted(replicates):
        rep = replicates[r]
        f = pd.read_csv(rep["fits"], sep="\t", dtype={"animal": str})
        a5 = pd.read_csv(rep["activation"], sep="\t", dtype={"animal": str}).set_index("animal")
        m = f.set_index("animal")[list(TABLE_4_1_COLUMNS)].astype(float)
        fitted[r] = m
        for row in f.itertuples():
            reason = "; ".join(str(x) for x in (row.reason, a5.loc[row.animal, "reason"])
                               if isinstance(x, str) and x and x != "nan")
            animal_rows.append(dict(replicate=r, animal=row.animal, fitted=bool(row.usable),
                                    n_parameters=int(m.loc[row.animal].notna().sum()),
                                    chapter_5=bool(a5.loc[row.animal, "ok"]), reason=reason))
        for p in rep["nrmsd"]:
            d = pd.read_csv(p, sep="\t", dtype={"animal": str})
            if len(d):
                nrmsd.append(d.assign(replicate=r))
    det = ST.detections(fitted, sizes, classes)
    pw = ST.power(det)
    sp = ST.spread(fitted, sizes, model)
    order = ST.thesis_order(reference.item("fig_5_6")["rows"], CH5_CONFIGURATIONS)
    nr = pd.concat(nrmsd, ignore_index=True) if nrmsd else pd.DataFrame(
        columns=["replicate", "N", "animal", "configuration", "nrmsd_pct"])
    orders = ST.nrmsd_order(nr, order)
    osum = ST.order_summary(orders)
    animals = pd.DataFrame(animal_rows)
    _write(det, out["detections"])
    _write(pw, out["power"])
    _write(sp, out["spread"])
    _write(orders, out["nrmsd_order"])
    _write(osum, out["order_summary"])
    _write(animals, out["animals"])
    power_figure(pw, osum, out["figure"], note=protocol_note)
    return {"detections": det, "power": pw, "spread": sp, "nrmsd_order": orders, "order_summary": osum,
            "animals": animals}


def read_pair_classes(path: Path | str) -> pd.DataFrame:
    """model_pairs.tsv with its class column as text (pandas would read "true" as a boolean, "null" as NaN)."""
    return pd.read_csv(path, sep="\t", dtype={"pair_class": str, "parameter_a": str, "parameter_b": str},
                       keep_default_na=False, na_values=[""])


def protocol_table(protocol: Mapping[str, Any]) -> pd.DataFrame:
    """What the study ran (the chosen scale's settings), one row per setting, for the report."""
    rows = [dict(setting=k, value=json.dumps(v) if not isinstance(v, str) else v) for k, v in sorted(protocol.items())]
    return pd.DataFrame(rows, columns=["setting", "value"])
