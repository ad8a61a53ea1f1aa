"""Virtual lab generator: determinism, noise switch, integrator convergence, the muscle's construction."""

from __future__ import annotations

import filecmp
from pathlib import Path

import numpy as np
import pytest
import yaml

from insectmodel import rawdata
from insectmodel.muscle import HillParameters
from insectmodel.virtual_lab.engine import Lane, resting_state, simulate
from insectmodel.virtual_lab.generate import (generate_animal, make_animal, simulate_batch, simulate_session)
from insectmodel.virtual_lab.lever import LeverSettings
from insectmodel.virtual_lab.muscle import VirtualMuscle
from insectmodel.virtual_lab.params import read_params_file
from insectmodel.virtual_lab.protocols import TrialPlan, build_session, train_pulses
from insectmodel.virtual_lab.activation import population_activations
from insectmodel.virtual_lab.patterns import all_patterns
from insectmodel.virtual_lab.settings import load_settings

SETTINGS = load_settings()


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def test_same_seed_gives_byte_identical_files(tmp_path):
    va = make_animal("H", 108, SETTINGS)
    a, b = tmp_path / "a" / "H", tmp_path / "b" / "H"
    for out in (a, b):
        generate_animal(va, 108, out, settings=SETTINGS, protocols=["isometric_twitch"])
    assert _files(a) == _files(b) and "traces/T02.csv.gz" in _files(a)
    for f in _files(a):
        assert filecmp.cmp(a / f, b / f, shallow=False), f
    # a different seed changes the noise
    c = tmp_path / "c" / "H"
    generate_animal(make_animal("H", 109, SETTINGS), 109, c, settings=SETTINGS, protocols=["isometric_twitch"])
    assert not filecmp.cmp(a / "traces/T02.csv.gz", c / "traces/T02.csv.gz", shallow=False)


def test_noise_false_switches_off_noise_only(tmp_path):
    va = make_animal("H", 108, SETTINGS)
    _, noisy = simulate_session(va, 108, noise=True, settings=SETTINGS, trial_filter=["isometric_twitch"])
    _, clean = simulate_session(va, 108, noise=False, settings=SETTINGS, trial_filter=["isometric_twitch"])
    _, clean2 = simulate_session(va, 108, noise=False, settings=SETTINGS, trial_filter=["isometric_twitch"])
    n, c = noisy["T02"], clean["T02"]
    # the muscle is the same: identical true traces
    np.testing.assert_array_equal(n.force_mN, c.force_mN)
    np.testing.assert_array_equal(clean2["T02"].recorded["force_mN"], c.recorded["force_mN"])
    # the recording differs by sensor noise of the configured size only
    d = n.recorded["force_mN"] - c.recorded["force_mN"]
    d = d - np.mean(d)
    assert 0.8 * SETTINGS["sensors"]["force_noise_mN"] < np.std(d) < 1.3 * SETTINGS["sensors"]["force_noise_mN"]
    # noise-free: the pre-stimulus baseline is flat to the converter resolution
    pre = c.recorded["force_mN"][c.recorded["time_s"] < 0.15]
    assert np.ptp(pre) <= 2 * 2 * SETTINGS["sensors"]["force_adc_range_mN"] / 2 ** SETTINGS["sensors"]["adc_bits"]


def _release_plan(fs: float) -> TrialPlan:
    on = 0.01
    return TrialPlan(trial_id="T01", order=1, protocol="quick_release", stim_kind="train", duration_s=0.18,
                     sample_rate_hz=fs, pulses=train_pulses(on, 80.0, 0.16), stim_onset_s=on,
                     stim_pulse_width_ms=0.5, counter_force_rel=0.25, counter_force_mN=20.0, release_time_s=0.12,
                     lever_mode="release", clamp_end_s=0.16, return_start_s=0.17)


def test_integrator_converges_at_second_order():
    """Quick release (the stiffest case: SE spring, lever mass, force-velocity): halving the step
    reduces the error by about 4 (BDF2)."""
    va = make_animal("H", 108, SETTINGS)
    vm = VirtualMuscle(va)
    lever = LeverSettings.from_settings(SETTINGS)
    runs = {}
    for sub in (1, 2, 4):
        plan = _release_plan(10000.0)
        runs[sub] = simulate_batch([plan], vm, lever, SETTINGS, {"T01": 1.0}, sub)["T01"]
    # differences of successive halvings: ratio 4 for a second-order method
    d12 = np.max(np.abs(runs[1].force_mN - runs[2].force_mN))
    d24 = np.max(np.abs(runs[2].force_mN - runs[4].force_mN))
    x12 = np.max(np.abs(runs[1].length_mm - runs[2].length_mm))
    x24 = np.max(np.abs(runs[2].length_mm - runs[4].length_mm))
    assert d12 / d24 > 3.3 and x12 / x24 > 3.3
    # the committed quick-release step (2 substeps at 10 kHz) is accurate: its error (~ d24 * 4/3)
    # is below 4 x the force noise and below the length noise
    assert d24 * 4 / 3 < 4 * SETTINGS["sensors"]["force_noise_mN"]
    assert x24 * 4 / 3 < SETTINGS["sensors"]["length_noise_mm"]


