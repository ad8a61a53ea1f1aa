"""File-level steps of the muscle-driven stepping stage (issue 15; workflow/rules/hill_stepping.smk).

Per animal (any valid animal with a chapter-3 fit): the fitted extensor in each chapter-5 configuration
drives the middle leg (sideways and forward); the individual model also at dt/2 (convergence) and under
angle / activation noise (section 2.4.3.1).  The summary step adds the linear-muscle references, the
animal-independent ``all_averaged`` configuration, the tables, figures and a video.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from insectmodel.muscle import HillParameters
from insectmodel.simulation.configurations import ActivationDynamics, MuscleModel, averaged_configurations, mean_ad
from insectmodel.simulation.model import Damping
from insectmodel.stepping import analysis, body, hill_extensor, robustness, simulate
from insectmodel.stepping.muscles import MuscleSpec, muscle_specs

CONFIGURATIONS = ("muscle_specific", "fmax_averaged", "fmax_specific", "all_averaged")
ANIMAL_CONFIGURATIONS = ("muscle_specific", "fmax_averaged", "fmax_specific")  # all_averaged: once, in the summary
POPULATION = "population"  # the 'animal' of the all_averaged rows


def write_tsv(df: pd.DataFrame, path):
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, sep="\t", index=False, float_format="%.6g", lineterminator="\n")


def read_tsv(path) -> pd.DataFrame:
    if not Path(path).is_file():
        raise FileNotFoundError(f"hill stepping: expected table {path} does not exist")
    return pd.read_csv(path, sep="\t")


def read_tsv_or_empty(path) -> pd.DataFrame:
    try:
        return read_tsv(path)
    except pd.errors.EmptyDataError:
        return pd.DataFrame()


# ----------------------------------------------------------------------------------------------
# models


def own_model(animal: str, own_models_path=None, params_paths: dict | None = None, population_models_path=None,
              log=None) -> tuple[MuscleModel, str]:
    """The animal's individual (muscle-specific) model, from its own files where it has them.

    A chapter-5 animal: the muscle-specific model of its ``own_models.json`` (chapter 5: its own fit, a failed
    parameter filled with the chapter-5 mean, its own activation dynamics), so that this job does not depend
    on the other animals.  An animal without chapter-5 activation dynamics (no physiological trials, e.g. J):
    its fit (``params_paths``: its own parameters.tsv, plus the chapter-5 animals' where its fit lacks a
    parameter) with the mean activation dynamics of the chapter-5 animals (rates averaged, ``mean_ad``) of
    the pooled ``population_models.json``, flagged.  Returns (model, ad_source)."""
    from insectmodel.simulation.pipeline import load_models_with_fallback, read_models

    if own_models_path is not None:
        return read_models(own_models_path)["muscle_specific"], "own (chapter 5)"
    if not params_paths or population_models_path is None:
        raise ValueError(f"hill stepping: {animal} has no chapter-5 own models; its parameters.tsv and the pooled "
                         "population_models.json are needed")
    hills, _subst = load_models_with_fallback(params_paths, log)
    pop = read_models(population_models_path)
    if not pop:
        raise ValueError(f"hill stepping: {population_models_path} holds no chapter-5 animal (no activation dynamics)")
    if log:
        log.warning("%s: no chapter-5 activation dynamics; using the mean of %s", animal, ",".join(sorted(pop)))
    return MuscleModel(hills[animal], mean_ad([m.ad for m in pop.values()])), "chapter-5 mean (no physiological trials)"


def own_model_from_inputs(animal: str, inputs: dict, log=None) -> tuple[MuscleModel, str]:
    """:func:`own_model` from a job's named inputs (workflow ``hill_own_model_inputs``): ``own`` (a chapter-5
    animal's own_models.json), or ``params`` (parameters.tsv files, fits/<animal>/...) and ``population``."""
    if inputs.get("own"):
        return own_model(animal, own_models_path=inputs["own"])
    params = inputs.get("params") or []
    params = [params] if isinstance(params, (str, Path)) else list(params)
    return own_model(animal, params_paths={Path(p).parent.name: str(p) for p in params},
                     population_models_path=inputs.get("population"), log=log)


