"""Mechanical stick-insect model (section 2.2.2, Table 2.1) built as MJCF in code.

Units: mm, kg, s, so that force is mN and torque mN*mm (1 kg*mm/s^2 = 1 mN).  Angles in the
model are radians; everything this package reports is in degrees.

Layout (body frame): x anterior, y left, z up.  The trunk (head + thorax + abdomen) is one capsule
whose cylinder is Table 2.1's 73.2 mm long.  Each leg is coxa, femur, tibia, capsules whose
cylinder lengths (joint to joint) are the Table 2.1 lengths and whose masses are the Table 2.1
masses.  Every leg has its own frame ``<leg>_base`` at the thorax-coxa joint: x distal (lateral),
y anterior for right legs (posterior for left legs), z up.  Joints (docs/errata.md, "angle
conventions"):

* ``<leg>_alpha`` thorax-coxa about the vertical axis, + = protraction,
* ``<leg>_beta`` coxa-trochanter about the horizontal axis normal to the leg plane, + = depression,
* ``<leg>_gamma`` femur-tibia, parallel to beta, + = flexion (0 = tibia in line with femur).

Each joint is driven by an antagonist pair of muscles (see :mod:`insectmodel.stepping.muscles`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np

from insectmodel import reference
from insectmodel.stepping import muscles
from insectmodel.stepping.model_params import _default_model_params, _merge, model_params  # noqa: F401

LEG_TYPES = ("front", "middle", "hind")
SIDES = ("L", "R")
SEGMENTS = ("coxa", "femur", "tibia")
JOINTS = ("alpha", "beta", "gamma")
KG_PER_MG = 1e-6


def leg_name(side: str, leg_type: str) -> str:
    return f"{side}{LEG_TYPES.index(leg_type) + 1}"


PER_LEG_KEYS = ("muscle", "fmax_scale", "passive", "armature_kg_mm2")


def leg_params(params: dict, leg_type: str) -> dict:
    """Model parameters of one leg type: the global ones with ``leg_overrides[leg_type]`` merged in."""
    over = (params.get("leg_overrides") or {}).get(leg_type) or {}
    bad = sorted(set(over) - set(PER_LEG_KEYS))
    if bad:
        raise KeyError(f"stepping model leg_overrides.{leg_type}: keys {bad} cannot be set per leg; allowed: {PER_LEG_KEYS}")
    return _merge(params, over, f"leg_overrides[{leg_type}]")


GROUND_MODELS = ("slippery", "tread_plate")


def ground_params(params: dict) -> dict:
    """The ``ground`` section of the model parameters, checked (docs/stepping.md, "Ground")."""
    g = params.get("ground") or {"model": "slippery"}
    if g.get("model") not in GROUND_MODELS:
        raise ValueError(f"stepping model ground.model must be one of {GROUND_MODELS}, got {g.get('model')!r}")
    if g["model"] == "tread_plate":
        for key in ("mass_kg", "damping_mN_s_mm", "friction", "half_size_mm", "thickness_mm"):
            v = g.get(key)
            if not (isinstance(v, (int, float)) and v >= 0 and (key != "mass_kg" or v > 0)):
                raise ValueError(f"stepping model ground.{key} must be a number >= 0 (mass > 0), got {v!r}")
    return g


def table_2_1() -> dict[str, dict[str, tuple[float, float]]]:
    """Table 2.1 as {leg_type: {segment: (length_mm, mass_mg)}} plus 'trunk'."""
    t = reference.item("table_2_1")
    out = {lt: {s: tuple(map(float, t["legs"][lt][s])) for s in SEGMENTS} for lt in LEG_TYPES}
    out["trunk"] = tuple(map(float, t["trunk"]))
    return out


@dataclass(frozen=True)
class BodySpec:
    """What :func:`build_mjcf` needs to know about the run: the stepping leg and its friction."""

    stepping_leg: str = "R2"  # the one frictionless, controller-driven leg
    with_muscles: bool = True  # False builds the bare capsule model (benchmark reference)


def _fmt(*v: float) -> str:
    return " ".join(f"{x:.9g}" for x in v)


def _axis_angle_quat(axis, angle_rad) -> tuple[float, float, float, float]:
    ax = np.asarray(axis, float) / np.linalg.norm(axis)
    s = math.sin(angle_rad / 2)
    return (math.cos(angle_rad / 2), *(ax * s))


def rest_height(params: dict) -> float:
    """Trunk-centre height above ground at which the held legs' tarsi touch the floor (mm)."""
    sizes = table_2_1()
    zs = []
    for lt in LEG_TYPES:
        _, b, g = (math.radians(x) for x in params["rest_posture"][lt])
        lf = sizes[lt]["femur"][0]
        lt_ = sizes[lt]["tibia"][0]
        z = -lf * math.sin(b) - lt_ * math.sin(b + g)
        zs.append(z)
    return -min(zs) + params["segment_radius"]["tibia"]


