"""Table 2.5's hind column in numbers (docs/errata.md, "Table 2.5, hind column: resolved")."""

import numpy as np
import pytest

from insectmodel.stepping import body, hind_column
from insectmodel.stepping.controller import MagnitudeFunctions


def test_only_the_unmirrored_reading_does_what_section_2_4_2_says_of_the_hind_leg():
    assert hind_column.text_checks("printed") == {"depressor_rises_with_flexion": True, "levator_falls_with_flexion": True}
    assert hind_column.text_checks("mirrored") == {"depressor_rises_with_flexion": False, "levator_falls_with_flexion": False}
    with pytest.raises(ValueError, match="unknown reading"):
        hind_column.rows("swapped")


def test_swing_needs_a_levator_2_34x_the_depressor():
    need = hind_column.levator_strength_needed("printed")
    m = MagnitudeFunctions()
    lo, hi = hind_column.hind_range()
    assert (lo, hi) == (90.0, 125.0)  # Table 2.11 "Pos ext > 90", "Pos flx < 55" at 180 - gamma
    # at FT pos flex the levation row is DEP 0.51 l(125) against LEV 4 d(125) + 0.1 (d is clipped to 0 there)
    assert need["at_gamma"] == hi
    assert need["ratio"] == pytest.approx(0.51 * float(m.l(hi)) / (4 * float(m.d(hi)) + 0.1))
    assert 93.0 < need["crossing_gamma"] < 94.5
    # the model's hind levator is stronger than that by the factor the yaml states
    lp = body.leg_params(body.model_params(condition="hind_forward"), "hind")
    assert lp["fmax_scale"]["lev"] / lp["fmax_scale"]["dep"] > need["ratio"]


def test_swing_ft_equilibrium_reaches_ft_pos_flex_only_with_the_shallower_force_length_line():
    _, hi = hind_column.hind_range()
    assert hind_column.swing_ft_equilibrium_deg(4.0) < hi < hind_column.swing_ft_equilibrium_deg(2.0)
    # the closed form: the flexor/extensor forces of the flexion row balance there
    p = body.model_params(condition="hind_forward")
    mp = body.leg_params(p, "hind")["muscle"]["gamma"]
    for k in (2.0, 4.0):
        x = np.radians(hind_column.swing_ft_equilibrium_deg(k) - p["rest_posture"]["hind"][2])
        strain = k * mp["moment_arm"] * x / mp["l0"]
        assert 0.02 * (1 - strain) == pytest.approx(0.01 * (1 + strain))
