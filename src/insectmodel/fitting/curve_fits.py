"""The curve fits of thesis section 3.3, each on plain arrays of extracted points.

Every fit returns a :class:`FitResult` (status ``ok``/``failed`` with a reason, number of points, R^2,
fitted parameters, intermediate values). A fit that cannot run raises :class:`FitFailed` internally and
is reported as ``failed``; it never stops the other fits of the animal.

R^2 = 1 - SS_res / SS_tot of the fitted quantity (force, or length step for the series elasticity).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from insectmodel.muscle.curves import (
    C_POS,
    FL_ACTIVATION_OFFSET,
    FL_AMPLITUDE_INTERCEPT,
    FL_AMPLITUDE_SLOPE,
    FL_FREQ_OFFSET,
    VMAX_ACTIVATION_CONSTANT,
    ForceLength,
    ForceVelocity,
)

_UN_PER_MN = 1e3
_MN_PER_N = 1e3


class FitFailed(Exception):
    """A fit cannot be made from the data given; the message is the reason."""


@dataclass
class FitResult:
    curve: str
    status: str = "ok"
    reason: str = ""
    n_points: int = 0
    r2: float = math.nan
    params: dict[str, float] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def r_squared(y, y_hat) -> float:
    y = np.asarray(y, float)
    y_hat = np.asarray(y_hat, float)
    ss_res = float(np.sum((y - y_hat) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    if ss_tot == 0.0:
        return 1.0 if ss_res == 0.0 else math.nan
    return 1.0 - ss_res / ss_tot


def _finite(*arrays):
    arrays = [np.asarray(a, float) for a in arrays]
    m = np.ones(arrays[0].shape, bool)
    for a in arrays:
        m &= np.isfinite(a)
    return [a[m] for a in arrays]


def _run(curve: str, fn, *args, **kwargs) -> FitResult:
    try:
        return fn(*args, **kwargs)
    except FitFailed as exc:
        return FitResult(curve, "failed", str(exc))


# ---------------------------------------------------------------------------------------------
# eq 3.1 passive force


PASSIVE_FITS = ("log_linear", "force")


def log_linear_passive(length_mm, force_mN) -> tuple[float, float, float]:
    """ln F = ln k1 + k2 L by linear least squares (an exponential trendline): (k1 mN, k2 1/mm, R^2 of ln F).
    Forces must be > 0; no check of the signs of k1, k2 (:func:`fit_passive` adds them)."""
    L = np.asarray(length_mm, float)
    y = np.log(np.asarray(force_mN, float))
    k2, lnk1 = np.polyfit(L, y, 1)
    return math.exp(lnk1), float(k2), r_squared(y, lnk1 + k2 * L)


def fit_passive(length_mm, force_mN, method: str = "log_linear") -> FitResult:
    """Eq 3.1 F = k1 exp(k2 L) through the passive steady-state points.

    ``method="log_linear"`` (the thesis's procedure, docs/errata.md "Passive fit: log-linear"): linear least
    squares of ln F on L (an exponential trendline), R^2 of ln F; the residuals are relative (the bootstrap
    resamples them multiplicatively).  ``method="force"``: least squares in force, started from the log-linear
    fit and parametrised as (ln k1, k2), which keeps k1 > 0 without a bound and makes the problem well scaled
    (k1 is of order 1e-3 mN and strongly correlated with k2), so Levenberg-Marquardt converges in a few
    iterations to tight tolerances; R^2 of the forces.
    """
    if method not in PASSIVE_FITS:
        raise ValueError(f"passive fit method must be one of {', '.join(PASSIVE_FITS)}, got {method!r}")
    L, F = _finite(length_mm, force_mN)
    n = L.size
    if n < 3:
        raise FitFailed(f"needs at least 3 passive steady-state points for 2 parameters, got {n}")
    if np.unique(np.round(L, 6)).size < 2:
        raise FitFailed("passive points all at one length")
    pos = F > 0
    if method == "log_linear":
        if not pos.all():
            bad = ", ".join(f"{f:.4g} mN at {x:.3f} mm" for x, f in zip(L[~pos], F[~pos]))
            raise FitFailed(f"the log-linear passive fit needs forces > 0; got {bad}")
        k1_mN, k2, r2 = log_linear_passive(L, F)
        if not (math.isfinite(k1_mN) and k1_mN > 0 and k2 > 0):
            raise FitFailed(f"log-linear fit gave no positive k1, k2 (k1={k1_mN * _UN_PER_MN:g} uN, k2={k2:g})")
        F_hat = k1_mN * np.exp(k2 * L)
        return FitResult("passive", n_points=n, r2=r2,
                         params={"k1": k1_mN * _UN_PER_MN, "k2": k2},
                         extra={"fitted": F_hat, "x": L, "y": F, "method": method})
    if pos.sum() >= 2:
        k2_0, lnk1_0 = np.polyfit(L[pos], np.log(F[pos]), 1)
    else:
        raise FitFailed("fewer than 2 passive points with positive force")
    k2_0 = max(k2_0, 1e-3)

    def res(q):  # q = (ln k1, k2)
        return np.exp(q[0] + q[1] * L) - F

    def jac(q):
        e = np.exp(q[0] + q[1] * L)
        return np.column_stack([e, L * e])

    sol = least_squares(res, [lnk1_0, k2_0], jac=jac, method="lm", xtol=1e-12, ftol=1e-12)
    k1_mN, k2 = math.exp(sol.x[0]), float(sol.x[1])
    if not (sol.success and math.isfinite(k1_mN) and k1_mN > 0 and k2 > 0):
        raise FitFailed(f"fit did not converge to positive k1, k2 (k1={k1_mN * _UN_PER_MN:g} uN, k2={k2:g})")
    F_hat = k1_mN * np.exp(k2 * L)
    return FitResult("passive", n_points=n, r2=r_squared(F, F_hat),
                     params={"k1": k1_mN * _UN_PER_MN, "k2": float(k2)},
                     extra={"fitted": F_hat, "x": L, "y": F, "method": method})


# ---------------------------------------------------------------------------------------------
# eqs 3.7 / 3.9 series elasticity


def series_elastic_m(se_step_mm, f1_mN, f2_mN):
    """Eq 3.7 per quick release: m = dL / (sqrt F1 - sqrt F2) (mm / sqrt mN)."""
    d = np.sqrt(np.asarray(f1_mN, float)) - np.sqrt(np.asarray(f2_mN, float))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(se_step_mm, float) / d


def slope_through_origin_nonneg(x, y, use_cvxpy: bool = True) -> float:
    """min ||y - b x||^2 subject to b >= 0 (the constrained linear fit of eq 3.9).

    Solved with cvxpy (a convex QP); ``use_cvxpy=False`` gives the closed-form solution of the same
    problem, max(0, sum(xy) / sum(xx)), used inside the bootstrap loop for speed.
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if not use_cvxpy:
        return max(0.0, float(x @ y) / float(x @ x))
    import cvxpy as cp

    b = cp.Variable(nonneg=True)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(y - b * x)))
    prob.solve(solver=cp.CLARABEL) if "CLARABEL" in cp.installed_solvers() else prob.solve()
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise FitFailed(f"constrained linear fit of eq 3.9 failed (cvxpy status {prob.status})")
    return float(b.value)


