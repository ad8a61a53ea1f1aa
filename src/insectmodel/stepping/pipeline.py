"""File-level steps of the stepping stage (called by workflow scripts and the CLI)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from insectmodel.stepping import analysis
from insectmodel.stepping.controller import CONDITIONS

if TYPE_CHECKING:
    from insectmodel.stepping import simulate

STATE_TABLE_OF_CONDITION = {
    "middle_sideways": "table_2_6",
    "middle_forward": "table_2_8",
    "front_forward": "table_2_10",
    "hind_forward": "table_2_12",
}


def write_tsv(df: pd.DataFrame, path: str | Path):
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, sep="\t", index=False, float_format="%.6g", lineterminator="\n")


def read_tsv(path: str | Path) -> pd.DataFrame:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"stepping: expected table {path} does not exist")
    return pd.read_csv(path, sep="\t")


def run_config(section: dict, condition: str, timestep_s: float | None = None, **extra) -> simulate.RunConfig:
    """RunConfig of `condition` from the config section ``stepping``."""
    from insectmodel.stepping import simulate  # MuJoCo and numba: only the jobs that simulate import them

    if condition not in CONDITIONS:
        raise ValueError(f"config stepping: unknown condition {condition!r}; known: {CONDITIONS}")
    return simulate.RunConfig(
        condition=condition,
        duration_s=float(extra.pop("duration_s", section["duration_s"])),
        timestep_s=float(timestep_s or section["timestep_s"]),
        record_interval_s=float(section["record_interval_s"]),
        control_interval_s=float(section["control_interval_s"]),
        model_overrides=section.get("model") or {},
        **extra,
    )


def run_condition(section: dict, condition: str, run_tsv, transitions_tsv, info_json, timestep_s=None, log=None):
    from insectmodel.stepping import simulate

    cfg = run_config(section, condition, timestep_s)
    res = simulate.run(cfg)
    if run_tsv:
        write_tsv(res.table, run_tsv)
    write_tsv(res.transitions, transitions_tsv)
    info = dict(condition=condition, leg=res.leg, timestep_s=cfg.timestep_s, duration_s=cfg.duration_s,
                n_steps=res.n_steps, wall_s=res.wall_s, realtime_factor=cfg.duration_s / res.wall_s,
                us_per_step=1e6 * res.wall_s / res.n_steps)
    Path(info_json).write_text(json.dumps(info, indent=1) + "\n")
    if log:
        log.info("%s: %d steps in %.2f s wall (%.1f x real time, %.1f us/step)", condition, res.n_steps,
                 res.wall_s, info["realtime_factor"], info["us_per_step"])
    return res


def figure(section: dict, condition: str, run_tsv, out_png):
    run = read_tsv(run_tsv)
    t0, t1 = section["figure_window_s"]
    from insectmodel.stepping import figures  # matplotlib: only the jobs that draw import it

    fig = figures.kinematics_figure(run, condition, float(t0), float(t1))
    figures.save_png(fig, out_png)


def state_table(condition: str, transitions_tsv, out_tsv):
    tr = read_tsv(transitions_tsv)
    write_tsv(analysis.state_sequence_table(tr, condition), out_tsv)


def summary(section: dict, conditions, transitions, half_dt_transitions, out_tsv, quarter_dt_transitions=None):
    """stepping_summary.tsv: cycles, period, CV, conformity per condition at dt, dt/2 (and dt/4).

    The time-step criterion (issue 6) is the dt/2 change; the dt/4 columns (when given) report the
    change from dt to dt/4 with the same limit as a convergence check beyond it.
    """
    crit = section["criteria"]
    lim = crit["max_half_dt_change"]
    t0 = float(crit["analysis_start_s"])
    quarter = list(quarter_dt_transitions) if quarter_dt_transitions is not None else [None] * len(conditions)
    if len(quarter) != len(conditions):
        raise ValueError(f"stepping summary: {len(quarter)} dt/4 transition tables for {len(conditions)} conditions")
    rows = []
    for cond, tr_path, half_path, q_path in zip(conditions, transitions, half_dt_transitions, quarter):
        s = analysis.summary(read_tsv(tr_path), cond, section["duration_s"], start_s=t0)
        s["timestep_s"] = float(section["timestep_s"])
        variants = [("half_dt", half_path)] + ([("quarter_dt", q_path)] if q_path is not None else [])
        for prefix, path in variants:
            h = analysis.summary(read_tsv(path), cond, section["duration_s"], start_s=t0)
            s[f"{prefix}_cycles"] = h["cycles"]
            s[f"{prefix}_period_mean_s"] = h["period_mean_s"]
            s[f"{prefix}_conformity"] = h["conformity"]
            s[f"{prefix}_cycles_rel_change"] = abs(h["cycles"] - s["cycles"]) / s["cycles"] if s["cycles"] else np.nan
            s[f"{prefix}_period_rel_change"] = abs(h["period_mean_s"] - s["period_mean_s"]) / s["period_mean_s"]
        s["meets_stepping_criteria"] = analysis.meets_criteria(s, crit["min_cycles"], crit["max_period_cv"],
                                                               crit["min_conformity"])
        s["meets_timestep_criterion"] = bool(
            s["half_dt_cycles_rel_change"] < lim and s["half_dt_period_rel_change"] < lim
        )
        if q_path is not None:
            s["quarter_dt_within_limit"] = bool(
                s["quarter_dt_cycles_rel_change"] < lim and s["quarter_dt_period_rel_change"] < lim
            )
        rows.append(s)
    write_tsv(pd.DataFrame(rows), out_tsv)


def table_2_1(section: dict, out_tsv):
    from insectmodel.stepping import body

    params = body.model_params(section.get("model") or {})
    model = body.build_model(body.BodySpec(), params)
    write_tsv(body.regenerate_table_2_1(model), out_tsv)


def robustness_sweep(section: dict, out_tsv, tolerance_tsv, out_png):
    from insectmodel.stepping import robustness

    rb = section["robustness"]
    base = run_config(section, rb["conditions"][0], duration_s=rb["duration_s"])
    st = rb["stable"]
    table = robustness.sweep(base, rb["conditions"], rb["levels"], rb["seeds"], st["min_conformity"],
                             st["max_period_cv"], st["min_cycle_fraction"],
                             start_s=float(section["criteria"]["analysis_start_s"]),
                             max_cycle_fraction=float(st.get("max_cycle_fraction", float("inf"))))
    write_tsv(table, out_tsv)
    write_tsv(robustness.tolerance(table), tolerance_tsv)
    from insectmodel.stepping import figures

    figures.save_png(figures.robustness_figure(table), out_png)


def video(section: dict, condition: str, out_mp4):
    from insectmodel.stepping import render

    v = section["video"]
    return render.render_video(run_config(section, condition), out_mp4, duration_s=float(v["duration_s"]),
                               fps=int(v["fps"]), width=int(v["width"]), height=int(v["height"]),
                               camera=str(v["camera"]))


def working_point(section: dict, oat_tsv, map_tsv, summary_tsv, out_png, log=None):
    """Working-point map (issue 14): one-at-a-time box and two-parameter map per condition."""
    import time

    from insectmodel.stepping import workingpoint

    wp = section["working_point"]
    crit = dict(section["criteria"], full_duration_s=float(section["duration_s"]))
    oats, maps = [], []
    for cond in wp["conditions"]:
        c0 = time.process_time()
        base = run_config(section, cond, duration_s=float(wp["duration_s"]))
        oat = workingpoint.one_at_a_time(base, crit, wp["levels"])
        names = workingpoint.most_sensitive(oat, 2)
        maps.append(workingpoint.two_parameter_map(base, crit, names, wp["map_levels"]))
        oats.append(oat)
        if log:
            log.info("%s: %d runs, %.1f CPU s", cond, len(oat) + len(maps[-1]), time.process_time() - c0)
    oat, mp = pd.concat(oats, ignore_index=True), pd.concat(maps, ignore_index=True)
    summ = workingpoint.summarize(oat, mp)
    write_tsv(oat, oat_tsv)
    write_tsv(mp, map_tsv)
    write_tsv(summ, summary_tsv)
    from insectmodel.stepping import figures

    figures.save_png(figures.working_point_figure(oat, mp, summ), out_png)
