"""The Hill-type model of chapter 3 as the simulation evaluates it: array parameters + eq 5.6.

:class:`ModelParams` holds the Table 4.1 parameters of one *or many* muscle models as numpy arrays
(one entry per simulated element), so that a whole batch of simulations - several trials, several
activation-dynamics candidates, several muscles or configurations - runs as one vectorised
integration.  The curve equations are the chapter-3 ones from :mod:`insectmodel.muscle.curves`
(which broadcast over array-valued parameters); this module adds what only the simulation needs:
the passive damping and the inverse of eq 5.6 for the contractile-element velocity.

Units: length mm, force mN, velocity mm/s (``v`` > 0 = shortening, as in eq 3.30), time s.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from insectmodel.muscle import HillParameters, curves
from insectmodel.muscle import formulas as _f

# Table 4.1 parameters that make up the Hill model (F_max is handled separately, section 5.2.1.4)
HILL_FIELDS = ("k1", "k2", "k3", "A", "B", "curv_hyp", "vmax_inf", "v0", "c_neg", "c_pos")
ALL_FIELDS = HILL_FIELDS + ("Fmax",)


@dataclass(frozen=True)
class ModelParams:
    """Array-valued Hill parameters (Table 4.1 names and units) for a batch of simulations."""

    k1: np.ndarray
    k2: np.ndarray
    k3: np.ndarray
    Fmax: np.ndarray
    A: np.ndarray
    B: np.ndarray
    curv_hyp: np.ndarray
    vmax_inf: np.ndarray
    v0: np.ndarray
    c_neg: np.ndarray
    c_pos: np.ndarray

    @classmethod
    def from_hill(cls, hill: Any) -> "ModelParams":
        """From a :class:`insectmodel.muscle.curves.HillParameters` (or anything with its fields)."""
        return cls(**{f: np.atleast_1d(np.asarray(getattr(hill, f), float)) for f in ALL_FIELDS})

    @classmethod
    def from_mapping(cls, values: dict[str, Any]) -> "ModelParams":
        missing = [f for f in ALL_FIELDS if f not in values]
        if missing:
            raise KeyError(f"Hill parameters lack {', '.join(missing)}")
        return cls(**{f: np.atleast_1d(np.asarray(values[f], float)) for f in ALL_FIELDS})

    @classmethod
    def stack(cls, items: list["ModelParams"]) -> "ModelParams":
        return cls(**{f.name: np.concatenate([getattr(p, f.name) for p in items]) for f in fields(cls)})

    def repeat(self, n: int) -> "ModelParams":
        """Each element repeated n times consecutively (element i -> rows i*n ... i*n+n-1)."""
        return ModelParams(**{f.name: np.repeat(getattr(self, f.name), n) for f in fields(self)})

    def take(self, idx) -> "ModelParams":
        return ModelParams(**{f.name: np.atleast_1d(getattr(self, f.name)[idx]) for f in fields(self)})

    def broadcast(self, n: int) -> "ModelParams":
        return ModelParams(**{f.name: np.broadcast_to(getattr(self, f.name), (n,)).copy() for f in fields(self)})

    def with_values(self, **kw) -> "ModelParams":
        return replace(self, **{k: np.broadcast_to(np.asarray(v, float), self.k1.shape).copy() for k, v in kw.items()})

    def hill(self, i: int) -> HillParameters:
        """Element i as a :class:`HillParameters`."""
        return HillParameters(**{f: float(getattr(self, f)[i]) for f in ALL_FIELDS})

    @property
    def size(self) -> int:
        return int(self.k1.size)


@dataclass(frozen=True)
class Damping:
    """Activation-independent passive damping (section 5.2.1.3), mN s/mm.

    ``lengthening_mN_s_per_mm`` acts for v < 0 (CE lengthening); for shortening it is multiplied by
    ``shortening_factor`` (< 1) so that a muscle shortened by an external force does not push.
    """

    lengthening_mN_s_per_mm: float
    shortening_factor: float

    def __post_init__(self):
        if not self.lengthening_mN_s_per_mm > 0:
            raise ValueError("passive damping must be positive (it makes eq 5.6 solvable at zero activation)")
        if not 0 < self.shortening_factor <= 1:
            raise ValueError("the shortening damping factor must lie in (0, 1]")


class Curves:
    """The chapter-3 curves (:mod:`insectmodel.muscle.curves`) for a batch of array parameters.

    The curve classes are plain numpy formulas, so they broadcast over array-valued parameters.
    Every distinct parameter set is first validated by building the real (scalar) curve objects;
    the batch objects are then built around the arrays (ForceVelocity's scalar-only validation is
    bypassed after that check).
    """

    def __init__(self, p: ModelParams):
        self.p = p
        seen = set()
        for i in range(p.size):
            key = tuple(float(getattr(p, f)[i]) for f in ALL_FIELDS)
            if key not in seen:
                seen.add(key)
                curves.HillCurves.from_parameters(HillParameters(**dict(zip(ALL_FIELDS, key))))
        self._passive = curves.PassiveForce(p.k1, p.k2)
        self._series = curves.SeriesElastic(p.k3)
        self._length = curves.ForceLength(p.curv_hyp)
        fv = object.__new__(curves.ForceVelocity)
        for name, value in (("vmax_inf", p.vmax_inf), ("v0", p.v0), ("c_neg", p.c_neg), ("c_pos", p.c_pos)):
            object.__setattr__(fv, name, value)
        self._velocity = fv

    def passive(self, L):  # eq 3.1 (mN)
        return self._passive.force(L)

    def se_force(self, Lse):  # eq 3.11 (mN)
        return self._series.force(Lse)

    def se_length(self, F):  # eq 3.11 solved for L_SE (mm)
        return self._series.extension(F)

    def force_length(self, act, L):  # eqs 3.27-3.29 (normalised)
        return self._length.relative(np.asarray(L, float), np.asarray(act, float))

    def vmax(self, act):  # eq 3.35 (mm/s)
        return self._velocity.vmax(act)

    def force_velocity(self, v, act):  # eqs 3.30/3.33 factor (1 at v = 0)
        return self._velocity.relative(np.asarray(v, float), np.asarray(act, float))


def ce_force(c: Curves, d: Damping, L, v, act):
    """eq 5.6 plus passive damping: force (mN) of CE || PE at CE length L, shortening velocity v."""
    p = c.p
    damp = np.where(v > 0, d.lengthening_mN_s_per_mm * d.shortening_factor, d.lengthening_mN_s_per_mm) * v
    return p.Fmax * c.force_length(act, L) * c.force_velocity(v, act) + c.passive(L) - damp


def ce_velocity(c: Curves, d: Damping, L, act, target_mN):
    """Solve eq 5.6 (+ damping) for the CE shortening velocity at which CE || PE carries ``target_mN``.

    The active part uses eqs 3.30 (shortening) and 3.33 (lengthening: Hill's continuation and its
    saturating continuation beyond v_j) exactly as :class:`insectmodel.muscle.curves.ForceVelocity`
    evaluates them, with linear damping, so on each part the balance is a quadratic in v, solved in closed
    form by the formulas the integrator uses (:func:`insectmodel.muscle.formulas.hyperbola_balance_velocity`,
    :func:`~insectmodel.muscle.formulas.fv_lengthening_saturated_balance`).  The CE side force is strictly
    decreasing in v (damping > 0), so the solution is unique.
    """
    p = c.p
    P = np.maximum(p.Fmax * c.force_length(act, L), 0.0)  # isometric active force (mN)
    T = target_mN - c.passive(L)  # what active force + damping must carry
    ds = d.lengthening_mN_s_per_mm * d.shortening_factor
    dl = d.lengthening_mN_s_per_mm
    vm = c.vmax(act)
    cp = p.c_pos
    with np.errstate(divide="ignore", invalid="ignore"):
        # shortening (v >= 0, T <= P): P (cp (1+cp) / (v/vm + cp) - cp) - ds v = T (valid also for vm -> 0)
        v_pos = _f.hyperbola_balance_velocity(P, T, cp, cp * vm, ds)
        # lengthening (v < 0, T > P), eq 3.33 as Hill's continuation (docs/errata.md "Eq 3.33 revisited"):
        # the root in (-c_L v0, 0) of the hyperbolic part, and beyond v_j the saturating continuation
        cl, v0 = _f.fv_lengthening_hyperbola(p.v0, p.c_neg)  # (c, w) of the hyperbolic part
        v_neg = _f.hyperbola_balance_velocity(P, T, cl, cl * v0, dl)
        v_j, f_j, w_j = curves.ForceVelocity.lengthening_cap(p.v0, p.c_neg)
        v_sat = _f.fv_lengthening_saturated_balance(P, T, dl, v_j, f_j, w_j, curves.LENGTHENING_MAX_FACTOR)[0]
        v_neg = np.where(v_neg >= v_j, v_neg, v_sat)
    return np.where(T > P, v_neg, v_pos)


class StageModel:
    """eq 5.6 at one fixed activation, for the implicit integrator's Newton iterations.

    The activation-dependent factors (force-length amplitude and frequency, eqs 3.27/3.28, and
    v_max, eq 3.35) are evaluated once per stage with :mod:`insectmodel.muscle.curves`; each
    iteration then needs only the length-dependent parts.  :meth:`velocity` returns the CE
    shortening velocity that balances the SE force and its derivative with respect to the CE length
    (implicit-function theorem), used for Newton's method.
    """

    def __init__(self, c: Curves, d: Damping, act, rest_mm, lse_counter_mm):
        p = c.p
        self.c, self.d, self.p = c, d, p
        self.rest = rest_mm
        self.lse_c = lse_counter_mm
        self.k1 = p.k1 * 1e-3  # uN -> mN (eq 3.1)
        self.ks = p.k3 * 1e3  # N/mm^2 -> mN/mm^2 (eq 3.11)
        self.L0 = curves.FL_ZERO_LENGTH_MM
        self.ds = d.lengthening_mN_s_per_mm * d.shortening_factor
        self.dl = d.lengthening_mN_s_per_mm
        # eq 3.33 as Hill's continuation: curvature -c_neg, velocity scale v0 (errata "Eq 3.33 revisited"),
        # then the saturating continuation beyond v_j
        self.c_l, w_l = _f.fv_lengthening_hyperbola(p.v0, p.c_neg)  # eq 3.33 as c (1 + c) / (v / w + c) - c
        self.cw_l = self.c_l * w_l
        self.c1w_l = self.c_l * (1.0 + self.c_l) * w_l
        self.v_j, self.f_j, self.w_j = curves.ForceVelocity.lengthening_cap(p.v0, p.c_neg)
        self.f_max = curves.LENGTHENING_MAX_FACTOR
        self.any_isotonic = bool(np.any(np.isfinite(self.lse_c)))
        self.set_factors(self.activation_factors(act))

    def activation_factors(self, act) -> tuple[np.ndarray, ...]:
        """The activation-dependent factors for activations ``act`` of shape (n_el,) or (n_stages, n_el):
        (freq_act, A_act, c_pos vmax, c_pos (1 + c_pos) vmax)."""
        p = self.p
        fl = self.c._length
        freq = fl.frequency(act)  # eq 3.28
        amp = fl.amplitude_of_frequency(freq)  # eq 3.27, limited to [0, 1]
        # vmax(0) = 0 (eq 3.35): keep it positive so the quadratic never degenerates (1e-9 mm/s)
        vm = np.maximum(self.c.vmax(act), 1e-9)
        return freq, amp, p.c_pos * vm, p.c_pos * (1.0 + p.c_pos) * vm

    def set_factors(self, factors) -> "StageModel":
        """Switch to another activation (a tuple from :meth:`activation_factors`, one row each)."""
        self.freq, self.amp, self.cw_s, self.c1w_s = factors
        return self

    def velocity(self, L):
        """CE shortening velocity (mm/s) balancing the SE force at CE length L, and dv/dL (1/s).

        Both branches of eq 5.6 + damping (eq 3.30 for v >= 0, eq 3.33 for v < 0) have the form
        ``P (c (1 + c) / (v / w + c) - c) - dd v = T`` with (c, w, dd) = (c_pos, vmax, d_short) or
        (-c_neg, v0, d_long) (eq 3.33 as Hill's continuation, docs/errata.md "Eq 3.33 revisited");
        multiplied by (v + c w) this is ``dd v^2 + beta v - gamma = 0``, whose positive (shortening) root
        or, when lengthening, root in (-c w, 0) is taken with the cancellation-free formula; beyond
        ``v_j`` the lengthening branch is the saturating continuation (as in the curves).  Call inside ``np.errstate(all="ignore")``.
        """
        p = self.p
        fl = _f.fl_shape(L, self.freq, self.amp, self.L0)  # eq 3.29
        fl_L = _f.fl_shape_slope(L, self.freq, self.amp, self.L0)
        P = p.Fmax * fl
        pf = _f.passive_force(L, self.k1, p.k2)  # eq 3.1
        x = self.rest - L
        if self.any_isotonic:
            held = x < self.lse_c  # at rest length (isometric part of the servo)
            lse = np.maximum(np.minimum(x, self.lse_c), 0.0)
            kse = np.where(held, _f.se_stiffness(lse, self.ks), 0.0)
        else:
            lse = np.maximum(x, 0.0)
            kse = _f.se_stiffness(lse, self.ks)
        T = _f.se_force(lse, self.ks) - pf  # eq 3.11 minus the PE force
        lengthening = T > P
        if lengthening.any():
            c = np.where(lengthening, self.c_l, p.c_pos)
            cw = np.where(lengthening, self.cw_l, self.cw_s)  # c * w
            c1w = np.where(lengthening, self.c1w_l, self.c1w_s)  # c (1 + c) w
            dd = np.where(lengthening, self.dl, self.ds)
        else:  # all shortening (or isometric)
            c, cw, c1w, dd = p.c_pos, self.cw_s, self.c1w_s, self.ds
        v = _f.hyperbola_balance_velocity(P, T, c, cw, dd)  # eq 5.6 on the hyperbolic part of the branch
        den = v + cw
        tq = c1w / den
        dF_dv = -P * tq / den - dd  # slope of eq 5.6 + damping (< 0)
        dF_dL = p.Fmax * fl_L * (tq - c) + p.k2 * pf  # (tq - c) = fv, eqs 3.30 / 3.33
        if lengthening.any():
            # beyond v_j eq 3.33 continues as a saturating hyperbola (curves.ForceVelocity.lengthening_cap)
            sat = lengthening & (v < self.v_j)
            if sat.any():
                v_s, fv_s, dfv_s = _f.fv_lengthening_saturated_balance(P, T, dd, self.v_j, self.f_j, self.w_j,
                                                                       self.f_max)
                v = np.where(sat, v_s, v)
                dF_dv = np.where(sat, P * dfv_s - dd, dF_dv)
                dF_dL = np.where(sat, p.Fmax * fl_L * fv_s + p.k2 * pf, dF_dL)
        return v, (kse + dF_dL) / -dF_dv