def test_isometric_force_at_rest_length_follows_gompertz():
    """Reconciliation: a long train at rest length approaches Fmax * G0(f/200) once the slow fibres are on."""
    va = make_animal("B", 102, SETTINGS)
    vm = VirtualMuscle(va)
    act = np.array([0.2, 0.4])
    expected = vm.Fmax * vm.rest_length_relative(act)
    # SE-compensated: the CE of an isometric muscle is shorter than the muscle by the SE extension
    l_ce = vm.rest - vm.series_extension(expected)
    got = vm.isometric_force_of_activation(np.full(2, vm.rest), act)
    np.testing.assert_allclose(got, expected, rtol=1e-6)
    # the force-length model alone (printed eq 3.29) gives ~0 for B at 40 Hz; the virtual muscle does not
    assert vm.curves.length.relative(vm.rest, 0.2) < 0.01 < got[0] / vm.Fmax
    # length dependence: longer is stronger at low activation (peak right of rest length, section 4.3.4)
    assert vm.isometric_force_of_activation(vm.rest + 0.15, 0.2) > vm.isometric_force_of_activation(vm.rest, 0.2)
    assert np.all(l_ce < vm.rest)


def test_passive_element_relaxes_to_eq_3_1():
    """QLV passive element: the instantaneous response exceeds eq 3.1, the long-time force equals it."""
    va = make_animal("A", 101, SETTINGS)
    vm = VirtualMuscle(va)
    lever = LeverSettings.from_settings(SETTINGS)
    from insectmodel.virtual_lab.generate import precondition

    st = precondition(vm, lever, np.array([0.15]), 0.75, 400.0)
    f = float(vm.series_force(vm.rest + 0.15 - st.l_ce[0]))
    static = float(vm.passive_static(st.l_ce[0]))
    assert f == pytest.approx(static, rel=0.01)
    # the whole-muscle force is eq 3.1 at the CE length = muscle length - SE extension (section 5.4.4)
    assert st.l_ce[0] == pytest.approx(vm.rest + 0.15 - float(vm.series_extension(f)), abs=1e-9)
    assert f < float(vm.passive_static(vm.rest + 0.15))


def test_passive_fluctuation_has_its_size_and_correlation_time():
    """The slow passive-tension fluctuation is a stationary Ornstein-Uhlenbeck process of the configured size:
    ensemble sd at start and end, and the lag-tau autocorrelation e^-1 (so a wrong recursion fails)."""
    from insectmodel.virtual_lab.generate import passive_fluctuation

    pf = SETTINGS["muscle"]["passive_fluctuation"]
    # generator 1.4: the relative part carries the fluctuation (the read-outs' scatter in ln F), the additive part is
    # off (docs/virtual-lab.md, "Passive, generator 1.4")
    sd, tau = float(pf["rel_sd"]), float(pf["correlation_time_s"])
    assert 0.0 < sd <= 0.3 and float(pf["abs_sd_mN"]) == 0.0
    t = np.arange(0.0, 3.0 * tau, 0.5)
    rng = np.random.default_rng(5)
    e = np.array([passive_fluctuation(t, sd, tau, rng) for _ in range(4000)])
    assert np.std(e[:, 0]) == pytest.approx(sd, rel=0.05)
    assert np.std(e[:, -1]) == pytest.approx(sd, rel=0.05)
    k = int(round(tau / 0.5))
    assert np.mean(e[:, 0] * e[:, k]) / sd**2 == pytest.approx(np.exp(-1.0), abs=0.05)
    assert not passive_fluctuation(t, 0.0, tau, rng).any()


def test_session_has_the_thesis_protocol():
    plans = build_session(SETTINGS, True, all_patterns(SETTINGS["patterns"]))
    protos = [p.protocol for p in plans]
    # order: passive, isometric, force-length, physiological isometric, QR shortening, isotonic, lengthening
    assert protos[0] == "passive_stretch" and protos[1] == "isometric_twitch"
    qr = [p for p in plans if p.protocol == "quick_release"]
    assert [p.counter_force_rel > 1 for p in qr] == [False] * 9 + [True] * 2
    assert all(p.order > max(q.order for q in plans if q.protocol == "physiological_isotonic")
               for p in qr if p.counter_force_rel > 1)
    n28 = 4 + 1 + 4 + 8 + 11  # passive read-outs, twitch, trains, force-length, quick releases
    assert len(plans[0].readouts_s) + len([p for p in plans if p.protocol not in
                                           ("passive_stretch", "physiological_isometric", "physiological_isotonic")]) == n28
    no_phys = build_session(SETTINGS, False, all_patterns(SETTINGS["patterns"]))
    assert not any(p.protocol.startswith("physiological") for p in no_phys)


