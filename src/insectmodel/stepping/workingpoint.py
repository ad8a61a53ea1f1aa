"""Working-point map of the stepping model (issue 14): how much of the parameter box gives the normal loop.

Every free model parameter of a condition (the numbers of ``stepping_model.yaml`` that act on its run:
the stepping leg's muscle, passive, armature and strength parameters, the ground, contact and sensing
choices; the thesis's printed values - Tables 2.1, 2.4, 2.5 and the thresholds - are not free) is scaled
one at a time by each factor 1 + level (default +-30 %), with everything else at its default.  A point
gives the *normal loop* when the shortened run meets the stepping criteria (conformity, period CV,
cycle rate of ``stepping: criteria``).  The two most sensitive parameters (most failing levels, then the
lowest mean conformity) are then varied together over a grid.  The fractions of the one-at-a-time box
and of the grid that give the normal loop are the working point's width.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from insectmodel.stepping import analysis, body, simulate
from insectmodel.stepping.controller import CONDITION_LEG

PER_LEG = ("muscle", "fmax_scale", "passive", "armature_kg_mm2")


@dataclass(frozen=True)
class Parameter:
    name: str  # dotted name, e.g. "muscle.gamma.fmax" (per leg) or "ground.mass_kg"
    value: float  # default (effective) value for the condition
    per_leg: bool

    def override(self, leg_type: str, value: float) -> dict:
        """Model override setting this parameter to `value` (merged into the config's `model:`)."""
        keys = self.name.split(".")
        if keys[0] == "contact" and keys[1] == "solref":
            return {"contact": {"solref": [float(value), 1.0]}}
        leaf: dict = {keys[-1]: float(value)}
        for k in reversed(keys[:-1]):
            leaf = {k: leaf}
        return {"leg_overrides": {leg_type: leaf}} if self.per_leg else leaf


def free_parameters(condition: str, model_overrides: dict | None = None) -> list[Parameter]:
    """The free (not printed) model parameters acting on `condition`'s run, with their default values."""
    params = body.model_params(model_overrides, condition)
    lt = CONDITION_LEG[condition]
    lp = body.leg_params(params, lt)
    out = []
    for joint, mp in lp["muscle"].items():
        for key in ("fmax", "moment_arm", "l0", "k_l", "vmax"):
            out.append(Parameter(f"muscle.{joint}.{key}", float(mp[key]), True))
    for m, v in lp["fmax_scale"].items():
        out.append(Parameter(f"fmax_scale.{m}", float(v), True))
    for joint, pp in lp["passive"].items():
        for key, v in pp.items():
            out.append(Parameter(f"passive.{joint}.{key}", float(v), True))
    for joint, v in lp["armature_kg_mm2"].items():
        out.append(Parameter(f"armature_kg_mm2.{joint}", float(v), True))
    ground = body.ground_params(params)
    if ground["model"] == "tread_plate":
        for key in ("mass_kg", "damping_mN_s_mm", "friction"):
            out.append(Parameter(f"ground.{key}", float(ground[key]), False))
    out.append(Parameter("contact.solref", float(params["contact"]["solref"][0]), False))
    out.append(Parameter("hold_activation", float(params["hold_activation"]), False))
    if condition != "hind_forward":  # the hind leg has no AR velocity criterion (Table 2.11)
        out.append(Parameter("ar_flexion_velocity_deg_s", float(params["ar_flexion_velocity_deg_s"]), False))
    if params.get("ground_contact_signal", "force") == "force":
        out.append(Parameter("ground_contact_force_mN", float(params["ground_contact_force_mN"]), False))
    if float(params["fco_velocity_tau_s"]) > 0:
        out.append(Parameter("fco_velocity_tau_s", float(params["fco_velocity_tau_s"]), False))
    return [p for p in out if p.value != 0.0]  # scaling a zero changes nothing


def _merge_over(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge_over(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _evaluate(cfg: simulate.RunConfig, crit: dict) -> dict:
    res = simulate.run(cfg)
    t0 = float(crit["analysis_start_s"])
    s = analysis.summary(res.transitions, cfg.condition, cfg.duration_s, start_s=t0)
    # the criteria's cycle count is for the full run; a shortened run needs the same cycle rate
    min_cycles = crit["min_cycles"] * (cfg.duration_s - t0) / (crit["full_duration_s"] - t0)
    normal = bool(s["cycles"] >= min_cycles and np.isfinite(s["period_cv"]) and s["period_cv"] < crit["max_period_cv"]
                  and s["conformity"] >= crit["min_conformity"])
    return dict(cycles=s["cycles"], period_mean_s=s["period_mean_s"], period_cv=s["period_cv"],
                conformity=s["conformity"], strict_conformity=s["strict_conformity"], normal_loop=normal)


def one_at_a_time(base: simulate.RunConfig, crit: dict, levels) -> pd.DataFrame:
    """One row per (parameter, level) plus the default point (parameter 'default', level 0)."""
    cond = base.condition
    lt = CONDITION_LEG[cond]
    rows = [dict(condition=cond, parameter="default", level=0.0, value=float("nan"), **_evaluate(base, crit))]
    for p in free_parameters(cond, base.model_overrides):
        for level in levels:
            v = p.value * (1.0 + float(level))
            cfg = replace(base, model_overrides=_merge_over(base.model_overrides, p.override(lt, v)))
            rows.append(dict(condition=cond, parameter=p.name, level=float(level), value=v, **_evaluate(cfg, crit)))
    return pd.DataFrame(rows)


def most_sensitive(oat: pd.DataFrame, n: int = 2) -> list[str]:
    """The `n` parameters with the most failing levels (ties: lowest mean conformity, then name)."""
    g = oat[oat.parameter != "default"].groupby("parameter", sort=True)
    score = pd.DataFrame({"fails": g["normal_loop"].apply(lambda x: int((~x.astype(bool)).sum())),
                          "conf": g["conformity"].mean()})
    score = score.reset_index().sort_values(["fails", "conf", "parameter"], ascending=[False, True, True], kind="stable")
    return list(score["parameter"].iloc[:n])


def two_parameter_map(base: simulate.RunConfig, crit: dict, names: list[str], levels) -> pd.DataFrame:
    cond = base.condition
    lt = CONDITION_LEG[cond]
    params = {p.name: p for p in free_parameters(cond, base.model_overrides)}
    p1, p2 = params[names[0]], params[names[1]]
    rows = []
    for l1 in levels:
        for l2 in levels:
            over = _merge_over(base.model_overrides, p1.override(lt, p1.value * (1 + float(l1))))
            over = _merge_over(over, p2.override(lt, p2.value * (1 + float(l2))))
            rows.append(dict(condition=cond, parameter_1=p1.name, level_1=float(l1), parameter_2=p2.name,
                             level_2=float(l2), **_evaluate(replace(base, model_overrides=over), crit)))
    return pd.DataFrame(rows)


def summarize(oat: pd.DataFrame, maps: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for cond, g in oat.groupby("condition", sort=False):
        box = g[g.parameter != "default"]
        m = maps[maps.condition == cond]
        failing = sorted(set(box.loc[~box.normal_loop.astype(bool), "parameter"]))
        rows.append(dict(condition=cond, default_normal_loop=bool(g.loc[g.parameter == "default", "normal_loop"].iloc[0]),
                         n_parameters=int(box.parameter.nunique()), n_points=int(len(box)),
                         fraction_normal_one_at_a_time=float(box.normal_loop.mean()),
                         map_parameter_1=m.parameter_1.iloc[0] if len(m) else "",
                         map_parameter_2=m.parameter_2.iloc[0] if len(m) else "",
                         fraction_normal_map=float(m.normal_loop.mean()) if len(m) else float("nan"),
                         failing_parameters=" ".join(failing)))
    return pd.DataFrame(rows)
