"""The characteristic curves reproduce the numbers the thesis derives from Table 4.1 (chapter 4 text)."""

import math

import numpy as np
import pytest

from insectmodel.muscle import (
    REST_LENGTH_MM,
    TABLE_4_1_COLUMNS,
    UNITS,
    WORKING_RANGE_MM,
    ForceActivation,
    ForceLength,
    ForceVelocity,
    HillCurves,
    HillParameters,
    PassiveForce,
    SeriesElastic,
    activation_from_frequency,
)
from insectmodel.reference import item, table_4_1

CHECKS = item("hill_curve_checks_chapter_4")
ANIMALS = list(table_4_1().index)
PARAMS = {a: HillParameters.from_table_4_1(a) for a in ANIMALS}


def _rounds_to(value, printed, decimals):
    return round(value, decimals) == pytest.approx(printed)


# ---------------------------------------------------------------- parameters


def test_parameters_from_table_and_dict_roundtrip():
    p = PARAMS["H"]
    assert p.k3 == table_4_1().loc["H", "k3"]
    assert p.c_pos == 0.5
    d = p.to_dict()
    assert list(d)[:10] == list(TABLE_4_1_COLUMNS) and list(d)[10] == "c_pos"
    assert HillParameters.from_dict(d) == p
    assert set(UNITS) == set(d)


def test_parameters_errors_name_the_problem():
    d = PARAMS["A"].to_dict()
    with pytest.raises(ValueError, match="missing Hill parameter.*k3"):
        HillParameters.from_dict({k: v for k, v in d.items() if k != "k3"}, source="x.tsv")
    with pytest.raises(ValueError, match="x.tsv: unknown Hill parameter.*vmax"):
        HillParameters.from_dict({**d, "vmax": 1.0}, source="x.tsv")
    with pytest.raises(ValueError, match="Fmax must be a finite number"):
        HillParameters.from_dict({**d, "Fmax": float("nan")})
    with pytest.raises(KeyError, match="no animal 'Z'"):
        HillParameters.from_table_4_1("Z")


# ---------------------------------------------------------------- passive force


def test_passive_force_ranges_of_section_4_3_1():
    lo, hi = WORKING_RANGE_MM
    f_lo = np.array([PassiveForce(p.k1, p.k2).force(lo) for p in PARAMS.values()])
    f_hi = np.array([PassiveForce(p.k1, p.k2).force(hi) for p in PARAMS.values()])
    # printed with 1-2 significant digits: 0.4-0.85 mN at 1.2 mm, 3-7.6 mN at 1.6 mm
    assert f_lo.min() == pytest.approx(CHECKS["passive_force_mN_at_1_2_mm"]["range"][0], abs=0.01)
    assert f_lo.max() == pytest.approx(CHECKS["passive_force_mN_at_1_2_mm"]["range"][1], abs=0.025)
    assert f_hi.min() == pytest.approx(CHECKS["passive_force_mN_at_1_6_mm"]["range"][0], abs=0.05)
    assert f_hi.max() == pytest.approx(CHECKS["passive_force_mN_at_1_6_mm"]["range"][1], abs=0.15)
    assert f_hi.max() / f_hi.min() == pytest.approx(CHECKS["passive_fold_at_1_6_mm"]["value"], abs=0.05)
    assert f_lo.max() / f_lo.min() == pytest.approx(CHECKS["passive_fold_at_1_2_mm"]["value"], abs=0.1)
    # steepest curve is animal H (section 4.3.1)
    assert ANIMALS[int(np.argmax(f_hi))] == "H"


def test_passive_force_inverse_and_stiffness():
    pf = PassiveForce(PARAMS["A"].k1, PARAMS["A"].k2)
    L = np.linspace(1.2, 1.6, 9)
    assert np.allclose(pf.length(pf.force(L)), L)
    h = 1e-6
    assert np.allclose(pf.stiffness(L), (pf.force(L + h) - pf.force(L - h)) / (2 * h), rtol=1e-6)
    assert isinstance(pf.force(1.41), float)


# ---------------------------------------------------------------- series elasticity


def test_series_elastic_force_extension_both_directions():
    se = SeriesElastic(PARAMS["A"].k3)
    x = np.linspace(0, 0.15, 7)
    assert np.allclose(se.extension(se.force(x)), x)
    assert se.force(-0.01) == 0.0 and se.extension(-5.0) == 0.0
    # k3 in N/mm^2: 12.1 N/mm^2 * (0.1 mm)^2 = 0.121 N = 121 mN
    assert se.force(0.1) == pytest.approx(PARAMS["A"].k3 * 1e3 * 0.01)
    # eq 3.4 and 3.7: m recovered from one quick release gives k3 back
    f1, f2 = 150.0, 40.0
    dl = se.length_step(f1, f2)
    m = dl / (math.sqrt(f1) - math.sqrt(f2))  # eq 3.7
    assert SeriesElastic.k3_from_m(m) == pytest.approx(PARAMS["A"].k3)
    assert dl > 0