def linear_extensor(condition: str, overrides: dict | None = None) -> tuple[MuscleSpec, float]:
    """The stepping leg's linear extensor and its rest FT angle (deg)."""
    params = body.model_params(overrides or {}, condition)
    leg = simulate.stepping_leg(condition)
    lt = body.LEG_TYPES[int(leg[1]) - 1]
    ext = next(m for m in muscle_specs(leg, lt, body.leg_params(params, lt)) if m.name == "ext")
    return ext, float(params["rest_posture"][lt][2])


def settings(config: dict) -> dict:
    hs = dict(config["hill_stepping"])
    hs.setdefault("rate_cap_hz", None)
    if hs["rate_cap_hz"] is None:
        hs["rate_cap_hz"] = hill_extensor.full_activation_rate_hz()
    return hs


def rest_length_mm(config: dict, raw_folder) -> float:
    """The animal's rest length as chapter 5 uses it (measured, else the default of the extraction settings)."""
    from insectmodel.rawdata import read_animal
    from insectmodel.simulation.pipeline import settings as sim_settings

    default = float(sim_settings(config)["default_rest_length_mm"])
    try:
        animal = read_animal(raw_folder)
    except Exception as exc:  # noqa: BLE001 - a user animal without raw folder: say so, use the default
        raise ValueError(f"hill stepping: cannot read the raw folder {raw_folder}: {exc}") from exc
    return float(animal.rest_length_or(default, "default rest length (not measured)")[0])


def extensor_spec(hs: dict, condition: str, model: MuscleModel, damping: Damping, rest_len: float, label: str,
                  overrides: dict | None = None) -> hill_extensor.HillExtensorSpec:
    ext, gamma_rest = linear_extensor(condition, overrides)
    g = hs["geometry"]
    geo = hill_extensor.Geometry(float(g["moment_arm_mm"]), float(g["reference_angle_deg"]), rest_len)
    tau, sc = model.ad.for_condition(isotonic=hs["activation_paradigm"] == "IT_phys")
    return hill_extensor.build_spec(model.hill, tau, sc, damping, geo, ext, gamma_rest, float(hs["rate_cap_hz"]),
                                    float(hs["max_level"]), label=label)


def benchmark_spec(condition: str, params_tsv=None, paradigms_tsv=None) -> hill_extensor.HillExtensorSpec:
    """Spec for benchmarks/bench_hill_stepping.py (fitted files if given, else Table 4.1 row A)."""
    if params_tsv:
        from insectmodel.simulation.pipeline import activation_of, load_models_with_fallback

        # a failed fit's parameter: the mean of the other animals in the same results folder (as chapter 5)
        params_tsv = Path(params_tsv)
        others = {p.parent.name: str(p) for p in sorted(params_tsv.parent.parent.glob("*/parameters.tsv"))}
        others[params_tsv.parent.name] = str(params_tsv)
        hill = load_models_with_fallback(others)[0][params_tsv.parent.name]
        ad = activation_of(paradigms_tsv) if paradigms_tsv else ActivationDynamics(0.04, 5.0, 0.04, 5.0)
    else:
        hill, ad = HillParameters.from_table_4_1("A"), ActivationDynamics(0.04, 5.0, 0.04, 5.0)
    hs = {"geometry": {"moment_arm_mm": 0.4, "reference_angle_deg": 90.0}, "activation_paradigm": "IT_phys",
          "rate_cap_hz": hill_extensor.full_activation_rate_hz(), "max_level": 4.0}
    return extensor_spec(hs, condition, MuscleModel(hill, ad), Damping(0.05, 0.2), 1.41, "benchmark")


# ----------------------------------------------------------------------------------------------
# analysis of one run