def fit_series_elastic(se_step_mm, f1_mN, f2_mN, use_cvxpy: bool = True) -> tuple[FitResult, FitResult]:
    """k3 two ways (section 3.3.2): mean of the per-release eq 3.7 values ('analytic'), and the slope
    of sqrt F1 - sqrt F2 against L1 - L2 through the origin (eq 3.9, 'linear'); shortening releases
    (F2 < F1) only, see docs/errata.md."""
    dl, f1, f2 = _finite(se_step_mm, f1_mN, f2_mN)
    keep = (f1 > 0) & (f2 > 0) & (np.abs(np.sqrt(f1) - np.sqrt(f2)) > 0)
    dl, f1, f2 = dl[keep], f1[keep], f2[keep]
    # Only shortening releases (F2 < F1): section 3.3.2 attributes the rapid initial length change
    # "exclusively to shortening of the series elastic component" (Figs 3.2, 3.5; section 3.3.5: "three
    # force step changes at three activation levels"). The 1.2x / 1.8x steps of section 3.2.4 serve
    # the lengthening branch of force-velocity; their rapid step mixes CE yielding into the SE step.
    short = f2 < f1
    n_long = int((~short).sum())
    dl, f1, f2 = dl[short], f1[short], f2[short]
    m = series_elastic_m(dl, f1, f2)
    good = np.isfinite(m) & (m > 0)
    n_bad = int((~good).sum())
    dl, f1, f2, m = dl[good], f1[good], f2[good], m[good]
    n = dl.size
    notes = []
    if n_long:
        notes.append(f"{n_long} lengthening release(s) (F2 > F1) not used: the series-elastic step of section "
                     "3.3.2 comes from the shortening releases")
    if n_bad:
        notes.append(f"{n_bad} shortening release(s) with a length step of the wrong sign left out")
    note = "; ".join(notes)
    if n < 1:
        fail = FitFailed("no shortening quick release with a usable series-elastic step (need F2 < F1 and a "
                         "positive shortening step L1 - L2)")
        return (FitResult("series_elastic_analytic", "failed", str(fail)),
                FitResult("series_elastic_linear", "failed", str(fail)))
    k_each = 1.0 / m**2  # eq 3.4, mN/mm^2
    k3_analytic = float(np.mean(k_each)) / _MN_PER_N  # "an average of all calculated spring constants"
    dsq = np.sqrt(f1) - np.sqrt(f2)
    pred_a = dsq / math.sqrt(k3_analytic * _MN_PER_N)  # eq 3.6 with the mean k
    ana = FitResult("series_elastic_analytic", n_points=n, r2=r_squared(dl, pred_a) if n >= 2 else math.nan,
                    params={"k3": k3_analytic}, reason=note,
                    extra={"k3_each": k_each / _MN_PER_N, "x": dl, "y": dsq, "fitted": pred_a})
    if n < 2:
        lin = FitResult("series_elastic_linear", "failed", "needs at least 2 quick releases for the linear fit")
        return ana, lin
    slope = slope_through_origin_nonneg(dl, dsq, use_cvxpy)  # eq 3.9: slope = 1/m = sqrt(k)
    if slope <= 0:
        lin = FitResult("series_elastic_linear", "failed", "eq 3.9 slope is not positive")
        return ana, lin
    lin = FitResult("series_elastic_linear", n_points=n, r2=r_squared(dsq, slope * dl),
                    params={"k3": slope**2 / _MN_PER_N}, reason=note,
                    extra={"slope": slope, "x": dl, "y": dsq, "fitted": slope * dl})
    return ana, lin