def test_series_elastic_working_length_of_section_4_3_2():
    # "working range ... maximum force (usually below 200 mN) ... length values between 0 and ~0.14 mm"
    ext = [SeriesElastic(p.k3).extension(p.Fmax) for p in PARAMS.values()]
    assert max(ext) == pytest.approx(CHECKS["series_elastic_length_at_200_mN_mm"]["value"], abs=0.01)


# ---------------------------------------------------------------- force-activation


def test_half_maximal_activation_of_section_4_3_3():
    half = {a: ForceActivation(p.Fmax, p.A, p.B).half_max_activation() for a, p in PARAMS.items()}
    lo, hi = CHECKS["half_max_activation"]["range"]
    m_lo, m_hi = CHECKS["half_max_activation"]["muscles"]
    assert min(half, key=half.get) == m_lo and max(half, key=half.get) == m_hi
    assert _rounds_to(half[m_lo], lo, 2) and _rounds_to(half[m_hi], hi, 2)
    fa = ForceActivation(PARAMS["B"].Fmax, PARAMS["B"].A, PARAMS["B"].B)
    assert fa.force(half["B"]) == pytest.approx(PARAMS["B"].Fmax / 2)
    acts = np.array([0.05, 0.2, 0.5, 0.9])
    assert np.allclose(fa.activation(fa.force(acts)), acts)
    assert activation_from_frequency(40.0) == pytest.approx(0.2)


# ---------------------------------------------------------------- force-length


def test_force_length_zero_at_2_7_mm_and_peak_position():
    fl = ForceLength(PARAMS["A"].curv_hyp)
    for act in (0.2, 0.3, 0.4, 0.7, 1.0):
        assert fl.relative(2.7, act) == pytest.approx(0.0, abs=1e-12)
        L = np.linspace(0.5, 2.69, 20001)
        y = fl.relative(L, act)
        assert L[np.argmax(y)] == pytest.approx(fl.peak_length(act), abs=2e-4)
        assert y.max() == pytest.approx(fl.amplitude(act), abs=1e-7)  # grid step 1e-4 mm
    assert fl.relative(3.0, 1.0) == 0.0  # beyond the zero-force length


def test_force_length_peak_moves_right_as_activation_falls():
    fl = ForceLength(PARAMS["C"].curv_hyp)
    acts = np.array([0.3, 0.4, 0.6, 1.0])
    assert np.all(np.diff(fl.peak_length(acts)) < 0)
    assert np.all(np.diff(fl.amplitude(acts)) > 0)


def test_force_length_fig_4_4a1_numbers():
    # Fig 4.4a1: max normalised force 0.25-0.7 and peak 1.8-1.6 mm across muscles. These are the
    # values of eqs 3.27-3.29 at act = 0.3 (see docs/errata.md "Eq 3.29"); the literal printed
    # eq 3.29 puts the peaks anywhere (test below).
    c = CHECKS["force_length_fig_4_4a1"]
    fls = [ForceLength(p.curv_hyp) for p in PARAMS.values()]
    amp = np.array([f.amplitude(0.3) for f in fls])
    peak = np.array([f.peak_length(0.3) for f in fls])
    assert amp.min() == pytest.approx(c["max_normalised_force"][0], abs=0.03)
    assert amp.max() == pytest.approx(c["max_normalised_force"][1], abs=0.06)
    assert peak.max() == pytest.approx(c["peak_length_mm"][0], abs=0.02)
    assert peak.min() == pytest.approx(c["peak_length_mm"][1], abs=0.04)
    # at activation 1 the normalised curves are "essentially identical" (Fig 4.4c1)
    at1 = np.array([f.relative(REST_LENGTH_MM, 1.0) for f in fls])
    assert at1.max() - at1.min() < 0.06


def test_force_length_printed_eq_3_29_literal_form_is_not_zero_at_2_7():
    # documents the erratum: freq*(L - (pi/2 + 2.7 freq)) does not vanish at 2.7 mm
    f = ForceLength(PARAMS["A"].curv_hyp).frequency(np.array([0.2, 0.4, 1.0]))
    literal = (1 + np.sin(f * (2.7 - (np.pi / 2 + 2.7 * f)))) / 2
    assert np.all(literal > 0.05)


def test_force_length_amplitude_clipped_to_unit_interval():
    fl = ForceLength(PARAMS["B"].curv_hyp)  # curv_hyp 3.23: eq 3.27 gives A_act < 0 at act 0.2
    assert fl.amplitude(0.2, clip=False) < 0
    assert fl.amplitude(0.2) == 0.0
    assert np.all(fl.relative(np.linspace(1.0, 2.0, 11), 0.2) == 0.0)
    assert np.all(fl.amplitude(np.linspace(0, 5, 51)) <= 1.0)


# ---------------------------------------------------------------- force-velocity