def phase_durations(table: pd.DataFrame, start_s: float) -> dict:
    """Mean stance (ground contact) and swing durations of the complete phases after ``start_s``."""
    t = table["time_s"].to_numpy(float)
    gc = table["ground_contact"].to_numpy(int)
    edges = np.flatnonzero(np.diff(gc) != 0) + 1
    out = {"stance_mean_s": float("nan"), "swing_mean_s": float("nan")}
    if edges.size < 2:
        return out
    seg_start, seg_end = edges[:-1], edges[1:]
    dur = t[seg_end] - t[seg_start]
    val = gc[seg_start]
    ok = t[seg_start] >= start_s
    for key, v in (("stance_mean_s", 1), ("swing_mean_s", 0)):
        sel = ok & (val == v)
        if sel.any():
            out[key] = float(dur[sel].mean())
    return out


def activation_delays(t: np.ndarray, command: np.ndarray, effective: np.ndarray, start_s: float) -> dict:
    """How long after each switch of the extensor command the muscle's effective activation (its
    activation as a Table 2.5 level, :meth:`HillExtensorSpec.effective_level`) is half-way from the old
    to the new level (linear interpolation between samples): median over the rises (onsets) and the
    falls (ends) after ``start_s``.  The linear muscle has no activation dynamics (its activation *is*
    the command), so these are the times by which activation must start and end earlier to act when the
    linear model's does (section 2.5.3).  A switch whose half-way point is not reached before the next
    switch counts in ``*_missed``."""
    sel = t >= start_s
    span = np.percentile(command[sel], 99) - np.percentile(command[sel], 1) if sel.any() else 0.0
    out = {}
    for key in ("rise", "fall"):
        out.update({f"{key}_delay_s": float("nan"), f"{key}_n": 0, f"{key}_missed": 0})
    if not span > 0:
        return out
    jumps = np.flatnonzero(np.abs(np.diff(command)) > 0.5 * span) + 1
    jumps = jumps[t[jumps] >= start_s]
    delays = {"rise": [], "fall": []}
    missed = {"rise": 0, "fall": 0}
    for k, i in enumerate(jumps):
        old, new = command[i - 1], command[i]
        key = "rise" if new > old else "fall"
        mid = 0.5 * (old + new)
        end = jumps[k + 1] if k + 1 < jumps.size else t.size
        seg = effective[i - 1:end] - mid
        hit = np.flatnonzero(seg >= 0) if key == "rise" else np.flatnonzero(seg <= 0)
        if hit.size == 0 or hit[0] == 0:
            missed[key] += 1
            continue
        j = i - 1 + hit[0]
        y0, y1 = effective[j - 1] - mid, effective[j] - mid
        tc = t[j - 1] + (t[j] - t[j - 1]) * (y0 / (y0 - y1) if y0 != y1 else 1.0)
        delays[key].append(tc - t[i - 1])  # the command switched within (t[i-1], t[i]]; its sample is t[i]
    for key in ("rise", "fall"):
        if delays[key]:
            out[f"{key}_delay_s"] = float(np.median(delays[key]))
        out[f"{key}_n"] = len(delays[key])
        out[f"{key}_missed"] = missed[key]
    return out


def timing(table: pd.DataFrame, start_s: float) -> dict:
    """Activation delays of a Hill-extensor run (NaN for a linear run: its delay is 0 by definition)."""
    if "ext_effective_level" not in table:
        return {"rise_delay_s": 0.0, "fall_delay_s": 0.0}
    return activation_delays(table["time_s"].to_numpy(float), table["act_ext"].to_numpy(float),
                             table["ext_effective_level"].to_numpy(float), start_s)


def linear_extensor_force(table: pd.DataFrame, ext: MuscleSpec) -> np.ndarray:
    """Force (mN) of the linear extensor over a linear run's record (velocity by central differences)."""
    t = table["time_s"].to_numpy(float)
    g = np.radians(table["gamma_deg"].to_numpy(float))
    return np.asarray(ext.force(table["act_ext"].to_numpy(float), g, np.gradient(g, t)), float)


