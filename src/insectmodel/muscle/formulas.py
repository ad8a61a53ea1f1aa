"""The characteristic-curve formulas of chapter 3, written once for every code path.

Each function here is one thesis equation, written with operations that work alike on Python floats,
numpy arrays and inside numba-compiled code (``np.exp``, ``np.minimum``, ``np.where``, arithmetic).
Three users evaluate them:

* the numpy curve objects of :mod:`insectmodel.muscle.curves` (fits, tables, figures, the numpy
  reference paths of the simulators) call them on arrays;
* the compiled kernels (:mod:`insectmodel.simulation.kernels`, :mod:`insectmodel.virtual_lab.kernels`)
  call ``numba.njit`` versions of the *same* functions on scalars (:mod:`insectmodel.jit`);
* nothing else re-types a curve: a change of reading (e.g. of eq 3.33) is made here, once.

All constants are arguments (compiled code freezes module globals at compile time, so a constant
read from thesis_reference.yaml must not be a global here), and no function here calls another one
(a compiled function cannot call a plain one). This module does not import numba.

The force-velocity branches are hyperbolae ``fv = c (1 + c) / (v / w + c) - c`` (eq 3.30 with
(c, w) = (c_pos, vmax), eq 3.33 with :func:`fv_lengthening_hyperbola`); the simulators' closed-form
inverse of eq 5.6 (:func:`hyperbola_balance_velocity`) relies on that form, and a test checks that it
inverts :func:`fv_lengthening` / :func:`fv_shortening` (tests/test_muscle_formulas.py), so a changed
branch that is no longer such a hyperbola fails there instead of silently diverging.

Units: mm, mN, s; ``v`` > 0 = CE shortening.
"""

from __future__ import annotations

import numpy as np

TWO_PI = 2.0 * np.pi


def passive_force(length_mm, k1_mN, k2):
    """eq 3.1: PE force (mN) ``k1 exp(k2 L)``; ``k1_mN`` already in mN (Table 4.1 gives uN)."""
    return k1_mN * np.exp(k2 * length_mm)  # eq 3.1


def se_force(extension_mm, k_mN_per_mm2):
    """eq 3.2 / 3.11: SE force (mN) ``k L_SE^2``, 0 when slack."""
    x = np.maximum(extension_mm, 0.0)
    return k_mN_per_mm2 * x * x  # eq 3.11


def se_stiffness(extension_mm, k_mN_per_mm2):
    """dF_SE/dL_SE (mN/mm) = 2 k L_SE, 0 when slack (derivative of eq 3.11)."""
    return 2.0 * k_mN_per_mm2 * np.maximum(extension_mm, 0.0)


def se_extension(force_mN, k_mN_per_mm2):
    """eq 3.3 / 3.14: SE extension (mm) carrying ``force_mN``, ``sqrt(F / k)``; 0 for F <= 0."""
    return np.sqrt(np.maximum(force_mN, 0.0) / k_mN_per_mm2)  # eq 3.3


def force_activation(act, A, B):
    """eq 3.25 = eq 3.32: Gompertz force-activation, F / Fmax = exp(-exp(-A (act - B)))."""
    return np.exp(-np.exp(-A * (act - B)))  # eq 3.25


def fl_frequency(act, curv_hyp, freq_offset, activation_offset):
    """eq 3.28: freq_act (1/mm) = offset + 1 / (curv_hyp (act + act_offset))^2."""
    return freq_offset + 1.0 / (curv_hyp * (act + activation_offset)) ** 2  # eq 3.28


def fl_amplitude(freq_act, intercept, slope):
    """eq 3.27: A_act = intercept - slope freq_act, limited to [0, 1] (section 3.3.4)."""
    return np.minimum(np.maximum(intercept - slope * freq_act, 0.0), 1.0)  # eq 3.27


def fl_amplitude_unclipped(freq_act, intercept, slope):
    """eq 3.27 without the [0, 1] limits."""
    return intercept - slope * freq_act  # eq 3.27


def fl_shape(length_mm, freq_act, amplitude, zero_length_mm):
    """eq 3.29 (read as docs/errata.md "Eq 3.29"): A_act (1 - cos(freq (L - L0))) / 2 on the one hump
    ``L0 - 2 pi / freq < L < L0``, 0 outside."""
    phase = freq_act * (length_mm - zero_length_mm)  # = freq*L - (pi/2 + 2.7 freq) + pi/2, eq 3.29
    inside = (phase < 0.0) & (phase > -TWO_PI)
    return np.where(inside, amplitude * (1.0 - np.cos(phase)) / 2.0, 0.0)  # eq 3.29


def fl_shape_slope(length_mm, freq_act, amplitude, zero_length_mm):
    """d(eq 3.29)/dL (1/mm): A_act freq sin(freq (L - L0)) / 2 on the hump, 0 outside."""
    phase = freq_act * (length_mm - zero_length_mm)
    inside = (phase < 0.0) & (phase > -TWO_PI)
    return np.where(inside, 0.5 * amplitude * freq_act * np.sin(phase), 0.0)


def vmax_of_activation(act, vmax_inf, activation_constant):
    """eq 3.35 (as docs/errata.md "Eq 3.35"): vmax(act) = vmax_inf (1 - exp(-act / constant)), mm/s."""
    return vmax_inf * (1.0 - np.exp(-act / activation_constant))  # eq 3.35


def fv_shortening(v, vmax, c_pos):
    """eq 3.30: Hill hyperbola for shortening (v >= 0): 1 at v = 0, 0 at v = vmax."""
    return c_pos * (1.0 + c_pos) / (v / vmax + c_pos) - c_pos  # eq 3.30


def fv_lengthening_hyperbola(v0, c_neg):
    """(c, w) of the lengthening branch written as ``c (1 + c) / (v / w + c) - c`` (eq 3.33,
    docs/errata.md "Eq 3.33"): curvature c_neg, velocity scale v0."""
    return c_neg, v0


def fv_lengthening(v, v0, c_neg):
    """eq 3.33 normalised to 1 at v = 0 (v <= 0, mm/s): the hyperbola of :func:`fv_lengthening_hyperbola`."""
    return c_neg * (1.0 + c_neg) / (v / v0 + c_neg) - c_neg  # eq 3.33 (bracket, see errata)


def hyperbola_balance_velocity(P, T, c, cw, dd, lengthening):
    """Velocity v of eq 5.6 on one force-velocity branch: ``P fv(v) - dd v = T`` with
    ``fv = c (1 + c) / (v / w + c) - c`` (``cw`` = c w, ``dd`` damping).

    Multiplied by (v + c w) this is ``dd v^2 + beta v - gamma = 0``, beta = c P + dd c w + T,
    gamma = c w (P - T); the shortening (positive, ``lengthening`` False) or lengthening (negative)
    root with the cancellation-free formula.
    """
    beta = c * P + dd * cw + T
    gamma = cw * (P - T)
    sq = np.sqrt(beta * beta + 4.0 * dd * gamma)
    q = -0.5 * (beta + np.copysign(sq, beta))
    return np.where((beta > 0) != lengthening, -gamma / q, q / dd)
