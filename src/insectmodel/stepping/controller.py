"""The memoryless stepping controller of section 2.4.

* Signals (Table 2.3) are computed from the sensed joint angles, FT angular velocity and ground
  contact with the thresholds of Tables 2.7 (middle leg), 2.9 (front leg), 2.11 (hind leg).
* State transitions are exactly Tables 2.4 a-d: at every control update, each signal that is
  present moves the state along its row of the table, in the table's row order (so where two
  present signals set the same joint differently the later row wins: PEP over FT position, AEP
  over FT position).  Table 2.4 a is used with the five cells corrected that docs/errata.md
  ("Table 2.4 a") shows to be printing errors.
* Activations of the six muscles follow the state's letters through Table 2.5, with the
  magnitude functions l, d, h (equations under Table 2.5).

Everything the thesis prints is read from ``thesis_reference.yaml``; nothing here is a thesis
number.  Angle convention (docs/errata.md): alpha + = protraction, beta + = depression,
gamma + = flexion, all in degrees.  For the hind leg the printed FT thresholds and the window of
p(x) are in the mirrored sense gamma' = 180 - gamma (Table 2.11 "Pos ext > 90, Pos flx < 55");
they are converted on loading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from insectmodel import reference
from insectmodel.stepping.muscles import MUSCLE_LONG, MUSCLE_NAMES

CONDITIONS = ("middle_sideways", "middle_forward", "front_forward", "hind_forward")
CONDITION_LEG = {
    "middle_sideways": "middle",
    "middle_forward": "middle",
    "front_forward": "front",
    "hind_forward": "hind",
}
# Table 2.5 column of each condition
ACTIVATION_COLUMN = {
    "middle_sideways": "middle_sideways",
    "middle_forward": "middle",
    "front_forward": "front",
    "hind_forward": "hind",
}
THRESHOLD_TABLE = {
    "middle_sideways": "table_2_7",
    "middle_forward": "table_2_7",
    "front_forward": "table_2_9",
    "hind_forward": "table_2_11",
}
MIRROR_DEG = 180.0  # gamma' = 180 - gamma for the hind leg's printed values

# Table 2.4 a corrections (docs/errata.md "Table 2.4 a"): (state, signal) -> corrected next state
TABLE_2_4A_CORRECTIONS = {
    ("FL", "ft_pos_flex"): "FL",
    ("FL", "ft_pos_ext"): "FD",
    ("ED", "ft_pos_flex"): "EL",
    ("ED", "ft_pos_ext"): "ED",
    ("FL", "gc_ar"): "FL",
}

SIGNAL_LABELS = {
    "ft_pos_flex": "FT pos flex",
    "ft_pos_ext": "FT pos ext",
    "gc_not_ar": "GC ∧ ¬AR",
    "gc_ar": "GC ∧ AR",
    "gc": "GC",
    "not_gc": "¬GC",
    "pep": "PEP",
    "aep": "AEP",
}


def transition_table(condition: str, corrected: bool = True) -> dict:
    """Table 2.4 for one condition: {'states': [...], 'rows': {signal: {state: next}}}."""
    t = reference.item("table_2_4")[condition]
    states = list(t["states"])
    rows = {sig: dict(zip(states, nxt)) for sig, nxt in t["rows"].items()}
    for sig, nxt in t["rows"].items():
        if len(nxt) != len(states):
            raise ValueError(f"thesis_reference.yaml table_2_4.{condition}.{sig}: {len(nxt)} entries for {len(states)} states")
    if corrected and condition == "middle_sideways":
        for (state, sig), nxt in TABLE_2_4A_CORRECTIONS.items():
            rows[sig][state] = nxt
    return {"states": states, "rows": rows}


def normal_sequence(condition: str) -> list[str]:
    return list(reference.item("normal_sequences_chapter_2")[condition])


@dataclass(frozen=True)
class Thresholds:
    """Signal thresholds in this package's convention (degrees, gamma + = flexion)."""

    pos_ext_below: float  # FT pos ext  <=> gamma < this
    pos_flex_above: float  # FT pos flex <=> gamma > this
    pep: float  # PEP <=> alpha < this
    aep: float | None  # AEP <=> alpha > this (front: printed but no Table 2.4 c row)
    ar: float | None  # AR needs gamma < this (None: hind leg, no active reaction)
    ar_flex_velocity: float | None  # ... and |FT angular velocity| below this (deg/s)
    gamma_mirrored: bool  # hind leg: printed values in gamma' = 180 - gamma