def trunk_held_pose(params: dict) -> list[float] | None:
    """The holder's trunk pose [x, y, z, qw, qx, qy, qz] (mm), or None for a free trunk.

    ``trunk.held: true`` fixes the trunk (the animal on a holder above a tread-band, docs/stepping.md
    "Holder"); ``trunk.held_pose`` is the pose, which :func:`insectmodel.stepping.simulate.setup` measures
    by letting the free body settle on its six held legs.  Without it the rest height is used.
    """
    t = params.get("trunk") or {}
    held = t.get("held", False)
    if not isinstance(held, bool):
        raise ValueError(f"stepping model trunk.held must be true or false, got {held!r}")
    if not held:
        return None
    pose = t.get("held_pose")
    if pose is None:
        return [0.0, 0.0, rest_height(params), 1.0, 0.0, 0.0, 0.0]
    pose = [float(x) for x in pose]
    if len(pose) != 7 or not all(math.isfinite(x) for x in pose):
        raise ValueError(f"stepping model trunk.held_pose must be 7 finite numbers [x, y, z, qw, qx, qy, qz], got {pose!r}")
    return pose


def supporting_legs_static(params: dict) -> bool:
    """Whether the five supporting legs are welded at their rest posture (``trunk.supporting_legs_when_held:
    static``, only with ``trunk.held``): on a held trunk they are mechanically apart from the stepping leg
    (the trunk does not move, and they touch neither its ground nor it), so they are drawn, not simulated."""
    t = params.get("trunk") or {}
    mode = t.get("supporting_legs_when_held", "jointed")
    if mode not in ("jointed", "static"):
        raise ValueError(f"stepping model trunk.supporting_legs_when_held must be jointed or static, got {mode!r}")
    return mode == "static" and trunk_held_pose(params) is not None


