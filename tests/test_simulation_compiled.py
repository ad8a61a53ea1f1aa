"""The compiled chapter-5 integrator (numba) against the numpy reference, on real chapter-5 traces."""
import numpy as np
import pytest
import yaml

from insectmodel.muscle import HillParameters, formulas
from insectmodel.simulation import pipeline
from insectmodel.simulation.batch import run_batch
from insectmodel.simulation.contraction import simulate
from insectmodel.simulation.model import ModelParams

from conftest import REPO


@pytest.fixture(scope="module")
def physiological_H():
    """Animal H's committed physiological trials (isometric and isotonic, patterns 1-3), as chapter 5 reads them."""
    s = pipeline.settings(yaml.safe_load(open(REPO / "config" / "config.yaml")))
    trials = pipeline.trials_of(REPO / "raw_data" / "H", s)
    idx = [i for i, t in enumerate(trials) if t.paradigm in ("IM_phys", "IT_phys")]
    assert {trials[i].isotonic for i in idx} == {False, True}
    return trials, idx, s


def test_compiled_equals_numpy_reference_on_real_physiological_trials(physiological_H):
    trials, idx, s = physiological_H
    n = len(idx)
    # two muscles x two activation dynamics per trial: elements with different parameters in one batch
    p = ModelParams.stack([ModelParams.from_hill(HillParameters.from_table_4_1(a)).repeat(n) for a in ("H", "C")])
    tri = np.r_[idx, idx]
    tau = np.r_[np.full(n, 0.03), np.full(n, 0.06)]
    sc = np.r_[np.full(n, 6.0), np.full(n, 4.0)]
    args = (trials, tri, p, tau, sc, pipeline.damping_of(s), float(s["dt_s"]))
    ref = run_batch(*args, keep_result=True, engine="numpy")
    comp = run_batch(*args, keep_result=True, engine="compiled")
    assert comp.steps == ref.steps > 1000
    for name in ("force_mN", "length_mm", "ce_length_mm"):
        a, b = getattr(ref.result, name), getattr(comp.result, name)
        assert np.all(np.isfinite(a))
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-12 * np.abs(a).max())
    np.testing.assert_allclose(comp.nrmsd, ref.nrmsd, rtol=1e-9, atol=0)
    # the isotonic trials really shortened (the servo branch was exercised), the isometric ones did not
    iso = np.array([trials[i].isotonic for i in tri])
    assert np.all(ref.result.length_mm[iso].min(axis=1) < -0.05)
    assert np.allclose(ref.result.length_mm[~iso], 0.0, atol=1e-12)


def test_compiled_engine_reports_non_convergence_like_the_reference():
    p = ModelParams.from_hill(HillParameters.from_table_4_1("A"))
    t = np.linspace(0.0, 0.01, 11)
    act = np.full((1, 11), np.nan)  # no finite root: both engines must refuse, not return garbage
    st = np.full((1, 10), np.nan)
    for engine in ("numpy", "compiled"):
        with pytest.raises(FloatingPointError, match="did not converge"):
            simulate(p, pipeline.Damping(0.05, 0.2), t, act, st, 1.41, engine=engine)
    with pytest.raises(ValueError, match="unknown simulation engine"):
        simulate(p, pipeline.Damping(0.05, 0.2), t, act, st, 1.41, engine="fortran")


@pytest.mark.parametrize("lengthening", [False, True])
def test_branch_balance_inverts_the_force_velocity_formulas(lengthening):
    """hyperbola_balance_velocity (and, beyond v_j, fv_lengthening_saturated_balance: the simulators'
    closed-form inverse of eq 5.6) solves P fv(v) - d v = T with fv = fv_shortening / fv_lengthening:
    a change of one without the other fails here.  Lengthening loads up to 2.9 x P reach both parts of
    eq 3.33 (Hill's continuation and its saturating continuation)."""
    from insectmodel.muscle import curves

    rng = np.random.default_rng(5)
    P = rng.uniform(1.0, 200.0, 200)
    d = rng.uniform(0.01, 0.2, 200)
    parts = set()
    for an in "ABCDEFGHIJ":
        h = HillParameters.from_table_4_1(an)
        if lengthening:
            T = P * rng.uniform(1.01, 2.9, 200)
            c, w = formulas.fv_lengthening_hyperbola(h.v0, h.c_neg)
            v_j, f_j, w_j = curves.ForceVelocity.lengthening_cap(h.v0, h.c_neg)
            fm = curves.LENGTHENING_MAX_FACTOR
            fv = lambda v: formulas.fv_lengthening(v, h.v0, h.c_neg, v_j, f_j, w_j, fm)  # noqa: E731
            v = formulas.hyperbola_balance_velocity(P, T, c, c * w, d)
            v_sat, fv_sat, dfv_sat = formulas.fv_lengthening_saturated_balance(P, T, d, v_j, f_j, w_j, fm)
            sat = v < v_j
            parts |= {"hyperbola"} if (~sat).any() else set()
            parts |= {"saturating"} if sat.any() else set()
            v = np.where(sat, v_sat, v)
            # the factor and slope it returns are those of the forward formula
            np.testing.assert_allclose(fv_sat[sat], fv(v[sat]), rtol=1e-12)
            hh = 1e-6 * np.abs(v[sat])
            np.testing.assert_allclose(dfv_sat[sat], (fv(v[sat] + hh) - fv(v[sat] - hh)) / (2 * hh), rtol=1e-5)
        else:
            T = P * rng.uniform(-0.3, 0.99, 200)
            w = formulas.vmax_of_activation(rng.uniform(0.05, 1.0, 200), h.vmax_inf, 0.3)
            c = h.c_pos
            fv = lambda v: formulas.fv_shortening(v, w, h.c_pos)  # noqa: E731
            v = formulas.hyperbola_balance_velocity(P, T, c, c * w, d)
        assert np.all(v < 0) if lengthening else np.all(v > 0)
        np.testing.assert_allclose(P * fv(v) - d * v, T, rtol=1e-9, atol=1e-9)
    if lengthening:
        assert parts == {"hyperbola", "saturating"}


