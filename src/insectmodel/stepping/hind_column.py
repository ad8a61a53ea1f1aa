"""Table 2.5, hind column, in numbers (issue 14; docs/errata.md "Table 2.5, hind column: resolved").

Which reading of the hind column's levator/depressor cells the thesis's own text supports, and what
the column asks of the leg's muscles.  Everything is computed from thesis_reference.yaml (Tables 2.5 and
2.11 via :mod:`insectmodel.stepping.controller`) and the model's muscle law (stepping_model.yaml).

``python -m insectmodel.stepping.hind_column`` prints the numbers the errata section quotes.
"""

from __future__ import annotations

import numpy as np

from insectmodel import reference
from insectmodel.stepping import body
from insectmodel.stepping.controller import MIRROR_DEG, MagnitudeFunctions, thresholds

READINGS = ("printed", "mirrored")  # l, d evaluated at gamma (flexion +) or at 180 - gamma


def _cell(spec: dict, m: MagnitudeFunctions, gamma: np.ndarray, beta: float, mirrored: bool) -> np.ndarray:
    """One Table 2.5 cell, const + a l(x) + b d(x) + c h(beta), x = gamma or 180 - gamma."""
    x = MIRROR_DEG - gamma if mirrored else gamma
    return (float(spec.get("const", 0.0)) + float(spec.get("l", 0.0)) * m.l(x) + float(spec.get("d", 0.0)) * m.d(x)
            + float(spec.get("h", 0.0)) * m.h(beta))


def hind_range() -> tuple[float, float]:
    """The hind FT range between its two printed thresholds (FT pos ext, FT pos flex), gamma + = flexion."""
    t = thresholds("hind_forward", None)
    return t.pos_ext_below, t.pos_flex_above


def rows(reading: str, beta_deg: float | None = None, n: int = 351) -> dict[str, np.ndarray]:
    """Levator/depressor activation of both CT rows over the hind FT range for one reading."""
    if reading not in READINGS:
        raise ValueError(f"unknown reading {reading!r}; known: {READINGS}")
    col = reference.item("table_2_5")["legs"]["hind"]
    beta = body.model_params()["rest_posture"]["hind"][1] if beta_deg is None else beta_deg
    m = MagnitudeFunctions()
    g = np.linspace(*hind_range(), n)
    mir = reading == "mirrored"
    return dict(
        gamma=g,
        lev_levation=_cell(col["levation"]["levator"], m, g, beta, mir),
        dep_levation=_cell(col["levation"]["depressor"], m, g, beta, mir),
        dep_depression=_cell(col["depression"]["depressor"], m, g, beta, mir),
        lev_depression=_cell(col["depression"]["levator"], m, g, beta, mir),
    )


def text_checks(reading: str) -> dict[str, bool]:
    """Section 2.4.2's statements on the hind leg's magnitude control, checked for one reading.

    Front and middle leg: l(x) raises the levator and d(x) lowers the depressor as the FT flexes; "for
    the hind leg ... the kinematic of the hind leg FT joint is inverted", so its depressor (depression
    row, l) must rise and its levator (levation row, d) fall as the FT flexes.
    """
    r = rows(reading)
    return dict(
        depressor_rises_with_flexion=bool(np.all(np.diff(r["dep_depression"]) >= -1e-12)
                                          and r["dep_depression"][-1] > r["dep_depression"][0]),
        levator_falls_with_flexion=bool(np.all(np.diff(r["lev_levation"]) <= 1e-12)
                                        and r["lev_levation"][-1] < r["lev_levation"][0]),
    )


def levator_strength_needed(reading: str = "printed") -> dict[str, float]:
    """Levator/depressor Fmax ratio the swing needs so that the levator wins up to FT pos flex.

    Section 2.4.4: in the swing (PLF, levation row) "the FT angle gets more and more flexed eventually
    triggering the FT pos flex signal. This switches into the PDF state ... the leg starts to move
    downwards"; so the levator must exceed the depressor co-activation over the whole swing range.
    Returns the ratio max(DEP/LEV) and the angle where the two cells cross with equal muscles.
    """
    r = rows(reading)
    ratio = r["dep_levation"] / r["lev_levation"]
    diff = r["lev_levation"] - r["dep_levation"]
    cross = np.nan
    idx = np.nonzero(np.diff(np.sign(diff)))[0]
    if len(idx):
        i = idx[0]
        g0, g1, d0, d1 = r["gamma"][i], r["gamma"][i + 1], diff[i], diff[i + 1]
        cross = float(g0 - d0 * (g1 - g0) / (d1 - d0))
    return dict(ratio=float(ratio.max()), at_gamma=float(r["gamma"][int(np.argmax(ratio))]), crossing_gamma=cross)


def swing_ft_equilibrium_deg(k_l: float, params: dict | None = None) -> float:
    """FT angle at which the swing's flexor/extensor (Table 2.5 hind "Flexion" row) balance.

    The model's muscle law (section 2.2.2, docs/stepping.md): F = a Fmax (1 + k_l (l - l0)/l0), l = l0 -
    s r (gamma - gamma_rest), no passive FT stiffness: a_F (1 - k_l r x / l0) = a_E (1 + k_l r x / l0) at
    x = (a_F - a_E) / ((a_F + a_E) k_l r / l0) rad of flexion from the rest posture.
    """
    p = params or body.model_params(condition="hind_forward")
    lp = body.leg_params(p, "hind")
    flx = reference.item("table_2_5")["legs"]["hind"]["flexion"]
    a_f = float(flx["flexor"]["const"]) * lp["fmax_scale"]["flx"]
    a_e = float(flx["extensor"]["const"]) * lp["fmax_scale"]["ext"]
    mp = lp["muscle"]["gamma"]
    x = (a_f - a_e) / ((a_f + a_e) * k_l * mp["moment_arm"] / mp["l0"])
    return float(p["rest_posture"]["hind"][2] + np.degrees(x))


def main() -> None:
    lo, hi = hind_range()
    print(f"hind FT range (Table 2.11, gamma + = flexion): FT pos ext {lo:g} .. FT pos flex {hi:g} deg")
    for reading in READINGS:
        r = rows(reading)
        print(f"\n{reading}: text checks {text_checks(reading)}")
        for g in (lo, 100.0, 110.0, hi):
            i = int(np.argmin(abs(r["gamma"] - g)))
            print(f"  gamma {g:5.1f}: levation LEV {r['lev_levation'][i]:.3f} / DEP {r['dep_levation'][i]:.3f};"
                  f" depression DEP {r['dep_depression'][i]:.3f} / LEV {r['lev_depression'][i]:.3f}")
        print(f"  levator/depressor strength the swing needs: {levator_strength_needed(reading)}")
    for k in (4.0, 2.0):
        print(f"swing FT equilibrium with k_l {k:g}: {swing_ft_equilibrium_deg(k):.1f} deg (FT pos flex {hi:g})")


if __name__ == "__main__":
    main()
