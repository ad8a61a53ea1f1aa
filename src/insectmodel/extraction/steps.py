"""Single-trace read-outs of thesis section 3.2.4 (passive steady state, isometric peaks, quick releases).

All functions work on one :class:`~insectmodel.rawdata.Trace` (time s, length mm relative to rest
length, force mN) and return plain dicts: the read-out values plus the marks a diagnostic plot draws.
Problems in the data raise :class:`ExtractionError` naming the trace and what is wrong.
"""

from __future__ import annotations

import math

import numpy as np

from insectmodel.extraction.settings import ExtractionSettings, QuickReleaseSettings
from insectmodel.rawdata import Trace


class ExtractionError(ValueError):
    def __init__(self, trace: Trace | str, problem: str):
        src = trace.source if isinstance(trace, Trace) else str(trace)
        super().__init__(f"{src}: {problem}")
        self.problem = problem


def moving_average(x: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over n samples (n <= 1: the input), same length (edges: shorter windows)."""
    n = int(n)
    if n <= 1:
        return np.asarray(x, float)
    c = np.cumsum(np.r_[0.0, np.asarray(x, float)])
    i = np.arange(len(x))
    lo = np.clip(i - n // 2, 0, len(x))
    hi = np.clip(i - n // 2 + n, 0, len(x))
    return (c[hi] - c[lo]) / (hi - lo)


def _mask(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    return (t >= t0) & (t < t1)


def _mean_in(trace: Trace, x: np.ndarray, t0: float, t1: float, what: str) -> float:
    m = _mask(trace.time_s, t0, t1)
    if not m.any():
        raise ExtractionError(trace, f"no samples between {t0:.4g} s and {t1:.4g} s for {what}")
    return float(np.mean(x[m]))


# ---------------------------------------------------------------------------------------------
# passive stretch


def find_holds(trace: Trace, tolerance_mm: float, lag_s: float = 0.1, min_duration_s: float = 2.0):
    """Segments where the lever length is constant: |L(t) - L(t - lag)| < tolerance on the smoothed length.
    Returns a list of (t_start, t_end, level_mm)."""
    t, L = trace.time_s, trace.length_mm
    n = max(int(round(lag_s / trace.dt)), 1)
    Ls = moving_average(L, n)
    moving = np.ones(L.size, bool)
    moving[n:] = np.abs(Ls[n:] - Ls[:-n]) >= tolerance_mm
    holds = []
    i = 0
    while i < L.size:
        if moving[i]:
            i += 1
            continue
        j = i
        while j < L.size and not moving[j]:
            j += 1
        level = float(np.median(L[i:j]))
        k = i  # the lag criterion starts late: walk back to where the length reached the hold level
        while k > 0 and abs(L[k - 1] - level) < tolerance_mm:
            k -= 1
        t0, t1 = t[k], t[j - 1]
        if t1 - t0 >= min_duration_s:
            holds.append([t0, t1, level])
        i = j
    merged = []
    for h in holds:  # a brief disturbance (e.g. the slack stimulation) may split one hold
        if merged and abs(h[2] - merged[-1][2]) < 2 * tolerance_mm:
            merged[-1][1] = h[1]
        else:
            merged.append(h)
    return [tuple(h) for h in merged]


def passive_readouts(trace: Trace, slack_time_s: float | None, s: ExtractionSettings) -> list[dict]:
    """Steady-state passive force at each length (section 3.2.4): the first length is read
    ``passive_readout_s[0]`` after the slack-removing stimulation, each following length
    ``passive_readout_s[k]`` after the stretch to it. One dict per read-out."""
    holds = find_holds(trace, s.passive_hold_tolerance_mm)
    if not holds:
        raise ExtractionError(trace, "no constant-length hold found in the passive stretch trial")
    if slack_time_s is not None:
        first = next((k for k, h in enumerate(holds) if h[0] <= slack_time_s <= h[1]), None)
        if first is None:  # stimulation during the ramp's end: take the next hold
            first = next((k for k, h in enumerate(holds) if h[0] >= slack_time_s), None)
        if first is None:
            raise ExtractionError(trace, f"no hold at or after the slack-removing stimulation ({slack_time_s:.3f} s)")
        anchor0, note0 = slack_time_s, "after the slack-removing stimulation"
    else:
        first = int(np.argmin([h[2] for h in holds]))
        anchor0, note0 = holds[first][0], "no slack stimulation recorded: after the hold started"
    out = []
    for k, hold in enumerate(holds[first:first + len(s.passive_readout_s)]):
        t0, t1, level = hold
        anchor = anchor0 if k == 0 else t0
        t_read = anchor + s.passive_readout_s[k]
        row = dict(hold_start_s=t0, hold_end_s=t1, level_mm=level, anchor_s=anchor, t_read_s=t_read,
                   used=1, note=f"read {s.passive_readout_s[k]:g} s " + (note0 if k == 0 else "after the stretch"))
        if t_read > t1 + 1e-9:
            row.update(used=0, force_mN=math.nan, length_rel_mm=level,
                       note=f"hold ends at {t1:.1f} s, before the read-out time {t_read:.1f} s")
        else:
            w0 = t_read - s.passive_readout_window_s
            row["force_mN"] = _mean_in(trace, trace.force_mN, w0, t_read + 1e-12, "the passive read-out")
            row["length_rel_mm"] = _mean_in(trace, trace.length_mm, w0, t_read + 1e-12, "the passive read-out")
        out.append(row)
    if len(out) < len(s.passive_readout_s):
        out.append(dict(used=0, note=f"only {len(out)} length hold(s) after the first read-out; "
                                     f"expected {len(s.passive_readout_s)}"))
    return out


# ---------------------------------------------------------------------------------------------
# isometric peaks


def isometric_peak(trace: Trace, onset_s: float, end_s: float, s: ExtractionSettings) -> dict:
    """Peak of the smoothed force after ``onset_s`` (until ``end_s``), its baseline (mean force over
    ``baseline_window_s`` before the onset = passive force, Fig 3.10) and the active force."""
    t = trace.time_s
    if onset_s <= t[0] or onset_s >= t[-1]:
        raise ExtractionError(trace, f"stimulation onset {onset_s:.4g} s lies outside the trace ({t[0]:.4g}-{t[-1]:.4g} s)")
    base = _mean_in(trace, trace.force_mN, onset_s - s.baseline_window_s, onset_s, "the pre-stimulus baseline")
    length = _mean_in(trace, trace.length_mm, onset_s - s.baseline_window_s, onset_s, "the pre-stimulus length")
    sm = moving_average(trace.force_mN, round(s.peak_smoothing_s / trace.dt))
    m = _mask(t, onset_s, end_s)
    if not m.any():
        raise ExtractionError(trace, "no samples after the stimulation onset")
    i = int(np.flatnonzero(m)[np.argmax(sm[m])])
    return dict(baseline_mN=base, peak_mN=float(sm[i]), t_peak_s=float(t[i]), active_mN=float(sm[i] - base),
                length_rel_mm=length)


# ---------------------------------------------------------------------------------------------
# quick release


def _linefit(t: np.ndarray, y: np.ndarray):
    """OLS y = a + b (t - t[0]); returns (a, b, se_b, t0, residual sd)."""
    t0 = t[0]
    x = t - t0
    X = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    res = y - X @ coef
    dof = max(len(y) - 2, 1)
    s2 = float(res @ res) / dof
    sxx = float(np.sum((x - x.mean()) ** 2))
    se_b = math.sqrt(s2 / sxx) if sxx > 0 else math.inf
    return float(coef[0]), float(coef[1]), se_b, t0, math.sqrt(s2)


def analyse_release(trace: Trace, release_s: float, q: QuickReleaseSettings, settle_dt_s: float | None = None,
                    search_s: float | None = None) -> dict:
    """One quick release (Figs 3.2, 3.13): F1, L1 before the switch; the slow phase found as the part after
    the rapid step and the oscillation where the length stays on a straight line (within
    ``settle_noise_factor`` x the length noise); its slope over ``slope_window_s`` gives the contractile
    velocity, its back-extrapolation to the rapid step gives L2 (series-elastic step L1 - L2).
    ``settle_dt_s`` fixes the slow-phase start at ``release_s + settle_dt_s`` (the thesis's timing rule for
    releases that reach steady state within the window). ``search_s`` (default ``q.settle_search_s``): where
    the backward search for the slow phase's start begins; it must lie before the first ripple of an
    unfused tetanus (one stimulus period, 25 ms at 40 Hz), otherwise the window is one period late."""
    t, L, F = trace.time_s, trace.length_mm, trace.force_mN
    search_s = q.settle_search_s if search_s is None else float(search_s)
    if not (t[0] + q.f1_window_s <= release_s < t[-1] - search_s - q.slope_window_s):
        raise ExtractionError(trace, f"release time {release_s:.4g} s leaves no room for the pre-release window "
                                     f"and the slow phase inside the trace ({t[0]:.4g}-{t[-1]:.4g} s)")
    pre = _mask(t, release_s - q.f1_window_s, release_s)
    L1 = float(L[pre].mean())
    # F1: the force at the instant of the switch, the series-elastic spring's force at L1 (Fig 3.5); with
    # an unfused tetanus (40 Hz) the force ripples by ~20 % within a stimulus period, and the mean over
    # f1_window_s is not the spring's force at the release
    F1 = float(F[_mask(t, release_s - q.f1_instant_s, release_s)].mean()) if q.f1_instant_s > 0 else float(F[pre].mean())
    steps = np.abs(np.diff(L[pre]))
    resolution = float(steps[steps > 0].min()) if np.any(steps > 0) else 1e-5  # recording resolution
    sigma = max(float(L[pre].std(ddof=1)), resolution)
    W = q.slope_window_s
    tol = q.settle_noise_factor * sigma

    def fit_from(td):
        m = _mask(t, td, td + W)
        return _linefit(t[m], L[m]), m

    def curve_from(td):
        """Quadratic through the window: follows the slow phase's gradual slowing when it is extrapolated
        back towards the release (the oscillation test); the velocity itself is the linear slope."""
        m = _mask(t, td, td + W)
        x = t[m] - td
        coef = np.polyfit(x, L[m], 2) if m.sum() > 5 else np.polyfit(x, L[m], 1)
        return coef, float(np.std(L[m] - np.polyval(coef, x)))

    iters = 0
    if settle_dt_s is None:
        td = release_s + search_s
        for iters in range(1, 20):
            coef, scatter = curve_from(td)
            back = _mask(t, release_s, td)
            idx = np.flatnonzero(back)
            if idx.size == 0:  # the curve fits right back to the release: no rapid step
                break
            res = np.abs(L[idx] - np.polyval(coef, t[idx] - td))
            # tolerance: sensor noise, or the window's own scatter about the curve (e.g. the ripple of an
            # unfused 40 Hz tetanus once the lever is in force control), whichever is larger
            bad = np.flatnonzero(res > max(tol, q.settle_noise_factor * scatter))
            new_td = t[idx[bad[-1] + 1]] if bad.size and bad[-1] + 1 < idx.size else (td if bad.size else t[idx[0]])
            if abs(new_td - td) < 0.5 * trace.dt:
                break
            td = float(new_td)
    else:
        td = release_s + settle_dt_s
    (a, b, se_b, t0, _), m = fit_from(td)
    line = lambda tt: a + b * (np.asarray(tt) - t0)  # noqa: E731
    L_at_release = float(line(release_s))
    after = np.flatnonzero(t > release_s)
    half = 0.5 * abs(L_at_release - L1)
    crossed = after[np.abs(L[after] - L1) > half]
    t_step = float(t[crossed[0]]) if crossed.size else release_s
    if settle_dt_s is None:
        L2 = float(line(t_step))
    else:  # the timing rule: "the position value at this time" (section 3.2.4)
        L2 = float(np.mean(L[_mask(t, td - 2.5e-4, td + 2.5e-4)]))
    # the extrapolated line must meet the rapid step: L2 no further from L1 than the length got during
    # the rapid phase (otherwise the slow phase found is not the continuation of a step, e.g. a muscle
    # that keeps yielding to a counter-force it cannot hold)
    rapid = _mask(t, release_s, release_s + q.rapid_phase_s)
    reach_rapid = float(np.max(np.abs(L[rapid] - L1))) if rapid.any() else 0.0
    meets_step = abs(L2 - L1) <= 1.5 * reach_rapid + 3 * sigma
    F2 = float(F[m].mean())
    # speed of the rapid step: 90 % of |L2 - L1| covered in how long after the release
    d = np.abs(L[after] - L1)
    reach = after[d >= 0.9 * abs(L2 - L1)]
    t90 = float(t[reach[0]]) if reach.size else td
    rapid_speed = 0.9 * abs(L2 - L1) / max(t90 - release_s, trace.dt)
    slow_speed = abs(b)
    ratio = rapid_speed / slow_speed if slow_speed > 0 else math.inf
    # steady state within the window? compare the speed of the window's two halves
    mm = np.flatnonzero(m)
    h1, h2 = mm[: mm.size // 2], mm[mm.size // 2:]
    b1 = _linefit(t[h1], L[h1])[1] if h1.size > 2 else b
    b2 = _linefit(t[h2], L[h2])[1] if h2.size > 2 else b
    steady = abs(b2) < q.steady_state_ratio * abs(b1) and abs(b1) > 3 * se_b
    return dict(release_s=release_s, L1_rel_mm=L1, F1_mN=F1, F2_mN=F2, t_step_s=t_step, L2_rel_mm=L2,
                t_slow_s=td, settle_dt_s=td - release_s, slope_mm_s=b, velocity_mm_s=-b, velocity_se_mm_s=se_b,
                se_step_mm=L1 - L2, slope_ratio=ratio, steady_within_window=bool(steady), meets_step=bool(meets_step),
                length_noise_mm=sigma,
                line_a=a, line_t0=t0, iterations=iters)



def deconvolve_first_order(force: np.ndarray, dt: float, bandwidth_hz: float | None) -> np.ndarray:
    """Inverse of a first-order transducer of ``bandwidth_hz`` (exact for the discrete filter
    y[n] = a y[n-1] + (1 - a) x[n]); ``None`` or 0: the input unchanged."""
    f = np.asarray(force, float)
    if not bandwidth_hz:
        return f.copy()
    a = math.exp(-2.0 * math.pi * float(bandwidth_hz) * dt)
    g = f.copy()
    g[1:] = (f[1:] - a * f[:-1]) / (1.0 - a)
    return g


def regressor_noise_variance(tr: Trace, bandwidth_hz: float | None, smooth_samples: int = 5,
                             quiet_s: float = 0.15, smoothed: np.ndarray | None = None) -> float:
    """Variance (mN^2) of the sensor noise in the force as :func:`recoil_se_stiffness` uses it (deconvolved with
    ``bandwidth_hz``, then the centred ``smooth_samples`` moving average), measured on the quiet stretch of the same
    trace before the first stimulus pulse (the resting muscle at a held length: only the sensor's noise and a slow
    drift, removed by a straight line); the last ``quiet_s`` s before the pulse. NaN when there is no such stretch.
    ``smoothed``: that deconvolved, averaged force of the whole trace where the caller has it already."""
    pulses = tr.stim_pulse_times()
    t_end = float(pulses[0]) - 0.005 if pulses.size else math.nan
    m = (tr.time_s >= t_end - quiet_s) & (tr.time_s < t_end)
    if not m.sum() > 10 * max(int(smooth_samples), 1):
        return math.nan
    if smoothed is None:
        smoothed = moving_average(deconvolve_first_order(tr.force_mN, tr.dt, bandwidth_hz), smooth_samples)
    t, y = tr.time_s[m], smoothed[m]
    trim = max(int(smooth_samples), 1)  # edge samples of the window average neighbours outside it: keep them out
    t, y = t[trim:-trim], y[trim:-trim]
    res = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    return float(res @ res) / max(res.size - 2, 1)


def recoil_se_stiffness(releases: list[tuple[Trace, dict]], bandwidth_hz: float | None = None, degree: int = 4,
                        skip_s: float = 5e-4, extra_s: float = 0.01, smooth_samples: int = 5,
                        _jackknife: bool = True, errors_in_variables: bool = False) -> dict:
    """Series-elastic constant k3 (N/mm^2) from the recoil oscillation of shortening quick releases (issue 13;
    beyond the thesis, which reads k3 from the step L1 - L2, eq 3.7).

    After the switch the lever and the series-elastic spring ring for ~10 ms. The contractile element, massless and
    damped by its force-velocity relation, cannot follow that oscillation, so over the window
    [t_step + ``skip_s``, t_slow + ``extra_s``] the length is L(t) = l_CE(t) + sqrt(F(t) / k3) (eq 3.11,
    F = k3 L_SE^2) with l_CE a smooth curve (a polynomial of ``degree`` per release) plus the CE's response to the
    force oscillation, linearised: -b * integral of F dt (b = -dv_CE/dF of the release, fitted). k3 is the one
    common coefficient of sqrt F in a pooled least-squares fit over all ``releases`` ((trace, analyse_release
    result) pairs); the force is first deconvolved with the transducer's first-order ``bandwidth_hz``, then
    sqrt F and L both smoothed by the same centred ``smooth_samples`` moving average (linear, so the relation
    holds for the smoothed signals; it lowers the deconvolved force's noise, which as an error in the regressor
    would bias k3 up). The step's CE shortening during the recoil (which makes the thesis's k3 low) never
    enters.

    ``errors_in_variables``: the regressor sqrt F carries the force sensor's noise (amplified by the deconvolution),
    which attenuates its least-squares coefficient and so biases k3 up, most for weak muscles whose ring is small
    against that noise. With this switch the fit is the method-of-moments estimator for a regressor with known error
    variance (Fuller 1987, Measurement Error Models, section 2.2): the normal matrix's sqrt F entry is reduced by the
    sum of the per-sample noise variances of sqrt F, var(F noise) / (4 F) (delta method), with var(F noise)
    measured on each trace's own pre-stimulus stretch (:func:`regressor_noise_variance`). Returns k3, its standard
    error (from the fit; ``k3_se_jackknife`` over releases where there are three or more) and the number of
    releases and samples."""
    cols, ys, blocks = [], [], []
    u_var = 0.0  # errors in variables: summed noise variance of the sqrt F regressor
    for k, (tr, r) in enumerate(releases):
        m = (tr.time_s >= r["t_step_s"] + skip_s) & (tr.time_s < r["t_slow_s"] + extra_s)
        if m.sum() < degree + 4:
            continue
        g = deconvolve_first_order(tr.force_mN, tr.dt, bandwidth_hz)
        h = moving_average(np.sqrt(np.clip(g, 0.0, None)), smooth_samples)
        if errors_in_variables:
            gs = moving_average(g, smooth_samples)  # the same deconvolved force, averaged once for both uses
            nv = regressor_noise_variance(tr, bandwidth_hz, smooth_samples, smoothed=gs)
            if math.isfinite(nv):
                u_var += float(np.sum(nv / (4.0 * np.clip(gs[m], 1e-3, None))))
        tt = tr.time_s[m] - r["release_s"]
        blocks.append(np.column_stack([tt**j for j in range(degree + 1)] + [np.cumsum(g[m]) * tr.dt]))
        cols.append(h[m])
        ys.append(moving_average(tr.length_mm, smooth_samples)[m])
    out = dict(k3=math.nan, k3_se=math.nan, k3_se_jackknife=math.nan, n_releases=len(blocks),
               n_samples=int(sum(len(y) for y in ys)))
    if not blocks:
        return out
    n = out["n_samples"]
    p = sum(b.shape[1] for b in blocks) + 1
    X = np.zeros((n, p))
    r0 = c0 = 0
    for b in blocks:
        X[r0:r0 + b.shape[0], c0:c0 + b.shape[1]] = b
        r0 += b.shape[0]
        c0 += b.shape[1]
    X[:, -1] = np.concatenate(cols)
    y = np.concatenate(ys)
    if errors_in_variables and u_var > 0.0:
        XtX = X.T @ X
        XtX[-1, -1] -= u_var  # method of moments (Fuller 1987, 2.2): E[X'X] = X0'X0 + sum of the noise variances
        try:
            coef = np.linalg.solve(XtX, X.T @ y)
        except np.linalg.LinAlgError:
            return out
        # share of the sqrt F regressor's variance (left after the CE columns) that is noise: the attenuation removed
        hr = X[:, -1] - X[:, :-1] @ np.linalg.lstsq(X[:, :-1], X[:, -1], rcond=None)[0]
        out["regressor_noise_share"] = u_var / float(hr @ hr)
    else:
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        XtX = X.T @ X
    slope = float(coef[-1])  # mm / sqrt(mN) = 1 / sqrt(k)
    if not slope > 0:
        return out
    res = y - X @ coef
    s2 = float(res @ res) / max(n - p, 1)
    try:
        se_slope = math.sqrt(s2 * float(np.linalg.inv(XtX)[-1, -1]))
    except (np.linalg.LinAlgError, ValueError):
        se_slope = math.nan
    k = 1.0 / slope**2 / 1e3  # eq 3.4: mN/mm^2 -> N/mm^2
    out.update(k3=k, k3_se=2.0 * k * se_slope / slope)
    if _jackknife and len(releases) >= 3:
        # leave-one-release-out jackknife: the residuals within a release are correlated (the CE curve's
        # truncation, the ripple of an unfused tetanus), so the sample-based error above is too small
        ks = []
        for j in range(len(releases)):
            kj = recoil_se_stiffness([x for i, x in enumerate(releases) if i != j], bandwidth_hz, degree, skip_s,
                                     extra_s, smooth_samples, _jackknife=False,
                                     errors_in_variables=errors_in_variables)["k3"]
            if math.isfinite(kj):
                ks.append(kj)
        ks = np.asarray(ks)
        if ks.size >= 3:
            out["k3_se_jackknife"] = float(math.sqrt((ks.size - 1) / ks.size * np.sum((ks - ks.mean()) ** 2)))
    return out
