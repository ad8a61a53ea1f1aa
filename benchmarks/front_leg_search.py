"""Random search for a front leg that takes the Table 2.10 loop on the loaded ground (issue 14; on demand).

Section 2.4.4 has the front stance go RDF -> RDE ("advanced flexion") and end RDE -> RLE at PEP. With the printed
Table 2.9 thresholds RDE can only come from the velocity part of not-AR (`insectmodel.stepping.stance_probe`,
docs/errata.md "Table 2.9, front leg"). This script asks whether *any* setting of the front leg's free model
parameters (none of them printed) gives that loop on the loaded ground, with the printed controller and thresholds
and no fCO low-pass: it draws every parameter of :data:`SPACE` log-uniformly in its box, the ground as a one-axis
tread-band along the body (70 % of the draws) or the two-axis plate, the trunk free or on the holder (50 %), runs
4 s (analysis from 1 s) and counts the stance ends. ``--ground slippery`` asks the same on the thesis's own
frictionless ground (section 2.2.2), GC by collision or by the normal force (50 %); the plate draws are unused.

    .venv/bin/python benchmarks/front_leg_search.py [--draws 1500] [--seed 5] [--ground plate|slippery] [--out X]

A draw *takes the loop* when its cycle count is that of stepping (3-12 cycles in the 3 s analysed; the normal
front period is 0.3-0.6 s), its macro conformity is at least 0.9 and every stance ends RDE -> RLE by PEP. The
summary prints how many draws meet each part. docs/stepping.md (Gaps, "front leg") quotes the result.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

# name: (path in the model overrides, low, high); every value drawn log-uniformly
SPACE = {
    "flexor scale": (("leg_overrides", "front", "fmax_scale", "flx"), 0.2, 3.0),
    "extensor scale": (("leg_overrides", "front", "fmax_scale", "ext"), 0.2, 3.0),
    "depressor scale": (("leg_overrides", "front", "fmax_scale", "dep"), 1.0, 5.0),
    "levator scale": (("leg_overrides", "front", "fmax_scale", "lev"), 0.5, 3.0),
    "protractor scale": (("leg_overrides", "front", "fmax_scale", "pro"), 0.2, 2.0),
    "retractor scale": (("leg_overrides", "front", "fmax_scale", "ret"), 0.5, 3.0),
    "TC Fmax mN": (("leg_overrides", "front", "muscle", "alpha", "fmax"), 250.0, 1500.0),
    "TC vmax mm/s": (("leg_overrides", "front", "muscle", "alpha", "vmax"), 2.0, 16.0),
    "TC k_l": (("leg_overrides", "front", "muscle", "alpha", "k_l"), 0.5, 6.0),
    "FT vmax mm/s": (("leg_overrides", "front", "muscle", "gamma", "vmax"), 2.0, 16.0),
    "FT k_l": (("leg_overrides", "front", "muscle", "gamma", "k_l"), 0.5, 6.0),
    "TC passive stiffness mN mm/rad": (("leg_overrides", "front", "passive", "alpha", "stiffness_mN_mm_rad"), 5.0, 200.0),
    "FT armature kg mm2": (("leg_overrides", "front", "armature_kg_mm2", "gamma"), 0.05, 0.8),
    "v_AR deg/s": (("ar_flexion_velocity_deg_s",), 100.0, 600.0),
    "plate mass kg": (("ground", "mass_kg"), 0.0005, 0.02),
    "plate damping mN s/mm": (("ground", "damping_mN_s_mm"), 0.002, 0.2),
}
DURATION_S = 4.0
START_S = 1.0


def overrides(x: dict, band: bool, held: bool, ground: str = "plate", gc: str = "collision") -> dict:
    """Model overrides of one draw plus `x`: no fCO low-pass; the loaded ground (collision GC, 5 ms contacts), or
    the thesis's frictionless ground with GC by collision or by force (then the plate's mass and damping draws
    are unused)."""
    if ground == "plate":
        ov = {"ground": {"model": "tread_plate", "slide_axes": ["x"] if band else ["x", "y"]},
              "ground_contact_signal": "collision", "contact": {"solref": [0.005, 1.0]}}
    elif ground == "slippery":
        ov = {"ground": {"model": "slippery"}, "ground_contact_signal": gc}
    else:
        raise ValueError(f"front_leg_search: unknown ground {ground!r} (plate or slippery)")
    ov.update(fco_velocity_tau_s=0.0, trunk={"held": bool(held)})
    for name, value in x.items():
        path = SPACE[name][0]
        d = ov
        for p in path[:-1]:
            d = d.setdefault(p, {})
        if not (ground == "slippery" and path[0] == "ground"):
            d[path[-1]] = float(value)
    return ov


def draw(rng, ground: str = "plate") -> tuple[dict, bool, bool, str]:
    x = {k: float(math.exp(rng.uniform(math.log(lo), math.log(hi)))) for k, (_, lo, hi) in SPACE.items()}
    band, held = bool(rng.random() < 0.7), bool(rng.random() < 0.5)
    # the GC mode is drawn on the frictionless ground only, so the plate draws of a seed stay what they were
    gc = ("collision" if rng.random() < 0.5 else "force") if ground == "slippery" else "collision"
    return x, band, held, gc


def evaluate(args) -> dict:
    i, x, band, held, gc, ground = args
    from insectmodel.stepping import analysis, simulate

    cond = "front_forward"
    r = simulate.run(simulate.RunConfig(cond, DURATION_S, model_overrides=overrides(x, band, held, ground, gc)))
    s = analysis.summary(r.transitions, cond, DURATION_S, start_s=START_S)
    tr = r.transitions[r.transitions.time_s >= START_S]
    ends = tr[tr.from_state.str.match(r"^RD") & tr.to_state.str.match(r"^RL")]
    by_pep = int(((ends.from_state == "RDE") & (ends.to_state == "RLE") & (ends.signal == "pep")).sum())
    kinds = {f"{a}->{b} by {g}": int(n) for (a, b, g), n in ends.groupby(["from_state", "to_state", "signal"]).size().items()}
    return dict(draw=i, ground=ground, band=band, held=held, gc=gc if ground == "slippery" else "collision", x=x, cycles=int(s["cycles"]), conformity=float(s["conformity"]),
                strict_conformity=float(s["strict_conformity"]), stance_ends=int(len(ends)), rde_rle_by_pep=by_pep,
                ends=kinds)


def summarize(rows: list[dict]) -> dict:
    stepping = [r for r in rows if 3 <= r["cycles"] <= 12]
    conform = [r for r in stepping if r["conformity"] >= 0.9]
    some_pep = [r for r in stepping if r["rde_rle_by_pep"] > 0]
    all_pep = [r for r in conform if r["stance_ends"] > 0 and r["rde_rle_by_pep"] == r["stance_ends"]]
    best = max(stepping, key=lambda r: r["rde_rle_by_pep"] / max(r["stance_ends"], r["cycles"], 1), default=None)
    return dict(draws=len(rows), stepping=len(stepping), conformity_0_9=len(conform),
                any_stance_rde_rle_by_pep=len(some_pep), takes_the_loop=len(all_pep),
                best_share_rde_rle_by_pep=(best["rde_rle_by_pep"] / max(best["stance_ends"], best["cycles"], 1)) if best else 0.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--draws", type=int, default=1500)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--ground", choices=("plate", "slippery"), default="plate",
                    help="plate: the loaded ground (band or two-axis plate); slippery: the thesis's frictionless "
                         "ground, GC by collision or force (half the draws each)")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default=None, help="one JSON line per draw")
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    jobs = [(i, *draw(rng, a.ground), a.ground) for i in range(a.draws)]
    with mp.get_context("spawn").Pool(a.processes) as pool:
        rows = sorted(pool.map(evaluate, jobs, chunksize=8), key=lambda r: r["draw"])
    if a.out:
        Path(a.out).write_text("".join(json.dumps(r) + "\n" for r in rows))
    print(json.dumps(summarize(rows), indent=1))


if __name__ == "__main__":
    main()