def run_summary(res: simulate.RunResult, condition: str, duration_s: float, start_s: float, crit: dict,
                linear_ext: MuscleSpec | None = None) -> dict:
    s = analysis.summary(res.transitions, condition, duration_s, start_s=start_s)
    row = {k: s[k] for k in ("cycles", "period_mean_s", "period_cv", "conformity", "coordination",
                             "strict_conformity")}
    row.update(phase_durations(res.table, start_s))
    row.update(timing(res.table, start_s))
    row["meets_stepping_criteria"] = analysis.meets_criteria(s, crit["min_cycles"], crit["max_period_cv"],
                                                             crit["min_conformity"])
    return row


def scaled_criteria(crit: dict, duration_s: float, reference_duration_s: float) -> dict:
    """The stepping criteria for a run of ``duration_s``: min_cycles scaled from the reference duration
    (20 cycles in 30 s -> 8 in 12 s)."""
    out = dict(crit)
    out["min_cycles"] = int(math.ceil(crit["min_cycles"] * duration_s / reference_duration_s - 1e-9))
    return out


def _run_cfg(section: dict, condition: str, duration_s: float, timestep_s: float | None = None,
             extensor=None) -> simulate.RunConfig:
    from insectmodel.stepping.pipeline import run_config

    return run_config(section, condition, timestep_s, duration_s=duration_s, extensor=extensor)


# ----------------------------------------------------------------------------------------------
# per animal


OWN_CONFIGURATIONS = ("muscle_specific",)  # need the animal's own files only (hill_stepping_animal)


def _run_rows(config: dict, animal: str, confs: dict[str, MuscleModel], ad_source: str, rest_len: float,
              log=None, with_trajectory: bool = False):
    """Runs of ``confs`` (configuration x condition x dt) in the stage's order (conditions, then
    configurations as listed in the config); rows keyed by (condition, configuration), and the trajectory
    tables of the trajectory configuration."""
    from insectmodel.simulation.pipeline import damping_of
    from insectmodel.simulation.pipeline import settings as sim_settings

    hs = settings(config)
    section = config["stepping"]
    crit = section["criteria"]
    start_s = float(crit["analysis_start_s"])
    dur = float(hs["duration_s"])
    damping = damping_of(sim_settings(config))
    rows, traj = {}, []
    for cond in hs["conditions"]:
        for conf in (c for c in hs["configurations"] if c in confs):
            spec = extensor_spec(hs, cond, confs[conf], damping, rest_len, f"{animal}/{conf}", section.get("model"))
            full = conf in hs["half_dt_configurations"]
            dts = [None, float(section["timestep_s"]) / 2] if full else [None]
            d_s = dur if full else float(hs["configuration_duration_s"])
            crit_d = scaled_criteria(crit, d_s, float(section["duration_s"]))
            for dt in dts:
                c0 = time.process_time()
                res = simulate.run(_run_cfg(section, cond, d_s, dt, spec))
                row = dict(animal=animal, configuration=conf, condition=cond,
                           timestep_s=dt or float(section["timestep_s"]),
                           ad_source=ad_source, tau_s=spec.tau_s,
                           scaling=spec.scaling, Fmax_mN=spec.hill.Fmax,
                           rate_low_level_hz=float(spec.rate(hs["report_levels"][0])),
                           rate_high_level_hz=float(spec.rate(hs["report_levels"][1])),
                           saturation_level=spec.info["saturation_level"])
                row["duration_s"] = d_s
                row.update(run_summary(res, cond, d_s, start_s, crit_d))
                rows.setdefault((cond, conf), []).append(row)  # (CPU time only in the log: tables byte-reproducible)
                if log:
                    log.info("%s %s %s dt=%s: %d cycles, period %.4f s, CV %.3g, %.1f CPU s", animal, conf, cond,
                             row["timestep_s"], row["cycles"], row["period_mean_s"], row["period_cv"],
                             time.process_time() - c0)
                if with_trajectory and dt is None and conf == hs["trajectory_configuration"]:
                    tb = res.table[["time_s", "state", "ground_contact", "gamma_deg", "beta_deg", "alpha_deg",
                                    "tarsus_x_mm", "tarsus_y_mm", "tarsus_z_mm", *hill_extensor.HILL_COLUMNS]]
                    traj.append(tb.assign(condition=cond))
    return rows, traj


