"""Working-point map bookkeeping (issue 14): the free parameters, their overrides, ranking and fractions."""

from __future__ import annotations

import mujoco
import pandas as pd
import pytest

from insectmodel.stepping import body, workingpoint
from insectmodel.stepping.muscles import MUSCLE_NAMES


def test_free_parameters_cover_the_legs_model_and_exclude_printed_values():
    names = {p.name for p in workingpoint.free_parameters("middle_forward")}
    for j in body.JOINTS:
        assert {f"muscle.{j}.{k}" for k in ("fmax", "moment_arm", "l0", "k_l", "vmax")} <= names
        assert f"armature_kg_mm2.{j}" in names
    assert {f"fmax_scale.{m}" for m in MUSCLE_NAMES} <= names
    assert {"ground.mass_kg", "ground.damping_mN_s_mm", "ground.friction", "ar_flexion_velocity_deg_s"} <= names
    assert not any(n.startswith(("rest_posture", "joint_range")) for n in names)  # geometry, not tuned
    hind = {p.name for p in workingpoint.free_parameters("hind_forward")}
    assert "ar_flexion_velocity_deg_s" not in hind  # Table 2.11: no active reaction


def test_parameter_override_changes_the_compiled_stepping_leg_only():
    p = next(p for p in workingpoint.free_parameters("middle_forward") if p.name == "muscle.gamma.fmax")
    over = p.override("middle", 1.3 * p.value)
    params = body.model_params(over, "middle_forward")
    assert body.leg_params(params, "middle")["muscle"]["gamma"]["fmax"] == pytest.approx(1.3 * p.value)
    assert body.leg_params(params, "front")["muscle"]["gamma"]["fmax"] == pytest.approx(
        body.leg_params(body.model_params(None, "middle_forward"), "front")["muscle"]["gamma"]["fmax"])
    m0 = body.build_model(body.BodySpec("R2"), body.model_params(None, "middle_forward"))
    m1 = body.build_model(body.BodySpec("R2"), params)
    a = mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_ACTUATOR, "R2_flx")
    assert m1.actuator_gainprm[a, 2] == pytest.approx(1.3 * m0.actuator_gainprm[a, 2])
    g = next(p for p in workingpoint.free_parameters("middle_forward") if p.name == "ground.mass_kg")
    mp = body.build_model(body.BodySpec("R2"), body.model_params(g.override("middle", 0.7 * g.value), "middle_forward"))
    b = mujoco.mj_name2id(mp, mujoco.mjtObj.mjOBJ_BODY, "tread_plate")
    assert mp.body_mass[b] == pytest.approx(0.7 * g.value)


def test_ranking_and_fractions_on_a_known_table():
    rows = [dict(condition="c", parameter="default", level=0.0, conformity=1.0, normal_loop=True)]
    for name, ok_lo, ok_hi, conf in [("a", True, True, 1.0), ("b", False, True, 0.5), ("c", False, False, 0.2),
                                     ("d", True, False, 0.9)]:
        rows += [dict(condition="c", parameter=name, level=-0.3, conformity=conf, normal_loop=ok_lo),
                 dict(condition="c", parameter=name, level=0.3, conformity=conf, normal_loop=ok_hi)]
    oat = pd.DataFrame(rows)
    assert workingpoint.most_sensitive(oat, 2) == ["c", "b"]  # most failures, then the lower conformity
    maps = pd.DataFrame([dict(condition="c", parameter_1="c", parameter_2="b", level_1=x, level_2=y,
                              normal_loop=(x == 0 and y == 0)) for x in (-0.3, 0.0, 0.3) for y in (-0.3, 0.0, 0.3)])
    s = workingpoint.summarize(oat, maps).iloc[0]
    assert s["fraction_normal_one_at_a_time"] == pytest.approx(4 / 8) and s["n_parameters"] == 4
    assert s["fraction_normal_map"] == pytest.approx(1 / 9) and s["failing_parameters"] == "b c d"


def test_tread_band_axes_select_the_plate_joints():
    m = body.build_model(body.BodySpec("R2"), body.model_params({"ground": {"slide_axes": ["x"]}}, "middle_forward"))
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "tread_x") >= 0
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "tread_y") < 0
    m2 = body.build_model(body.BodySpec("R1"), body.model_params(None, "front_forward"))  # slippery: no plate
    assert mujoco.mj_name2id(m2, mujoco.mjtObj.mjOBJ_BODY, "tread_plate") < 0
