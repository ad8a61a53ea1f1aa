"""Issue 15: the compiled extensor step inside the stepping loop, against the chapter-5 library."""
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import yaml

from insectmodel.muscle import HillParameters
from insectmodel.simulation import activation, contraction, pipeline
from insectmodel.simulation.configurations import ActivationDynamics, MuscleModel
from insectmodel.simulation.model import Damping, ModelParams
from insectmodel.stepping import analysis, hill_extensor, hill_pipeline, simulate

from conftest import REPO

DAMP = Damping(0.05, 0.2)
H = 5e-4  # the stepping loop's time step


def _spec(hill, tau=0.03, scaling=6.0, rest=1.41, moment_arm=0.4):
    geo = hill_extensor.Geometry(moment_arm, 90.0, rest)
    return hill_extensor.HillExtensorSpec(hill, tau, scaling, DAMP, geo, (0.0, 1.0), (0.0, 100.0))


@pytest.fixture(scope="module")
def physiological_H():
    """Animal H's committed isometric physiological trials (chapter-5 traces), pulses on the 0.5 ms grid."""
    s = pipeline.settings(yaml.safe_load(open(REPO / "config" / "config.yaml")))
    trials = [t for t in pipeline.trials_of(REPO / "raw_data" / "H", s) if t.paradigm == "IM_phys"]
    assert trials
    return trials


def test_compiled_step_agrees_with_chapter5_integrator_on_a_physiological_trace(physiological_H):
    tr = physiological_H[0]
    hill = HillParameters.from_table_4_1("H")
    tau, sc = 0.03, 6.0
    stim = np.round(tr.stim_s / H) * H  # onsets on the loop's grid: the drive is constant over every step
    n = int(np.ceil(tr.duration_s / H))
    t = np.arange(n + 1) * H
    # chapter-5 library: exact activation (eqs 5.1-5.3) + the numpy reference SDIRK2 integrator (eq 5.6)
    act = activation.activation(t, stim, tau, sc, tr.pulse_width_s)
    act_s = activation.activation(contraction.stage_times(t), stim, tau, sc, tr.pulse_width_s)
    ref = contraction.simulate(ModelParams.from_hill(hill), DAMP, t, act[None], act_s[None], tr.rest_length_mm,
                               engine="numpy")
    # compiled loop step: the pulse train as a per-step drive (scaling x fraction of the step a pulse covers)
    x = np.zeros(n)
    for t0 in stim:
        k0 = int(round(t0 / H))
        x[k0:k0 + int(round(tr.pulse_width_s / H))] = 1.0
    ms = hill_extensor.MuscleState(_spec(hill, tau, sc, tr.rest_length_mm), H, tr.rest_length_mm)
    f = np.empty(n + 1)
    f[0] = ms.ws[0] * 0 + ms.ws[3]
    a = np.empty(n + 1)
    a[0] = 0.0
    for k in range(n):
        f[k + 1] = ms.step(sc * x[k], tr.rest_length_mm, 0.0)
        a[k + 1] = ms.ws[2]
    F = ref.force_mN[0]
    assert F.max() > 20.0 and n > 1000  # a real contraction, not a resting muscle
    np.testing.assert_allclose(a, act, rtol=1e-9, atol=1e-12)
    rel = np.max(np.abs(f - F)) / np.max(np.abs(F))
    assert rel < 1e-9, rel
    assert ms.ws[6] == 0  # no non-converged stage


def test_moving_muscle_step_is_second_order():
    """Muscle-tendon length changing with the joint (accelerating shortening, CE shortening throughout):
    the stage lengths are placed right, so the step keeps SDIRK2's second order (error ratio ~4 on dt/2).
    (Where the CE velocity changes sign the fv kink at v = 0 lowers the order, as in chapter 5.)"""
    hill = HillParameters.from_table_4_1("A")
    spec = _spec(hill, rest=1.5)
    T = 0.2

    def run(h):
        ms = hill_extensor.MuscleState(spec, h, 1.5)
        vmin = np.inf
        for k in range(int(round(T / h))):
            t = k * h
            f = ms.step(0.4, 1.5 - 0.5 * t - 2 * t * t, -0.5 - 4 * t, h)
            vmin = min(vmin, ms.ws[1])
        return f, vmin

    (f1, _), (f2, _), (f8, vmin) = run(1e-3), run(5e-4), run(1.25e-4)
    assert f8 > 10.0 and vmin > 0  # active, and the CE shortened all the time
    e1, e2 = abs(f1 - f8), abs(f2 - f8)
    assert e2 < e1 / 3.0, (e1, e2)  # a first-order scheme would give ~2


