"""Eq 3.33: which reading lets the printed v0/c_neg of Table 4.1 hold both lengthening counter-forces."""

import math

import numpy as np
import pytest

from insectmodel.muscle import HillParameters
from insectmodel.muscle.curves import ForceVelocity
from insectmodel.muscle.lengthening_readings import COUNTER_FORCES, evaluate_readings, summary


@pytest.fixture(scope="module")
def readings():
    return evaluate_readings()


def test_counter_forces_are_the_thesis_lengthening_steps():
    assert COUNTER_FORCES == (1.2, 1.8)


def test_saturating_readings_cannot_hold_1_8_x(readings):
    s = summary(readings).set_index("reading")
    for name in ("M-iso", "M-max", "A-iso", "A-max", "P-iso", "P-max"):
        assert s.loc[name, "n_finite_1.8x_mm_s"] == 0, name
    # even with the most fatigue the 80 % criterion admits, A, B and J (-c_neg < 1.44) yield at 1.8 x,
    # and 0.96 x F_A at the 1.2 x step does not lengthen the muscle at all
    f = readings[readings.reading == "M-fat"].set_index("animal")
    assert sorted(f.index[np.isinf(f["v_len_1.8x_mm_s"])]) == ["A", "B", "J"]
    assert (f["v_len_1.2x_mm_s"] == 0).all()
    # the earlier implementation (M-iso) holds 1.2 x for every animal, 1.8 x for none
    m = readings[readings.reading == "M-iso"]
    assert np.isfinite(m["v_len_1.2x_mm_s"]).all() and np.isinf(m["v_len_1.8x_mm_s"]).all()


def test_only_the_hill_continuation_gives_finite_velocities_for_all_ten(readings):
    s = summary(readings).set_index("reading")
    complete = s.index[(s["n_finite_both"] == 10) & s["meets_F_A_at_0"] & s["monotone"]]
    assert list(complete) == ["H-iso"]


def test_hill_continuation_velocities_are_slower_than_shortening_and_ordered(readings):
    h = readings[readings.reading == "H-iso"].set_index("animal")
    for animal, row in h.iterrows():
        p = HillParameters.from_table_4_1(animal)
        vmax = ForceVelocity(p.vmax_inf, p.v0, p.c_neg).vmax(0.4)
        assert 0 < row["v_len_1.2x_mm_s"] < row["v_len_1.8x_mm_s"] < min(vmax, -p.c_neg * p.v0)


def test_curves_implement_the_hill_continuation(readings):
    """ForceVelocity's lengthening branch gives back the reading's velocities (same formula)."""
    h = readings[readings.reading == "H-iso"].set_index("animal")
    for animal in ("B", "D", "I"):
        p = HillParameters.from_table_4_1(animal)
        fv = ForceVelocity(p.vmax_inf, p.v0, p.c_neg)
        for r in COUNTER_FORCES:
            v = fv.velocity(r, 0.4)
            assert math.isclose(-v, h.loc[animal, f"v_len_{r:g}x_mm_s"], rel_tol=1e-6)
            assert math.isclose(fv.relative(v, 0.4), r, rel_tol=1e-9)
