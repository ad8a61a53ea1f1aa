"""The robustness noise's sampling (issue 14; docs/stepping.md "Noise sampling"): the white noise redrawn at every
control update reproduces the draws the loop always made, the Ornstein-Uhlenbeck option has the same statistics at
every update interval, and the sideways leg's 5 % angle-noise verdict depends on the white noise's update interval
but not on the update interval of a noise with a fixed correlation time."""

import math
from pathlib import Path

import numpy as np
import pytest

from insectmodel.stepping import noise_sampling, robustness, simulate


def test_white_noise_is_the_generator_s_own_draws():
    a = simulate.SensorNoise(np.random.default_rng(7), 4, 5e-4, 0.0)
    ref = np.random.default_rng(7)
    for _ in range(3):
        assert np.array_equal(a.block(100), ref.standard_normal((100, 4)))


@pytest.mark.parametrize("interval_s", [2.5e-4, 5e-4, 1e-3])
def test_ou_noise_has_unit_variance_and_the_same_correlation_at_every_update_interval(interval_s):
    tau = 0.01
    noise = simulate.SensorNoise(np.random.default_rng(3), 2, interval_s, tau)
    n = int(round(400.0 / interval_s / 8192)) + 1  # ~400 s of noise, in the loop's 8192-update blocks
    x = np.concatenate([noise.block(8192) for _ in range(n)])[:, 0]
    lag = int(round(tau / interval_s))  # one correlation time
    r = np.corrcoef(x[:-lag], x[lag:])[0, 1]
    # 400 s / (2 tau) ~ 20 000 independent samples: sd of the estimates ~0.01
    assert abs(x.var() - 1.0) < 0.05
    assert abs(r - math.exp(-1.0)) < 0.04
    # white noise at the same interval has no correlation at that lag
    w = simulate.SensorNoise(np.random.default_rng(3), 1, interval_s, 0.0).block(len(x))[:, 0]
    assert abs(np.corrcoef(w[:-lag], w[lag:])[0, 1]) < 0.02


def test_ou_noise_blocks_continue_the_process():
    one = simulate.SensorNoise(np.random.default_rng(5), 3, 5e-4, 0.02).block(400)
    two = simulate.SensorNoise(np.random.default_rng(5), 3, 5e-4, 0.02)
    assert np.allclose(np.concatenate([two.block(200), two.block(200)]), one, rtol=0, atol=1e-12)


def test_negative_correlation_time_is_refused():
    with pytest.raises(ValueError, match="correlation time"):
        simulate.SensorNoise(np.random.default_rng(0), 1, 5e-4, -0.01)


def test_sideways_angle_noise_verdict_depends_on_the_white_noise_update_interval_only():
    base = simulate.RunConfig("middle_sideways", 12.0)
    st = dict(min_conformity=0.8, max_cv=0.1, min_cycle_fraction=0.5, max_cycle_fraction=1.5)

    def row(ci, tau):
        t = robustness.sweep(noise_sampling.variant_config(base, ci, tau), ["middle_sideways"], {"angle": [0.05]},
                             [11], start_s=1.0, **st)
        return t.iloc[0]

    fast, slow = row(2.5e-4, 0.0), row(2e-3, 0.0)
    # white noise at 4 kHz: premature stance and swing ends, cycles over twice as many, coordination lost
    assert fast.cycle_fraction > 1.8 and fast.coordination < 0.8 and not fast.stable
    # the same relative noise at 500 Hz: coordinated, within the criterion
    assert slow.cycle_fraction < 1.5 and slow.coordination == 1.0 and slow.stable
    # a noise with a 10 ms correlation time: the same cycles and coordination at 0.25 and 1 ms updates
    a, b = row(2.5e-4, 0.01), row(1e-3, 0.01)
    assert a.coordination == 1.0 and b.coordination == 1.0
    assert abs(a.cycle_fraction - b.cycle_fraction) <= 0.15


def test_the_study_runs_every_variant_at_the_physics_step_it_is_given():
    base = simulate.RunConfig("middle_sideways", 1.5)
    assert noise_sampling.variant_config(base, 1e-3, 0.0).timestep_s == noise_sampling.TIMESTEP_S
    assert noise_sampling.variant_config(base, 1e-3, 0.0, timestep_s=5e-4).timestep_s == 5e-4
    st = dict(min_conformity=0.8, max_period_cv=0.1, min_cycle_fraction=0.5, max_cycle_fraction=1.5)
    t = noise_sampling.study(base, ["middle_sideways"], {"angle": [0.0]}, [11], st, 0.5,
                             variants=[("white, update 1 ms", 1e-3, 0.0)], timestep_s=5e-4)
    assert list(t.timestep_s) == [5e-4] and list(t.control_interval_s) == [1e-3]
    # an update interval that is no whole multiple of the physics step is refused, naming the variant
    with pytest.raises(ValueError, match="'white, update 0.25 ms'.*must be a whole multiple"):
        noise_sampling.study(base, ["middle_sideways"], {"angle": [0.0]}, [11], st, 0.5,
                             variants=[("white, update 0.25 ms", 2.5e-4, 0.0)], timestep_s=5e-4)


def test_the_command_line_leaves_out_and_names_the_updates_faster_than_its_physics_step(tmp_path, capsys, monkeypatch):
    calls = {}

    def fake_study(base, conditions, levels, seeds, stable, start_s, variants, processes, timestep_s):
        calls.update(variants=[v[0] for v in variants], timestep_s=timestep_s)
        import pandas as pd
        return pd.DataFrame(dict(variant=[], condition=[], noise=[], level=[], seed=[], stable=[], strict_stable=[],
                                 cycle_fraction=[], coordination=[], period_cv=[]))

    monkeypatch.setattr(noise_sampling, "study", fake_study)
    config = Path(__file__).resolve().parents[1] / "config" / "config.yaml"
    noise_sampling.main(["--config", str(config), "--timestep-s", "5e-4", "--white-only"])
    assert calls["timestep_s"] == 5e-4
    assert calls["variants"] == ["white, update 0.5 ms (default)", "white, update 1 ms", "white, update 2 ms"]
    assert "left out (update interval below the 0.0005 s physics step): white, update 0.25 ms" in capsys.readouterr().out
