"""Does the noise tolerance of section 2.4.3.1 depend on how the noise is sampled? (issue 14)

The thesis adds "random noise to joint angles and muscle activation levels" and reports 5 % (angles) and 50 %
(activations) as tolerated "without losing stable inter joint coordination".  It prints neither the noise's
spectrum nor the rate at which its controller read the sensors.  The stepping model draws the relative noise
afresh at every control update (``control_interval_s``, 0.5 ms, a numerical choice), i.e. white noise whose
bandwidth is the update rate: the more often the controller samples, the sooner some sample crosses a level
threshold.  A noise defined in physical terms has a spectrum that does not depend on the sampling: here an
Ornstein-Uhlenbeck process of correlation time tau (``angle_noise_correlation_s``,
``activation_noise_correlation_s`` in stepping_model.yaml; :class:`simulate.SensorNoise`), exactly
discretised so that its statistics are the same at every update interval.

:func:`study` runs the robustness sweep (:func:`robustness.sweep`, the criteria of ``stepping: robustness:
stable``) at the thesis's levels for each sampling variant of :data:`VARIANTS`, every run at the same physics
step (0.25 ms by default, ``--timestep-s``), so that only the control interval and the noise's correlation time
change.

``python -m insectmodel.stepping.noise_sampling [--config config/config.yaml] [--out X.tsv] [--timestep-s 5e-4]
[--white-only]`` writes the table
and prints the summary that docs/stepping.md ("Noise sampling") quotes (~250 runs of 12 s, a few CPU minutes,
on demand; not part of the default workflow).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
from dataclasses import replace
from pathlib import Path

import pandas as pd
import yaml

from insectmodel.stepping import robustness, simulate

TIMESTEP_S = 2.5e-4  # one physics step for every variant (dt/2 of the production runs)

# (name, control interval s, correlation time s of both noises; 0 = white, redrawn at every update)
VARIANTS: list[tuple[str, float, float]] = [
    ("white, update 0.25 ms", 2.5e-4, 0.0),
    ("white, update 0.5 ms (default)", 5e-4, 0.0),
    ("white, update 1 ms", 1e-3, 0.0),
    ("white, update 2 ms", 2e-3, 0.0),
    ("OU 10 ms, update 0.25 ms", 2.5e-4, 0.01),
    ("OU 10 ms, update 0.5 ms", 5e-4, 0.01),
    ("OU 10 ms, update 1 ms", 1e-3, 0.01),
    ("OU 5 ms, update 0.5 ms", 5e-4, 0.005),
    ("OU 20 ms, update 0.5 ms", 5e-4, 0.02),
]


def variant_config(base: simulate.RunConfig, control_interval_s: float, tau_s: float,
                   timestep_s: float = TIMESTEP_S) -> simulate.RunConfig:
    """`base` at the study's physics step with this control interval and noise correlation time."""
    over = {"angle_noise_correlation_s": float(tau_s), "activation_noise_correlation_s": float(tau_s)}
    return replace(base, timestep_s=float(timestep_s), control_interval_s=float(control_interval_s),
                   model_overrides={**(base.model_overrides or {}), **over})


def _one(args) -> pd.DataFrame:
    name, ci, tau, base, cond, levels, seeds, st, start_s, timestep_s = args
    t = robustness.sweep(variant_config(base, ci, tau, timestep_s), [cond], levels, seeds, st["min_conformity"],
                         st["max_period_cv"], st["min_cycle_fraction"], start_s=start_s,
                         max_cycle_fraction=float(st.get("max_cycle_fraction", float("inf"))))
    return t.assign(variant=name, timestep_s=timestep_s, control_interval_s=ci, noise_correlation_s=tau)


def study(base: simulate.RunConfig, conditions, levels: dict, seeds, stable: dict, start_s: float,
          variants=VARIANTS, processes: int = 1, timestep_s: float = TIMESTEP_S) -> pd.DataFrame:
    """Every (variant, condition, noise, level, seed) run of the robustness sweep, with both verdicts, every run
    at the physics step `timestep_s` (each variant's control interval must be a whole multiple of it)."""
    for n, ci, tau in variants:  # RunConfig checks the interval against the step; say which variant failed
        try:
            variant_config(base, ci, tau, timestep_s)
        except ValueError as e:
            raise ValueError(f"noise sampling variant {n!r}: {e}") from None
    jobs = [(n, ci, tau, base, c, levels, list(seeds), stable, start_s, timestep_s)
            for n, ci, tau in variants for c in conditions]
    if processes > 1:
        with mp.get_context("spawn").Pool(processes) as pool:
            parts = pool.map(_one, jobs)
    else:
        parts = [_one(j) for j in jobs]
    cols = ["variant", "timestep_s", "control_interval_s", "noise_correlation_s"]
    out = pd.concat(parts, ignore_index=True)
    return out[cols + [c for c in out.columns if c not in cols]]


def summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per variant, condition and noise type at its noisy level: stable over all seeds (thesis criterion and
    strict), mean cycle fraction and coordination."""
    noisy = table[table.level > 0]
    g = noisy.groupby(["variant", "condition", "noise", "level"], sort=False)
    return g.agg(seeds=("seed", "nunique"), stable_all_seeds=("stable", "all"),
                 strict_stable_all_seeds=("strict_stable", "all"), cycle_fraction_mean=("cycle_fraction", "mean"),
                 coordination_mean=("coordination", "mean"), period_cv_max=("period_cv", "max")).reset_index()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--out", default=None, help="write the run table here (TSV)")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--timestep-s", type=float, default=TIMESTEP_S,
                    help=f"physics step of every run (default {TIMESTEP_S}; the production runs use 5e-4)")
    ap.add_argument("--white-only", action="store_true", help="only the white-noise variants")
    a = ap.parse_args(argv)
    cfg = yaml.safe_load(Path(a.config).read_text())["stepping"]
    rb = cfg["robustness"]
    base = simulate.RunConfig(rb["conditions"][0], float(rb["duration_s"]), record_interval_s=float(cfg["record_interval_s"]),
                              model_overrides=cfg.get("model") or {})
    from insectmodel import reference

    thesis = reference.item("noise_tolerance_chapter_2")
    levels = {"angle": [0.0, float(thesis["joint_angle_rel"])], "activation": [0.0, float(thesis["muscle_activation_rel"])]}
    variants = [v for v in VARIANTS if v[2] == 0.0] if a.white_only else VARIANTS
    shorter = [v[0] for v in variants if v[1] / a.timestep_s < 1 - 1e-9]
    if shorter:  # the controller cannot update more often than the physics steps
        print(f"left out (update interval below the {a.timestep_s} s physics step): {', '.join(shorter)}")
    variants = [v for v in variants if v[0] not in shorter]
    table = study(base, rb["conditions"], levels, rb["seeds"], rb["stable"],
                  float(cfg["criteria"]["analysis_start_s"]), variants=variants, processes=a.processes,
                  timestep_s=a.timestep_s)
    if a.out:
        from insectmodel.stepping.pipeline import write_tsv

        write_tsv(table, a.out)
    with pd.option_context("display.width", 200, "display.max_rows", 200):
        print(summary(table).to_string(index=False, float_format=lambda x: f"{x:.3g}"))


if __name__ == "__main__":
    main()