def thresholds(condition: str, ar_flex_velocity: float | None, overrides: dict | None = None) -> Thresholds:
    """Thresholds of Tables 2.7/2.9/2.11 for `condition`, converted to this package's convention."""
    tab = THRESHOLD_TABLE[condition]
    raw = dict(reference.item(tab)[condition])
    raw.update(overrides or {})
    if condition == "hind_forward":
        # printed "Pos ext: > 90", "Pos flx: < 55" in gamma' = 180 - gamma
        return Thresholds(
            pos_ext_below=MIRROR_DEG - raw["pos_ext_above"],
            pos_flex_above=MIRROR_DEG - raw["pos_flex_below"],
            pep=raw["pep"], aep=raw["aep"], ar=None, ar_flex_velocity=None, gamma_mirrored=True,
        )
    return Thresholds(
        pos_ext_below=raw["pos_ext_below"], pos_flex_above=raw["pos_flex_above"], pep=raw["pep"],
        aep=raw.get("aep"), ar=raw["ar"], ar_flex_velocity=ar_flex_velocity, gamma_mirrored=False,
    )


class MagnitudeFunctions:
    """l(x), d(x), h(x) with p(x), q(x) of the equations under Table 2.5."""

    def __init__(self):
        mf = reference.item("table_2_5")["magnitude_functions"]
        self.l_p, self.l_q = float(mf["l"]["p"]), float(mf["l"]["q"])
        self.d_c, self.d_p, self.d_q = float(mf["d"]["const"]), float(mf["d"]["p"]), float(mf["d"]["q"])
        self.ld_min, self.ld_max = float(mf["window_l_d"]["w_min"]), float(mf["window_l_d"]["w_max"])
        self.h_min, self.h_max = float(mf["window_h"]["w_min"]), float(mf["window_h"]["w_max"])

    def l(self, x):
        p = (x - self.ld_min) / (self.ld_max - self.ld_min)  # p(x)
        return np.maximum(0.0, self.l_p * p + self.l_q * (1.0 - p))  # l(x)

    def d(self, x):
        p = (x - self.ld_min) / (self.ld_max - self.ld_min)
        return np.maximum(0.0, self.d_c + self.d_p * p + self.d_q * (1.0 - p))  # d(x)

    def h(self, x):
        p = (x - self.h_min) / (self.h_max - self.h_min)
        return np.maximum(0.0, 1.0 - p)  # h(x) = max(0, q(x))


_JOINT_ROWS = {
    "gamma": (("F", "flexion"), ("E", "extension"), ("flx", "ext")),
    "beta": (("D", "depression"), ("L", "levation"), ("dep", "lev")),
    "alpha": (("R", "retraction"), ("P", "protraction"), ("pro", "ret")),
}


def magnitudes(gamma: float, beta: float, mirror: bool, mirror_deg: float, ld0: float, ldw: float, h0: float,
               hw: float, lp: float, lq: float, dc: float, dp: float, dq: float) -> tuple[float, float, float]:
    """The magnitudes l(gamma), d(gamma), h(beta) of the equations under Table 2.5 on plain floats, clipped at 0:
    p = (gamma - ld_min) / (ld_max - ld_min), l = l_p p + l_q (1 - p), d = d_c + d_p p + d_q (1 - p),
    h = 1 - (beta - h_min) / (h_max - h_min); gamma read as ``mirror_deg - gamma`` where ``mirror``
    (hind leg, docs/errata.md).  One source for the Python loop (:meth:`StepController.fast_step`) and the
    compiled one (:mod:`insectmodel.stepping.loop_kernel` compiles this function)."""
    g = mirror_deg - gamma if mirror else gamma
    p = (g - ld0) / ldw
    lv = lp * p + lq * (1.0 - p)
    lv = lv if lv > 0.0 else 0.0
    dv = dc + dp * p + dq * (1.0 - p)
    dv = dv if dv > 0.0 else 0.0
    hv = 1.0 - (beta - h0) / hw
    hv = hv if hv > 0.0 else 0.0
    return lv, dv, hv


def activation_coefficients(condition: str, states: list[str]) -> dict[str, np.ndarray]:
    """Per state a (6, 4) array C so that activations = C @ [1, l(gamma), d(gamma), h(beta)]."""
    col = reference.item("table_2_5")["legs"][ACTIVATION_COLUMN[condition]]
    out = {}
    for state in states:
        c = np.zeros((len(MUSCLE_NAMES), 4))
        letters = set(state)
        for joint, ((l1, row1), (l2, row2), pair) in _JOINT_ROWS.items():
            if l1 in letters:
                row = row1
            elif l2 in letters:
                row = row2
            elif joint == "alpha" and condition == "middle_sideways":
                # TC held by co-activation; Table 2.5 gives identical protraction/retraction rows
                row = "protraction"
            else:
                raise ValueError(f"state {state!r} of {condition} sets no {joint} muscle pair")
            for muscle in pair:
                spec = col[row][MUSCLE_LONG[muscle]]
                i = MUSCLE_NAMES.index(muscle)
                for k, key in enumerate(("const", "l", "d", "h")):
                    c[i, k] = float(spec.get(key, 0.0))
        out[state] = c
    return out