def test_level_rate_calibration_matches_the_linear_torque():
    hill = HillParameters.from_table_4_1("C")
    ext, gamma_rest = hill_pipeline.linear_extensor("middle_sideways")
    geo = hill_extensor.Geometry(0.4, 90.0, 1.41)
    spec = hill_extensor.build_spec(hill, 0.04, 5.0, DAMP, geo, ext, gamma_rest, 200.0, 3.0)
    r = np.asarray(spec.rates_hz)
    assert np.all(np.diff(r) >= 0) and r[0] == 0 and r.max() <= 200.0
    for level in (0.1, 0.5):
        rate = float(spec.rate(level))
        assert 0 < rate < 200.0
        f = hill_extensor.isometric_active_force(hill, DAMP, 0.04, 5.0, float(geo.length(gamma_rest)), [rate])[0]
        # torque of the Hill extensor at the calibrated rate = the linear extensor's at that level (rest posture)
        assert f * 0.4 == pytest.approx(level * ext.fmax * ext.moment_arm, rel=2e-2)
    # above the muscle's capacity the rate saturates at the cap
    assert spec.rate(3.0) == pytest.approx(200.0)
    assert spec.info["saturation_level"] < 3.0


def test_hill_extensor_drives_the_leg_and_replaces_the_linear_actuator():
    spec = hill_pipeline.extensor_spec(
        {"geometry": {"moment_arm_mm": 0.4, "reference_angle_deg": 90.0}, "activation_paradigm": "IT_phys",
         "rate_cap_hz": 200.0, "max_level": 4.0},
        "middle_sideways", MuscleModel(HillParameters.from_table_4_1("A"), ActivationDynamics(0.03, 6, 0.03, 6)),
        DAMP, 1.41, "A")
    # 5 s: with eq 3.33 as Hill's continuation (virtual lab 1.2.1) A's leg settles into its 0.88 s cycle later
    # than before, and a 4 s run held only two whole cycles after the 1 s start-up
    cfg = simulate.RunConfig("middle_sideways", duration_s=5.0, extensor=spec)
    s = simulate.setup(cfg)
    res = simulate.run(cfg, s)
    tb = res.table
    ext_id = s.ctrl_slice.start + 5
    assert s.data.ctrl[ext_id] == 0.0  # the linear extensor actuator is off
    for c in hill_extensor.HILL_COLUMNS:
        assert c in tb and np.all(np.isfinite(tb[c]))
    # the torque on the FT joint is the muscle's: -r F_SE
    jid = s.model.joint(f"{s.leg}_gamma").dofadr[0]
    assert s.data.qfrc_applied[jid] == pytest.approx(-0.4 * tb["ext_force_mN"].iloc[-1], rel=0.2, abs=1.0)
    assert tb["ext_force_mN"].max() > 20
    # the force lags the command: activation dynamics are in the loop
    summ = hill_pipeline.run_summary(res, "middle_sideways", 5.0, 1.0, {"min_cycles": 1, "max_period_cv": 1,
                                                                          "min_conformity": 0})
    assert summ["rise_delay_s"] > 0.005 and summ["cycles"] >= 3
    assert analysis.summary(res.transitions, "middle_sideways", 5.0, start_s=1.0)["conformity"] == 1.0
    # without the plug-in the same config is the linear model (act_ext is the command, no hill columns)
    lin = simulate.run(replace(cfg, extensor=None, duration_s=0.5))
    assert "ext_force_mN" not in lin.table