def test_parameter_file_errors_name_the_file(tmp_path):
    p = tmp_path / "p.yaml"
    p.write_text("hill: {k1: 1.0, k2: 4.0}\n")
    with pytest.raises(ValueError, match="p.yaml.*missing Hill parameter"):
        read_params_file(p)
    hill = HillParameters.from_table_4_1("C").to_dict()
    p.write_text("hill: " + repr(hill).replace("'", "") + "\nvirtual_muscle: {slow_fraction: 0.12, bogus: 1}\n")
    _, h, over = read_params_file(p)
    assert h == HillParameters.from_table_4_1("C")
    with pytest.raises(ValueError, match="bogus"):
        make_animal("K", 7, SETTINGS, hill=h, overrides=over)
    va = make_animal("K", 7, SETTINGS, hill=h, overrides={"slow_fraction": 0.12})
    assert va.activation.slow_fraction == 0.12
    # overriding one draw leaves the others as drawn
    assert va.activation.fast_rise_s == make_animal("K", 7, SETTINGS, hill=h).activation.fast_rise_s


def test_generated_folder_reads_back(tmp_path):
    out = tmp_path / "K"
    generate_animal(HillParameters.from_table_4_1("D"), 7, out, settings=SETTINGS, protocols=["isometric_twitch"])
    a = rawdata.read_animal(out)
    assert a.metadata["source"] == {"kind": "synthetic", "generator": "insectmodel.virtual_lab",
                                    "version": SETTINGS["generator"]["version"], "seed": 7}
    tr = a.trace("T02")
    assert tr.sample_rate_hz == pytest.approx(SETTINGS["session"]["sample_rate_hz"]["contraction"])
    np.testing.assert_allclose(tr.stim_pulse_times(), a.stimulus_times("T02"))


def test_cli_makes_an_animal_from_a_parameter_file(tmp_path):
    from insectmodel.cli import main

    p = tmp_path / "p.yaml"
    p.write_text(yaml.safe_dump({"hill": HillParameters.from_table_4_1("E").to_dict()}))
    out = tmp_path / "raw" / "K"
    rc = main(["virtual-lab", "--params", str(p), "--seed", "7", "--out", str(out),
               "--ground-truth-dir", str(tmp_path / "gt"), "--protocols", "isometric_twitch"])
    assert rc == 0
    assert rawdata.read_animal(out).metadata["source"]["seed"] == 7
    gt = yaml.safe_load((tmp_path / "gt" / "K.yaml").read_text())
    assert gt["input"]["hill"]["Fmax"] == HillParameters.from_table_4_1("E").Fmax
    # a bad parameter file is an error naming the file, not a traceback
    p.write_text("hill: {k1: 1}\n")
    assert main(["virtual-lab", "--params", str(p), "--seed", "7", "--out", str(out)]) == 1


def test_slack_train_removes_the_slack_of_the_passive_element():
    """Generator 1.3 (issue 13): 40 s after the slack-removing train the read-out at -0.2 mm is the eq 3.1 force
    (the PE has no memory of the shortening); without the reset the PE is still recovering from the slack."""
    import dataclasses

    from insectmodel.virtual_lab.generate import simulate_passive
    from insectmodel.virtual_lab.patterns import all_patterns
    from insectmodel.virtual_lab.protocols import build_session

    va = make_animal("J", 110, SETTINGS)  # the steepest curve: 1.2.1 read 0.08 x eq 3.1 here
    vm = VirtualMuscle(va)
    lever = LeverSettings.from_settings(SETTINGS)
    p = next(q for q in build_session(SETTINGS, False, all_patterns(SETTINGS["patterns"]))
             if q.protocol == "passive_stretch")
    t_read = float(p.pulses[0]) + 40.0  # section 3.2.4: 40 s after the slack-removing stimulation
    p = dataclasses.replace(p)
    p.duration_s = t_read + 1.0
    reset = float(SETTINGS["session"]["passive"]["slack_reset_s"])
    t, x, f = simulate_passive(p, vm, lever, slack_reset_s=reset)
    _, _, f0 = simulate_passive(p, vm, lever, slack_reset_s=None)
    w = (t >= t_read - 1.0) & (t < t_read)
    L = vm.rest + float(np.mean(x[w]))
    static = float(vm.passive_static(L - vm.series_extension(np.mean(f[w]))))
    assert float(np.mean(f[w])) == pytest.approx(static, rel=0.02)
    assert float(np.mean(f0[w])) < 0.5 * static
    # before the reset the trace is that of the unreset muscle (the output samples within one grid step, <= 40 ms,
    # of the reset interpolate across it)
    before = t < float(p.pulses[-1]) + reset - 0.05
    np.testing.assert_array_equal(f[before], f0[before])
    with pytest.raises(ValueError, match="not inside a length hold"):
        simulate_passive(p, vm, lever, slack_reset_s=float(p.length_knots[0][1]) + 0.2 - float(p.pulses[-1]))