def _check_own_configurations(hs: dict) -> None:
    if hs["trajectory_configuration"] not in OWN_CONFIGURATIONS:
        raise ValueError(f"hill_stepping.trajectory_configuration must be one of {OWN_CONFIGURATIONS} (the per-animal "
                         f"job that runs it reads the animal's own files only), got {hs['trajectory_configuration']!r}")


def run_animal(config: dict, animal: str, own: MuscleModel, ad_source: str, raw_folder, out: dict,
               log=None) -> pd.DataFrame:
    """Per animal, own files only: the individual model (muscle_specific, also at dt/2) in every condition
    -> ``out["runs"]`` (own_runs.tsv), its trajectories -> ``out["trajectory"]`` and its noise sweep ->
    ``out["robustness"]``.  The averaged configurations: :func:`run_configurations`."""
    from insectmodel.simulation.pipeline import damping_of
    from insectmodel.simulation.pipeline import settings as sim_settings

    hs = settings(config)
    _check_own_configurations(hs)
    rest_len = rest_length_mm(config, raw_folder)
    confs = {c: own for c in OWN_CONFIGURATIONS}
    rows, traj = _run_rows(config, animal, confs, ad_source, rest_len, log, with_trajectory=True)
    runs = pd.DataFrame([r for rs in rows.values() for r in rs])
    write_tsv(runs, out["runs"])
    write_tsv(pd.concat(traj, ignore_index=True) if traj else pd.DataFrame(), out["trajectory"])
    conf = hs["trajectory_configuration"]
    section = config["stepping"]
    damping = damping_of(sim_settings(config))
    rb = noise_sweep(hs, section, spec_of=lambda cond: extensor_spec(hs, cond, own, damping, rest_len,
                                                                     f"{animal}/{conf}", section.get("model")))
    write_tsv(rb.assign(animal=animal, configuration=conf), out["robustness"])
    return runs


def run_configurations(config: dict, animal: str, own: MuscleModel, ad_source: str, population_models_path,
                       raw_folder, own_runs_path, out_runs, log=None) -> pd.DataFrame:
    """Per animal, after the pooled population_models.json: the averaged configurations (fmax_averaged,
    fmax_specific) in every condition, merged with the animal's own runs (``own_runs_path``) into
    ``out_runs`` (runs.tsv) in the stage's order.  Cheap next to :func:`run_animal`; reruns when an animal
    joins the means."""
    from insectmodel.simulation.pipeline import read_models

    hs = settings(config)
    pop = read_models(population_models_path)
    confs = {c: m for c, m in averaged_configurations(own, pop).items() if c in ANIMAL_CONFIGURATIONS}
    rows, _ = _run_rows(config, animal, confs, ad_source, rest_length_mm(config, raw_folder), log)
    own_runs = read_tsv(own_runs_path)
    parts = []
    for cond in hs["conditions"]:
        for conf in hs["configurations"]:
            if conf in OWN_CONFIGURATIONS:
                parts.append(own_runs[(own_runs.condition == cond) & (own_runs.configuration == conf)])
            elif (cond, conf) in rows:
                parts.append(pd.DataFrame(rows[(cond, conf)]))
    runs = pd.concat(parts, ignore_index=True)[list(own_runs.columns)]
    write_tsv(runs, out_runs)
    return runs


def run_population(config: dict, population_models_path, out: dict, log=None) -> pd.DataFrame:
    """The all-averaged configuration (the 'population' rows), once."""
    from insectmodel.simulation.pipeline import read_models
    from insectmodel.simulation.pipeline import settings as sim_settings

    conf = averaged_configurations(None, read_models(population_models_path))
    rest_len = float(sim_settings(config)["default_rest_length_mm"])
    rows, _ = _run_rows(config, POPULATION, conf, "chapter-5 mean", rest_len, log)
    runs = pd.DataFrame([r for rs in rows.values() for r in rs])
    write_tsv(runs, out["runs"])
    return runs


