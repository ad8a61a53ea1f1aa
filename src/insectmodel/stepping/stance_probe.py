"""Where stances end, in numbers (issue 14): the front leg against Table 2.9 (section 2.4.4; docs/errata.md
"Table 2.9, front leg: AR above FT pos flex"), and the sideways leg's threshold crossings under angle noise
(section 2.4.3.1; docs/stepping.md, "Sideways leg at 5 % angle noise").

Section 2.4.4 has the front stance go RDF -> RDE by "advanced flexion" (the second part of the active
reaction) and end RDE -> RLE by PEP (Table 2.10, numbers 3-5).  Table 2.9 prints AR 95 deg above FT pos
flex 94.5 deg.  :func:`threshold_ordering` drives the controller itself (Tables 2.4 c and 2.9, nothing
simulated) over a grid of FT angles and velocities and reports which signal combinations give RDE from
RDF and keep it; :func:`probe` runs front-leg model variants and reports how their stances end.

:func:`sideways_noise_shift` measures the true FT angle at which the sideways leg's stance (FD -> EL, not-AR
at gamma > AR) and swing (EL -> ED, FT pos ext) end under sensed-angle noise.

``python -m insectmodel.stepping.stance_probe`` prints the numbers the errata section and docs/stepping.md quote.
"""

from __future__ import annotations

import numpy as np

from insectmodel.stepping import analysis, body, simulate
from insectmodel.stepping.controller import StepController

CONDITION = "front_forward"

# The issue-6 front leg these variants were measured on (the default until issue 14's random search moved the
# front leg to its own working point, stepping_model.yaml condition_overrides.front_forward): frictionless ground,
# force GC, 20 ms contacts, the 50 ms fCO low-pass, the free trunk, v_AR 300 deg/s and the front muscles of
# leg_overrides.front.  Pinned here so that the probe's numbers stay those of that model.
ISSUE6 = {
    "ground": {"model": "slippery"},
    "ground_contact_signal": "force",
    "contact": {"solref": [0.02, 1.0]},
    "fco_velocity_tau_s": 0.05,
    "trunk": {"held": False},
    "ar_flexion_velocity_deg_s": 300.0,
    "leg_overrides": {"front": {
        "fmax_scale": {"flx": 0.5, "ext": 1.0, "dep": 0.85, "lev": 1.0, "pro": 1.0, "ret": 1.0},
        "muscle": {"alpha": {"fmax": 450.0, "vmax": 4.0, "k_l": 4.0}, "gamma": {"vmax": 4.0, "k_l": 4.0}},
        "passive": {"alpha": {"stiffness_mN_mm_rad": 30.0}},
        "armature_kg_mm2": {"gamma": 0.4},
    }},
}

# The front leg on the loaded tread-plate of the middle and hind legs (collision GC, 5 ms contacts, no
# fCO low-pass), trunk on the holder, depressor 3x the issue-6 value (the previous session's finding:
# this removes the touch-down chatter), then one change at a time.  Model overrides on top of
# stepping_model.yaml (they replace the yaml's front_forward condition overrides).
_PLATE_ONLY = {
    "ground": {"model": "tread_plate"},
    "ground_contact_signal": "collision",
    "contact": {"solref": [0.005, 1.0]},
    "fco_velocity_tau_s": 0.0,
    "trunk": {"held": True},
}
_PLATE = body._merge(ISSUE6, _PLATE_ONLY, "model.leg_overrides")  # on the issue-6 front leg


def _front(**scale) -> dict:
    fs = {"dep": 2.55, "flx": 0.5}
    fs.update(scale.pop("fmax_scale", {}))
    return {"leg_overrides": {"front": {"fmax_scale": fs, **scale}}}


def _merge(*parts: dict) -> dict:
    out: dict = {}
    for p in parts:
        out = body._merge(out, p, "model.leg_overrides") if out else dict(p)
    return out