def test_activation_delays_of_a_first_order_lag():
    """A command square wave through a first-order lag of tau: the half-way time is tau ln 2 (rise and fall)."""
    tau = 0.04
    t = np.arange(0.0, 4.0, 0.005)
    cmd = np.where((t % 0.8) < 0.4, 0.1, 0.95)
    eff = np.empty_like(cmd)
    eff[0] = cmd[0]
    for k in range(1, t.size):  # exact response to the command held over (t[k-1], t[k]] at its new value
        eff[k] = cmd[k] + (eff[k - 1] - cmd[k]) * np.exp(-(t[k] - t[k - 1]) / tau)
    d = hill_pipeline.activation_delays(t, cmd, eff, 0.5)
    assert d["rise_n"] >= 4 and d["fall_n"] >= 4 and d["rise_missed"] == d["fall_missed"] == 0
    # the switch happened within the sample interval before its sample: delay resolution is one sample
    assert d["rise_delay_s"] == pytest.approx(tau * np.log(2), abs=0.005)
    assert d["fall_delay_s"] == pytest.approx(tau * np.log(2), abs=0.005)
    # a muscle too weak to reach half-way: the switch is counted as missed, not as a delay
    d2 = hill_pipeline.activation_delays(t, cmd, np.minimum(eff, 0.3), 0.5)
    assert d2["rise_missed"] >= 4 and np.isnan(d2["rise_delay_s"])


def test_animal_without_chapter5_dynamics_gets_the_mean_and_is_flagged(tmp_path):
    from insectmodel.simulation.configurations import averaged_configurations
    from insectmodel.simulation.pipeline import write_models, write_population_models

    rows = {}
    for a in ("A", "B", "J"):
        h = HillParameters.from_table_4_1(a)
        p = tmp_path / "fits" / a / "parameters.tsv"
        p.parent.mkdir(parents=True)
        pd.DataFrame({"parameter": list(h.to_dict()), "value": list(h.to_dict().values())}).to_csv(p, sep="\t", index=False)
        rows[a] = str(p)
    par = {}
    for a, tau in (("A", 0.05), ("B", 0.025)):
        p = tmp_path / f"{a}_par.tsv"
        p.write_text("paradigm\ttau_s\tscaling\nIM_all\t0.04\t5\nIT_phys\t%g\t4\n" % tau)
        par[a] = str(p)
    pop_path = tmp_path / "population_models.json"
    pop = write_population_models({a: rows[a] for a in ("A", "B")}, par, pop_path)  # chapter 5's pooled file
    own_a = tmp_path / "A_own_models.json"
    write_models({"muscle_specific": pop["A"]}, own_a)
    # J: its own fit, the chapter-5 mean activation dynamics, flagged; A: chapter 5's own model, read back exactly
    j, j_source = hill_pipeline.own_model_from_inputs("J", {"params": [rows["J"]], "population": str(pop_path)})
    a, a_source = hill_pipeline.own_model_from_inputs("A", {"own": str(own_a)})
    assert j_source.startswith("chapter-5 mean") and a_source.startswith("own")
    assert a == pop["A"]
    assert j.hill == HillParameters.from_table_4_1("J")
    assert j.ad.tau_it_s == pytest.approx(1 / np.mean([1 / 0.05, 1 / 0.025]))  # rates averaged
    with pytest.raises(ValueError, match="population_models.json"):
        hill_pipeline.own_model_from_inputs("J", {"params": [rows["J"]]})
    conf = averaged_configurations(j, pop)
    assert conf["fmax_specific"].hill.Fmax == pytest.approx(j.hill.Fmax)
    # the rest averaged
    assert conf["fmax_specific"].hill.k1 == pytest.approx((pop["A"].hill.k1 + pop["B"].hill.k1) / 2)
    assert conf["fmax_averaged"].hill.Fmax == pytest.approx((pop["A"].hill.Fmax + pop["B"].hill.Fmax) / 2)
    assert conf["fmax_averaged"].ad == j.ad
    assert set(averaged_configurations(None, pop)) == {"all_averaged"}
