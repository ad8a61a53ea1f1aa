"""The characteristic-curve formulas of chapter 3, written once for every code path.

Each function here is one thesis equation, written with operations that work alike on Python floats,
numpy arrays and inside numba-compiled code (``np.exp``, ``np.minimum``, :func:`where_`, arithmetic).
Three users evaluate them:

* the numpy curve objects of :mod:`insectmodel.muscle.curves` (fits, tables, figures, the numpy
  reference paths of the simulators) call them on arrays;
* the compiled kernels (:mod:`insectmodel.simulation.kernels`, :mod:`insectmodel.virtual_lab.kernels`)
  call ``numba.njit`` versions of the *same* functions on scalars (:mod:`insectmodel.jit`);
* nothing else re-types a curve: a change of reading (e.g. of eq 3.33) is made here, once.

All constants are arguments (compiled code freezes module globals at compile time, so a constant
read from thesis_reference.yaml must not be a global here), and no function here calls another one
(a compiled function cannot call a plain one), except :func:`where_`, which :mod:`insectmodel.jit`
makes compilable (a plain selection on scalars there). This module does not import numba.

The force-velocity branches are hyperbolae ``fv = c (1 + c) / (v / w + c) - c`` (eq 3.30 with
(c, w) = (c_pos, vmax); eq 3.33 read as Hill's continuation with :func:`fv_lengthening_hyperbola` down
to ``v_j``, continued by a saturating hyperbola beyond, :func:`fv_lengthening_cap`); the simulators'
closed-form inverse of eq 5.6 is :func:`hyperbola_balance_velocity` on the hyperbolic parts and
:func:`fv_lengthening_saturated_balance` beyond ``v_j``, and a test checks that together they invert
:func:`fv_lengthening` / :func:`fv_shortening` (tests/test_simulation_compiled.py), so a changed
branch without its inverse fails there instead of silently diverging.  The per-muscle constants of
the continuation (v_j, w) are computed once by the caller (numpy) and passed in, so every path uses
the same bits.

Units: mm, mN, s; ``v`` > 0 = CE shortening.
"""

from __future__ import annotations

import numpy as np


def where_(condition, x, y):
    """np.where; inside compiled code on scalars a plain selection (insectmodel.jit registers it), so no
    0-d array is allocated. The same bits either way: a selection does no arithmetic."""
    return np.where(condition, x, y)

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
    return where_(inside, amplitude * (1.0 - np.cos(phase)) / 2.0, 0.0)  # eq 3.29


def fl_shape_slope(length_mm, freq_act, amplitude, zero_length_mm):
    """d(eq 3.29)/dL (1/mm): A_act freq sin(freq (L - L0)) / 2 on the hump, 0 outside."""
    phase = freq_act * (length_mm - zero_length_mm)
    inside = (phase < 0.0) & (phase > -TWO_PI)
    return where_(inside, 0.5 * amplitude * freq_act * np.sin(phase), 0.0)


def vmax_of_activation(act, vmax_inf, activation_constant):
    """eq 3.35 (as docs/errata.md "Eq 3.35"): vmax(act) = vmax_inf (1 - exp(-act / constant)), mm/s."""
    return vmax_inf * (1.0 - np.exp(-act / activation_constant))  # eq 3.35


def fv_shortening(v, vmax, c_pos):
    """eq 3.30: Hill hyperbola for shortening (v >= 0): 1 at v = 0, 0 at v = vmax."""
    return c_pos * (1.0 + c_pos) / (v / vmax + c_pos) - c_pos  # eq 3.30


def fv_lengthening_hyperbola(v0, c_neg):
    """(c, w) of the hyperbolic part of the lengthening branch written as ``c (1 + c) / (v / w + c) - c``
    (eq 3.33 as Hill's continuation, docs/errata.md "Eq 3.33 revisited"): curvature ``-c_neg`` (> 0),
    velocity scale v0.  Valid for ``v_j <= v <= 0`` (:func:`fv_lengthening_cap`)."""
    return -c_neg, v0