VARIANTS: dict[str, tuple[str, dict]] = {
    "issue6": ("issue-6 point: slippery ground, force GC, 20 ms contacts, 50 ms fCO low-pass", ISSUE6),
    "plate": ("tread-plate, holder, no filter, depressor 2.55, flexor 0.5", _merge(_PLATE, _front())),
    "plate_flx1": ("plate, flexor 1.0 (stance flexion reaches v_AR)", _merge(_PLATE, _front(fmax_scale={"flx": 1.0}))),
    "plate_flx1.2": ("plate, flexor 1.2", _merge(_PLATE, _front(fmax_scale={"flx": 1.2}))),
    "plate_tc": ("plate, TC Fmax 700 mN and TC k_l 2 (retraction reaches PEP)",
                 _merge(_PLATE, _front(muscle={"alpha": {"fmax": 700.0, "k_l": 2.0}}))),
    "plate_tc_flx1.2": ("plate, TC Fmax 700, TC k_l 2, flexor 1.2",
                        _merge(_PLATE, _front(fmax_scale={"flx": 1.2}, muscle={"alpha": {"fmax": 700.0, "k_l": 2.0}}))),
    "plate_tc_vmax":  ("plate, TC Fmax 1000 mN, TC k_l 2, TC vmax 12 mm/s, flexor 1.0",
                       _merge(_PLATE, _front(fmax_scale={"flx": 1.0},
                                             muscle={"alpha": {"fmax": 1000.0, "k_l": 2.0, "vmax": 12.0}}))),
    "plate_band": ("plate as a one-axis band along the body (slide x only)",
                   _merge(_PLATE, {"ground": {"slide_axes": ["x"]}}, _front())),
    "plate_heavy": ("plate 20 g, bearing friction 0.005 mN s/mm (an inertia-loaded treadwheel), flexor 1.0",
                    _merge(_PLATE, {"ground": {"mass_kg": 0.02, "damping_mN_s_mm": 0.005}},
                           _front(fmax_scale={"flx": 1.0}))),
    "plate_vAR150": ("plate, v_AR 150 deg/s", _merge(_PLATE, {"ar_flexion_velocity_deg_s": 150.0}, _front())),
    "plate_tau50": ("plate, 50 ms fCO low-pass, flexor 1.2",
                    _merge(_PLATE, {"fco_velocity_tau_s": 0.05}, _front(fmax_scale={"flx": 1.2}))),
}


def threshold_ordering(v_ar: float | None = None, gammas=None) -> dict:
    """Which (FT angle, FT velocity) give RDE from RDF, and which keep RDE, with ground contact and
    alpha between PEP and AEP (Tables 2.4 c and 2.9; the controller's own update, nothing simulated).

    Returns the FT-angle bounds of the RDE cells for a slow (|v| < v_AR) and a fast (|v| >= v_AR)
    flexion, and the state an update from RDF and from RDE gives above AR.
    """
    v_ar = float(v_ar if v_ar is not None else body.model_params()["ar_flexion_velocity_deg_s"])
    ctl = StepController.for_condition(CONDITION, v_ar)
    t = ctl.thr
    alpha = 0.5 * (t.pep + t.aep)
    g = np.round(np.arange(50.0, 110.0001, 0.05), 2) if gammas is None else np.asarray(gammas, float)
    out = dict(ar=t.ar, pos_flex_above=t.pos_flex_above, pep=t.pep, v_ar=v_ar)
    for name, v in (("slow", 0.5 * v_ar), ("fast", 1.5 * v_ar)):
        for start in ("RDF", "RDE"):
            hit = []
            for gamma in g:
                ctl.state = start
                if ctl.update(alpha, -20.0, float(gamma), v, True) == "RDE":
                    hit.append(float(gamma))
            out[f"{start}_to_RDE_{name}"] = (min(hit), max(hit)) if hit else None
    for start in ("RDF", "RDE"):
        ctl.state = start
        out[f"{start}_above_ar"] = ctl.update(alpha, -20.0, t.ar + 0.5, 0.0, True)
    return out


def probe(name: str, duration_s: float = 4.0, timestep_s: float = 5e-4, start_s: float = 1.0) -> dict:
    """One front-leg variant of :data:`VARIANTS`: cycles, conformity and how its stances end."""
    if name not in VARIANTS:
        raise ValueError(f"unknown front-leg variant {name!r}; known: {sorted(VARIANTS)}")
    cfg = simulate.RunConfig(CONDITION, duration_s, timestep_s=timestep_s, model_overrides=VARIANTS[name][1])
    res = simulate.run(cfg)
    tr, tb = res.transitions, res.table
    s = analysis.summary(tr, CONDITION, duration_s, start_s=start_s)
    late = tr[tr.time_s >= start_s]
    # a stance ends when levation starts from a depression state with retraction (R?D? -> R?L?)
    ends = late[late.from_state.str.match(r"^RD") & late.to_state.str.match(r"^RL")]
    end_kinds = {f"{a}->{b} by {sig}": int(n) for (a, b, sig), n in
                 ends.groupby(["from_state", "to_state", "signal"]).size().items()}
    t = tb.time_s.to_numpy()
    g = tb.gamma_deg.to_numpy()
    a = tb.alpha_deg.to_numpy()
    gv = np.gradient(g, t)
    av = np.gradient(a, t)
    stance = tb.state.str.startswith("R").to_numpy() & (t >= start_s)
    alpha_end = np.interp(ends.time_s.to_numpy(), t, a) if len(ends) else np.array([np.nan])
    touch = late[late.from_state.str.startswith("P") & late.to_state.str.startswith("R")]
    gamma_touch = np.interp(touch.time_s.to_numpy(), t, g) if len(touch) else np.array([np.nan])
    alpha_touch = np.interp(touch.time_s.to_numpy(), t, a) if len(touch) else np.array([np.nan])
    rdf_rde = late[(late.from_state == "RDF") & (late.to_state == "RDE")]
    return dict(
        variant=name, cycles=s["cycles"], conformity=s["conformity"], coordination=s["coordination"],
        strict_conformity=s["strict_conformity"], stance_ends=end_kinds,
        rdf_to_rde=int(len(rdf_rde)),
        rdf_to_rde_at_gamma_max=float(np.interp(rdf_rde.time_s.to_numpy(), t, g).max()) if len(rdf_rde) else None,
        peak_stance_flexion_deg_s=float(gv[stance].max()) if stance.any() else float("nan"),
        mean_stance_flexion_deg_s=float(gv[stance].mean()) if stance.any() else float("nan"),
        mean_stance_retraction_deg_s=float(-av[stance].mean()) if stance.any() else float("nan"),
        gamma_at_touch_down=float(np.mean(gamma_touch)), alpha_at_touch_down=float(np.mean(alpha_touch)),
        alpha_at_stance_end=float(np.nanmean(alpha_end)),
        alpha_min=float(a[t >= start_s].min()), gamma_min=float(g[t >= start_s].min()),
    )