def test_compiled_stage_velocity_equals_stage_model_on_every_lengthening_part():
    """The compiled stage kernel and StageModel.velocity (the numpy reference) agree to 1e-9 on stretched,
    weakly activated muscles: shortening, the hyperbolic part of eq 3.33, its saturating continuation
    beyond v_j and pure damping are all reached."""
    from insectmodel.muscle import curves as mc
    from insectmodel.simulation import kernels
    from insectmodel.simulation.model import Curves, Damping, StageModel

    damp = Damping(0.05, 0.2)
    p = ModelParams.stack([ModelParams.from_hill(HillParameters.from_table_4_1(a)) for a in "ABCDEFGHIJ"])
    c = Curves(p)
    rng = np.random.default_rng(11)
    seen = set()
    for _ in range(40):
        L = rng.uniform(1.25, 1.45, 10)
        act = rng.choice([0.0, 0.12, 0.2, 0.3, 0.5], 10) * rng.uniform(0.9, 1.1, 10)
        sm = StageModel(c, damp, act, np.full(10, 1.41), np.full(10, np.inf))
        with np.errstate(all="ignore"):
            v, dv = sm.velocity(L)
        for e in range(10):
            vk, dvk = kernels.stage_velocity(
                L[e], sm.freq[e], sm.amp[e], sm.cw_s[e], sm.c1w_s[e], p.Fmax[e], sm.k1[e], p.k2[e], sm.ks[e],
                p.c_pos[e], sm.c_l[e], sm.cw_l[e], sm.c1w_l[e], sm.v_j[e], sm.f_j[e], sm.w_j[e], sm.f_max,
                1.41, np.inf, sm.ds, sm.dl, sm.L0)
            assert vk == pytest.approx(v[e], rel=1e-9, abs=1e-12)
            assert dvk == pytest.approx(dv[e], rel=1e-9, abs=1e-12)
            P = p.Fmax[e] * c.force_length(act, L)[e]
            fvv = (c.se_force(1.41 - L)[e] - c.passive(L)[e] + sm.dl * v[e]) / P if P > 0 else np.nan
            seen |= {"shortening"} if v[e] > 0 else set()
            seen |= {"hyperbola"} if 1 < fvv < mc.LENGTHENING_HYPERBOLA_MAX else set()
            seen |= {"saturating"} if mc.LENGTHENING_HYPERBOLA_MAX < fvv < mc.LENGTHENING_MAX_FACTOR else set()
            seen |= {"damping"} if P == 0 and v[e] < 0 else set()
    assert seen == {"shortening", "hyperbola", "saturating", "damping"}


def test_kernels_cache_key_contains_the_formulas_source_hash():
    """numba's disk cache checks only the kernel's own file; the formulas' hash in each kernel's closure
    makes a changed formula (or a changed compiled where_ of insectmodel.jit) recompile the kernels that
    inline it."""
    from insectmodel import jit
    from insectmodel.simulation import kernels

    assert jit.FORMULAS_HASH == jit.source_hash(formulas, jit)
    assert jit.FORMULAS_HASH != jit.source_hash(formulas)
    for k in (kernels.stage_velocity, kernels.solve_stage, kernels.integrate):
        cells = [c.cell_contents for c in (k.py_func.__closure__ or ())]
        assert cells == [jit.FORMULAS_HASH]
