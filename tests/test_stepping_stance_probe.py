"""The front leg's stance end against Table 2.9 and the sideways leg's threshold shift under angle noise,
in numbers (issue 14; docs/errata.md "Table 2.9, front leg: AR above FT pos flex"; docs/stepping.md)."""

from __future__ import annotations

import pytest

from insectmodel.stepping import stance_probe


def test_front_thresholds_leave_only_the_velocity_path_into_rde():
    o = stance_probe.threshold_ordering()
    assert o["ar"] > o["pos_flex_above"]  # as printed: AR 95 deg above FT pos flex 94.5 deg
    # a slow FT never gives or keeps RDE; a fast one only below FT pos flex
    assert o["RDF_to_RDE_slow"] is None and o["RDE_to_RDE_slow"] is None
    for key in ("RDF_to_RDE_fast", "RDE_to_RDE_fast"):
        lo, hi = o[key]
        assert hi == pytest.approx(o["pos_flex_above"], abs=0.05)
    # above AR (the position part of not-AR) the update ends the stance by FT pos flex from either state
    assert o["RDF_above_ar"] == "RLE" and o["RDE_above_ar"] == "RLE"


def test_front_leg_stance_reaches_pep_only_when_its_flexion_stays_below_v_ar():
    v_ar = stance_probe.threshold_ordering()["v_ar"]
    slow = stance_probe.probe("plate_tc", duration_s=3.0)
    assert set(slow["stance_ends"]) == {"RDF->RLF by pep"}  # the dashed path of Table 2.10
    assert slow["peak_stance_flexion_deg_s"] < 0.6 * v_ar and slow["rdf_to_rde"] == 0
    fast = stance_probe.probe("plate_flx1.2", duration_s=3.0)
    assert fast["peak_stance_flexion_deg_s"] > 0.95 * v_ar and fast["rdf_to_rde"] > 0
    assert set(fast["stance_ends"]) == {"RDF->RLF by ft_pos_flex"} and fast["alpha_at_stance_end"] > 30.0
    assert fast["mean_stance_retraction_deg_s"] < fast["mean_stance_flexion_deg_s"]
    with pytest.raises(ValueError, match="unknown front-leg variant"):
        stance_probe.probe("no_such_variant")


def test_sideways_stance_ends_early_under_angle_noise():
    quiet, noisy = stance_probe.sideways_noise_shift(levels=(0.0, 0.05), duration_s=6.0)
    assert quiet["gamma_at_stance_end"] == pytest.approx(105.0, abs=0.2)  # AR (Table 2.7)
    assert quiet["gamma_at_swing_end"] == pytest.approx(70.0, abs=0.2)  # FT pos ext
    # the first noisy sample past the threshold ends the phase: both ends move towards each other
    assert noisy["gamma_at_stance_end"] < 100.0 and noisy["gamma_at_swing_end"] > 74.0
    assert noisy["period_mean_s"] < 0.7 * quiet["period_mean_s"]
    # counted by physical steps (lift-off to lift-off) the step itself shortens, so the state-based cycle
    # count is not what fails: one lift-off per stance, quiet and noisy
    assert quiet["lift_offs"] == quiet["stances"] and noisy["lift_offs"] == noisy["stances"]
    assert quiet["step_period_mean_s"] == pytest.approx(quiet["period_mean_s"], rel=1e-6)
    assert noisy["step_period_mean_s"] < 0.7 * quiet["step_period_mean_s"]
    assert noisy["step_excursion_deg"] < 0.75 * quiet["step_excursion_deg"]
    # the premature swing EL -> FL: none without noise; with it, after every stance end at the next update
    assert quiet["el_to_fl"] == 0 and noisy["el_to_fl_next_update"] == noisy["stances"]
