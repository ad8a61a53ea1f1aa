"""Mechanics of chapter 5: eq 5.6 inverse, isometric/isotonic conditions, convergence in the step."""
import numpy as np
import pytest

from insectmodel.muscle import HillParameters
from insectmodel.simulation.activation import unit_activation
from insectmodel.simulation.batch import run_batch
from insectmodel.simulation.contraction import simulate, stage_times, step_grid
from insectmodel.simulation.experiments import SimTrial
from insectmodel.simulation.model import Curves, Damping, ModelParams, StageModel, ce_force

DAMP = Damping(0.05, 0.2)
REST = 1.41


def params(*animals):
    return ModelParams.stack([ModelParams.from_hill(HillParameters.from_table_4_1(a)) for a in animals])


def test_velocity_inverts_eq_5_6_and_its_derivative():
    p = params(*"ABCDEFGHI")
    c = Curves(p)
    rng = np.random.default_rng(3)
    for _ in range(50):
        L = rng.uniform(1.2, 1.45, 9)
        act = rng.uniform(0.0, 1.5, 9)
        sm = StageModel(c, DAMP, act, np.full(9, REST), np.full(9, np.inf))
        with np.errstate(all="ignore"):
            v, dv = sm.velocity(L)
            v2, _ = sm.velocity(L + 1e-7)
        # the CE || PE force (curves of chapter 3 + damping) at that velocity equals the SE force
        assert np.allclose(ce_force(c, DAMP, L, v, act), c.se_force(REST - L), rtol=0, atol=1e-9)
        assert np.allclose((v2 - v) / 1e-7, dv, rtol=1e-3, atol=1e-3)


def test_velocity_on_every_lengthening_branch_of_eq_3_33():
    """Stretched SE, weak activation: the hyperbolic part of eq 3.33 (Hill continuation), its saturating
    continuation beyond 2.25 x F_iso and pure damping (no active force) all solve eq 5.6; the closed-form
    ce_velocity agrees with the integrator's StageModel."""
    from insectmodel.muscle import curves as mc
    from insectmodel.simulation.model import ce_velocity
    p = params(*"ABCDEFGHI")
    c = Curves(p)
    rng = np.random.default_rng(5)
    seen = set()
    for _ in range(60):
        L = rng.uniform(1.25, 1.41, 9)
        act = rng.choice([0.0, 0.12, 0.2, 0.3, 0.5], 9) * rng.uniform(0.9, 1.1, 9)
        sm = StageModel(c, DAMP, act, np.full(9, REST), np.full(9, np.inf))
        with np.errstate(all="ignore"):
            v, dv = sm.velocity(L)
            v2, _ = sm.velocity(L + 1e-8)
            vc = ce_velocity(c, DAMP, L, act, c.se_force(REST - L))
        assert np.allclose(ce_force(c, DAMP, L, v, act), c.se_force(REST - L), rtol=1e-9, atol=1e-7)
        assert np.allclose(vc, v, rtol=1e-7, atol=1e-9)
        assert np.allclose((v2 - v) / 1e-8, dv, rtol=2e-3, atol=1e-2)
        P = p.Fmax * c.force_length(act, L)
        fvv = np.where(P > 0, (c.se_force(REST - L) - c.passive(L) + DAMP.lengthening_mN_s_per_mm * v) / np.where(P > 0, P, 1), np.nan)
        seen |= {"hyperbola" for f in fvv if 1 < f < mc.LENGTHENING_HYPERBOLA_MAX}
        seen |= {"saturating" for f in fvv if mc.LENGTHENING_HYPERBOLA_MAX < f < mc.LENGTHENING_MAX_FACTOR}
        seen |= {"damping" for pp, vv in zip(P, v) if pp == 0 and vv < 0}
    assert seen == {"hyperbola", "saturating", "damping"}


def _run(p, stim, tau, scaling, isotonic, dt=1e-3, T=0.8):
    t = step_grid(T, dt, stim, 1e-3)
    both = np.sort(np.r_[t, stage_times(t)])
    u = unit_activation(both, stim, tau)
    n = p.size
    act = np.tile(scaling * u[0::2], (n, 1))
    act_st = np.tile(scaling * u[1::2], (n, 1))
    return simulate(p, DAMP, t, act, act_st, REST, isotonic, 40.0)