def noise_sweep(hs: dict, section: dict, spec_of=None) -> pd.DataFrame:
    """Section 2.4.3.1 sweep (robustness.sweep) with the Hill extensor (``spec_of(condition)``) or linear."""
    rb = hs["robustness"]
    st = section["robustness"]["stable"]
    tables = []
    for cond in rb["conditions"]:
        base = _run_cfg(section, cond, float(rb["duration_s"]), extensor=spec_of(cond) if spec_of else None)
        tables.append(robustness.sweep(base, [cond], rb["levels"], rb["seeds"], st["min_conformity"],
                                       st["max_period_cv"], st["min_cycle_fraction"],
                                       start_s=float(section["criteria"]["analysis_start_s"]),
                                       max_cycle_fraction=float(st.get("max_cycle_fraction", math.inf))))
    return pd.concat(tables, ignore_index=True)


# ----------------------------------------------------------------------------------------------
# linear reference


def run_linear(config: dict, out: dict, log=None):
    """The linear-muscle references: same conditions / duration (runs + timing), and the noise sweep."""
    hs = settings(config)
    section = config["stepping"]
    crit = section["criteria"]
    start_s = float(crit["analysis_start_s"])
    dur = float(hs["duration_s"])
    rows, traj = [], []
    for cond in hs["conditions"]:
        ext, _ = linear_extensor(cond, section.get("model"))
        for dt in (None, float(section["timestep_s"]) / 2):
            res = simulate.run(_run_cfg(section, cond, dur, dt))
            row = dict(animal="linear", configuration="linear", condition=cond,
                       timestep_s=dt or float(section["timestep_s"]), duration_s=dur)
            row.update(run_summary(res, cond, dur, start_s, crit, linear_ext=ext))
            rows.append(row)
            if dt is None:
                tb = res.table[["time_s", "state", "ground_contact", "gamma_deg", "beta_deg", "alpha_deg",
                                "tarsus_x_mm", "tarsus_y_mm", "tarsus_z_mm", "act_ext"]]
                traj.append(tb.assign(ext_force_mN=linear_extensor_force(res.table, ext), condition=cond))
    write_tsv(pd.DataFrame(rows), out["runs"])
    write_tsv(pd.concat(traj, ignore_index=True), out["trajectory"])
    rb = noise_sweep(hs, section)
    write_tsv(rb.assign(animal="linear", configuration="linear"), out["robustness"])


# ----------------------------------------------------------------------------------------------
# summary tables


def convergence(runs: pd.DataFrame, dt: float, limit: float) -> pd.DataFrame:
    """Per (animal, configuration, condition) with a dt/2 run: relative change of cycles and period."""
    rows = []
    for key, g in runs.groupby(["animal", "configuration", "condition"], sort=True):
        full = g[np.isclose(g["timestep_s"], dt)]
        half = g[np.isclose(g["timestep_s"], dt / 2)]
        if full.empty or half.empty:
            continue
        f, h = full.iloc[0], half.iloc[0]
        dc = abs(h["cycles"] - f["cycles"]) / f["cycles"] if f["cycles"] else np.nan
        dp = abs(h["period_mean_s"] - f["period_mean_s"]) / f["period_mean_s"] if f["cycles"] else np.nan
        rows.append(dict(zip(["animal", "configuration", "condition"], key), half_dt_cycles=int(h["cycles"]),
                         half_dt_period_mean_s=h["period_mean_s"], half_dt_cycles_rel_change=dc,
                         half_dt_period_rel_change=dp,
                         converged=bool(dc < limit and dp < limit)))
    return pd.DataFrame(rows)


