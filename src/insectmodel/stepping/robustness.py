"""Robustness analysis of section 2.4.3.1: noise on joint angles and on muscle activations.

Each (condition, noise type, level, seed) is one run of ``duration_s`` with relative Gaussian
noise (see :mod:`insectmodel.stepping.simulate`).  A run steps *stably* when its fraction of
conforming cycles, its period CV and its cycle count relative to the noise-free run meet the
thresholds given in config.  The tolerated level of a noise type is the largest level up to
which every tested level and seed was stable; the breakdown level the first one that was not.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from insectmodel import reference
from insectmodel.stepping import analysis, simulate

NOISE_FIELD = {"angle": "angle_noise_rel", "activation": "activation_noise_rel"}


def sweep(base: simulate.RunConfig, conditions, levels: dict[str, list[float]], seeds: list[int],
          min_conformity: float, max_cv: float, min_cycle_fraction: float, start_s: float = 0.0,
          max_cycle_fraction: float = float("inf")) -> pd.DataFrame:
    """Every (condition, noise, level, seed) run with two verdicts.

    ``stable`` is the thesis's criterion, stable coordination over the run (section 2.4.3.1: noise
    "tolerated without losing stable inter joint coordination"; its failure mode is a cycle that gets
    "shorter and shorter until it ends in functionless, high-frequency oscillations"): at least
    `min_conformity` of the cycles are coordinated (:func:`analysis.coordinated`: only normal-loop states,
    entered in the normal order), the period CV stays below `max_cv` and the cycle count stays within
    [min, max]_cycle_fraction of the noise-free run.  ``strict_stable`` asks the same with every cycle's
    raw state sequence exactly the normal one (``conformity``, the macro-sequence fraction, is reported).
    """
    rows = []
    for cond in conditions:
        ref = simulate.run(replace(base, condition=cond))
        ref_cycles = analysis.summary(ref.transitions, cond, base.duration_s, start_s=start_s)["cycles"]
        for kind, lv in levels.items():
            if kind not in NOISE_FIELD:
                raise ValueError(f"stepping robustness: unknown noise type {kind!r}; known: {sorted(NOISE_FIELD)}")
            for level in sorted(lv):
                for seed in seeds:
                    if level == 0:
                        res = ref
                    else:
                        res = simulate.run(replace(base, condition=cond, seed=int(seed), **{NOISE_FIELD[kind]: float(level)}))
                    s = analysis.summary(res.transitions, cond, base.duration_s, start_s=start_s)
                    frac = s["cycles"] / ref_cycles if ref_cycles else 0.0
                    cv_ok = bool(np.isfinite(s["period_cv"]) and s["period_cv"] < max_cv)
                    count_ok = bool(min_cycle_fraction <= frac <= max_cycle_fraction)
                    stable = bool(s["coordination"] >= min_conformity and cv_ok and count_ok)
                    strict = bool(s["strict_conformity"] >= 1.0 and cv_ok and count_ok)
                    rows.append(dict(condition=cond, noise=kind, level=float(level), seed=int(seed),
                                     cycles=s["cycles"], cycle_fraction=frac, period_mean_s=s["period_mean_s"],
                                     period_cv=s["period_cv"], coordination=s["coordination"],
                                     conformity=s["conformity"],
                                     strict_conformity=s["strict_conformity"], stable=stable, strict_stable=strict))
    return pd.DataFrame(rows).sort_values(["condition", "noise", "level", "seed"], kind="stable").reset_index(drop=True)


def tolerance(table: pd.DataFrame) -> pd.DataFrame:
    """Tolerated and breakdown level per condition and noise type, with the thesis's tolerance."""
    thesis = reference.item("noise_tolerance_chapter_2")
    thesis_level = {"angle": thesis["joint_angle_rel"], "activation": thesis["muscle_activation_rel"]}
    def levels(per_level):
        tolerated, breakdown = float("nan"), float("nan")
        for level, ok in per_level.items():
            if ok:
                tolerated = level
            else:
                breakdown = level
                break
        return tolerated, breakdown

    rows = []
    for (cond, kind), g in table.groupby(["condition", "noise"], sort=True):
        tol, brk = levels(g.groupby("level", sort=True)["stable"].all())
        row = dict(condition=cond, noise=kind, tolerated_level=tol, breakdown_level=brk)
        if "strict_stable" in g:
            row["strict_tolerated_level"], row["strict_breakdown_level"] = levels(
                g.groupby("level", sort=True)["strict_stable"].all())
        t = float(thesis_level[kind])
        row.update(thesis_tolerated_level=t, seeds=int(g["seed"].nunique()),
                   stable_at_thesis_level=bool(g.loc[np.isclose(g.level, t), "stable"].all()) if np.isclose(g.level, t).any() else None,
                   max_level_tested=float(g["level"].max()))
        rows.append(row)
    return pd.DataFrame(rows)
