"""Stepping body and muscles: Table 2.1 read back from MuJoCo, joint conventions, muscle torque."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from insectmodel import reference
from insectmodel.stepping import body, muscles


@pytest.fixture(scope="module")
def model():
    return body.build_model(body.BodySpec(stepping_leg="R2"))


def test_table_2_1_read_back_from_compiled_model(model):
    t = body.regenerate_table_2_1(model)
    ref = reference.item("table_2_1")
    assert len(t) == 10
    for _, row in t.iterrows():
        if row["segment"] == "trunk":
            length, mass = ref["trunk"]
        else:
            length, mass = ref["legs"][row["leg"]][row["segment"]]
            assert row["n_sides"] == 2 and row["length_spread_mm"] == 0 and row["mass_spread_mg"] == 0
        assert row["length_mm"] == pytest.approx(length, rel=1e-9)
        assert row["mass_mg"] == pytest.approx(mass, rel=1e-9)
    # the masses are the whole model's mass: trunk + 6 legs (Table 2.1 sum)
    legs = sum(sum(ref["legs"][lt][s][1] for s in body.SEGMENTS) for lt in body.LEG_TYPES)
    plate = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "tread_plate")
    plate_mass = model.body_mass[plate] if plate >= 0 else 0.0
    assert plate_mass == pytest.approx(body.model_params()["ground"]["mass_kg"], rel=1e-12)
    insect = model.body_mass.sum() - plate_mass
    assert insect / body.KG_PER_MG == pytest.approx(ref["trunk"][1] + 2 * legs, rel=1e-9)


def _tarsus_in_leg_frame(model, data, leg):
    mujoco.mj_kinematics(model, data)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_tarsus")
    tc = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_tc")
    rot = data.site_xmat[tc].reshape(3, 3)
    return rot.T @ (data.site_xpos[site] - data.site_xpos[tc])


@pytest.mark.parametrize("leg", ["R1", "R2", "R3", "L2"])
def test_joint_angle_conventions(model, leg):
    """alpha + protracts (tarsus anterior), beta + depresses (down), gamma + flexes (tibia toward the body)."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    jid = {j: model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_{j}")] for j in body.JOINTS}
    data.qpos[jid["alpha"]] = 0.0
    data.qpos[jid["beta"]] = 0.0
    data.qpos[jid["gamma"]] = math.radians(60)
    p0 = _tarsus_in_leg_frame(model, data, leg)
    anterior = 1.0 if leg[0] == "R" else -1.0  # left legs' y axis points posterior
    data.qpos[jid["alpha"]] = math.radians(10)
    assert _tarsus_in_leg_frame(model, data, leg)[1] * anterior > p0[1] * anterior + 1.0
    data.qpos[jid["alpha"]] = 0.0
    # alpha + moves the tarsus towards the head in world coordinates for both sides
    mujoco.mj_kinematics(model, data)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_tarsus")
    x0 = data.site_xpos[site][0]
    data.qpos[jid["alpha"]] = math.radians(10)
    mujoco.mj_kinematics(model, data)
    assert data.site_xpos[site][0] > x0 + 1.0
    data.qpos[jid["alpha"]] = 0.0
    data.qpos[jid["beta"]] = math.radians(10)
    assert _tarsus_in_leg_frame(model, data, leg)[2] < p0[2] - 1.0
    data.qpos[jid["beta"]] = 0.0
    data.qpos[jid["gamma"]] = math.radians(80)
    p = _tarsus_in_leg_frame(model, data, leg)
    assert p[0] < p0[0] - 1.0 and p[2] < p0[2]  # flexion: tarsus inward and down
    # gamma = 0 is the tibia in line with the femur: distance coxa-base to tarsus is maximal
    data.qpos[jid["gamma"]] = 0.0
    lt = body.LEG_TYPES[int(leg[1]) - 1]
    sizes = body.table_2_1()[lt]
    assert np.linalg.norm(_tarsus_in_leg_frame(model, data, leg)) == pytest.approx(
        sizes["coxa"][0] + sizes["femur"][0] + sizes["tibia"][0], rel=1e-9)


def test_unknown_model_override_is_rejected():
    with pytest.raises(KeyError, match="unknown key 'nonsense'"):
        body.model_params({"muscle": {"alpha": {"nonsense": 1}}})
    with pytest.raises(KeyError, match="cannot be set per leg"):
        body.leg_params(body.model_params({"leg_overrides": {"middle": {"gravity_mm_s2": 1.0}}}), "middle")


def test_bad_muscle_parameter_names_place():
    p = body.model_params({"muscle": {"beta": {"vmax": -1.0}}})
    with pytest.raises(ValueError, match=r"muscle\.beta\.vmax must be a positive number"):
        muscles.muscle_specs("R2", "middle", p)