def summarize(config: dict, animal_runs: list[str], linear_runs: str, rob_paths: list[str], linear_rob: str,
              out: dict):
    """Tables: all runs at dt with convergence and criteria; done-when count; timing vs linear; robustness."""
    section = config["stepping"]
    hs = settings(config)
    dt = float(section["timestep_s"])
    lim = float(section["criteria"]["max_half_dt_change"])
    # a job with no configuration to run (e.g. all_averaged not configured) wrote an empty table
    runs = pd.concat([t for t in (read_tsv_or_empty(p) for p in animal_runs) if not t.empty], ignore_index=True)
    lin = read_tsv(linear_runs)
    conv = convergence(pd.concat([runs, lin], ignore_index=True), dt, lim)
    main = pd.concat([runs, lin], ignore_index=True)
    main = main[np.isclose(main["timestep_s"], dt)].merge(conv, on=["animal", "configuration", "condition"], how="left")
    # activation timing relative to the linear model of the same condition
    lin_t = lin[np.isclose(lin["timestep_s"], dt)].set_index("condition")
    main["start_earlier_s"] = main["rise_delay_s"] - main["condition"].map(lin_t["rise_delay_s"])
    main["end_earlier_s"] = main["fall_delay_s"] - main["condition"].map(lin_t["fall_delay_s"])
    main["period_vs_linear"] = main["period_mean_s"] / main["condition"].map(lin_t["period_mean_s"])
    # stable: the stepping criteria and (where a dt/2 run exists) the dt/2 convergence
    main["stable"] = main["meets_stepping_criteria"].astype(bool) & main["converged"].astype(object).fillna(True).astype(bool)
    main = main.sort_values(["condition", "configuration", "animal"], kind="stable").reset_index(drop=True)
    write_tsv(main, out["table"])
    # done-when: individual models, sideways
    ind = main[(main["configuration"] == "muscle_specific") & (main["condition"] == "middle_sideways")]
    done = pd.DataFrame([dict(condition="middle_sideways", animals=int(len(ind)),
                              stable_animals=int(ind["stable"].sum()),
                              stable_list=",".join(ind.loc[ind["stable"], "animal"]),
                              not_stable_list=",".join(ind.loc[~ind["stable"], "animal"]),
                              required=int(math.ceil(0.8 * len(ind))))])
    done["met"] = done["stable_animals"] >= done["required"]
    write_tsv(done, out["criteria"])
    # timing: how much earlier must activation start / end (individual models)
    trows = []
    for (cond, conf), g in main[main["configuration"] != "linear"].groupby(["condition", "configuration"], sort=True):
        trows.append(dict(condition=cond, configuration=conf, animals=int(len(g)),
                          start_earlier_median_ms=1e3 * float(np.nanmedian(g["start_earlier_s"])),
                          start_earlier_min_ms=1e3 * float(np.nanmin(g["start_earlier_s"])),
                          start_earlier_max_ms=1e3 * float(np.nanmax(g["start_earlier_s"])),
                          end_earlier_median_ms=1e3 * float(np.nanmedian(g["end_earlier_s"])),
                          end_earlier_min_ms=1e3 * float(np.nanmin(g["end_earlier_s"])),
                          end_earlier_max_ms=1e3 * float(np.nanmax(g["end_earlier_s"])),
                          period_vs_linear_median=float(np.nanmedian(g["period_vs_linear"]))))
    write_tsv(pd.DataFrame(trows), out["timing"])
    # robustness: tolerated levels per animal, muscle vs linear
    rob = pd.concat([read_tsv(p) for p in rob_paths] + [read_tsv(linear_rob)], ignore_index=True)
    tol = []
    for animal, g in rob.groupby("animal", sort=True):
        t = robustness.tolerance(g.drop(columns=["animal", "configuration"]))
        t.insert(0, "animal", animal)
        frac = g.groupby(["condition", "noise"])["stable"].mean().rename("stable_fraction").reset_index()
        tol.append(t.merge(frac, on=["condition", "noise"], how="left"))
    tol = pd.concat(tol, ignore_index=True)
    write_tsv(rob, out["robustness"])
    write_tsv(tol, out["tolerance"])
    if out.get("answers"):
        write_tsv(answers(main, tol, done), out["answers"])
    return main, tol