# ---------------------------------------------------------------------------------------------
# eq 3.25 force-activation


def gompertz(act, Fmax, A, B):
    return Fmax * np.exp(-np.exp(-A * (np.asarray(act, float) - B)))  # eq 3.25


def fit_force_activation(act, force_mN) -> FitResult:
    """Gompertz eq 3.25 (Fmax, A, B) by least squares in force."""
    a, F = _finite(act, force_mN)
    n = a.size
    if n < 4:
        raise FitFailed(f"needs at least 4 isometric points for 3 parameters, got {n}")
    if np.unique(np.round(a, 6)).size < 3:
        raise FitFailed("isometric points at fewer than 3 activation levels")
    Fmax0 = 1.05 * F.max()
    r = F / Fmax0
    sel = (r > 0.02) & (r < 0.98)
    if sel.sum() >= 2:
        slope, icpt = np.polyfit(a[sel], -np.log(-np.log(r[sel])), 1)  # linearised eq 3.25
        A0 = max(slope, 0.5)
        B0 = -icpt / A0
    else:
        A0, B0 = 8.0, float(np.median(a))

    def res(p):
        return gompertz(a, *p) - F

    def jac(p):
        e = np.exp(-p[1] * (a - p[2]))
        g = np.exp(-e)
        return np.column_stack([g, p[0] * g * e * (a - p[2]), -p[0] * g * e * p[1]])

    sol = least_squares(res, [Fmax0, A0, B0], jac=jac, bounds=([0.0, 0.0, -np.inf], [np.inf, np.inf, np.inf]),
                        x_scale=[Fmax0, A0, 0.1])
    Fmax, A, B = (float(x) for x in sol.x)
    F_hat = gompertz(a, Fmax, A, B)
    return FitResult("force_activation", n_points=n, r2=r_squared(F, F_hat),
                     params={"Fmax": Fmax, "A": A, "B": B}, extra={"x": a, "y": F, "fitted": F_hat})


