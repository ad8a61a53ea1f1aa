"""The virtual lab's first-order filters (insectmodel.virtual_lab.filters) give scipy.signal.lfilter's bits, and
the jobs that do not need scipy's heavy subpackages do not import them (issue 16)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.signal import lfilter as scipy_lfilter

from conftest import REPO
from insectmodel.virtual_lab import activation, generate, lever, sensors
from insectmodel.virtual_lab.filters import lfilter
from insectmodel.virtual_lab.generate import make_animal, simulate_session
from insectmodel.virtual_lab.settings import load_settings


def _coefficients():
    a = float(np.exp(-2.0 * np.pi * 2000.0 * 1e-4))  # transducer bandwidth (sensors.record)
    wn, dt = 2.0 * np.pi * 150.0, 1e-4  # lever lag (lever.servo_response)
    al = float(np.exp(-wn * dt))
    b0, b1 = 1.0 - (1.0 - al) / (wn * dt), (1.0 - al) / (wn * dt) - al
    return [([1.0 - a], [1.0, -a]), ([b0, b1], [1.0, -al]), ([1.0], [1.0, -np.exp(-1e-4 / 0.03)]),
            ([0.3 * np.sqrt(1.0 - 0.99 ** 2)], [1.0, -0.99]), ([2.0, -1.5], [4.0, 0.7])]  # a[0] != 1 normalised


@pytest.mark.parametrize("b, a", _coefficients())
def test_equals_scipy_bit_for_bit(b, a):
    rng = np.random.default_rng(5)
    step = np.r_[np.zeros(50), np.full(300, 120.0), np.linspace(120.0, -3.0, 400)]
    for x in (rng.standard_normal(5000) * 37.0, step, np.zeros(10), np.array([1.0]), np.array([])):
        np.testing.assert_array_equal(lfilter(b, a, x), scipy_lfilter(b, a, x))
        assert lfilter(b, a, x).tobytes() == scipy_lfilter(b, a, x).tobytes()


def test_rejects_what_it_does_not_implement():
    for b, a in (([1.0], [1.0]), ([1.0, 2.0, 3.0], [1.0, 0.5]), ([1.0], [1.0, 0.5, 0.2]), ([1.0], [0.0, 1.0])):
        with pytest.raises(ValueError):
            lfilter(b, a, np.ones(4))
    with pytest.raises(ValueError, match="1-d"):
        lfilter([1.0], [1.0, -0.5], np.ones((2, 3)))


def test_a_session_recorded_with_scipy_lfilter_is_the_same(monkeypatch):
    """Every filter of a recorded session (activation, lever, sensors, passive fluctuation) through scipy instead:
    identical recordings, noise on."""
    settings = load_settings()
    va = make_animal("C", 103, settings)
    protocols = ["isometric_twitch", "quick_release", "passive_stretch", "physiological_isotonic"]
    _, ours = simulate_session(va, 103, noise=True, settings=settings, trial_filter=protocols)
    for mod in (activation, generate, lever, sensors):
        monkeypatch.setattr(mod, "lfilter", scipy_lfilter)
    _, theirs = simulate_session(va, 103, noise=True, settings=settings, trial_filter=protocols)
    assert sorted(ours) == sorted(theirs) and len(ours) >= 4
    for tid in ours:
        for ch, v in ours[tid].recorded.items():
            np.testing.assert_array_equal(v, theirs[tid].recorded[ch], err_msg=f"{tid} {ch}")


LIGHT = r"""
import json, sys
import insectmodel.virtual_lab.generate, insectmodel.population.tables, insectmodel.fitting.parameter_table
print(json.dumps(sorted(m for m in ("scipy.signal", "scipy.stats", "scipy.optimize") if m in sys.modules)))
"""


def test_virtual_lab_and_table_modules_load_without_scipy_signal_stats_optimize():
    env = dict(os.environ, PYTHONPATH=str(REPO / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", LIGHT], capture_output=True, text=True, env=env, check=True)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []
