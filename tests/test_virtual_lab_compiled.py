"""The compiled virtual-lab engine (numba) against the numpy reference loop, in every lever mode."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from insectmodel.virtual_lab.engine import resting_state, simulate
from insectmodel.virtual_lab.generate import make_animal, simulate_batch, simulate_passive
from insectmodel.virtual_lab.lever import LeverSettings
from insectmodel.virtual_lab.muscle import VirtualMuscle
from insectmodel.virtual_lab.patterns import all_patterns
from insectmodel.virtual_lab.protocols import build_session
from insectmodel.virtual_lab.settings import load_settings

SETTINGS = load_settings()


@pytest.fixture(scope="module")
def rig():
    va = make_animal("H", 108, SETTINGS)
    plans = build_session(SETTINGS, True, all_patterns(SETTINGS["patterns"]))
    return VirtualMuscle(va), LeverSettings.from_settings(SETTINGS), plans


def _close(a, b):
    assert np.all(np.isfinite(a))
    np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-12 * np.abs(a).max())


def test_compiled_equals_reference_in_length_release_and_isotonic_modes(rig):
    """One batch with the session's real plans, shortened: force-length (held at an offset after the
    passive preconditioning), shortening and lengthening quick releases (force clamp, stop, return to
    rest length) and an isotonic physiological trial (force clamp against the rest-length stop)."""
    vm, lever, plans = rig
    fmax = vm.Fmax
    pick = [next(p for p in plans if p.protocol == "force_length" and p.length_offset_mm < 0),
            next(p for p in plans if p.protocol == "quick_release" and p.counter_force_rel < 1),
            next(p for p in plans if p.protocol == "quick_release" and p.counter_force_rel > 1),
            next(p for p in plans if p.protocol == "physiological_isotonic")]
    short = []
    for p in pick:
        q = dataclasses.replace(p)
        if q.lever_mode == "release":
            q.counter_force_mN = round(q.counter_force_rel * fmax, 2)
            q.release_time_s = q.stim_onset_s + 0.1  # released early (a short test)
            q.clamp_end_s = q.release_time_s + 0.03
            q.duration_s = q.clamp_end_s + 0.01  # through the clamp and back under length control
        else:
            q.duration_s = q.stim_onset_s + 0.15
        short.append(q)
    assert {q.lever_mode for q in short} == {"length", "release", "isotonic"}
    fatigue = {q.trial_id: 0.95 for q in short}
    ref, comp = {}, {}
    for batch in ([q for q in short if q.lever_mode == "release"], [q for q in short if q.lever_mode != "release"]):
        ref.update(simulate_batch(batch, vm, lever, SETTINGS, fatigue, 1, engine="numpy"))
        comp.update(simulate_batch(batch, vm, lever, SETTINGS, fatigue, 1, engine="compiled"))
    for q in short:
        _close(ref[q.trial_id].force_mN, comp[q.trial_id].force_mN)
        _close(ref[q.trial_id].length_mm, comp[q.trial_id].length_mm)
    # every mode did what it is for (so the comparison covers it)
    rel = [q for q in short if q.lever_mode == "release"]
    assert ref[rel[0].trial_id].length_mm.min() < -0.005  # the shortening release shortened
    assert ref[rel[1].trial_id].length_mm.max() > 0.005  # the lengthening release lengthened
    iso = next(q for q in short if q.lever_mode == "isotonic")
    assert ref[iso.trial_id].length_mm.min() < -0.05


def test_compiled_equals_reference_on_the_variable_passive_grid(rig):
    """Passive stretch on its variable grid (variable-step BDF2, QLV branches): the first ramp and the
    slack-removing train."""
    vm, lever, plans = rig
    p = dataclasses.replace(plans[0])
    p.duration_s = 5.0
    t1, x1, f1 = simulate_passive(p, vm, lever, engine="numpy")
    t2, x2, f2 = simulate_passive(p, vm, lever, engine="compiled")
    assert np.array_equal(t1, t2) and np.array_equal(x1, x2)
    _close(f1, f2)
    assert np.ptp(f1) > 0.5  # the ramps and the slack train moved the force


def test_compiled_final_state_and_errors(rig):
    vm, lever, plans = rig
    p = next(p for p in plans if p.protocol == "isometric_train")
    t = np.arange(0.0, 0.3, 1e-4)
    from insectmodel.virtual_lab.activation import population_activations
    from insectmodel.virtual_lab.engine import Lane

    af, as_ = population_activations(t, p.pulses, vm.animal.activation)
    lanes = [Lane(af, as_, np.zeros_like(t), np.zeros_like(t))]
    s0 = resting_state(vm, np.zeros(1))
    a = simulate(vm, lever, t, lanes, s0, engine="numpy")
    b = simulate(vm, lever, t, lanes, s0, engine="compiled")
    for name in ("l_ce", "x", "w", "u", "q"):
        _close(np.atleast_1d(getattr(a.final, name)), np.atleast_1d(getattr(b.final, name)))
    assert a.unconverged_steps == b.unconverged_steps
    with pytest.raises(ValueError, match="unknown virtual-lab engine"):
        simulate(vm, lever, t, lanes, s0, engine="fortran")
