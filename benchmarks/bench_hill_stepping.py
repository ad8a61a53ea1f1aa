"""Benchmark (issue 15): cost of the muscle-driven stepping loop vs the linear-muscle loop.

    .venv/bin/python benchmarks/bench_hill_stepping.py [--params results/fits/A/parameters.tsv
        --paradigms results/simulation/A/activation_paradigms.tsv] [--condition middle_sideways]
        [--seconds 10] [--repeats 5]

Both loops are :func:`insectmodel.stepping.simulate.run` on the same model and condition; the muscle
loop has the fitted Hill extensor plugged in (:mod:`insectmodel.stepping.hill_extensor`; its compiled
step is called once per physics step).  Without ``--params`` the printed Table 4.1 row of animal A and
tau = 40 ms, scaling 5 stand in (the cost does not depend on the parameter values).  Reports CPU
microseconds per physics step of the loop (process time of the run minus that of the settling phase,
measured separately), best of ``--repeats`` interleaved repeats, and the ratio (issue 15: <= 1.5).
The numba compilation is excluded (one warm-up run first; the kernels are disk-cached).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

from insectmodel.stepping import hill_pipeline, simulate


def cpu_us_per_step(cfg) -> float:
    s = simulate.setup(cfg)
    c0 = time.process_time()
    simulate.settle(s)
    settle_cpu = time.process_time() - c0
    s = simulate.setup(cfg)
    c0 = time.process_time()
    r = simulate.run(cfg, s)
    cpu = time.process_time() - c0 - settle_cpu
    return cpu / r.n_steps * 1e6


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", default=None)
    ap.add_argument("--paradigms", default=None)
    ap.add_argument("--condition", default="middle_sideways")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    base = simulate.RunConfig(args.condition, duration_s=args.seconds)
    spec = hill_pipeline.benchmark_spec(args.condition, args.params, args.paradigms)
    hill = replace(base, extensor=spec)
    simulate.run(replace(hill, duration_s=0.1))  # warm-up (numba cache load / compile)
    res = {"linear": [], "hill": []}
    for _ in range(args.repeats):
        res["linear"].append(cpu_us_per_step(base))
        res["hill"].append(cpu_us_per_step(hill))
    best = {k: min(v) for k, v in res.items()}
    print(f"condition {args.condition}, dt = {base.timestep_s * 1e3:.3f} ms, {args.seconds:g} s simulated, "
          f"best of {args.repeats} (CPU time)")
    for k, v in best.items():
        print(f"  {k:8s} {v:8.2f} us/step   (all: {', '.join(f'{x:.1f}' for x in res[k])})")
    print(f"  ratio hill / linear = {best['hill'] / best['linear']:.3f} (limit 1.5)")
    return best


if __name__ == "__main__":
    main()
