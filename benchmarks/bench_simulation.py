"""Benchmark of the chapter-5 simulator: simulated seconds per wall second and steps per trace.

Run:  .venv/bin/python benchmarks/bench_simulation.py [--animal H] [--raw raw_data] [--fits results/fits]
      .venv/bin/python benchmarks/bench_simulation.py --stage     # the whole stage, 2 processes
      .venv/bin/python benchmarks/bench_simulation.py --snakemake # the stage's rules through Snakemake

Reports, for one 1-s trace (a 100 Hz train, muscle model from the animal's fitted parameters or,
without them, Table 4.1), the step count and the simulated time per wall second of one simulation
and of a 250-element batch (the size of one activation-search level), at the production step of
config/config.yaml, with and without pulse alignment, and the step-halving change of the NRMSD.
If raw data of the animal exist, also the wall time of the animal's full activation search.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import yaml

from insectmodel.muscle import HillParameters
from insectmodel.simulation import pipeline
from insectmodel.simulation.batch import run_batch
from insectmodel.simulation.experiments import SimTrial
from insectmodel.simulation.model import ModelParams


def one_second_trial(d) -> SimTrial:
    """A 1-s isometric trace (80 Hz train, pulses off the ms grid); its "recording" is a fine-step
    simulation of another muscle (Table 4.1 row A), so the NRMSD is of realistic size."""
    stim = 0.05037 + np.arange(40) / 80.0
    tc = np.arange(0.0, 1.0 + 1e-9, 1e-3)
    tr = SimTrial("bench", "T", "IM_fixed", "80 Hz", 1, 80.0, "", False, float("nan"), 1.41, 0.0, 1.0, stim, 1e-3,
                  tc, np.zeros_like(tc), "force_mN")
    ref = run_batch([tr], [0], ModelParams.from_hill(HillParameters.from_table_4_1("A")), 0.04, 6.0, d, 1.25e-4,
                    score=False)
    tr.recorded = ref.simulated[0]
    return tr


def timed(fn, repeat=3):
    best = np.inf
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _activation_job(args):
    folder, params, cfg, out_t, out_p, all_params = args
    pipeline.run_activation(folder, params, cfg, out_t, out_p, all_params=all_params)


def _models_job(args):
    animal, folder, params, paradigms, points, cfg, out = args
    pipeline.run_models(animal, folder, params, paradigms, points, cfg, out)


def stage(raw: Path, results: Path, cfg: dict, animals: list[str], processes: int = 2, out: Path | None = None) -> None:
    """The whole chapter-5 stage (activation, models, summary) for ``animals`` in a process pool,
    into a temporary folder (or ``out``, kept): wall time and CPU time (all processes)."""
    import multiprocessing as mp
    import resource
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(out) if out is not None else Path(tmp)
        params = {a: str(results / "fits" / a / "parameters.tsv") for a in animals}
        par = {a: str(tmp / a / "activation_paradigms.tsv") for a in animals}
        trials = {a: str(tmp / a / "activation_trials.tsv") for a in animals}
        t0 = time.perf_counter()
        with mp.get_context("fork").Pool(processes) as pool:
            pool.map(_activation_job, [(raw / a, params[a], cfg, trials[a], par[a], params) for a in animals])
            t1 = time.perf_counter()
            outs = {a: {k: str(tmp / a / f"{k}.{'png' if 'png' in k or k.startswith('fig') else 'tsv'}")
                        for k in ("nrmsd", "traces", "se_points", "traces_png", "fig_5_8", "fig_5_9", "fig_5_10",
                                  "substituted")} for a in animals}
            pool.map(_models_job, [(a, raw / a, params, par, str(results / "extraction" / a / "points.tsv"), cfg,
                                    outs[a]) for a in animals])
        t2 = time.perf_counter()
        keys = ("table_5_1", "configurations", "fig_5_6_tsv", "per_muscle", "leave_one_out", "activation",
                "activation_paradigms", "ttests", *[f"fig_5_{n}" for n in range(3, 11)])
        summary = {k: str(tmp / "summary" / f"{k}.{'png' if k.startswith('fig_5_') and k != 'fig_5_6_tsv' else 'tsv'}")
                   for k in keys}
        pipeline.run_summary([outs[a]["nrmsd"] for a in animals], [trials[a] for a in animals],
                             {a: outs[a]["traces"] for a in animals}, summary, sim_dir=tmp)
        t3 = time.perf_counter()
        ch = resource.getrusage(resource.RUSAGE_CHILDREN)
        me = resource.getrusage(resource.RUSAGE_SELF)
        cpu = ch.ru_utime + ch.ru_stime + me.ru_utime + me.ru_stime
        print(f"chapter-5 stage, {len(animals)} muscles, {processes} processes: activation {t1 - t0:.1f} s, "
              f"models {t2 - t1:.1f} s, summary {t3 - t2:.1f} s, total {t3 - t0:.1f} s wall; "
              f"{cpu:.1f} CPU s (= {cpu / processes:.1f} s wall on {processes} idle cores)")


def snakemake_stage(raw: Path, cores: int = 2) -> None:
    """The chapter-5 rules through Snakemake, as a user runs them: a fresh results folder, the
    upstream stages (validation, extraction, fits) built first and not timed, then the three
    chapter-5 rules forced to run and timed from the Snakemake call to its exit."""
    import subprocess
    import sys
    import tempfile

    root = Path(__file__).resolve().parents[1]
    exe = str(root / ".venv" / "bin" / "snakemake")
    with tempfile.TemporaryDirectory() as tmp:
        res = Path(tmp) / "results"
        base = [exe, "--cores", str(cores), "--quiet", "all", "--config", f"raw_data_dir={raw}", f"results_dir={res}"]
        target = str(res / "tables" / "table_5_1.tsv")
        prep = subprocess.run([*base, "--", target], cwd=root, capture_output=True, text=True)
        if prep.returncode:
            sys.exit(f"upstream stages failed:\n{prep.stderr[-3000:]}")
        t0 = time.perf_counter()
        run = subprocess.run([*base, "--forcerun", "simulation_activation", "simulation_own_models",
                              "simulation_population_models", "simulation_models", "simulation_summary",
                              "--", target], cwd=root, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if run.returncode:
            sys.exit(f"chapter-5 rules failed:\n{run.stderr[-3000:]}")
        n = len(list((res / "simulation").glob("*/nrmsd.tsv")))
        print(f"chapter-5 stage through Snakemake ({n} muscles, {cores} cores, the 3 x {n} + 2 jobs of "
              f"simulation_activation, simulation_own_models, simulation_population_models, simulation_models "
              f"and simulation_summary): {wall:.1f} s wall")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--stage", action="store_true", help="time the whole stage for the animals in --raw")
    ap.add_argument("--snakemake", action="store_true", help="time the stage's rules through Snakemake")
    ap.add_argument("--animal", default="H")
    ap.add_argument("--raw", default="raw_data")
    ap.add_argument("--fits", default="results/fits")
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--out", default=None, help="--stage: keep the stage's outputs in this folder")
    a = ap.parse_args()
    cfg = yaml.safe_load(open(a.config))
    if a.snakemake:
        snakemake_stage(Path(a.raw).resolve())
        return
    if a.stage:
        from insectmodel.simulation.experiments import has_physiological_data

        raw = Path(a.raw)
        animals = [p.name for p in sorted(raw.iterdir()) if p.is_dir() and has_physiological_data(p)]
        stage(raw, Path(a.fits).parent, cfg, animals, out=a.out)
        return
    s = pipeline.settings(cfg)
    params_path = Path(a.fits) / a.animal / "parameters.tsv"
    if params_path.is_file():
        from insectmodel.fitting import load_parameters

        hill, src = load_parameters(params_path), str(params_path)
    else:
        hill, src = HillParameters.from_table_4_1(a.animal), f"Table 4.1 row {a.animal}"
    p = ModelParams.from_hill(hill)
    d = pipeline.damping_of(s)
    tr = [one_second_trial(d)]
    dt = float(s["dt_s"])
    print(f"model: {src}; production step {dt * 1e3:g} ms")
    for align in (True, False):
        w, r = timed(lambda: run_batch(tr, [0], p, 0.05, 5.0, d, dt, align_pulses=align))
        w2, r2 = timed(lambda: run_batch(tr, [0], p, 0.05, 5.0, d, dt / 2, align_pulses=align))
        print(f"1-s trace, align_pulses={align}: {r.steps} steps, {1.0 / w:.2f} simulated s per wall s "
              f"(one element); halving the step changes the NRMSD by {abs(r.nrmsd[0] - r2.nrmsd[0]):.4f} pp")
    n = 250
    w, r = timed(lambda: run_batch(tr, np.zeros(n, int), p.repeat(n), np.geomspace(0.01, 0.1, n), 5.0, d, dt,
                                   align_pulses=False), repeat=1)
    print(f"batch of {n} elements: {n / w:.1f} simulated s per wall s ({w:.2f} s wall for {r.steps} steps)")
    folder = Path(a.raw) / a.animal
    paradigms = Path(a.fits).parent / "simulation" / a.animal / "activation_paradigms.tsv"
    if folder.is_dir() and params_path.is_file() and paradigms.is_file():
        from insectmodel.simulation.configurations import MuscleModel

        trials = pipeline.trials_of(folder, s)
        model = {"muscle_specific": MuscleModel(hill, pipeline.activation_of(paradigms))}
        t0 = time.perf_counter()
        e1, _, steps = pipeline.simulate_models(trials, model, d, s)
        w = time.perf_counter() - t0
        e2, _, _ = pipeline.simulate_models(trials, model, d, dict(s, dt_s=dt / 2))
        diff = (e1["nrmsd_pct"] - e2["nrmsd_pct"]).abs()
        sim_s = sum(tr.duration_s for tr in trials)
        print(f"animal {a.animal}, muscle-specific, all {len(trials)} trials ({sim_s:.1f} s simulated, {steps} steps "
              f"on the common grid) in {w:.2f} s wall; halving the step changes the NRMSD by at most "
              f"{diff.max():.4f} pp (trial {e1.loc[diff.idxmax(), 'label']})")
    if folder.is_dir() and params_path.is_file():
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            df = pipeline.run_activation(folder, params_path, cfg, Path(tmp) / "t.tsv", Path(tmp) / "p.tsv")
            print(f"activation search of animal {a.animal}: {len(df)} trials in {time.perf_counter() - t0:.1f} s wall")


if __name__ == "__main__":
    main()
