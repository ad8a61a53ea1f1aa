"""The characteristic curves of the Hill-type extensor tibiae model (thesis chapter 3).

Each curve is a small immutable object holding its own parameters (in the spirit of OpenSim's
``Function`` objects), with vectorised numpy methods that accept floats or arrays:

=====================  =====================================  ===========================
curve                  parameters (Table 4.1 names)            thesis equations
=====================  =====================================  ===========================
:class:`PassiveForce`    k1 [uN], k2 [1/mm]                    eq 3.1
:class:`SeriesElastic`   k3 [N/mm^2]                           eqs 3.2-3.9, 3.11-3.21
:class:`ForceActivation` Fmax [mN], A, B                       eq 3.25 = eq 3.32
:class:`ForceLength`     curv_hyp                              eqs 3.26-3.29
:class:`ForceVelocity`   vmax_inf [mm/s], v0 [mm/s], c_neg,     eqs 3.30-3.35
                         c_pos (fixed 0.5)
=====================  =====================================  ===========================

Conventions (used by every curve):

* lengths are **absolute** muscle (fibre) lengths in mm (rest length :data:`REST_LENGTH_MM`,
  working range :data:`WORKING_RANGE_MM`); a trace's ``length_mm`` is relative to rest length,
  so add the animal's rest length first;
* ``act`` is the normalised activation; for fixed-frequency stimulation the thesis uses
  ``act = stimulation frequency / 200 Hz`` (:func:`activation_from_frequency`);
* ``v`` in :class:`ForceVelocity` is the contractile-element **shortening** velocity in mm/s
  (positive = shortening, negative = lengthening), i.e. ``v = -d(length)/dt``;
* forces are in mN where a method is called ``force``; methods called ``relative`` return force
  normalised by Fmax (force-length, force-activation) or the dimensionless force-velocity factor
  (1 at v = 0), as the thesis's model works with normalised force (sections 3.3.3, 5.2.1.3).

The printed equations 3.29, 3.31/3.34, 3.33 and 3.35 contradict the thesis's own numbers; the forms
implemented here and the numerical evidence for them are in ``docs/errata.md`` (sections
"Eq 3.29", "Eqs 3.31 and 3.34", "Eq 3.33", "Eq 3.35"). Every fixed constant is read from
``thesis_reference.yaml`` (item ``hill_model_constants``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from insectmodel.muscle import formulas as _f
from insectmodel.reference import item

if TYPE_CHECKING:  # pragma: no cover
    from insectmodel.muscle.parameters import HillParameters

_C = item("hill_model_constants")
_FL = _C["force_length"]
_FV = _C["force_velocity"]

REST_LENGTH_MM: float = float(_C["rest_length_mm"]["value"])
"""Extensor rest length (90 deg femur-tibia angle), mm."""
WORKING_RANGE_MM: tuple[float, float] = tuple(float(x) for x in _C["working_range_mm"]["value"])
"""Physiological working range of muscle length, mm."""
FULL_ACTIVATION_FREQUENCY_HZ: float = float(_C["full_activation_frequency_hz"]["value"])
"""Stimulation frequency that corresponds to activation 1 (section 3.3.3)."""

FL_ZERO_LENGTH_MM: float = float(_FL["zero_force_length_mm"])  # eqs 3.26/3.29
FL_AMPLITUDE_INTERCEPT: float = float(_FL["amplitude_intercept"])  # eq 3.27
FL_AMPLITUDE_SLOPE: float = float(_FL["amplitude_slope"])  # eq 3.27
FL_FREQ_OFFSET: float = float(_FL["freq_offset"])  # eq 3.28
FL_ACTIVATION_OFFSET: float = float(_FL["activation_offset"])  # eq 3.28
VMAX_ACTIVATION_CONSTANT: float = float(_FV["vmax_activation_constant"])  # eq 3.35
C_POS: float = float(item("table_4_1")["fixed"]["c_pos"]["value"])  # section 3.3.5
LENGTHENING_HYPERBOLA_MAX: float = 2.25
LENGTHENING_MAX_FACTOR: float = 3.0
"""Model choices, not thesis numbers (docs/errata.md "Eq 3.33 revisited").  Eq 3.33 read as Hill's
continuation rises without bound towards its pole at v = c_neg v0; it is used as printed up to the factor
2.25 (= 1.8 / 0.8: the thesis's largest counter-force over the 80 % fatigue floor of section 3.2.4, the
largest F2/F1 an admitted lengthening release can have) and continued beyond by a second, saturating
hyperbola that joins it with the same slope (C1) and levels off at 3.0 x F_iso (the muscle yields), above the
~1.25 x force transient of the lever at a release on top of 2.25 (a plateau at 2.5 let D's 1.8 x release
yield during that transient).  Without a plateau an almost inactive muscle could not be stretched faster
than -c_neg v0."""

_UN_TO_MN = 1e-3  # k1 is tabulated in uN
_N_TO_MN = 1e3  # k3 is tabulated in N/mm^2

__all__ = [
    "REST_LENGTH_MM",
    "WORKING_RANGE_MM",
    "FULL_ACTIVATION_FREQUENCY_HZ",
    "C_POS",
    "activation_from_frequency",
    "PassiveForce",
    "SeriesElastic",
    "ForceActivation",
    "ForceLength",
    "ForceVelocity",
    "HillCurves",
]


def activation_from_frequency(frequency_hz):
    """Normalised activation of a fixed-frequency train: frequency / 200 Hz (section 3.3.3)."""
    return np.asarray(frequency_hz, dtype=float) / FULL_ACTIVATION_FREQUENCY_HZ


def _out(x):
    """Return a Python float for 0-d results, the array otherwise."""
    return float(x) if np.ndim(x) == 0 else x


# ----------------------------------------------------------------------------------------------
# passive force (parallel elasticity)


@dataclass(frozen=True)
class PassiveForce:
    """Steady-state passive force of the parallel elastic element, eq 3.1: ``F = k1 * exp(k2 * L)``.

    ``k1`` in uN (as in Table 4.1), ``k2`` in 1/mm; ``L`` absolute muscle length in mm; force in mN.
    """

    k1: float
    k2: float

    def force(self, length_mm):
        """Passive force (mN) at absolute length ``length_mm`` (eq 3.1)."""
        return _out(_f.passive_force(np.asarray(length_mm, dtype=float), self.k1 * _UN_TO_MN, self.k2))  # eq 3.1

    def stiffness(self, length_mm):
        """dF/dL in mN/mm."""
        return _out(self.k2 * np.asarray(self.force(length_mm)))

    def length(self, force_mN):
        """Inverse of eq 3.1: the length (mm) at which the passive force equals ``force_mN`` (> 0)."""
        f = np.asarray(force_mN, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            return _out(np.log(f / (self.k1 * _UN_TO_MN)) / self.k2)


# ----------------------------------------------------------------------------------------------
# series elasticity


@dataclass(frozen=True)
class SeriesElastic:
    """Quadratic series-elastic spring, eqs 3.2/3.11: ``F = k3 * L_SE^2`` (``L_SE`` = extension >= 0).

    ``k3`` in N/mm^2 (Table 4.1); extension in mm; force in mN. A slack spring (extension <= 0)
    carries no force. ``m = 1/sqrt(k)`` of eqs 3.3-3.4 is :attr:`m` (mm per sqrt(mN)).
    """

    k3: float

    @property
    def k_mN_per_mm2(self) -> float:
        return self.k3 * _N_TO_MN

    @property
    def m(self) -> float:
        """eq 3.4: m = 1 / sqrt(k), in mm / sqrt(mN)."""
        return 1.0 / np.sqrt(self.k_mN_per_mm2)

    def force(self, extension_mm):
        """Spring force (mN) at extension ``extension_mm`` (eq 3.2; 0 when slack)."""
        return _out(_f.se_force(np.asarray(extension_mm, dtype=float), self.k_mN_per_mm2))  # eq 3.2 / 3.11

    def extension(self, force_mN):
        """Extension (mm) that carries ``force_mN`` (eq 3.3 / 3.14: L_SE = m * sqrt(F)); 0 for F <= 0."""
        return _out(_f.se_extension(np.asarray(force_mN, dtype=float), self.k_mN_per_mm2))  # eq 3.3

    def stiffness(self, extension_mm):
        """dF/dL_SE (mN/mm) = 2 k L_SE (0 when slack)."""
        return _out(_f.se_stiffness(np.asarray(extension_mm, dtype=float), self.k_mN_per_mm2))

    def length_step(self, f1_mN, f2_mN):
        """Length change of the spring when its force goes from F1 to F2 (eq 3.6): m (sqrt F1 - sqrt F2).

        Positive when the spring shortens (F2 < F1), as ``L1 - L2`` in Fig 3.2.
        """
        return _out(self.m * (np.sqrt(np.asarray(f1_mN, float)) - np.sqrt(np.asarray(f2_mN, float))))  # eq 3.6

    @staticmethod
    def k3_from_m(m):
        """eq 3.4 with units: k3 (N/mm^2) from m (mm / sqrt(mN))."""
        return _out(1.0 / np.asarray(m, dtype=float) ** 2 / _N_TO_MN)


# ----------------------------------------------------------------------------------------------
# force-activation


@dataclass(frozen=True)
class ForceActivation:
    """Isometric force at rest length vs activation, Gompertz eq 3.25 (= eq 3.32):
    ``F = Fmax * exp(-exp(-A * (act - B)))``.

    ``Fmax`` in mN (force at activation 1 = 200 Hz, section 3.3.3; strictly the Gompertz
    asymptote, which it approaches within 1 % at act 1 for Table 4.1's A and B).
    """

    Fmax: float
    A: float
    B: float

    def relative(self, act):
        """F / Fmax (eq 3.25 / 3.32)."""
        a = np.asarray(act, dtype=float)
        return _out(_f.force_activation(a, self.A, self.B))  # eq 3.25

    def force(self, act):
        """Isometric force in mN at rest length (eq 3.25)."""
        return _out(self.Fmax * np.asarray(self.relative(act)))

    def activation(self, force_mN):
        """Inverse of eq 3.25: the activation that gives ``force_mN`` (0 < F < Fmax)."""
        r = np.asarray(force_mN, dtype=float) / self.Fmax
        with np.errstate(divide="ignore", invalid="ignore"):
            return _out(self.B - np.log(-np.log(r)) / self.A)

    def half_max_activation(self) -> float:
        """Activation at which F = Fmax / 2 (section 4.3.3)."""
        return float(self.B - np.log(np.log(2.0)) / self.A)


# ----------------------------------------------------------------------------------------------
# force-length


@dataclass(frozen=True)
class ForceLength:
    """Active force-length curve normalised by Fmax, eqs 3.26-3.29 with the single parameter ``curv_hyp``.

    * eq 3.28: ``freq_act = 2.5 + 1 / (curv_hyp * (act + 0.005))^2``
    * eq 3.27: ``A_act = 2.7 - 0.7 * freq_act``, limited to [0, 1] (section 3.3.4: "constrain A_act
      to lie between 0 and 1")
    * eq 3.29 (read as the text describes it, see docs/errata.md "Eq 3.29"):
      ``F = A_act * (1 + sin(freq_act * L - (pi/2 + 2.7 * freq_act))) / 2
      = A_act * (1 - cos(freq_act * (L - 2.7))) / 2``,
      which is 0 at L = 2.7 mm for every activation and peaks at ``L = 2.7 - pi / freq_act``.

    Outside the one sine hump ``2.7 - 2 pi / freq_act < L < 2.7`` the force is 0 (the periodic sine
    continuation has no physical meaning; with freq_act >= 2.5 the hump covers 0.19-2.7 mm).
    """

    curv_hyp: float

    def frequency(self, act):
        """freq_act (1/mm), eq 3.28."""
        a = np.asarray(act, dtype=float)
        return _out(_f.fl_frequency(a, self.curv_hyp, FL_FREQ_OFFSET, FL_ACTIVATION_OFFSET))  # eq 3.28

    @staticmethod
    def amplitude_of_frequency(freq_act, clip: bool = True):
        """A_act of eq 3.27 (clipped to [0, 1] unless ``clip=False``)."""
        f = np.asarray(freq_act, dtype=float)
        if clip:
            return _out(_f.fl_amplitude(f, FL_AMPLITUDE_INTERCEPT, FL_AMPLITUDE_SLOPE))  # eq 3.27
        return _out(_f.fl_amplitude_unclipped(f, FL_AMPLITUDE_INTERCEPT, FL_AMPLITUDE_SLOPE))

    def amplitude(self, act, clip: bool = True):
        """A_act (peak normalised force) at activation ``act`` (eqs 3.27-3.28)."""
        return self.amplitude_of_frequency(self.frequency(act), clip)

    def peak_length(self, act):
        """Length (mm) of the curve's maximum: 2.7 - pi / freq_act."""
        return _out(FL_ZERO_LENGTH_MM - np.pi / np.asarray(self.frequency(act)))

    @staticmethod
    def shape(length_mm, freq_act, amplitude=None):
        """Eq 3.26/3.29 for a given ``freq_act``; amplitude from eq 3.27 unless given (eq 3.26's A*_act)."""
        L = np.asarray(length_mm, dtype=float)
        f = np.asarray(freq_act, dtype=float)
        amp = ForceLength.amplitude_of_frequency(f) if amplitude is None else np.asarray(amplitude, float)
        return _out(_f.fl_shape(L, f, amp, FL_ZERO_LENGTH_MM))  # eq 3.29: (1 + sin(phase - pi/2)) / 2

    def relative(self, length_mm, act):
        """Normalised active isometric force F/Fmax at absolute length ``length_mm`` and activation ``act``."""
        if isinstance(length_mm, float) and isinstance(act, float):  # scalar fast path (simulator steps)
            f = _f.fl_frequency(act, self.curv_hyp, FL_FREQ_OFFSET, FL_ACTIVATION_OFFSET)  # eq 3.28
            amp = _f.fl_amplitude(f, FL_AMPLITUDE_INTERCEPT, FL_AMPLITUDE_SLOPE)  # eq 3.27
            return float(_f.fl_shape(length_mm, f, amp, FL_ZERO_LENGTH_MM))  # eq 3.29
        return self.shape(length_mm, self.frequency(act))


# ----------------------------------------------------------------------------------------------
# force-velocity


@dataclass(frozen=True)
class ForceVelocity:
    """Force-velocity factor (1 at v = 0), eqs 3.30-3.35.

    * shortening (v >= 0), Hill hyperbola eq 3.30 with ``vmax(act)``:
      ``fv = c_pos (1 + c_pos) / (v / vmax + c_pos) - c_pos`` (0 at v = vmax);
    * ``vmax(act) = vmax_inf * (1 - exp(-act / 0.3))`` (eq 3.35 as the text's numbers require,
      see docs/errata.md "Eq 3.35");
    * lengthening (v < 0), eq 3.33 in the only reading under which Table 4.1's v0 and c_neg hold both
      lengthening counter-forces of section 3.2.4 (1.2 and 1.8 x F_iso; docs/errata.md "Eq 3.33
      revisited", :mod:`insectmodel.muscle.lengthening_readings`): Hill's hyperbola continued into
      lengthening with curvature ``c_L = -c_neg`` (> 0) and velocity scale ``v0``,
      ``fv = c_L (1 + c_L) / (v / v0 + c_L) - c_L``; 1 at v = 0, rising towards a pole at
      ``v = -c_L v0``.  It is used up to ``fv = LENGTHENING_HYPERBOLA_MAX`` (2.25 = 1.8 / 0.8) at
      ``v_j`` and continued by a saturating hyperbola with the same slope there, levelling off at
      ``LENGTHENING_MAX_FACTOR`` (3.0; the muscle yields above), so the curve is finite, C1 and strictly
      monotone (:meth:`lengthening_cap`).

    The muscle force is ``F_A * fv`` (eqs 3.31/3.33 with the scaling bracketed, docs/errata.md
    "Eqs 3.31 and 3.34"), or ``fl(act, L) * fv`` in the simulation's eq 5.6.
    """

    vmax_inf: float
    v0: float
    c_neg: float
    c_pos: float = C_POS

    def __post_init__(self):
        if not self.c_neg < 0.0:
            raise ValueError(f"ForceVelocity: c_neg must be < 0 (lengthening curvature -c_neg > 0, eq 3.33), "
                             f"got {self.c_neg!r}")
        if not (self.v0 > 0 and self.vmax_inf > 0 and self.c_pos > 0):
            raise ValueError(f"ForceVelocity: vmax_inf, v0 and c_pos must be positive, got "
                             f"vmax_inf={self.vmax_inf!r}, v0={self.v0!r}, c_pos={self.c_pos!r}")

    def vmax(self, act):
        """Maximum shortening velocity (mm/s) at activation ``act`` (eq 3.35, corrected)."""
        a = np.asarray(act, dtype=float)
        return _out(_f.vmax_of_activation(a, self.vmax_inf, VMAX_ACTIVATION_CONSTANT))  # eq 3.35

    @staticmethod
    def shortening(v, vmax, c_pos=C_POS):
        """Hill hyperbola eq 3.30 (v >= 0, mm/s): 1 at v = 0, 0 at v = vmax, -> -c_pos for v >> vmax."""
        v = np.asarray(v, dtype=float)
        vmax = np.maximum(np.asarray(vmax, dtype=float), 1e-300)
        return _out(_f.fv_shortening(v, vmax, c_pos))  # eq 3.30

    @staticmethod
    def lengthening_cap(v0, c_neg):
        """(v_j mm/s, f_j, w mm/s) of the lengthening branch's saturating continuation: eq 3.33 (Hill's
        continuation) reaches f_j = :data:`LENGTHENING_HYPERBOLA_MAX` at v_j; for v < v_j
        ``fv = F_M - (F_M - f_j) w / (w + v_j - v)`` (F_M = :data:`LENGTHENING_MAX_FACTOR`), whose slope at
        v_j equals the hyperbola's (:func:`insectmodel.muscle.formulas.fv_lengthening_cap`)."""
        f_j = LENGTHENING_HYPERBOLA_MAX
        v_j, w = _f.fv_lengthening_cap(np.asarray(v0, dtype=float), np.asarray(c_neg, dtype=float), f_j,
                                       LENGTHENING_MAX_FACTOR)
        return v_j, f_j + 0.0 * v_j, w

    @staticmethod
    def lengthening(v, v0, c_neg):
        """Lengthening branch eq 3.33 (v <= 0, mm/s): 1 at v = 0, Hill hyperbola with curvature -c_neg
        and velocity scale v0 up to the factor 2.25, then the saturating C1 continuation to 3.0
        (class docstring, :meth:`lengthening_cap`, :func:`insectmodel.muscle.formulas.fv_lengthening`)."""
        v = np.asarray(v, dtype=float)
        v_j, f_j, w = ForceVelocity.lengthening_cap(v0, c_neg)
        return _out(_f.fv_lengthening(v, v0, np.asarray(c_neg, dtype=float), v_j, f_j, w,
                                      LENGTHENING_MAX_FACTOR))  # eq 3.33 (errata "Eq 3.33 revisited")

    def relative(self, v, act):
        """Force-velocity factor at shortening velocity ``v`` (mm/s) and activation ``act``."""
        if isinstance(v, float) and isinstance(act, float):  # scalar fast path (simulator steps)
            if v >= 0.0:
                vm = max(float(_f.vmax_of_activation(act, self.vmax_inf, VMAX_ACTIVATION_CONSTANT)), 1e-300)  # eq 3.35
                return float(_f.fv_shortening(v, vm, self.c_pos))  # eq 3.30
            return float(self.lengthening(v, self.v0, self.c_neg))  # eq 3.33
        v = np.asarray(v, dtype=float)
        vm = np.maximum(np.asarray(self.vmax(act), dtype=float), 1e-300)
        vs = np.maximum(v, 0.0)
        vl = np.minimum(v, 0.0)
        short = _f.fv_shortening(vs, vm, self.c_pos)  # eq 3.30
        length = self.lengthening(vl, self.v0, self.c_neg)  # eq 3.33
        return _out(np.where(v >= 0.0, short, length))

    def velocity(self, fv, act):
        """Inverse: shortening velocity (mm/s) at which the factor equals ``fv``.

        ``fv`` in (-c_pos, LENGTHENING_MAX_FACTOR); fv <= -c_pos gives +inf, fv >= the maximum -inf (the
        muscle yields).  Every load below 3 x the isometric force has a finite velocity.
        """
        f = np.asarray(fv, dtype=float)
        vm = np.asarray(self.vmax(act), dtype=float)
        v_j, f_j, w = self.lengthening_cap(self.v0, self.c_neg)
        with np.errstate(divide="ignore", invalid="ignore"):
            u_short = self.c_pos * (1.0 + self.c_pos) / (f + self.c_pos) - self.c_pos  # eq 3.30 solved for v/vmax
            v_long = _f.fv_lengthening_velocity(f, self.v0, np.asarray(self.c_neg, dtype=float), v_j, f_j, w,
                                                LENGTHENING_MAX_FACTOR)  # eq 3.33 solved for v
            v = np.where(f <= 1.0, u_short * vm, v_long)
        v = np.where(f <= -self.c_pos, np.inf, v)
        return _out(v)


# ----------------------------------------------------------------------------------------------
# the set of curves of one muscle


@dataclass(frozen=True)
class HillCurves:
    """All characteristic curves of one muscle, built from its :class:`HillParameters`."""

    passive: PassiveForce
    series: SeriesElastic
    activation: ForceActivation
    length: ForceLength
    velocity: ForceVelocity

    @classmethod
    def from_parameters(cls, p: "HillParameters") -> "HillCurves":
        return cls(
            passive=PassiveForce(p.k1, p.k2),
            series=SeriesElastic(p.k3),
            activation=ForceActivation(p.Fmax, p.A, p.B),
            length=ForceLength(p.curv_hyp),
            velocity=ForceVelocity(p.vmax_inf, p.v0, p.c_neg, p.c_pos),
        )

    @property
    def Fmax(self) -> float:
        return self.activation.Fmax

    def isometric_active_force(self, length_mm, act):
        """Active isometric force (mN) of the force-length model: Fmax * fl(act, L) (eq 3.29)."""
        return _out(self.Fmax * np.asarray(self.length.relative(length_mm, act)))

    def contractile_force(self, length_mm, v, act):
        """Eq 5.6 without the passive part, in mN: Fmax * fl(act, L) * fv(v, act)."""
        return _out(self.Fmax * np.asarray(self.length.relative(length_mm, act))
                    * np.asarray(self.velocity.relative(v, act)))