def fv_lengthening_cap(v0, c_neg, f_hyp_max, f_max):
    """(v_j mm/s, w mm/s) of the lengthening branch's saturating continuation (docs/errata.md "Eq 3.33
    revisited"): eq 3.33 read as Hill's continuation, ``h(v) = c_L (1 + c_L) / (v / v0 + c_L) - c_L``
    with ``c_L = -c_neg``, reaches ``f_hyp_max`` (2.25) at ``v_j``; beyond,
    ``fv = f_max - (f_max - f_hyp_max) w / (w + v_j - v)``, whose slope at v_j equals h's (C1) and which
    levels off at ``f_max`` (3.0).  Per muscle constants: callers evaluate this once (numpy) and pass
    (v_j, w) to :func:`fv_lengthening` and its inverses."""
    cl = -c_neg
    v_j = v0 * (cl * (1.0 + cl) / (f_hyp_max + cl) - cl)  # eq 3.33 (Hill continuation) solved for v
    slope = cl * (1.0 + cl) / (v0 * (v_j / v0 + cl) ** 2)  # |dh/dv| at v_j
    w = (f_max - f_hyp_max) / slope
    return v_j, w


def fv_lengthening(v, v0, c_neg, v_j, f_j, w, f_max):
    """eq 3.33, lengthening branch (v <= 0, mm/s; docs/errata.md "Eq 3.33 revisited"): 1 at v = 0, Hill's
    hyperbola with curvature ``c_L = -c_neg`` and velocity scale v0 down to ``v_j`` (where it reaches
    ``f_j``), then the saturating C1 continuation to ``f_max``; (v_j, w) from :func:`fv_lengthening_cap`."""
    cl = -c_neg
    vh = np.maximum(v, v_j)
    hyp = cl * (1.0 + cl) / (vh / v0 + cl) - cl  # eq 3.33 (Hill continuation)
    e = np.maximum(v_j - v, 0.0)
    sat = f_max - (f_max - f_j) * w / (w + e)  # saturating continuation beyond v_j
    return where_(v >= v_j, hyp, sat)


def fv_lengthening_velocity(f, v0, c_neg, v_j, f_j, w, f_max):
    """Inverse of :func:`fv_lengthening`: the (negative) shortening velocity at which the lengthening
    factor equals ``f`` (1 <= f); ``-inf`` for f >= f_max (the muscle yields).  Call inside
    ``np.errstate(divide="ignore", invalid="ignore")`` on arrays."""
    cl = -c_neg
    u = cl * (1.0 + cl) / (f + cl) - cl  # eq 3.33 (Hill continuation) solved for v / v0
    v_sat = v_j - w * ((f_max - f_j) / (f_max - f) - 1.0)  # the saturating continuation solved for v
    v = where_(f <= f_j, u * v0, v_sat)
    return where_(f >= f_max, -np.inf, v)


def fv_lengthening_saturated_balance(P, T, dd, v_j, f_j, w, f_max):
    """eq 5.6 on the saturating continuation of eq 3.33 (v < v_j): the velocity v solving
    ``P (f_max - (f_max - f_j) w / (w + e)) - dd (v_j - e) = T`` with ``e = v_j - v > 0`` (times (w + e) a
    quadratic ``dd e^2 + b e + c0 = 0``, c0 < 0 when the solution lies beyond v_j; cancellation-free
    root), and at it the factor fv and its slope dfv/dv (< 0).  Returns (v, fv, dfv_dv)."""
    D = f_max - f_j
    K = P * f_max - dd * v_j - T
    b = K + dd * w
    c0 = w * (K - P * D)
    sq = np.sqrt(np.maximum(b * b - 4.0 * dd * c0, 0.0))
    e = np.maximum(where_(b > 0, -2.0 * c0 / (b + sq), (sq - b) / (2.0 * dd)), 0.0)
    den = w + e
    return v_j - e, f_max - D * w / den, -D * w / (den * den)


def hyperbola_balance_velocity(P, T, c, cw, dd):
    """Velocity v of eq 5.6 on one hyperbolic force-velocity branch: ``P fv(v) - dd v = T`` with
    ``fv = c (1 + c) / (v / w + c) - c``, c > 0 (``cw`` = c w, ``dd`` damping): eq 3.30 (c_pos, vmax) or
    the hyperbolic part of eq 3.33 (:func:`fv_lengthening_hyperbola`; beyond its ``v_j`` use
    :func:`fv_lengthening_saturated_balance`).

    Multiplied by (v + c w) this is ``dd v^2 + beta v - gamma = 0``, beta = c P + dd c w + T,
    gamma = c w (P - T).  Shortening (gamma > 0): the positive root; lengthening (gamma < 0, beta > 0):
    the root in (-c w, 0), the larger one; both are ``-gamma / q`` when beta > 0 (cancellation-free).
    """
    beta = c * P + dd * cw + T
    gamma = cw * (P - T)
    sq = np.sqrt(beta * beta + 4.0 * dd * gamma)
    q = -0.5 * (beta + np.copysign(sq, beta))
    return where_(beta > 0, -gamma / q, q / dd)
