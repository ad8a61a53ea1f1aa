"""Shortened stepping runs: stable periodic stepping with the thesis's normal sequences, dt halving,
determinism, noise seeds; cycle analysis and state tables on known transition lists."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import mujoco

from insectmodel.stepping import analysis, body, pipeline, simulate
from insectmodel.stepping.controller import normal_sequence

REPO = Path(__file__).resolve().parents[1]
SECTION = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["stepping"]
CRIT = SECTION["criteria"]
SHORT_S = 10.0
START_S = SECTION["criteria"]["analysis_start_s"]
# conditions that meet the issue-6 criteria with the default model (docs/stepping.md, "Status")
STEPPING_OK = ["middle_sideways", "middle_forward", "front_forward", "hind_forward"]


@pytest.fixture(scope="module")
def short_runs():
    return {c: simulate.run(pipeline.run_config(SECTION, c, duration_s=SHORT_S)) for c in STEPPING_OK}


@pytest.mark.parametrize("condition", STEPPING_OK)
def test_short_run_steps_periodically_with_the_normal_sequence(short_runs, condition):
    res = short_runs[condition]
    s = analysis.summary(res.transitions, condition, SHORT_S, start_s=START_S)
    # the full runs need >= 20 cycles in 30 s; the shortened run needs the same cycle rate
    assert s["cycles"] >= CRIT["min_cycles"] * (SHORT_S - START_S) / (SECTION["duration_s"] - START_S)
    assert s["conformity"] >= CRIT["min_conformity"]
    assert s["period_cv"] < CRIT["max_period_cv"]
    c = analysis.cycles(res.transitions, condition, start_s=START_S)
    assert all(seq == tuple(normal_sequence(condition)) for seq in c.sequences)
    # each cycle has a stance (ground contact) and a swing (no contact) part
    t = res.table
    for a, b in zip(c.starts[:-1], c.starts[1:]):
        gc = t.loc[(t.time_s >= a) & (t.time_s < b), "ground_contact"]
        assert gc.max() == 1 and gc.min() == 0


@pytest.mark.parametrize("condition", STEPPING_OK)
def test_halving_the_time_step_changes_cycles_and_period_below_2_percent(short_runs, condition):
    base = short_runs[condition]
    half = simulate.run(replace(base.config, timestep_s=base.config.timestep_s / 2))
    a = analysis.summary(base.transitions, condition, SHORT_S, start_s=START_S)
    b = analysis.summary(half.transitions, condition, SHORT_S, start_s=START_S)
    assert abs(a["period_mean_s"] - b["period_mean_s"]) / a["period_mean_s"] < CRIT["max_half_dt_change"]
    # cycle counts of a short run can differ by the one cycle cut at the end
    assert abs(a["cycles"] - b["cycles"]) <= max(1, CRIT["max_half_dt_change"] * a["cycles"])


def test_run_table_contents_and_determinism(short_runs):
    res = short_runs["middle_sideways"]
    t = res.table
    assert list(t.columns) == simulate.RECORD_COLUMNS
    assert t["time_s"].iloc[0] == 0 and np.all(np.diff(t["time_s"]) > 0)
    assert set(t["state"]) == set(normal_sequence("middle_sideways"))
    # sideways: TC held by co-activation, alpha stays within a few degrees
    assert t["alpha_deg"].max() - t["alpha_deg"].min() < 10
    again = simulate.run(replace(res.config, duration_s=2.0))
    pd.testing.assert_frame_equal(again.table, t[t.time_s <= again.table.time_s.iloc[-1]].reset_index(drop=True))


def test_noise_is_seeded_and_changes_the_run():
    cfg = pipeline.run_config(SECTION, "middle_sideways", duration_s=3.0, angle_noise_rel=0.05, seed=4)
    a, b = simulate.run(cfg), simulate.run(cfg)
    pd.testing.assert_frame_equal(a.table, b.table)
    c = simulate.run(replace(cfg, seed=5))
    assert not a.table["gamma_deg"].equals(c.table["gamma_deg"])
    assert a.table["act_lev"].max() > 0


def test_bad_run_config_is_rejected():
    with pytest.raises(ValueError, match="timestep_s must be > 0"):
        simulate.RunConfig("middle_sideways", timestep_s=0)
    with pytest.raises(ValueError, match="unknown condition"):
        pipeline.run_config(SECTION, "middle_backward")


def _tr(rows):
    return pd.DataFrame(rows, columns=["time_s", "from_state", "to_state", "signal"])


def test_cycle_analysis_on_known_transitions():
    rows, t = [], 0.0
    for period in (1.0, 1.1, 0.9, 1.0):
        rows += [(t, "FD", "EL", "gc_not_ar"), (t + 0.3, "EL", "ED", "ft_pos_ext"), (t + 0.5, "ED", "FD", "gc_ar")]
        t += period
    rows += [(t, "FD", "EL", "gc_not_ar"), (t + 0.1, "EL", "FL", "gc_ar"), (t + 0.2, "FL", "EL", "not_gc"),
             (t + 1.2, "EL", "ED", "ft_pos_ext")]
    c = analysis.cycles(_tr(rows), "middle_sideways")
    np.testing.assert_allclose(c.periods, [1.0, 1.1, 0.9, 1.0, 0.2])
    assert list(c.conforming) == [True, True, True, True, False]
    s = analysis.summary(_tr(rows), "middle_sideways", 10.0)
    assert s["cycles"] == 5 and s["conforming_cycles"] == 4
    assert s["period_cv"] == pytest.approx(np.std([1.0, 1.1, 0.9, 1.0, 0.2], ddof=1) / 0.84)
    assert not analysis.meets_criteria(s, 5, 0.1, 1.0)
    tab = analysis.state_sequence_table(_tr(rows), "middle_sideways")
    el = tab[(tab.from_state == "EL") & (tab.signal == "ft_pos_ext")].iloc[0]
    assert el["count"] == 5 and el["to_state"] == "ED" and el["from_number"] == 1 and el["to_number"] == 2
    assert bool(el["normal_loop_step"]) and el["table_2_4_printed"] == "ED"
    fl = tab[tab.from_state == "FL"].iloc[0]
    assert fl["from_number"] == 0 and fl["to_state"] == "EL" and not fl["normal_loop_step"]


def test_stance_fraction_on_known_transitions():
    # forward leg: stance = the retraction states (GC on to GC off); 0.4 s of each 1 s cycle
    rows, t = [], 0.0
    for _ in range(4):
        rows += [(t + 0.1, "PLE", "PDE", "ft_pos_ext"), (t + 0.5, "PDE", "RDF", "gc_ar"),
                 (t + 0.7, "RDF", "RDE", "gc_not_ar"), (t + 0.8, "RDE", "RLE", "pep"), (t + 0.9, "RLE", "PLE", "not_gc")]
        t += 1.0
    assert analysis.stance_fraction(_tr(rows), "middle_forward", 4.0) == pytest.approx(0.4)
    assert analysis.stance_fraction(_tr(rows), "middle_forward", 4.0, start_s=0.6) == pytest.approx((0.3 + 3 * 0.4) / 3.4)
    assert analysis.summary(_tr(rows), "middle_forward", 4.0)["stance_fraction"] == pytest.approx(0.4)
    # sideways: stance = FD
    side = [(0.2, "EL", "ED", "ft_pos_ext"), (0.3, "ED", "FD", "gc_ar"), (0.8, "FD", "EL", "gc_not_ar")]
    assert analysis.stance_fraction(_tr(side), "middle_sideways", 1.0) == pytest.approx(0.5)
    assert analysis.stance_states("hind_forward") == {"RDF", "RLF", "RLE", "RDE"}
    with pytest.raises(ValueError, match="must exceed start_s"):
        analysis.stance_fraction(_tr(side), "middle_sideways", 1.0, start_s=1.0)


@pytest.mark.parametrize("condition", STEPPING_OK)
def test_stance_fraction_from_states_is_the_ground_contact_fraction(short_runs, condition):
    """stepping_summary's stance fraction (from the controller's states) against the run's own ground contact:
    equal for the forward legs (retraction is switched by GC), the sideways leg's lift-off after FD -> EL
    (~7 ms of each ~650 ms cycle, docs/stepping.md) aside."""
    res = short_runs[condition]
    t = res.table[res.table.time_s >= START_S]
    gc = float(t.ground_contact.mean())
    st = analysis.stance_fraction(res.transitions, condition, SHORT_S, START_S)
    tol = 0.02 if condition == "middle_sideways" else 0.005
    assert abs(st - gc) < tol
    assert 0.1 < st < 0.6


def test_pipeline_writes_summary_and_table_2_1(tmp_path, short_runs):
    paths, half = [], []
    for c in STEPPING_OK:
        p = tmp_path / f"{c}.tsv"
        pipeline.write_tsv(short_runs[c].transitions, p)
        paths.append(p)
        half.append(p)
    section = dict(SECTION, duration_s=SHORT_S)
    out = tmp_path / "summary.tsv"
    # dt/4 column: the sideways run's transitions stand in for every condition's dt/4 run (no cycle of
    # the other conditions' loops in them, so only the sideways row is within the limit)
    quarter = [paths[0]] * len(paths)
    pipeline.summary(section, STEPPING_OK, paths, half, out, quarter_dt_transitions=quarter)
    s = pd.read_csv(out, sep="\t")
    assert list(s.condition) == STEPPING_OK and (s.half_dt_period_rel_change == 0).all()
    assert s.meets_timestep_criterion.all()
    assert s.quarter_dt_within_limit.tolist() == [True] + [False] * (len(paths) - 1)
    assert s.quarter_dt_cycles.tolist() == [s.cycles[0]] + [0] * (len(paths) - 1)
    first = out.read_bytes()
    pipeline.summary(section, STEPPING_OK, paths, half, out, quarter_dt_transitions=quarter)
    assert out.read_bytes() == first  # byte-identical
    with pytest.raises(ValueError, match="dt/4 transition tables"):
        pipeline.summary(section, STEPPING_OK, paths, half, out, quarter_dt_transitions=quarter[:1])
    pipeline.table_2_1(SECTION, tmp_path / "t21.tsv")
    t21 = pd.read_csv(tmp_path / "t21.tsv", sep="\t")
    assert (t21.length_rel_error.abs() < 1e-9).all() and (t21.mass_rel_error.abs() < 1e-9).all()
    with pytest.raises(FileNotFoundError, match="does not exist"):
        pipeline.read_tsv(tmp_path / "missing.tsv")


def test_sliding_mode_alternation_is_one_macro_state_but_not_strict():
    # stance RDF, then RDF/RDE alternate every 1 ms at the AR angle, PEP during RDE, lift-off
    rows = [(0.0, "RLE", "PLE", "not_gc"), (0.3, "PLE", "PDE", "ft_pos_ext"), (0.4, "PDE", "RDF", "gc_ar")]
    t = 0.6
    for k in range(6):
        rows.append((t, "RDF" if k % 2 == 0 else "RDE", "RDE" if k % 2 == 0 else "RDF", "gc_not_ar" if k % 2 == 0 else "gc_ar"))
        t += 0.001
    rows += [(t, "RDF", "RDE", "gc_not_ar"), (t + 0.001, "RDE", "RLE", "pep"), (t + 0.03, "RLE", "PLE", "not_gc"),
             (t + 0.33, "PLE", "PDE", "ft_pos_ext")]
    tr = _tr(rows)
    assert [v[0] for v in analysis.macro_visits(tr)] == ["PLE", "PDE", "RDF", "RDE", "RLE", "PLE", "PDE"]
    assert analysis.cycles(tr, "middle_forward").conforming.tolist() == [True]
    assert analysis.cycles(tr, "middle_forward", strict=True).conforming.tolist() == [False]
    # a long visit is never merged: the dashed pathway RDF -> RLF stays non-conforming
    rows2 = rows[:3] + [(0.6, "RDF", "RLF", "pep"), (0.65, "RLF", "PLE", "not_gc"), (0.95, "PLE", "PDE", "ft_pos_ext")]
    assert analysis.cycles(_tr(rows2), "middle_forward").conforming.tolist() == [False]


def test_control_interval_must_be_a_multiple_of_the_time_step():
    with pytest.raises(ValueError, match="whole multiple"):
        simulate.RunConfig("middle_sideways", timestep_s=3e-4, control_interval_s=5e-4)
    simulate.RunConfig("middle_sideways", timestep_s=2.5e-4, control_interval_s=5e-4)  # ok: 2 steps per update


def test_fco_velocity_lowpass_gain_is_the_exact_first_order_step_response():
    k = simulate.lowpass_gain(5e-4, 0.05)
    y = 0.0
    for _ in range(100):  # 50 ms = one time constant
        y += k * (1.0 - y)
    assert y == pytest.approx(1.0 - np.exp(-1.0), rel=1e-12)
    assert simulate.lowpass_gain(5e-4, 0.0) == 1.0  # tau 0: the joint velocity itself
    with pytest.raises(ValueError, match="fco_velocity_tau_s must be >= 0"):
        simulate.lowpass_gain(5e-4, -0.01)


@pytest.mark.parametrize("divisor", [1, 2])
def test_front_leg_steps_without_a_sensor_filter_and_ends_every_stance_at_pep(divisor):
    """Issue 14: the front leg's default (stepping_model.yaml condition_overrides.front_forward) reads the
    instantaneous FT velocity, takes the Table 2.10 loop at dt and dt/2, and every stance ends by PEP (section
    2.4.4); its RDE phase is a sliding mode on v_AR (RDF <-> RDE within a few ms), so the raw sequence is not the
    normal one."""
    p = body.model_params(SECTION.get("model") or {}, "front_forward")
    assert p["fco_velocity_tau_s"] == 0 and p["ground"]["model"] == "slippery" and p["ground_contact_signal"] == "collision"
    cfg = pipeline.run_config(SECTION, "front_forward", duration_s=4.0, timestep_s=SECTION["timestep_s"] / divisor)
    tr = simulate.run(cfg).transitions
    s = analysis.summary(tr, "front_forward", 4.0, start_s=START_S)
    assert s["cycles"] >= 4 and s["conformity"] == 1.0 and s["strict_conformity"] == 0.0
    late = tr[tr.time_s >= START_S]
    ends = late[late.from_state.str.startswith("RD") & late.to_state.str.startswith("RL")]
    assert len(ends) >= s["cycles"] and set(ends.signal) == {"pep"}
    chatter = ((late.from_state == "RDF") & (late.to_state == "RDE")).sum()
    assert chatter > 10 * s["cycles"]  # the sliding mode: many RDF -> RDE entries per stance


def test_the_issue_6_front_leg_without_its_lowpass_loses_the_loop_at_half_dt():
    # the previous default (stance_probe.ISSUE6) needed its 50 ms fCO low-pass: without it the stance ends
    # RDF -> RLF (dashed path of Table 2.10) at dt/2 (docs/stepping.md, "Front leg")
    from insectmodel.stepping import stance_probe

    model = body._merge(stance_probe.ISSUE6, {"fco_velocity_tau_s": 0.0}, "model.leg_overrides")
    cfg = pipeline.run_config(dict(SECTION, model=model), "front_forward", duration_s=3.0,
                              timestep_s=SECTION["timestep_s"] / 2)
    s = analysis.summary(simulate.run(cfg).transitions, "front_forward", 3.0, start_s=START_S)
    assert s["cycles"] >= 4 and s["conformity"] == 0.0


def test_middle_legs_step_on_the_loaded_tread_plate_without_a_sensor_filter(short_runs):
    """Issue 14: the middle legs' stance moves a passive tread-plate (inertia + friction), the FT velocity
    is the joint's own (no fCO low-pass), and the forward middle leg's RDE ends at PEP (Table 2.8)."""
    for c in ("middle_sideways", "middle_forward"):
        p = body.model_params(SECTION.get("model") or {}, c)
        assert p["ground"]["model"] == "tread_plate" and p["fco_velocity_tau_s"] == 0
        assert p["ground_contact_signal"] == "collision"
        tr = short_runs[c].transitions
        s = analysis.summary(tr, c, SHORT_S, start_s=START_S)
        assert s["strict_conformity"] == 1.0
    tr = short_runs["middle_forward"].transitions
    late = tr[tr.time_s >= START_S]
    ends = late[(late.from_state == "RDE") & (late.to_state == "RLE")]
    assert len(ends) >= 5 and set(ends.signal) == {"pep"}
    # the plate is moved by the stance: it travels towards the body (leg frame -x = world +y for R2)
    cfg = pipeline.run_config(SECTION, "middle_sideways", duration_s=2.0)
    st = simulate.setup(cfg)
    simulate.run(cfg, s=st)
    jy = mujoco.mj_name2id(st.model, mujoco.mjtObj.mjOBJ_JOINT, "tread_y")
    assert st.data.qpos[st.model.jnt_qposadr[jy]] > 2.0  # mm over two steps


def test_bad_ground_model_is_rejected():
    with pytest.raises(ValueError, match="ground.model"):
        body.build_mjcf(params=body.model_params({"ground": {"model": "ice"}}))
    with pytest.raises(ValueError, match="ground.mass_kg"):
        body.build_mjcf(params=body.model_params({"ground": {"mass_kg": 0.0}}))


def test_hind_leg_steps_on_the_tread_plate_within_its_joint_ranges(short_runs):
    """Issue 14: the hind leg (tread-plate, trunk on the holder) takes the normal loop of Table 2.12
    with every stance ended by PEP, reaches no joint limit, keeps the tarsus below the hip throughout
    stance and keeps the tarsal distance within a few mm in stance (section 2.4.4, Fig 2.5)."""
    c = "hind_forward"
    p = body.model_params(SECTION.get("model") or {}, c)
    assert p["ground"]["model"] == "tread_plate" and p["trunk"]["held"] is True
    res = short_runs[c]
    s = analysis.summary(res.transitions, c, SHORT_S, start_s=START_S)
    assert s["strict_conformity"] == 1.0
    late = res.transitions[res.transitions.time_s >= START_S]
    ends = late[late.from_state == "RDE"]
    assert len(ends) >= 5 and set(ends.signal) == {"pep"}
    t = res.table[res.table.time_s >= START_S]
    lo, hi = p["joint_range"]["beta"], p["joint_range"]["gamma"]
    margin = 5.0  # degrees from either limit
    assert t.beta_deg.min() > lo[0] + margin and t.beta_deg.max() < lo[1] - margin
    assert t.gamma_deg.min() > hi[0] + margin and t.gamma_deg.max() < hi[1] - margin
    stance = t[t.state.str.startswith("R")]
    assert stance.tarsus_z_mm.max() < -5.0  # mm below the TC joint
    assert stance.tarsus_x_mm.max() - stance.tarsus_x_mm.min() < 4.0
    assert 0.1 < len(stance) / len(t) < 0.5


def test_held_trunk_stands_where_the_free_body_settles_and_does_not_move():
    cfg = pipeline.run_config(SECTION, "hind_forward", duration_s=1.0)
    st = simulate.setup(cfg)
    pose = st.params["trunk"]["held_pose"]
    assert 8.0 < pose[2] < body.rest_height(st.params)  # settled on the held legs, below the touching height
    assert all(st.model.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE for j in range(st.model.njnt))
    res = simulate.run(cfg, s=st)
    assert res.table.trunk_z_mm.max() - res.table.trunk_z_mm.min() < 1e-9
    free = body.model_params({"trunk": {"held": False}}, "hind_forward")
    assert body.trunk_held_pose(free) is None
    with pytest.raises(ValueError, match="trunk.held must be true or false"):
        body.trunk_held_pose({"trunk": {"held": "yes"}})
    with pytest.raises(ValueError, match="held_pose must be 7 finite numbers"):
        body.trunk_held_pose({"trunk": {"held": True, "held_pose": [0, 0, 1]}})