@dataclass
class StepController:
    """Memoryless state machine + magnitude control for one stepping leg."""

    condition: str
    thr: Thresholds
    table: dict
    coeffs: dict[str, np.ndarray]
    state: str
    magnitude: MagnitudeFunctions = field(default_factory=MagnitudeFunctions)
    last_signal: str = ""
    mirror_magnitude: bool = False  # evaluate l, d at 180 - gamma (hind-leg reading, docs/errata.md)

    @classmethod
    def for_condition(cls, condition: str, ar_flex_velocity: float | None = None,
                      threshold_overrides: dict | None = None, initial_state: str | None = None,
                      mirror_magnitude: bool = False):
        if condition not in CONDITIONS:
            raise ValueError(f"unknown stepping condition {condition!r}; known: {CONDITIONS}")
        table = transition_table(condition)
        thr = thresholds(condition, ar_flex_velocity, threshold_overrides)
        coeffs = activation_coefficients(condition, table["states"])
        state = initial_state or normal_sequence(condition)[0]
        if state not in table["states"]:
            raise ValueError(f"initial state {state!r} is not a state of {condition}: {table['states']}")
        ctl = cls(condition, thr, table, coeffs, state, mirror_magnitude=bool(mirror_magnitude and thr.gamma_mirrored))
        ctl._compile()
        return ctl

    def _compile(self):
        states = self.table["states"]
        self._order = list(self.table["rows"])  # table row order
        self._rows = [self.table["rows"][s] for s in self._order]
        self._c = self.coeffs

    # -- signals (Table 2.3) --------------------------------------------------------------
    def signals(self, alpha: float, beta: float, gamma: float, gamma_vel: float, contact: bool) -> list[str]:
        """Names of the signals present, in Table 2.4 row order."""
        t = self.thr
        present = set()
        if gamma > t.pos_flex_above:
            present.add("ft_pos_flex")
        if gamma < t.pos_ext_below:
            present.add("ft_pos_ext")
        if t.ar is None:  # hind leg: plain ground contact
            present.add("gc" if contact else "not_gc")
        elif contact:
            # AR: FT rather extended and FT angular velocity small; not AR otherwise (De Morgan)
            ar = gamma < t.ar and abs(gamma_vel) < t.ar_flex_velocity
            present.add("gc_ar" if ar else "gc_not_ar")
        else:
            present.add("not_gc")
        if alpha < t.pep:
            present.add("pep")
        if t.aep is not None and alpha > t.aep:
            present.add("aep")
        return [s for s in self._order if s in present]

    def update(self, alpha: float, beta: float, gamma: float, gamma_vel: float, contact: bool) -> str:
        """Apply the present signals' Table 2.4 rows to the state; returns the new state."""
        state = self.state
        for sig in self.signals(alpha, beta, gamma, gamma_vel, contact):
            nxt = self.table["rows"][sig][state]
            if nxt != state:
                self.last_signal = sig
                state = nxt
        self.state = state
        return state

    def transition(self, state: str, signal: str) -> str:
        """Next state for one signal from `state` (the Table 2.4 cell)."""
        return self.table["rows"][signal][state]

    def activations(self, beta: float, gamma: float, state: str | None = None) -> np.ndarray:
        """The six activations (MUSCLE_NAMES order) of `state` (default: current) at beta, gamma."""
        g = MIRROR_DEG - gamma if self.mirror_magnitude else gamma  # docs/errata.md
        m = self.magnitude
        v = np.array([1.0, float(m.l(g)), float(m.d(g)), float(m.h(beta))])
        return self._c[state or self.state] @ v

    def resolve(self, state: str, flex: bool, ext: bool, c: int, pep: bool, aep: bool) -> tuple[str, str | None]:
        """(new state, last signal that changed it or None) when these signals are present in ``state``:
        the present signals' Table 2.4 rows applied in table order.  ``c``: ground-contact signal,
        0 GC (hind leg), 1 not GC, 2 GC and AR, 3 GC and not AR."""
        order, rows = self._order, self._rows
        idx = {s: i for i, s in enumerate(order)}
        active = [False] * len(order)
        active[idx["ft_pos_flex"]] = flex
        active[idx["ft_pos_ext"]] = ext
        active[idx[("gc", "not_gc", "gc_ar", "gc_not_ar")[c]]] = True
        active[idx["pep"]] = pep
        if "aep" in idx:
            active[idx["aep"]] = aep
        sig = None
        for k in range(len(order)):
            if active[k]:
                nxt = rows[k][state]
                if nxt != state:
                    sig = order[k]
                    state = nxt
        return state, sig

    def compiled_tables(self):
        """The controller as arrays for the compiled loop (:mod:`insectmodel.stepping.loop_kernel`):
        states (names), signals (Table 2.4 row order), next-state and signal index of every
        (state, flex, ext, contact signal, pep, aep) combination (-1: no change / not a combination of
        this leg), activation coefficients (state x muscle x [1, l, d, h]) and the scalar constants."""
        states = list(self.table["states"])
        sidx = {s: i for i, s in enumerate(states)}
        hind = self.thr.ar is None
        nxt = np.full((len(states), 2, 2, 4, 2, 2), -1, dtype=np.int64)
        sig = np.full(nxt.shape, -1, dtype=np.int64)
        has_aep = "aep" in self._order and self.thr.aep is not None  # as fast_step's key
        for si, st in enumerate(states):
            for flex in (0, 1):
                for ext in (0, 1):
                    for c in ((0, 1) if hind else (1, 2, 3)):
                        for pep in (0, 1):
                            for aep in ((0, 1) if has_aep else (0,)):
                                new, sg = self.resolve(st, bool(flex), bool(ext), c, bool(pep), bool(aep))
                                nxt[si, flex, ext, c, pep, aep] = sidx[new]
                                sig[si, flex, ext, c, pep, aep] = -1 if sg is None else self._order.index(sg)
        coef = np.array([np.asarray(self._c[s], float) for s in states])
        t, m = self.thr, self.magnitude
        nan = float("nan")
        consts = dict(flex_thr=t.pos_flex_above, ext_thr=t.pos_ext_below, pep_thr=t.pep,
                      aep_thr=t.aep if has_aep else nan, ar_thr=t.ar if not hind else nan,
                      arv_thr=t.ar_flex_velocity if not hind else nan,
                      ld0=m.ld_min, ldw=m.ld_max - m.ld_min, h0=m.h_min, hw=m.h_max - m.h_min,
                      lp=m.l_p, lq=m.l_q, dc=m.d_c, dp=m.d_p, dq=m.d_q)
        flags = dict(hind=hind, has_aep=has_aep, mirror=bool(self.mirror_magnitude))
        return states, list(self._order), nxt, sig, coef, consts, flags

    def fast_step(self):
        """A closure doing update + activations with plain floats (the simulation inner loop)."""
        t = self.thr
        hind = t.ar is None
        m = self.magnitude
        ld0, ldw = m.ld_min, m.ld_max - m.ld_min
        h0, hw = m.h_min, m.h_max - m.h_min
        lp, lq, dc, dp, dq = m.l_p, m.l_q, m.d_c, m.d_p, m.d_q
        mirror_mag = self.mirror_magnitude
        flex_thr, ext_thr, pep_thr = t.pos_flex_above, t.pos_ext_below, t.pep
        aep_thr = t.aep if "aep" in self._order else None
        ar_thr, arv_thr = t.ar, t.ar_flex_velocity
        # per state: flattened coefficient rows (6 x 4) as tuples of floats
        coef = {s: tuple(tuple(float(x) for x in row) for row in c) for s, c in self._c.items()}
        ctl = self

        # The new state depends only on (state, which signals are present): resolved once per
        # combination by applying the present signals' rows in table order, then cached.
        cache = {}
        resolve = self.resolve

        def step(alpha, beta, gamma, gamma_vel, contact):
            if hind:
                c = 0 if contact else 1
            elif contact:
                c = 2 if (gamma < ar_thr and -arv_thr < gamma_vel < arv_thr) else 3
            else:
                c = 1
            key = (ctl.state, gamma > flex_thr, gamma < ext_thr, c, alpha < pep_thr,
                   aep_thr is not None and alpha > aep_thr)
            hit = cache.get(key)
            if hit is None:
                hit = cache[key] = resolve(*key)
            state, sig = hit
            if sig is not None:
                ctl.last_signal = sig
            ctl.state = state
            lv, dv, hv = magnitudes(gamma, beta, mirror_mag, MIRROR_DEG, ld0, ldw, h0, hw, lp, lq, dc, dp, dq)
            return state, [c0 + c1 * lv + c2 * dv + c3 * hv for (c0, c1, c2, c3) in coef[state]]

        return step