def test_mujoco_actuator_torque_equals_muscle_equation(model):
    """qfrc_actuator of the R2 joints = sum of the antagonists' s*r*F with F = a Fmax (1 + k dl/l0 - v/vmax)."""
    params = body.model_params()
    specs = muscles.muscle_specs("R2", "middle", body.leg_params(params, "middle"))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    for _ in range(20):
        mujoco.mj_resetDataKeyframe(model, data, 0)
        q = {}
        for j in body.JOINTS:
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"R2_{j}")
            theta = data.qpos[model.jnt_qposadr[jid]] + rng.uniform(-0.4, 0.4)
            omega = rng.uniform(-8, 8)
            data.qpos[model.jnt_qposadr[jid]] = theta
            data.qvel[model.jnt_dofadr[jid]] = omega
            q[j] = (theta, omega, model.jnt_dofadr[jid])
        acts = rng.uniform(0, 2, size=6)
        data.ctrl[:] = 0
        for spec, a in zip(specs, acts):
            data.ctrl[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"R2_{spec.name}")] = a
        mujoco.mj_forward(model, data)
        for j in body.JOINTS:
            theta, omega, dof = q[j]
            expected = sum(s.torque(a, theta, omega) for s, a in zip(specs, acts) if s.joint == j)
            assert data.qfrc_actuator[dof] == pytest.approx(float(expected), rel=1e-9, abs=1e-9)


def test_muscle_pulls_only_and_pair_balances_at_rest():
    params = body.model_params()
    specs = {s.name: s for s in muscles.muscle_specs("R2", "middle", params)}
    pro, ret = specs["pro"], specs["ret"]
    # fast shortening beyond vmax: no (negative) force
    assert pro.force(1.0, pro.theta_rest, 2 * pro.vmax / pro.moment_arm) == 0.0
    # lengthening raises the force above isometric (linear force-velocity)
    assert ret.force(1.0, ret.theta_rest, 1.0) > ret.force(1.0, ret.theta_rest, 0.0)
    # equal activation at the rest posture: zero net torque; away from it a restoring torque
    assert pro.torque(2.0, pro.theta_rest, 0) + ret.torque(2.0, ret.theta_rest, 0) == pytest.approx(0.0, abs=1e-12)
    off = pro.theta_rest + 0.2
    assert pro.torque(2.0, off, 0) + ret.torque(2.0, off, 0) < 0


# ------------------------------------------------------------------ supporting legs on a held trunk (issue 16)
@pytest.mark.parametrize("condition", ["front_forward", "hind_forward"])
def test_static_supporting_legs_on_a_held_trunk_leave_the_stepping_leg_as_it_was(condition):
    """With the trunk held the five supporting legs are mechanically apart from the stepping leg: welded at rest
    (the default, trunk.supporting_legs_when_held: static) the run is the jointed model's, to solver rounding."""
    from insectmodel.stepping import simulate

    jointed = {"trunk": {"supporting_legs_when_held": "jointed"}}
    runs = {}
    for name, over in (("static", {}), ("jointed", jointed)):
        cfg = simulate.RunConfig(condition, duration_s=3.0, model_overrides=over)
        s = simulate.setup(cfg)
        runs[name] = (s, simulate.run(cfg))
    (s_static, r_static), (s_jointed, r_jointed) = runs["static"], runs["jointed"]
    plate = 2 if body.ground_params(s_static.params)["model"] == "tread_plate" else 0
    assert (s_static.model.nv, s_static.model.nu) == (3 + plate, 6)
    assert (s_jointed.model.nv, s_jointed.model.nu) == (18 + plate, 36)
    assert len(r_static.transitions) > 10
    assert r_static.transitions.equals(r_jointed.transitions)
    assert (r_static.table["state"] == r_jointed.table["state"]).all()
    for col in ("alpha_deg", "beta_deg", "gamma_deg", "tarsus_z_mm", "contact_force_mN"):
        np.testing.assert_allclose(r_static.table[col], r_jointed.table[col], rtol=0, atol=1e-6, err_msg=col)


def test_static_supporting_legs_stand_at_their_rest_posture_and_touch_nothing():
    from insectmodel.stepping import simulate

    s = simulate.setup(simulate.RunConfig("hind_forward", duration_s=1.0))
    jointed = simulate.setup(simulate.RunConfig("hind_forward", duration_s=1.0,
                                                model_overrides={"trunk": {"supporting_legs_when_held": "jointed"}}))
    def pose(m):
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        mujoco.mj_forward(m, d)
        return {n: (d.geom(n).xpos.copy(), d.geom(n).xmat.copy()) for n in ("L1_tibia", "R2_tibia", "L3_femur")}

    # the welded legs stand where the jointed ones start (their keyframe posture)
    welded, start = pose(s.model), pose(jointed.model)
    for n in welded:
        np.testing.assert_allclose(welded[n][0], start[n][0], atol=1e-9, err_msg=n)
        np.testing.assert_allclose(welded[n][1], start[n][1], atol=1e-12, err_msg=n)
    for side in body.SIDES:
        for lt in body.LEG_TYPES:
            leg = body.leg_name(side, lt)
            if leg == s.leg:
                continue
            for seg in body.SEGMENTS:
                g = s.model.geom(f"{leg}_{seg}")
                assert g.contype[0] == 0 and g.conaffinity[0] == 0, f"{leg}_{seg}"


def test_supporting_legs_of_a_free_trunk_stay_jointed_and_a_bad_mode_is_named():
    from insectmodel.stepping import simulate

    s = simulate.setup(simulate.RunConfig("middle_sideways", duration_s=1.0))
    assert s.model.nu == 36  # free trunk: the five supporting legs carry it
    with pytest.raises(ValueError, match="supporting_legs_when_held"):
        body.supporting_legs_static(body.model_params({"trunk": {"held": True, "supporting_legs_when_held": "glued"}}))
