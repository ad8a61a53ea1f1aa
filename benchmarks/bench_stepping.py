"""Benchmark: cost per step of the stepping loop (controller + muscles + recording) vs a bare mj_step loop.

    .venv/bin/python benchmarks/bench_stepping.py [--condition middle_sideways] [--seconds 10]

Reports microseconds per physics step for
  bare_same_model   mj_step of the same model (muscle actuators present, constant activation),
  bare_no_muscles   mj_step of the same bodies without actuators (the plain capsule model),
  stepping_loop     the full run loop of insectmodel.stepping.simulate.run (sensors, controller,
                    activations, recording) with the same model: the compiled loop (the default engine,
                    stepping.loop_kernel, issue 16),
  python_loop       the same loop in Python (engine="python", the reference; runs with a frame callback),
and the ratio stepping_loop / bare_same_model (issue 6: at most 1.6) and the real-time factor.
The muscles are MuJoCo actuators, so their cost is inside mj_step in both loops; the ratio against
the actuator-free model shows what the muscles themselves add.  Each figure is the best of 3 repeats.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import mujoco

from insectmodel.stepping import body, simulate


def bare_loop(model, seconds: float, ctrl: float | None) -> float:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    if ctrl is not None:
        data.ctrl[:] = ctrl
    n = int(seconds / model.opt.timestep)
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(model, data)
    return (time.perf_counter() - t0) / n * 1e6


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--condition", default="middle_sideways")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    cfg = simulate.RunConfig(args.condition, duration_s=args.seconds)
    s = simulate.setup(cfg)
    params = s.params
    spec = body.BodySpec(stepping_leg=s.leg)
    no_muscles = body.build_model(replace(spec, with_muscles=False), params, cfg.timestep_s)
    res = {"bare_same_model": [], "bare_no_muscles": [], "stepping_loop": [], "python_loop": []}
    for _ in range(args.repeats):
        res["bare_same_model"].append(bare_loop(s.model, args.seconds, params["hold_activation"]))
        res["bare_no_muscles"].append(bare_loop(no_muscles, args.seconds, None))
        r = simulate.run(cfg)
        res["stepping_loop"].append(r.wall_s / r.n_steps * 1e6)
        r = simulate.run(cfg, engine="python")
        res["python_loop"].append(r.wall_s / r.n_steps * 1e6)
    best = {k: min(v) for k, v in res.items()}
    print(f"condition {args.condition}, dt = {cfg.timestep_s * 1e3:.3f} ms, {args.seconds:g} s simulated, best of {args.repeats}")
    for k, v in best.items():
        print(f"  {k:16s} {v:8.2f} us/step")
    print(f"  ratio stepping_loop / bare_same_model = {best['stepping_loop'] / best['bare_same_model']:.2f} (limit 1.6)")
    print(f"  ratio python_loop / bare_same_model = {best['python_loop'] / best['bare_same_model']:.2f}")
    print(f"  ratio stepping_loop / bare_no_muscles = {best['stepping_loop'] / best['bare_no_muscles']:.2f}")
    print(f"  real-time factor of the stepping loop = {cfg.timestep_s / (best['stepping_loop'] * 1e-6):.1f}")
    return best


if __name__ == "__main__":
    main()