def test_vmax_at_activation_1_section_4_3_5():
    lo, hi = CHECKS["vmax_at_activation_1_mm_s"]["range"]
    v = np.array([ForceVelocity(p.vmax_inf, p.v0, p.c_neg).vmax(1.0) for p in PARAMS.values()])
    assert _rounds_to(v.min(), lo, 1) and _rounds_to(v.max(), hi, 1)
    fv = ForceVelocity(6.0, 1.0, -1.5)
    acts = np.linspace(0.05, 3, 30)
    assert np.all(np.diff(fv.vmax(acts)) > 0) and fv.vmax(50.0) == pytest.approx(6.0)


def test_force_velocity_branches_meet_and_hill_shape():
    p = PARAMS["E"]
    fv = ForceVelocity(p.vmax_inf, p.v0, p.c_neg)
    act = 0.4
    vm = fv.vmax(act)
    assert fv.relative(0.0, act) == pytest.approx(1.0)
    assert fv.relative(vm, act) == pytest.approx(0.0, abs=1e-12)
    assert fv.relative(1e-9, act) == pytest.approx(fv.relative(-1e-9, act), abs=1e-6)
    v = np.linspace(-50, vm, 401)
    y = fv.relative(v, act)
    assert np.all(np.diff(y) <= 0)  # force falls monotonically with shortening velocity
    assert np.all(np.diff(y) < 0)  # strictly, also on the saturating continuation
    # eq 3.33 as Hill's continuation (errata "Eq 3.33 revisited"): 1.8 x at a finite lengthening velocity,
    # below the pole -c_neg v0; hyperbolic down to v_cap, linear (C1) beyond
    cl = -p.c_neg
    v18 = p.v0 * (cl * (1 + cl) / (1.8 + cl) - cl)
    assert -cl * p.v0 < v18 < 0 and fv.relative(v18, act) == pytest.approx(1.8)
    v_j, f_j, w = fv.lengthening_cap(p.v0, p.c_neg)
    assert -cl * p.v0 < v_j < v18 and fv.relative(v_j, act) == pytest.approx(f_j) and f_j == 2.25
    h = 1e-7  # the saturating continuation joins with the hyperbola's slope (C1) and levels off at 3
    left = (fv.relative(v_j, act) - fv.relative(v_j - h, act)) / h
    right = (fv.relative(v_j + h, act) - fv.relative(v_j, act)) / h
    assert left == pytest.approx(right, rel=1e-4) and w > 0
    assert fv.relative(-1e6, act) == pytest.approx(3.0, abs=1e-3) and fv.relative(-1e6, act) < 3.0
    # classical Hill: at v = vmax/2 with c = 0.5: 0.5*1.5/(0.5+0.5) - 0.5 = 0.25
    assert fv.relative(vm / 2, act) == pytest.approx(0.25)


def test_force_velocity_inverse():
    p = PARAMS["I"]
    fv = ForceVelocity(p.vmax_inf, p.v0, p.c_neg)
    for act in (0.2, 0.3, 0.4, 1.0):
        v = np.concatenate([np.linspace(-20, 0, 11), np.linspace(0, fv.vmax(act), 11)])
        assert np.allclose(fv.velocity(fv.relative(v, act), act), v, atol=1e-9)
    assert fv.velocity(-p.c_neg + 0.01, 0.4) < 0
    f = np.array([1.01, 1.2, 1.8, 2.25, 2.6, 2.999])  # every load below 3 x F_iso has a finite velocity
    assert np.isfinite(fv.velocity(f, 0.4)).all()
    assert np.allclose(fv.relative(fv.velocity(f, 0.4), 0.4), f)
    assert fv.velocity(3.0, 0.4) == -np.inf
    assert fv.velocity(-0.5, 0.4) == np.inf


def test_force_velocity_rejects_non_negative_c_neg():
    with pytest.raises(ValueError, match="c_neg must be < 0"):
        ForceVelocity(6.0, 1.0, 0.8)


# ---------------------------------------------------------------- the set


def test_hill_curves_vectorised_and_consistent():
    c = PARAMS["G"].curves()
    assert isinstance(c, HillCurves)
    L = np.full(5, REST_LENGTH_MM)
    act = np.array([0.2, 0.3, 0.4, 0.5, 1.0])
    out = c.contractile_force(L, np.zeros(5), act)
    assert out.shape == (5,)
    assert np.allclose(out, c.Fmax * c.length.relative(L, act))
    assert isinstance(c.contractile_force(1.41, 0.1, 0.4), float)


def test_scalar_fast_paths_equal_vectorised():
    c = PARAMS["D"].curves()
    for L in (0.1, 1.2, 1.41, 1.6, 2.69, 2.8):
        for act in (0.0, 0.2, 0.4, 1.0, 2.0):
            assert c.length.relative(L, act) == pytest.approx(float(c.length.relative(np.array([L]), act)[0]),
                                                              abs=1e-15)
    for v in (-30.0, -1.0, 0.0, 0.5, 3.0, 20.0):
        for act in (0.0, 0.2, 0.4, 1.0):
            assert c.velocity.relative(v, act) == pytest.approx(
                float(c.velocity.relative(np.array([v]), act)[0]), rel=1e-14, abs=1e-15)