def test_zero_stimulation_stays_at_passive_force():
    p = params("A", "H")
    c = Curves(p)
    for iso in (False, True):
        r = _run(p, np.empty(0), 0.03, 5.0, iso)
        # passive equilibrium: SE force = PE force at the CE length, constant, at rest length
        assert np.allclose(r.force_mN, r.force_mN[:, :1], atol=1e-9)
        assert np.allclose(r.force_mN[:, 0], c.passive(r.ce_length_mm[:, 0]), atol=1e-9)
        assert np.all(r.force_mN[:, 0] > 0) and np.all(r.force_mN[:, 0] < 10)
        assert np.allclose(r.length_mm, 0.0, atol=1e-12)


def test_isometric_keeps_total_length_and_isotonic_servo_rules():
    p = params("B", "D")
    stim = 0.05 + np.arange(40) / 100.0
    iso = _run(p, stim, 0.03, 6.0, False)
    assert np.allclose(iso.length_mm, 0.0, atol=1e-12)  # L_CE + L_SE = rest length
    assert iso.force_mN.max() > 60  # it did contract
    ton = _run(p, stim, 0.03, 6.0, True)
    assert ton.length_mm.max() <= 1e-12  # never stretched beyond rest length
    assert ton.length_mm.min() < -0.05  # it shortened
    assert ton.force_mN.max() <= 40.0 + 1e-9  # the SE never carries more than the counter-force
    short = ton.length_mm < -1e-9
    assert np.allclose(ton.force_mN[short], 40.0, atol=1e-6)  # shortening only at the counter-force
    below = ton.force_mN < 40.0 - 1e-6
    assert np.all(np.abs(ton.length_mm[below]) < 1e-9)  # below the counter-force: held at rest length
    # and it comes back to rest length after the train
    assert np.all(np.abs(ton.length_mm[:, -1]) < 1e-9)


def _trials():
    rng = np.random.default_rng(5)
    out = []

    def mk(par, label, stim, dur, iso):
        tc = np.arange(0, dur, 1e-3)
        return SimTrial("X", label, par, label, len(out) + 1, np.nan, "", iso, 40.0 if iso else np.nan, REST, 0.0,
                        float(tc[-1]), stim, 1e-3, tc, np.zeros_like(tc), "length_mm" if iso else "force_mN")

    for f in (40, 100):
        out.append(mk("IM_fixed", f"{f} Hz", 0.05 + np.arange(int(0.3 * f)) / f, 0.9, False))
    sp = np.sort(rng.uniform(0.05, 0.4, 50))
    out.append(mk("IM_phys", "pattern 1", sp, 0.9, False))
    out.append(mk("IT_phys", "pattern 1", sp, 0.9, True))
    return out


def test_halving_the_step_changes_no_nrmsd_by_a_tenth_of_a_percentage_point():
    """Convergence at the production step (config simulation.dt_s = 1 ms): recordings from one
    model (muscle A), simulated with another (muscle H) so that the errors are of realistic size."""
    trials = _trials()
    idx = np.arange(len(trials))
    truth = run_batch(trials, idx, params("A").repeat(len(trials)), 0.03, 7.0, DAMP, 2.5e-4, score=False)
    rng = np.random.default_rng(0)
    for tr, s in zip(trials, truth.simulated):
        tr.recorded = s + rng.normal(0, 0.002 if tr.isotonic else 0.3, s.size)
    p = params("H").repeat(3 * len(trials))
    tri = np.tile(idx, 3)
    tau = np.repeat([0.01, 0.03, 0.08], len(trials))
    sc = np.repeat([12.0, 6.0, 4.0], len(trials))
    e1 = run_batch(trials, tri, p, tau, sc, DAMP, 1e-3).nrmsd
    e2 = run_batch(trials, tri, p, tau, sc, DAMP, 5e-4).nrmsd
    assert np.all(e1 > 1.0)  # a real mismatch, not a trivially small error
    assert np.max(np.abs(e1 - e2)) < 0.1
