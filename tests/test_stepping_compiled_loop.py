"""Issue 16: the compiled stepping loop (stepping.loop_kernel) against the Python reference loop.

Both engines do the same floating-point operations in the same order, so the tables and the
transition lists must be identical, not only close: with noise (white and Ornstein-Uhlenbeck), at
dt/2 with the controller at its own interval, every condition, and with the fitted Hill extensor.
"""

from __future__ import annotations

from dataclasses import replace

import pandas as pd
import pytest

from insectmodel.muscle import HillParameters
from insectmodel.simulation.configurations import ActivationDynamics, MuscleModel
from insectmodel.simulation.model import Damping
from insectmodel.stepping import hill_pipeline, simulate
from insectmodel.stepping.controller import CONDITIONS


def _same(cfg, setup=None):
    a = simulate.run(cfg, setup() if setup else None, engine="python")
    b = simulate.run(cfg, setup() if setup else None, engine="compiled")
    pd.testing.assert_frame_equal(a.table, b.table, check_exact=True)
    pd.testing.assert_frame_equal(a.transitions, b.transitions, check_exact=True)
    return a, b


@pytest.mark.parametrize("condition", CONDITIONS)
def test_compiled_loop_equals_the_python_loop_with_noise(condition):
    cfg = simulate.RunConfig(condition, duration_s=2.5, angle_noise_rel=0.05, activation_noise_rel=0.5, seed=12)
    a, _ = _same(cfg)
    assert len(a.transitions) > 10  # the runs step: the comparison covers the state machine


def test_compiled_loop_equals_the_python_loop_at_half_dt_and_with_correlated_noise():
    cfg = simulate.RunConfig("middle_sideways", duration_s=2.0, timestep_s=2.5e-4, control_interval_s=5e-4,
                             angle_noise_rel=0.02, activation_noise_rel=0.25, seed=3,
                             model_overrides={"angle_noise_correlation_s": 0.01,
                                              "activation_noise_correlation_s": 0.005})
    a, b = _same(cfg)
    assert a.n_steps == b.n_steps == 8000
    # past one block of 8192 noise updates
    _same(replace(cfg, duration_s=4.5, timestep_s=5e-4, model_overrides={}))


def test_compiled_loop_equals_the_python_loop_with_the_hill_extensor():
    spec = hill_pipeline.extensor_spec(
        {"geometry": {"moment_arm_mm": 0.4, "reference_angle_deg": 90.0}, "activation_paradigm": "IT_phys",
         "rate_cap_hz": 200.0, "max_level": 4.0},
        "middle_sideways", MuscleModel(HillParameters.from_table_4_1("A"), ActivationDynamics(0.03, 6, 0.03, 6)),
        Damping(0.05, 0.2), 1.41, "A")
    cfg = simulate.RunConfig("middle_sideways", duration_s=2.5, extensor=spec, activation_noise_rel=0.5, seed=4)
    a, _ = _same(cfg)
    assert a.table["ext_force_mN"].max() > 20


def test_the_compiled_engine_leaves_the_controller_where_the_python_loop_does():
    cfg = simulate.RunConfig("front_forward", duration_s=1.3, angle_noise_rel=0.02, seed=1)
    sa, sb = simulate.setup(cfg), simulate.setup(cfg)
    simulate.run(cfg, sa, engine="python")
    simulate.run(cfg, sb, engine="compiled")
    assert (sa.controller.state, sa.controller.last_signal) == (sb.controller.state, sb.controller.last_signal)
    assert sa.data.time == sb.data.time
    assert (sa.data.qpos == sb.data.qpos).all()


def test_engine_choice_is_checked():
    cfg = simulate.RunConfig("middle_forward", duration_s=0.01)
    with pytest.raises(ValueError, match="stepping engine must be one of"):
        simulate.run(cfg, engine="fortran")
    with pytest.raises(ValueError, match="takes no callback"):
        simulate.run(cfg, callback=lambda m, d: None, engine="compiled")


def test_the_physics_tally_counts_every_mujoco_step_of_both_engines(monkeypatch):
    """The benchmark's physics floor (bench_reproduction.py, issue 16) sums this tally: every step of the
    settling phase and of the run, per model, in either engine, and the holder's free stand."""
    monkeypatch.setattr(simulate, "PHYSICS_TALLY", {})
    cfg = simulate.RunConfig("middle_sideways", duration_s=0.3, timestep_s=2.5e-4)
    for engine in ("python", "compiled"):
        simulate.run(cfg, engine=engine)
    (kind, (steps, _, warm_steps, _)), = simulate.PHYSICS_TALLY.items()
    assert (kind, steps) == ("nv26", 2 * (2000 + 1200))
    assert warm_steps >= 2 * 2000 + 1200  # not warm: only a compiled loop's first call in a process
    monkeypatch.setattr(simulate, "PHYSICS_TALLY", {})
    front = simulate.RunConfig("front_forward", duration_s=0.2)
    res = simulate.run(front)  # the holder first lets the free model stand 0.5 s, then the held one settles 0.5 s
    held = simulate.setup(front).model.nv  # a second free stand
    assert sorted(simulate.PHYSICS_TALLY) == sorted([f"nv{held}", "nv24"])
    assert simulate.PHYSICS_TALLY[f"nv{held}"][0] == 1000 + res.n_steps == 1400
    assert simulate.PHYSICS_TALLY["nv24"][0] == 2 * 1000
    for kind, (steps, cpu, warm_steps, warm_cpu) in simulate.PHYSICS_TALLY.items():
        assert 0 < warm_steps <= steps and 0 < warm_cpu <= cpu, kind