def sideways_noise_shift(levels=(0.0, 0.02, 0.05), seed: int = 11, duration_s: float = 12.0,
                         start_s: float = 1.0, control_interval_s: float = 5e-4) -> list[dict]:
    """The sideways leg under relative angle noise: cycles, period, coordination, and the true (not sensed) FT
    angle at each stance end (FD -> EL; AR 105 deg) and swing end (EL -> ED; FT pos ext 70 deg).

    The same run counted by its physical steps, not by the controller's states: ``lift_offs`` (ground contact
    lost, after `start_s`), the lift-off to lift-off period (``step_period_mean_s``, ``step_period_cv``) and
    the FT excursion per step; and the EL -> FL switches (``el_to_fl``), with how many come at the very next
    control update after a stance end (``el_to_fl_next_update``: the stance ended on one noisy sample, and
    the memoryless controller reads the next sample below AR with the tarsus still on the plate)."""
    cond = "middle_sideways"
    rows = []
    for level in levels:
        cfg = simulate.RunConfig(cond, duration_s, record_interval_s=5e-4, angle_noise_rel=float(level), seed=seed,
                                 control_interval_s=float(control_interval_s))
        res = simulate.run(cfg)
        tr, tb = res.transitions, res.table
        late = tr[tr.time_s >= start_s]
        s = analysis.summary(tr, cond, duration_s, start_s=start_s)
        t, g = tb.time_s.to_numpy(), tb.gamma_deg.to_numpy()
        stance_end = late[(late.from_state == "FD") & (late.to_state == "EL")].time_s.to_numpy()
        st = np.interp(stance_end, t, g)
        sw = np.interp(late[(late.from_state == "EL") & (late.to_state == "ED")].time_s.to_numpy(), t, g)
        gc = tb.ground_contact.to_numpy().astype(bool)
        off = np.flatnonzero(gc[:-1] & ~gc[1:]) + 1
        off = off[t[off] >= start_s]
        periods = np.diff(t[off])
        excursion = [g[a:b].max() - g[a:b].min() for a, b in zip(off[:-1], off[1:])]
        el_fl = late[(late.from_state == "EL") & (late.to_state == "FL")].time_s.to_numpy()
        prev_end = stance_end[np.clip(np.searchsorted(stance_end, el_fl) - 1, 0, None)] if len(stance_end) else el_fl
        next_update = int(np.sum(np.isclose(el_fl - prev_end, cfg.control_interval_s, atol=1e-9)))
        rows.append(dict(level=float(level), seed=seed, control_interval_s=float(control_interval_s),
                         cycles=s["cycles"], period_mean_s=s["period_mean_s"],
                         coordination=s["coordination"], stances=int(len(st)),
                         gamma_at_stance_end=float(st.mean()), gamma_at_stance_end_sd=float(st.std()),
                         gamma_at_swing_end=float(sw.mean()),
                         lift_offs=int(len(off)), step_period_mean_s=float(periods.mean()),
                         step_period_cv=float(periods.std(ddof=1) / periods.mean()),
                         step_excursion_deg=float(np.mean(excursion)),
                         el_to_fl=int(len(el_fl)), el_to_fl_next_update=next_update))
    return rows


def main():
    o = threshold_ordering()
    print("Table 2.9 thresholds: AR %(ar)g, FT pos flex > %(pos_flex_above)g, PEP %(pep)g deg; v_AR %(v_ar)g deg/s" % o)
    for k in ("RDF_to_RDE_slow", "RDF_to_RDE_fast", "RDE_to_RDE_slow", "RDE_to_RDE_fast"):
        print(f"  {k}: FT angles {o[k]}")
    print(f"  update from RDF above AR: {o['RDF_above_ar']}; from RDE above AR: {o['RDE_above_ar']}")
    for name, (desc, _) in VARIANTS.items():
        r = probe(name)
        print(f"{name}: {desc}")
        print("  " + ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items() if k != "variant"))
    print("sideways leg under angle noise (true FT angle at the stance end FD -> EL and the swing end EL -> ED):")
    for r in sideways_noise_shift():
        print("  " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items()))


if __name__ == "__main__":
    main()