def build_mjcf(spec: BodySpec = BodySpec(), params: dict | None = None, timestep: float = 5e-4) -> str:
    """Return the MJCF text of the six-legged model."""
    p = params or model_params()
    sizes = table_2_1()
    trunk_len, trunk_mass = sizes["trunk"]
    r_trunk = p["trunk"]["radius"]

    root = ET.Element("mujoco", model="stick_insect")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root,
        "option",
        timestep=_fmt(timestep),
        gravity=_fmt(0, 0, -p["gravity_mm_s2"]),
        integrator=p.get("integrator", "implicitfast"),
        cone="pyramidal",
    )
    ET.SubElement(root, "size", memory="4M")
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="640", offheight="480")
    ET.SubElement(visual, "quality", shadowsize="0", offsamples="0")
    ET.SubElement(visual, "map", znear="0.01", zfar="50")
    ET.SubElement(visual, "scale", contactwidth="0.3", contactheight="0.1", framelength="3", framewidth="0.2")
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "texture", name="grid", type="2d", builtin="checker", width="256", height="256",
                  rgb1=".85 .85 .8", rgb2=".7 .7 .65")
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="20 20")
    default = ET.SubElement(root, "default")
    # Only geoms of class "touch" (trunk, tibiae) collide, and only with the floor.
    ET.SubElement(default, "geom", contype="0", conaffinity="0", rgba=".45 .35 .2 1")
    solref = _fmt(*p["contact"]["solref"])
    solimp = _fmt(*p["contact"]["solimp"])

    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 200", dir="0 0 -1", diffuse=".8 .8 .8", castshadow="false")
    ET.SubElement(
        world, "geom", name="floor", type="plane", size="200 200 1", material="grid",
        contype="1", conaffinity="1", condim="1", friction=_fmt(p["contact"]["friction"], 0.005, 0.0001),
        solref=solref, solimp=solimp,
    )
    ground = ground_params(p)
    plate = ground["model"] == "tread_plate"
    step_type = LEG_TYPES[int(spec.stepping_leg[1]) - 1]
    if plate:
        # Passive tread-plate under the stepping leg (section 2.2.2: "comparable to ... experiments
        # performed with a tread-band"): a horizontal plate on two slide joints (body x, y) with the
        # belt's inertia (mass) and bearing friction (viscous damping).  The stepping tarsus grips it
        # (Coulomb friction, condim 3) and collides with nothing else (collision bit 2); the floor
        # and the supporting legs use bit 1.  The plate's top is the floor level z = 0.
        half = float(ground["half_size_mm"])
        thick = float(ground["thickness_mm"])
        pb = ET.SubElement(world, "body", name="tread_plate", pos=_fmt(p["leg_insertion_x"][step_type], 0, -thick))
        for ax, axis in (("x", "1 0 0"), ("y", "0 1 0")):
            if ax not in ground.get("slide_axes", ["x", "y"]):
                continue
            ET.SubElement(pb, "joint", name=f"tread_{ax}", type="slide", axis=axis,
                          damping=_fmt(ground["damping_mN_s_mm"]), armature="0")
        ET.SubElement(
            pb, "geom", name="tread_plate", type="box", size=_fmt(half, half, thick),
            mass=_fmt(ground["mass_kg"]), contype="2", conaffinity="2", condim="3",
            friction=_fmt(ground["friction"], 0.005, 0.0001), solref=solref, solimp=solimp, rgba=".6 .6 .75 1",
        )
    z0 = rest_height(p)
    held = trunk_held_pose(p)
    if held is None:
        trunk = ET.SubElement(world, "body", name="trunk", pos=_fmt(0, 0, z0))
        ET.SubElement(trunk, "freejoint", name="root")
    else:
        # trunk held by a holder (docs/stepping.md, "Holder"): no free joint, fixed at the pose it
        # took standing on its six held legs
        trunk = ET.SubElement(world, "body", name="trunk", pos=_fmt(*held[:3]), quat=_fmt(*held[3:]))
    half = trunk_len / 2
    ET.SubElement(
        trunk, "geom", name="trunk", type="capsule", fromto=_fmt(half, 0, 0, -half, 0, 0), size=_fmt(r_trunk),
        mass=_fmt(trunk_mass * KG_PER_MG), contype="1", conaffinity="1", condim="3", rgba=".35 .45 .2 1",
        solref=solref, solimp=solimp,
    )
    ET.SubElement(trunk, "site", name="trunk_site", pos="0 0 0", size="0.2")
    # cameras (fixed offset from the trunk): "leg" looks at the stepping leg from the right front
    step_x = p["leg_insertion_x"][LEG_TYPES[int(spec.stepping_leg[1]) - 1]]
    target = np.array([step_x, -12.0, -4.0])
    for cam_name, pos in (("leg", target + np.array([22.0, -38.0, 18.0])), ("side", np.array([0.0, -110.0, 30.0]))):
        look = (target if cam_name == "leg" else np.array([0.0, 0.0, -3.0])) - pos
        f = look / np.linalg.norm(look)
        right = np.cross(f, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, f)
        ET.SubElement(trunk, "camera", name=cam_name, mode="trackcom", pos=_fmt(*pos), xyaxes=_fmt(*right, *up), fovy="45")

    static_support = supporting_legs_static(p)
    per_leg = {lt: leg_params(p, lt) for lt in LEG_TYPES}  # merged once per leg type, not per leg

    def simulated(name: str) -> bool:  # jointed, with muscles and a keyframe posture
        return not static_support or name == spec.stepping_leg

    for side in SIDES:
        for lt in LEG_TYPES:
            name = leg_name(side, lt)
            pl = per_leg[lt]
            stepping = name == spec.stepping_leg
            static = not simulated(name)  # welded at its rest posture, drawn only
            ysign = 1.0 if side == "L" else -1.0
            # leg frame: x lateral (distal); right legs y anterior, z up; left legs y posterior.
            quat = _axis_angle_quat((0, 0, 1), ysign * math.pi / 2)
            base = ET.SubElement(
                trunk, "body", name=f"{name}_base", pos=_fmt(p["leg_insertion_x"][lt], ysign * r_trunk, 0),
                quat=_fmt(*quat),
            )
            ET.SubElement(base, "site", name=f"{name}_tc", pos="0 0 0", size="0.15")
            rest = [math.radians(x) for x in p["rest_posture"][lt]]
            rng = {j: [math.radians(x) for x in p["joint_range"][j]] for j in JOINTS}
            # alpha axis: +z (right legs) / -z (left legs, whose y is posterior): + = protraction
            axes = {"alpha": (0, 0, 1 if side == "R" else -1), "beta": (0, 1, 0), "gamma": (0, 1, 0)}
            parent, offset = base, 0.0
            for seg, joint in zip(SEGMENTS, JOINTS):
                length, mass = sizes[lt][seg]
                # each segment body starts at the distal end of its parent segment
                if static:  # the hinge's rotation at the rest angle, as the jointed leg has it at its keyframe
                    body = ET.SubElement(parent, "body", name=f"{name}_{seg}", pos=_fmt(offset, 0, 0),
                                         quat=_fmt(*_axis_angle_quat(axes[joint], rest[JOINTS.index(joint)])))
                else:
                    body = ET.SubElement(parent, "body", name=f"{name}_{seg}", pos=_fmt(offset, 0, 0))
                    k_p = pl["passive"][joint]["stiffness_mN_mm_rad"]
                    b_p = pl["passive"][joint]["damping_mN_mm_s_rad"]
                    ET.SubElement(
                        body, "joint", name=f"{name}_{joint}", type="hinge", axis=_fmt(*axes[joint]),
                        range=_fmt(*rng[joint]), stiffness=_fmt(k_p), springref=_fmt(rest[JOINTS.index(joint)]),
                        damping=_fmt(b_p), limited="true", armature=_fmt(pl["armature_kg_mm2"][joint]),
                    )
                gattr = dict(
                    name=f"{name}_{seg}", type="capsule", fromto=_fmt(0, 0, 0, length, 0, 0),
                    size=_fmt(p["segment_radius"][seg]), mass=_fmt(mass * KG_PER_MG),
                )
                if stepping:
                    gattr["rgba"] = ".75 .25 .15 1"
                if seg == "tibia" and not static:  # a static leg's segments are drawn only (no contacts)
                    if stepping and plate:  # grips the tread-plate, touches nothing else
                        gattr.update(contype="2", conaffinity="2", condim="3",
                                     friction=_fmt(ground["friction"], 0.005, 0.0001), solref=solref, solimp=solimp)
                    else:
                        gattr.update(contype="1", conaffinity="1", condim="1" if stepping else "3",
                                     friction=_fmt(0.0 if stepping else p["contact"]["friction"], 0.005, 0.0001),
                                     solref=solref, solimp=solimp)
                    ET.SubElement(body, "site", name=f"{name}_tarsus", pos=_fmt(length, 0, 0),
                                  size=_fmt(p["touch_site_radius"]), rgba="0 0 1 0.3")
                ET.SubElement(body, "geom", **gattr)
                parent, offset = body, length
    # qpos of the rest posture via keyframe
    if spec.with_muscles:
        act = ET.SubElement(root, "actuator")
        for side in SIDES:
            for lt in LEG_TYPES:
                if not simulated(leg_name(side, lt)):
                    continue
                for m in muscles.muscle_specs(leg_name(side, lt), lt, per_leg[lt]):
                    ET.SubElement(act, "general", **m.mjcf_attributes())
    sens = ET.SubElement(root, "sensor")
    leg = spec.stepping_leg
    for j in JOINTS:
        ET.SubElement(sens, "jointpos", name=f"{j}", joint=f"{leg}_{j}")
    for j in JOINTS:
        ET.SubElement(sens, "jointvel", name=f"{j}_vel", joint=f"{leg}_{j}")
    ET.SubElement(sens, "touch", name="touch", site=f"{leg}_tarsus")
    ET.SubElement(sens, "framepos", name="tarsus", objtype="site", objname=f"{leg}_tarsus",
                  reftype="site", refname=f"{leg}_tc")
    ET.SubElement(sens, "framepos", name="trunk_pos", objtype="site", objname="trunk_site")
    # collision detection of the stepping tarsus (section 2.4: "Whether the leg has ground contact or
    # not can be decided by performing a collision detection"): number of contacts, deepest distance
    ET.SubElement(sens, "contact", name="collision", geom1=f"{leg}_tibia", data="found dist", reduce="mindist")

    key_q = [0.0] * len(ground.get("slide_axes", ["x", "y"])) if plate else []  # tread-plate slides first (world body defined before the trunk)
    if held is None:
        key_q += [0.0, 0.0, z0, 1.0, 0.0, 0.0, 0.0]
    for side in SIDES:
        for lt in LEG_TYPES:
            if not simulated(leg_name(side, lt)):
                continue
            key_q += [math.radians(x) for x in p["rest_posture"][lt]]
    keyframe = ET.SubElement(root, "keyframe")
    ET.SubElement(keyframe, "key", name="rest", qpos=_fmt(*key_q))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def build_model(spec: BodySpec = BodySpec(), params: dict | None = None, timestep: float = 5e-4) -> mujoco.MjModel:
    """Compile the MJCF of :func:`build_mjcf` into an ``MjModel``."""
    return mujoco.MjModel.from_xml_string(build_mjcf(spec, params, timestep))