# ---------------------------------------------------------------------------------------------
# eqs 3.26-3.29 force-length

_F_ZERO_AMP = FL_AMPLITUDE_INTERCEPT / FL_AMPLITUDE_SLOPE  # freq_act at which eq 3.27 reaches A_act = 0


def _freq_of_curv(act, curv):
    return FL_FREQ_OFFSET + 1.0 / (curv * (np.asarray(act, float) + FL_ACTIVATION_OFFSET)) ** 2  # eq 3.28


def _curv_of_freq(act, freq):
    return 1.0 / ((act + FL_ACTIVATION_OFFSET) * math.sqrt(freq - FL_FREQ_OFFSET))  # eq 3.28 solved


def fit_freq_one_level(length_mm, force_rel) -> tuple[float, float]:
    """Eq 3.29 fitted to one activation level's normalised points by its freq_act (the thesis's 'optimisation
    of curv_hyp' per level). Returns (freq_act, R^2). Grid search then bounded refinement (1-D)."""
    L = np.asarray(length_mm, float)
    y = np.asarray(force_rel, float)
    lo, hi = FL_FREQ_OFFSET + 1e-6, _F_ZERO_AMP

    def sse(f):
        return float(np.sum((ForceLength.shape(L, f) - y) ** 2))

    grid = np.linspace(lo, hi, 121)
    vals = np.sum((ForceLength.shape(L[None, :], grid[:, None]) - y[None, :]) ** 2, axis=1)  # vectorised grid
    i = int(np.argmin(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    if b > a:
        sol = minimize_scalar(sse, bounds=(a, b), method="bounded", options={"xatol": 1e-9})
        f = float(sol.x) if sol.fun <= vals[i] else float(grid[i])
    else:
        f = float(grid[i])
    return f, r_squared(y, ForceLength.shape(L, f))


def fit_force_length(length_mm, act, active_force_mN, Fmax: float) -> FitResult:
    """Section 3.3.4: normalise by Fmax, fit freq_act per activation level (eq 3.29), then curv_hyp by
    the hyperbolic fit of eq 3.28 through the (act, freq_act) points (Fig 3.11b)."""
    L, a, F = _finite(length_mm, act, active_force_mN)
    if not (Fmax > 0 and math.isfinite(Fmax)):
        raise FitFailed("needs Fmax from the force-activation fit")
    y = F / Fmax
    levels = np.unique(np.round(a, 9))
    per = []
    for lev in levels:
        m = np.isclose(a, lev)
        if m.sum() < 2 or np.unique(np.round(L[m], 6)).size < 2:
            continue
        f, r2 = fit_freq_one_level(L[m], y[m])
        per.append((float(lev), f, r2, int(m.sum())))
    if not per:
        raise FitFailed("needs at least one activation level with force-length points at 2 or more lengths")
    acts = np.array([p[0] for p in per])
    freqs = np.array([p[1] for p in per])
    # A level whose best freq_act sits at the A_act = 0 bound of eq 3.27 (no active force) only says
    # freq_act >= that bound: it enters the hyperbolic fit as a one-sided (censored) point.
    censored = freqs >= _F_ZERO_AMP - 1e-6
    if censored.all() and len(per) > 1:
        censored[:] = False  # nothing else to go by: use the bound values as points

    def sse(log_c):
        d = _freq_of_curv(acts, math.exp(log_c)) - freqs
        d = np.where(censored, np.minimum(d, 0.0), d)
        return float(np.sum(d**2))

    c_each = np.array([_curv_of_freq(ac, fr) for ac, fr in zip(acts, freqs)])
    lo, hi = math.log(c_each.min()) - 0.5, math.log(c_each.max()) + 0.5
    if censored.any() and not censored.all():
        lo = min(lo, math.log(c_each[~censored].min()) - 0.5)
    sol = minimize_scalar(sse, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10})
    curv = math.exp(float(sol.x))
    used = np.isin(np.round(a, 9), acts)
    y_hat = ForceLength(curv).relative(L[used], a[used])
    saturated = [p[0] for p in per if p[1] >= _F_ZERO_AMP - 1e-6]
    reason = ""
    if saturated:
        reason = (f"at activation {', '.join(f'{s:g}' for s in saturated)} the best freq_act is at the A_act = 0 "
                  "bound of eq 3.27 (no active force): used as a lower bound on freq_act in the eq 3.28 fit")
    if len(per) < 2:
        reason = (reason + "; " if reason else "") + "only one activation level: curv_hyp from one point of eq 3.28"
    return FitResult("force_length", n_points=int(used.sum()), r2=r_squared(y[used], y_hat), reason=reason,
                     params={"curv_hyp": curv},
                     extra={"levels": acts, "censored": censored, "freq_act": freqs, "curv_each": c_each,
                            "r2_each": np.array([p[2] for p in per]), "n_each": np.array([p[3] for p in per]),
                            "x": L[used], "act": a[used], "y": y[used], "fitted": y_hat})


# ---------------------------------------------------------------------------------------------
# eqs 3.30-3.35 force-velocity


def _hill(v, vmax, c=C_POS):
    return c * (1.0 + c) / (np.asarray(v, float) / vmax + c) - c  # eq 3.30


def fit_force_velocity_level(v, force_rel, c_pos: float = C_POS) -> FitResult:
    """Eq 3.34 (bracketed, docs/errata.md) for one activation level: s and vmax free, c_pos fixed."""
    v, y = _finite(v, force_rel)
    n = v.size
    if n < 2 or (v > 0).sum() < 1:
        raise FitFailed(f"needs at least 2 points with at least one shortening velocity, got {n}")
    s0 = float(y[np.argmin(v)]) if np.any(v == 0) else float(y.max())
    i = int(np.argmax(v))
    h = min(max(y[i] / s0, 0.02), 0.98)
    u = c_pos * (1.0 - h) / (h + c_pos)  # eq 3.30 solved for v/vmax
    vmax0 = max(v[i] / u, 1e-3)

    def res(p):
        return p[0] * _hill(v, p[1], c_pos) - y  # eq 3.34

    def jac(p):
        w = v / p[1] + c_pos
        return np.column_stack([_hill(v, p[1], c_pos), p[0] * c_pos * (1 + c_pos) * v / p[1] ** 2 / w**2])

    sol = least_squares(res, [s0, vmax0], jac=jac, bounds=([0.0, 1e-6], [np.inf, np.inf]), x_scale=[max(s0, 1e-3), vmax0])
    s, vmax = (float(x) for x in sol.x)
    y_hat = s * _hill(v, vmax, c_pos)
    return FitResult("force_velocity", n_points=n, r2=r_squared(y, y_hat) if n > 2 else math.nan,
                     params={"s": s, "vmax": vmax}, extra={"x": v, "y": y, "fitted": y_hat})


def fit_vmax_inf(act, vmax) -> FitResult:
    """Eq 3.35 (1 - exp form, docs/errata.md): vmax_inf by linear least squares (one parameter)."""
    a, vm = _finite(act, vmax)
    if a.size < 1:
        raise FitFailed("no activation level with a vmax estimate")
    g = 1.0 - np.exp(-a / VMAX_ACTIVATION_CONSTANT)  # eq 3.35
    vinf = float(g @ vm / (g @ g))
    return FitResult("vmax_activation", n_points=int(a.size), r2=r_squared(vm, vinf * g) if a.size > 1 else math.nan,
                     params={"vmax_inf": vinf}, extra={"x": a, "y": vm, "fitted": vinf * g})


def fit_lengthening(v, force_rel, F_A, c_neg_min: float = -20.0) -> FitResult:
    """Eq 3.33 from the lengthening points (docs/errata.md "Eq 3.33 revisited"): v0 > 0 and
    c_neg in (c_neg_min, 0) of ``F = F_A [c_L (1 + c_L) / (v/v0 + c_L) - c_L]``, ``c_L = -c_neg``
    (Hill's hyperbola continued into lengthening; ``v`` < 0 the shortening velocity).

    ``force_rel`` and ``F_A`` are the counter-force and the isometric force it is relative to, in the
    same unit (F/Fmax): per release the isometric force just before it (``F1``) or the force-activation
    model's F_A.  With the factor ``h = F/F_A`` the model velocity is ``v = -v0 c_L (h - 1)/(h + c_L)``;
    the fit minimises the velocity residuals (the velocities are what is measured; the forces are set),
    exact for the thesis's two points.  Two points fix ``c_L`` through their velocity ratio, which for
    h = 1.2 / 1.8 must lie in (2.67, 4) (c_L from 0 to infinity); outside, c_neg ends on a bound and the
    reason says so."""
    v, y, fa = _finite(v, force_rel, F_A)
    n = v.size
    if n < 2:
        raise FitFailed(f"needs 2 lengthening quick releases (v < 0) for v0 and c_neg, got {n}")
    h = y / fa
    if np.any(h <= 1.0):
        raise FitFailed("a lengthening point has force below the isometric force F_A: eq 3.33 cannot pass through it")
    order = np.argsort(h)
    if np.any(np.diff(v[order]) >= 0):
        raise FitFailed("lengthening points are not monotonic (a larger force did not lengthen the muscle faster): "
                        "no rising eq 3.33 curve passes through them")
    c_hi = -float(c_neg_min)
    c_lo = 1e-3
    order = np.argsort(-v)  # slowest lengthening first
    v1, v2 = v[order[0]], v[order[-1]]
    h1, h2 = h[order[0]], h[order[-1]]
    rho = v1 / v2
    den = rho * (h2 - 1.0) - (h1 - 1.0)
    c0 = ((h1 - 1.0) * h2 - rho * (h2 - 1.0) * h1) / den if den != 0 else 1.5
    if not (c_lo < c0 < c_hi and math.isfinite(c0)):
        c0 = min(max(c0 if math.isfinite(c0) else 1.5, 2 * c_lo), 0.5 * c_hi)
    v00 = -v1 * (h1 + c0) / (c0 * (h1 - 1.0))
    if not (v00 > 0 and math.isfinite(v00)):
        v00 = 1.0
    scale = float(np.max(np.abs(v)))

    def res(p):
        v0, c = p
        return (-v0 * c * (h - 1.0) / (h + c) - v) / scale  # eq 3.33 solved for v

    def jac(p):
        v0, c = p
        return np.column_stack([-c * (h - 1.0) / (h + c), -v0 * (h - 1.0) * h / (h + c) ** 2]) / scale

    sol = least_squares(res, [v00, c0], jac=jac, bounds=([1e-6, c_lo], [np.inf, c_hi]), x_scale=[v00, 0.5],
                        xtol=1e-12, ftol=1e-12, gtol=1e-12)
    v0, c_l = (float(x) for x in sol.x)
    c_neg = -c_l
    y_hat = fa * ForceVelocity.lengthening(v, v0, c_neg)
    reason = "2 points, 2 parameters: exact fit, R^2 not informative" if n == 2 else ""
    if c_l >= c_hi * (1 - 1e-6):
        reason = (f"c_neg at its bound {c_neg_min:g} (fits.c_neg_min): the velocity ratio of the two steps is at "
                  "the hyperbola's upper limit (a nearly linear lengthening branch)")
    elif c_l <= c_lo * (1 + 1e-6):
        reason = ("c_neg at its bound 0: the velocity ratio of the two steps is below the hyperbola's lower limit "
                  "(the larger force lengthened the muscle too little)")
    r2 = r_squared(v, -v0 * c_l * (h - 1.0) / (h + c_l))
    return FitResult("force_velocity_lengthening", n_points=n, r2=r2, reason=reason,
                     params={"v0": v0, "c_neg": c_neg}, extra={"x": v, "y": y, "fitted": y_hat, "h": h})


__all__ = [
    "FitFailed",
    "FitResult",
    "r_squared",
    "fit_passive",
    "PASSIVE_FITS",
    "log_linear_passive",
    "fit_series_elastic",
    "series_elastic_m",
    "slope_through_origin_nonneg",
    "gompertz",
    "fit_force_activation",
    "fit_freq_one_level",
    "fit_force_length",
    "fit_force_velocity_level",
    "fit_vmax_inf",
    "fit_lengthening",
]