def answers(main: pd.DataFrame, tol: pd.DataFrame, done: pd.DataFrame) -> pd.DataFrame:
    """The issue's questions answered with the numbers of this run (individual models)."""
    rows = []
    d = done.iloc[0]
    rows.append(dict(question="individual models stepping stably sideways (criteria + dt/2 convergence)",
                     answer=f"{d['stable_animals']} of {d['animals']}" + (f"; not: {d['not_stable_list']}"
                                                                          if d["not_stable_list"] else "")))
    ind = main[main["configuration"] == "muscle_specific"]
    for cond, g in ind.groupby("condition", sort=True):
        for key, what in (("start_earlier_s", "start"), ("end_earlier_s", "end")):
            v = 1e3 * g[key].dropna()
            rows.append(dict(question=f"how much earlier must activation {what} ({cond})",
                             answer=(f"median {v.median():.0f} ms (range {v.min():.0f}-{v.max():.0f} ms, "
                                     f"{len(v)} of {len(g)} animals reach half-way)") if len(v) else "not reached"))
        lin = main[(main["configuration"] == "linear") & (main["condition"] == cond)]
        if not lin.empty:
            ratio = g["period_mean_s"] / float(lin["period_mean_s"].iloc[0])
            rows.append(dict(question=f"step period relative to the linear muscle ({cond})",
                             answer=f"median {ratio.median():.2f} (range {ratio.min():.2f}-{ratio.max():.2f})"))
    for (cond, noise), g in tol.groupby(["condition", "noise"], sort=True):
        lin = g[g["animal"] == "linear"]
        ind_t = g[g["animal"] != "linear"]
        if lin.empty or ind_t.empty:
            continue
        ref = float(lin["tolerated_level"].iloc[0])
        lv = ind_t["tolerated_level"].astype(float)
        rows.append(dict(question=f"does the muscle model change the tolerated {noise} noise ({cond})?",
                         answer=(f"linear muscle {ref:g}; fitted extensors: {int((lv == ref).sum())} same, "
                                 f"{int((lv < ref).sum())} lower, {int((lv > ref).sum())} higher "
                                 f"(levels {lv.min():g}-{lv.max():g}; seeds {int(g['seeds'].max())})")))
    return pd.DataFrame(rows)


def write_info(path, **kw):
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(kw, indent=1, sort_keys=True) + "\n")


def video(config: dict, animal: str, own: MuscleModel, raw_folder, out_mp4, log=None):
    """Video of the middle leg sideways driven by the animal's individual fitted extensor."""
    from insectmodel.simulation.pipeline import damping_of
    from insectmodel.simulation.pipeline import settings as sim_settings
    from insectmodel.stepping import render

    hs = settings(config)
    section = config["stepping"]
    cond = "middle_sideways"
    spec = extensor_spec(hs, cond, own, damping_of(sim_settings(config)), rest_length_mm(config, raw_folder),
                         f"{animal}/muscle_specific", section.get("model"))
    v = section["video"]
    dur = float(hs["video"]["duration_s"])
    return render.render_video(_run_cfg(section, cond, dur, extensor=spec), out_mp4, duration_s=dur,
                               fps=int(v["fps"]), width=int(v["width"]), height=int(v["height"]),
                               camera=str(v["camera"]))


def motor_rates(pattern_files: dict[str, list[str]]) -> pd.DataFrame:
    """Instantaneous firing rates (1 / inter-spike interval, Hz) of the physiological stimulation patterns
    (chapter 5: extensor motor neuron firing recorded during sideways stepping, Hooper et al. 2006), per
    animal and pattern: the physiological range the level -> rate mapping is compared with."""
    rows = []
    for animal, files in sorted(pattern_files.items()):
        for f in sorted(files):
            df = pd.read_csv(f)
            if "spike_time_s" not in df:
                raise ValueError(f"{f}: no column spike_time_s")
            t = np.sort(df["spike_time_s"].to_numpy(float))
            if t.size < 2:
                raise ValueError(f"{f}: fewer than two spikes")
            r = 1.0 / np.diff(t)
            rows.append(dict(animal=animal, pattern=Path(f).stem, spikes=int(t.size), duration_s=float(t[-1] - t[0]),
                             mean_rate_hz=float((t.size - 1) / (t[-1] - t[0])), median_rate_hz=float(np.median(r)),
                             p10_rate_hz=float(np.percentile(r, 10)), p90_rate_hz=float(np.percentile(r, 90)),
                             max_rate_hz=float(r.max())))
    return pd.DataFrame(rows)
