"""Which reading of eq 3.33 do the printed lengthening parameters obey? (issue 13)

Section 3.2.4 releases the muscle, at the lengthening activation 0.4 (80 Hz, section 3.3.5), to
counter-forces of 1.2 and 1.8 times the "maximal isometric force", and section 3.3.5 fits v0 and
c_neg of eq 3.33 through the two lengthening velocities measured; Table 4.1 prints v0 and c_neg for
all ten animals.  So under the reading the thesis used, every printed (v0, c_neg) must give a
**finite** lengthening velocity at both counter-forces.

This module evaluates, for every candidate reading, the steady CE lengthening velocity at which a
muscle with the printed Table 4.1 row holds each counter-force (no series elasticity, passive force or
force-length change: the force-velocity curve alone, as in the two-point fit).  Notation:
``G = exp(-exp(-A (0.4 - B)))`` is F_A / Fmax at the lengthening activation (eq 3.32), ``x = v / v0``
with ``v`` the shortening velocity (negative = lengthening), ``c = c_neg`` as printed (negative) and
``g(x) = c (1 + c) / (x + c) - c`` the printed hyperbola without the shift.

======  ======================================================  =======================  ==========
name    force during lengthening (F / Fmax)                     counter-force            saturates
======  ======================================================  =======================  ==========
M-iso   ``G g(x)`` (factor on F_iso, the earlier implementation) ``r G``                 at -c G
M-fat   ``G g(x)``                                              ``0.8 r G`` (fatigued)   at -c G
M-max   ``G g(x)``                                              ``r`` (r x Fmax)         at -c G
A-iso   ``G + g(x) - 1`` (enhancement added to F_A, in Fmax)    ``r G``                  at G - c - 1
A-max   ``G + g(x) - 1``                                        ``r``                    at G - c - 1
P-iso   ``g(x) - G`` (printed literally; 1 - G at v = 0)        ``r G``                  at -c - G
P-max   ``g(x) - G``                                            ``r``                    at -c - G
I-max   ``g(x)`` (lengthening force not scaled by activation)   ``r G``                  at -c
S-iso   ``G g(-x)`` (sign of v reversed in eq 3.33)             ``r G``                  (see below)
H-iso   ``G h(x)``, ``h(x) = |c| (1+|c|) / (x + |c|) - |c|``    ``r G``                  no: pole at
        (Hill's hyperbola continued into lengthening with                                x = -|c|
        curvature |c_neg| and velocity scale v0)
======  ======================================================  =======================  ==========

"iso" = the counter-force is r times the isometric force at the lengthening activation (F_iso = F_A);
"max" = r times Fmax.  ``S-iso`` has two branches: for 0 < -x < |c| the force falls below F_A
(a lengthening muscle weaker than an isometric one), for -x > |c| it falls from +inf to |c| G.

Run ``python -m insectmodel.muscle.lengthening_readings`` for the table; docs/errata.md
("Eq 3.33 revisited") has the result and ``tests/test_muscle_lengthening_readings.py`` checks it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pandas as pd

from insectmodel.reference import item, table_4_1

__all__ = ["READINGS", "Reading", "lengthening_velocity", "evaluate_readings", "COUNTER_FORCES"]

_PROTOCOL = item("experiment_protocol")


def _counter_forces() -> tuple[float, float]:
    rels = [float(x) for x in _PROTOCOL["quick_release_counter_force_rel"]["value"]]
    return tuple(r for r in rels if r > 1.0)  # the two lengthening steps (1.2, 1.8), section 3.2.4


COUNTER_FORCES: tuple[float, ...] = _counter_forces()
LENGTHENING_ACTIVATION: float = float(_PROTOCOL["quick_release_lengthening_activation"]["value"])


@dataclass(frozen=True)
class Reading:
    name: str
    description: str
    force: Callable[[np.ndarray, float, float], np.ndarray]  # (x = v/v0 <= 0, c_neg, G) -> F/Fmax
    target: Callable[[float, float], float]  # (r, G) -> counter-force / Fmax


def _g(x, c):
    with np.errstate(divide="ignore", invalid="ignore"):
        return c * (1.0 + c) / (x + c) - c  # eq 3.33 without the shift


def _h(x, c):
    a = -c
    with np.errstate(divide="ignore", invalid="ignore"):
        out = a * (1.0 + a) / (x + a) - a  # Hill's hyperbola with curvature |c_neg|
    return np.where(x > -a, out, np.inf)  # at and beyond the pole the muscle holds any load


_FATIGUE_FLOOR = 0.8  # section 3.2.4: every force measure reached at least 80 % of its maximum
_ISO = lambda r, G: r * G  # noqa: E731
_MAX = lambda r, G: r  # noqa: E731

READINGS: tuple[Reading, ...] = (
    Reading("M-iso", "F_A * g(v/v0), counter-force r * F_iso", lambda x, c, G: G * _g(x, c), _ISO),
    Reading("M-fat", "F_A * g(v/v0), counter-force r * 0.8 F_iso (the most fatigue the 80 % criterion admits)",
            lambda x, c, G: G * _g(x, c), lambda r, G: r * _FATIGUE_FLOOR * G),
    Reading("M-max", "F_A * g(v/v0), counter-force r * Fmax", lambda x, c, G: G * _g(x, c), _MAX),
    Reading("A-iso", "F_A + Fmax (g - 1), counter-force r * F_iso", lambda x, c, G: G + _g(x, c) - 1.0, _ISO),
    Reading("A-max", "F_A + Fmax (g - 1), counter-force r * Fmax", lambda x, c, G: G + _g(x, c) - 1.0, _MAX),
    Reading("P-iso", "printed: Fmax g - F_A, counter-force r * F_iso", lambda x, c, G: _g(x, c) - G, _ISO),
    Reading("P-max", "printed: Fmax g - F_A, counter-force r * Fmax", lambda x, c, G: _g(x, c) - G, _MAX),
    Reading("I-max", "Fmax g (no activation scaling), counter-force r * F_iso", lambda x, c, G: _g(x, c), _ISO),
    Reading("S-iso", "F_A g(-v/v0) (sign of v reversed), counter-force r * F_iso",
            lambda x, c, G: G * _g(-x, c), _ISO),
    Reading("H-iso", "F_A h(v/v0), h = Hill hyperbola with curvature |c_neg|, counter-force r * F_iso",
            lambda x, c, G: G * _h(x, c), _ISO),
)

# lengthening velocities are searched on -x in (0, X_MAX] (v0 >= 0.23 mm/s: up to 230 mm/s)
_X_GRID = -np.concatenate([np.geomspace(1e-9, 1e3, 200001)])


def lengthening_velocity(reading: Reading, r: float, v0: float, c_neg: float, G: float) -> float:
    """Slowest steady lengthening velocity (mm/s, > 0) at which the reading's force equals the
    counter-force ``r``; ``inf`` if the force never reaches it at any finite lengthening velocity.

    The force is evaluated on a dense logarithmic grid of -v/v0 in (1e-9, 1e3) and the first upward
    crossing refined by bisection (every reading is continuous on either side of its pole)."""
    target = reading.target(r, G)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.asarray(reading.force(_X_GRID, c_neg, G), dtype=float)
    above = f >= target
    if not above.any():
        return math.inf
    i = int(np.argmax(above))
    if i == 0:
        return 0.0
    lo, hi = _X_GRID[i - 1], _X_GRID[i]  # x values, lo > hi (less negative first)
    if f[i - 1] < 0.0 and not _rising_between(f[i - 1], f[i]):
        return math.nan  # reached only by jumping across a pole from negative force: no force-velocity relation
    if not math.isfinite(f[i]):  # the crossing is the pole itself
        return float(-hi * v0)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if float(reading.force(np.array([mid]), c_neg, G)[0]) >= target:
            hi = mid
        else:
            lo = mid
    return float(-0.5 * (lo + hi) * v0)


def _rising_between(a: float, b: float) -> bool:
    return math.isfinite(a) and math.isfinite(b) and b >= a and a >= 0.0


def _monotone(reading: Reading, c_neg: float, G: float) -> bool:
    """Force non-decreasing with lengthening speed over the whole grid (a pole to +inf allowed)."""
    with np.errstate(invalid="ignore"):
        f = np.asarray(reading.force(_X_GRID[::100], c_neg, G), dtype=float)
        d = np.diff(f)
    fin = np.isfinite(d)
    return bool(np.all(d[fin] >= -1e-12)) and bool(np.all(f[np.isfinite(f)] >= 0.0))


def _force_at_zero_matches(reading: Reading, c_neg: float, G: float) -> bool:
    """Does the lengthening branch meet the shortening branch (F_A at v = 0)?"""
    return abs(float(reading.force(np.array([-1e-12]), c_neg, G)[0]) - G) < 1e-6


def _rising(reading: Reading, c_neg: float, G: float) -> bool:
    """Does the force rise with lengthening velocity just below v = 0?"""
    f = reading.force(np.array([-1e-6, -1e-3]), c_neg, G)
    return bool(f[1] > f[0])


def evaluate_readings(table: pd.DataFrame | None = None, readings=READINGS,
                      counter_forces=COUNTER_FORCES, act: float = LENGTHENING_ACTIVATION) -> pd.DataFrame:
    """One row per (reading, animal): G, the velocity (mm/s) at each counter-force and whether the
    branch meets F_A at v = 0 and rises with lengthening speed."""
    t = table_4_1() if table is None else table
    rows = []
    for rd in readings:
        for animal, p in t.iterrows():
            G = math.exp(-math.exp(-p["A"] * (act - p["B"])))  # eq 3.32 / F_max
            row = {"reading": rd.name, "animal": animal, "F_A_rel": G,
                   "meets_F_A_at_0": _force_at_zero_matches(rd, p["c_neg"], G),
                   "rises": _rising(rd, p["c_neg"], G), "monotone": _monotone(rd, p["c_neg"], G)}
            for r in counter_forces:
                row[f"v_len_{r:g}x_mm_s"] = lengthening_velocity(rd, r, p["v0"], p["c_neg"], G)
            rows.append(row)
    return pd.DataFrame(rows)


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per reading: number of animals with a finite velocity at each counter-force and the ranges."""
    vcols = [c for c in df.columns if c.startswith("v_len_")]
    out = []
    for name, g in df.groupby("reading", sort=False):
        row = {"reading": name, "meets_F_A_at_0": bool(g["meets_F_A_at_0"].all()), "rises": bool(g["rises"].all()),
               "monotone": bool(g["monotone"].all())}
        fin_all = np.ones(len(g), bool)
        for c in vcols:
            fin = np.isfinite(g[c].to_numpy())
            fin_all &= fin
            row[f"n_finite_{c[6:]}"] = int(fin.sum())
            vals = g[c].to_numpy()[fin]
            row[f"range_{c[6:]}"] = f"{vals.min():.3g}-{vals.max():.3g}" if len(vals) else "-"
        row["n_finite_both"] = int(fin_all.sum())
        out.append(row)
    return pd.DataFrame(out)


if __name__ == "__main__":  # pragma: no cover
    pd.set_option("display.width", 200)
    d = evaluate_readings()
    print(summary(d).to_string(index=False))
    print()
    print(d[d.reading.isin(["M-iso", "H-iso"])].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