def regenerate_table_2_1(model: mujoco.MjModel) -> "pd.DataFrame":  # noqa: F821
    """Table 2.1 read back from the compiled model: lengths from geom sizes, masses from body_mass.

    Length is the capsule's cylinder length (2 x half-length = joint-to-joint distance); masses
    are those of the segment bodies in mg.  The printed values are joined for comparison.
    """
    import pandas as pd

    printed = table_2_1()
    rows = []
    for lt in LEG_TYPES:
        for seg in SEGMENTS:
            for side in SIDES:
                name = f"{leg_name(side, lt)}_{seg}"
                gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
                bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
                rows.append(dict(leg=lt, segment=seg, side=side, length_mm=2 * model.geom_size[gid, 1],
                                 mass_mg=model.body_mass[bid] / KG_PER_MG,
                                 printed_length_mm=printed[lt][seg][0], printed_mass_mg=printed[lt][seg][1]))
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "trunk")
    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
    rows.append(dict(leg="head_thorax_abdomen", segment="trunk", side="-", length_mm=2 * model.geom_size[gid, 1],
                     mass_mg=model.body_mass[bid] / KG_PER_MG, printed_length_mm=printed["trunk"][0],
                     printed_mass_mg=printed["trunk"][1]))
    df = pd.DataFrame(rows)
    # both sides must agree; report one row per segment with the side count
    g = df.groupby(["leg", "segment"], sort=False)
    out = g.agg(length_mm=("length_mm", "mean"), length_spread_mm=("length_mm", lambda x: x.max() - x.min()),
                mass_mg=("mass_mg", "mean"), mass_spread_mg=("mass_mg", lambda x: x.max() - x.min()),
                n_sides=("side", "count"), printed_length_mm=("printed_length_mm", "first"),
                printed_mass_mg=("printed_mass_mg", "first")).reset_index()
    out["length_rel_error"] = (out["length_mm"] - out["printed_length_mm"]) / out["printed_length_mm"]
    out["mass_rel_error"] = (out["mass_mg"] - out["printed_mass_mg"]) / out["printed_mass_mg"]
    return out
