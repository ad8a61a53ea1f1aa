"""All fits of one animal (section 3.3) from its points table, with a bootstrap interval per parameter.

Chain (the thesis's order of dependence):

1. passive force, eq 3.1 -> k1, k2 (log-linear, the thesis's procedure; ``passive_fit``)
2. series elasticity, eq 3.7 (mean, 'analytic') and eq 3.9 (linear) -> k3 (``k3_source`` picks the one
   that feeds the model; default ``analytic``: "For modeling an average of all calculated spring
   constants was used", section 3.3.2, and Fig 3.6 says the linear value differs from Table 4.1)
3. force-activation, eq 3.25 -> Fmax, A, B
4. force-length, eqs 3.27-3.29, normalised by Fmax -> curv_hyp
5. force-velocity per activation level, eq 3.34 (shortening releases plus the isometric force before
   the release at v = 0, normalised by Fmax) -> vmax(act); eq 3.35 -> vmax_inf
6. lengthening, eq 3.33 with F_A from step 3 -> v0, c_neg

Bootstrap (beyond the thesis): residual bootstrap of the whole chain, so that e.g. the uncertainty of
Fmax propagates into curv_hyp and vmax_inf. Each replicate adds resampled residuals of the original
fit (scaled by sqrt(n / (n - p)) for the degrees of freedom used) to the fitted values: ln F for the
passive points of the log-linear fit (forces for the force-space one), forces for the force-activation and
force-length points, the length step for the series elasticity
(residuals of eq 3.9 of the shortening releases only, resampled onto those), and relative
contractile velocities for the quick releases (residuals of the eq 3.34 fits, pooled over levels;
the two lengthening points, fitted exactly by two parameters, borrow this velocity scatter).
Percentile intervals.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from insectmodel.fitting.curve_fits import (
    FitFailed,
    FitResult,
    _run,
    fit_force_activation,
    fit_force_length,
    fit_force_velocity_level,
    fit_lengthening,
    PASSIVE_FITS,
    fit_passive,
    fit_series_elastic,
    fit_vmax_inf,
)
from insectmodel.fitting.parameter_table import (  # noqa: F401  (read back; defined apart, without scipy)
    FORCE_LENGTH_LEVEL_PREFIX,
    load_parameter_table,
    load_parameters,
    parameters_from_table,
)
from insectmodel.fitting.points import used
from insectmodel.muscle.curves import C_POS, FULL_ACTIVATION_FREQUENCY_HZ, ForceActivation
from insectmodel.muscle.parameters import TABLE_4_1_COLUMNS, UNITS, HillParameters

PARAMETER_NAMES = (*TABLE_4_1_COLUMNS, "c_pos")
K3_SOURCES = ("analytic", "linear")
# the isometric force the eq 3.33 counter-forces are relative to: the force just before each release (F1,
# the muscle as it is at the end of the session) or the force-activation model's F_A (docs/errata.md
# "Eq 3.33 revisited")
LENGTHENING_REFERENCES = ("release_f1", "gompertz")


@dataclass
class FitSettings:
    k3_source: str = "analytic"
    bootstrap_replicates: int = 200
    bootstrap_seed: int = 0
    ci_level: float = 0.95
    c_neg_min: float = -20.0
    lengthening_reference: str = "release_f1"
    passive_fit: str = "log_linear"  # eq 3.1: log-linear (the thesis's, docs/errata.md) or force least squares

    def __post_init__(self):
        if self.k3_source not in K3_SOURCES:
            raise ValueError(f"fits.k3_source must be one of {', '.join(K3_SOURCES)}, got {self.k3_source!r}")
        if self.lengthening_reference not in LENGTHENING_REFERENCES:
            raise ValueError(f"fits.lengthening_reference must be one of {', '.join(LENGTHENING_REFERENCES)}, "
                             f"got {self.lengthening_reference!r}")
        if self.passive_fit not in PASSIVE_FITS:
            raise ValueError(f"fits.passive_fit must be one of {', '.join(PASSIVE_FITS)}, got {self.passive_fit!r}")

    @classmethod
    def from_config(cls, cfg: dict) -> "FitSettings":
        return cls(k3_source=cfg.get("k3_source", "analytic"),
                   bootstrap_replicates=int(cfg.get("bootstrap_replicates", 200)),
                   bootstrap_seed=int(cfg.get("bootstrap_seed", 0)),
                   ci_level=float(cfg.get("ci_level", 0.95)),
                   c_neg_min=float(cfg.get("c_neg_min", -20.0)),
                   lengthening_reference=str(cfg.get("lengthening_reference", "release_f1")),
                   passive_fit=str(cfg.get("passive_fit", "log_linear")))


@dataclass
class Design:
    """The arrays the fits use (from the points table's used rows)."""

    passive_L: np.ndarray
    passive_F: np.ndarray
    fa_act: np.ndarray
    fa_F: np.ndarray
    fl_L: np.ndarray
    fl_act: np.ndarray
    fl_F: np.ndarray
    qr_act: np.ndarray
    qr_f1: np.ndarray
    qr_f2: np.ndarray
    qr_step: np.ndarray
    qr_v: np.ndarray
    # forces of the series-elastic fits (eqs 3.7/3.9) where they differ from qr_f1/qr_f2 (the corrected
    # estimators of fitting.corrected rescale the force-velocity forces for fatigue, never the spring's)
    se_f1: np.ndarray | None = None
    se_f2: np.ndarray | None = None

    def se_forces(self) -> tuple[np.ndarray, np.ndarray]:
        return (self.qr_f1 if self.se_f1 is None else self.se_f1, self.qr_f2 if self.se_f2 is None else self.se_f2)

    @classmethod
    def from_points(cls, pts: pd.DataFrame) -> "Design":
        p = used(pts, "passive")
        fa = used(pts, "force_activation")
        fl = used(pts, "force_length")
        qr = used(pts, "quick_release")
        a = lambda s: s.to_numpy(dtype=float)  # noqa: E731
        return cls(a(p["length_mm"]), a(p["force_mN"]), a(fa["activation"]), a(fa["force_mN"]),
                   a(fl["length_mm"]), a(fl["activation"]), a(fl["force_mN"]),
                   a(qr["activation"]), a(qr["f1_mN"]), a(qr["f2_mN"]), a(qr["se_step_mm"]),
                   a(qr["velocity_mm_s"]))


@dataclass
class ChainFit:
    results: dict[str, FitResult]
    params: dict[str, float]
    fv_levels: dict[float, FitResult] = field(default_factory=dict)




def _level_name(act: float) -> str:
    return f"force_velocity_{act * FULL_ACTIVATION_FREQUENCY_HZ:g}Hz"


def fit_chain(d: Design, k3_source: str = "analytic", use_cvxpy: bool = True, c_neg_min: float = -20.0,
              lengthening_reference: str = "release_f1", passive_fit: str = "log_linear") -> ChainFit:
    """Every fit of one animal in the thesis's order; failed fits leave their parameters NaN."""
    res: dict[str, FitResult] = {}
    P = {k: math.nan for k in PARAMETER_NAMES}
    P["c_pos"] = C_POS

    res["passive"] = _run("passive", fit_passive, d.passive_L, d.passive_F, passive_fit)
    if res["passive"].ok:
        P.update(res["passive"].params)

    try:
        ana, lin = fit_series_elastic(d.qr_step, *d.se_forces(), use_cvxpy=use_cvxpy)
    except FitFailed as exc:
        ana = FitResult("series_elastic_analytic", "failed", str(exc))
        lin = FitResult("series_elastic_linear", "failed", str(exc))
    res["series_elastic_analytic"], res["series_elastic_linear"] = ana, lin
    src = res[f"series_elastic_{k3_source}"]
    if src.ok:
        P["k3"] = src.params["k3"]

    res["force_activation"] = _run("force_activation", fit_force_activation, d.fa_act, d.fa_F)
    fa_ok = res["force_activation"].ok
    if fa_ok:
        P.update(res["force_activation"].params)
    Fmax = P["Fmax"]
    need_fmax = "needs Fmax: the force-activation fit failed"

    if fa_ok:
        res["force_length"] = _run("force_length", fit_force_length, d.fl_L, d.fl_act, d.fl_F, Fmax)
    else:
        res["force_length"] = FitResult("force_length", "failed", need_fmax)
    if res["force_length"].ok:
        P["curv_hyp"] = res["force_length"].params["curv_hyp"]

    # force-velocity, one fit per activation level
    fv_levels: dict[float, FitResult] = {}
    ok_qr = np.isfinite(d.qr_v) & np.isfinite(d.qr_f2) & np.isfinite(d.qr_act)
    levels = np.unique(np.round(d.qr_act[ok_qr], 9))
    if not fa_ok:
        for lev in levels:
            fv_levels[float(lev)] = FitResult(_level_name(lev), "failed", need_fmax)
    else:
        for lev in levels:
            m = ok_qr & np.isclose(d.qr_act, lev)
            short = m & (d.qr_v > 0) & (d.qr_f2 < d.qr_f1)
            if short.sum() < 1:
                continue  # a lengthening-only level
            f1 = d.qr_f1[m & np.isfinite(d.qr_f1)]
            v = np.r_[0.0, d.qr_v[short]] if f1.size else d.qr_v[short]
            y = (np.r_[f1.mean(), d.qr_f2[short]] if f1.size else d.qr_f2[short]) / Fmax
            r = _run(_level_name(lev), fit_force_velocity_level, v, y)
            r.curve = _level_name(lev)
            r.extra["activation"] = float(lev)
            fv_levels[float(lev)] = r
    for lev, r in fv_levels.items():
        res[r.curve] = r
    ok_lv = [(lev, r.params["vmax"]) for lev, r in fv_levels.items() if r.ok]
    if ok_lv:
        res["vmax_activation"] = _run("vmax_activation", fit_vmax_inf, [x[0] for x in ok_lv], [x[1] for x in ok_lv])
    else:
        res["vmax_activation"] = FitResult("vmax_activation", "failed",
                                           "no activation level with a force-velocity fit (needs shortening "
                                           "quick releases and Fmax)")
    if res["vmax_activation"].ok:
        P["vmax_inf"] = res["vmax_activation"].params["vmax_inf"]

    lng = ok_qr & (d.qr_v < 0)
    if fa_ok:
        fa = ForceActivation(P["Fmax"], P["A"], P["B"])
        ref = (d.qr_f1[lng] / Fmax if lengthening_reference == "release_f1"
               else np.asarray(fa.relative(d.qr_act[lng]), float))
        res["force_velocity_lengthening"] = _run(
            "force_velocity_lengthening", fit_lengthening, d.qr_v[lng], d.qr_f2[lng] / Fmax, ref, c_neg_min)
    else:
        res["force_velocity_lengthening"] = FitResult("force_velocity_lengthening", "failed", need_fmax)
    if res["force_velocity_lengthening"].ok:
        P.update(res["force_velocity_lengthening"].params)
    return ChainFit(res, P, fv_levels)


# ---------------------------------------------------------------------------------------------
# bootstrap


def _scaled_residuals(y, y_hat, n_params: int) -> np.ndarray:
    r = np.asarray(y, float) - np.asarray(y_hat, float)
    n = r.size
    if n <= n_params or n == 0:
        return np.zeros(max(n, 1))
    return r * math.sqrt(n / (n - n_params))


def _velocity_model(chain: ChainFit, d: Design) -> tuple[np.ndarray, np.ndarray]:
    """Model velocity of every quick release (NaN where no model) and the pooled relative residuals."""
    vhat = np.array(d.qr_v, float, copy=True)
    rel = []
    n_par = 0
    Fmax = chain.params["Fmax"]
    for lev, r in chain.fv_levels.items():
        if not r.ok:
            continue
        s, vmax = r.params["s"], r.params["vmax"]
        m = np.isclose(d.qr_act, lev) & (d.qr_v > 0) & (d.qr_f2 < d.qr_f1)
        h = np.clip(d.qr_f2[m] / Fmax / s, 1e-6, None)
        u = C_POS * (1.0 - h) / (h + C_POS)  # eq 3.30 solved for v / vmax
        model = u * vmax
        good = model > 0
        vhat[np.flatnonzero(m)[good]] = model[good]
        rel.extend(((d.qr_v[m][good] - model[good]) / model[good]).tolist())
        n_par += 2
    rel = np.asarray(rel, float)
    if rel.size > n_par > 0:
        rel = rel * math.sqrt(rel.size / (rel.size - n_par))
    elif rel.size:
        rel = np.zeros(1)
    return vhat, rel


def bootstrap_chain(d: Design, chain: ChainFit, settings: FitSettings, animal: str) -> pd.DataFrame:
    """Replicates x parameters (NaN where a replicate's fit failed)."""
    B = settings.bootstrap_replicates
    rng = np.random.default_rng([settings.bootstrap_seed, zlib.crc32(animal.encode())])
    R = chain.results
    P = chain.params

    def fitted_or(y, res: FitResult):
        return res.extra["fitted"] if res.ok else y

    pas_hat = fitted_or(d.passive_F, R["passive"])
    # log-linear eq 3.1 fit: relative residuals (of ln F), resampled multiplicatively; force fit: additive
    pas_log = R["passive"].ok and R["passive"].extra.get("method") == "log_linear"
    if not R["passive"].ok:
        pas_r = np.zeros(1)
    elif pas_log:
        pas_r = _scaled_residuals(np.log(d.passive_F), np.log(pas_hat), 2)
    else:
        pas_r = _scaled_residuals(d.passive_F, pas_hat, 2)
    fa_hat = fitted_or(d.fa_F, R["force_activation"])
    fa_r = _scaled_residuals(d.fa_F, fa_hat, 3) if R["force_activation"].ok else np.zeros(1)
    fl_res = R["force_length"]
    if fl_res.ok:
        # the fit's own points (those at levels it used), absolute force
        fl_hat = np.array(d.fl_F, float, copy=True)
        from insectmodel.muscle.curves import ForceLength

        m = np.isfinite(d.fl_F) & np.isin(np.round(d.fl_act, 9), fl_res.extra["levels"])
        fl_hat[m] = P["Fmax"] * ForceLength(P["curv_hyp"]).relative(d.fl_L[m], d.fl_act[m])
        fl_r = _scaled_residuals(d.fl_F[m], fl_hat[m], len(fl_res.extra["levels"]))
    else:
        fl_hat, fl_r = d.fl_F, np.zeros(1)
    lin = R["series_elastic_linear"]
    # series-elastic steps: residuals in the length step (where the reading noise lives) of the
    # shortening releases the eq 3.7/3.9 fits use, resampled onto those releases only; a lengthening
    # release's step (not used for k3) keeps its observed value, so its residual can never land on a
    # small shortening step and send that release's eq 3.7 k towards infinity
    se_hat = np.array(d.qr_step, float, copy=True)
    se_idx = np.zeros(0, dtype=int)
    se_r = np.zeros(1)
    if lin.ok:
        se_f1, se_f2 = d.se_forces()
        with np.errstate(invalid="ignore"):
            dsq = np.sqrt(se_f1) - np.sqrt(se_f2)
            se_idx = np.flatnonzero(np.isfinite(dsq) & (dsq > 0) & np.isfinite(d.qr_step) & (d.qr_step > 0))
        se_hat[se_idx] = dsq[se_idx] / lin.extra["slope"]  # eq 3.9
        se_r = _scaled_residuals(d.qr_step[se_idx], se_hat[se_idx], 1)
    v_hat, v_rel = _velocity_model(chain, d)
    if v_rel.size == 0:
        v_rel = np.zeros(1)

    def draw(r, n):
        return r[rng.integers(0, r.size, n)]

    def _with(base, idx, vals):
        out = np.array(base, float, copy=True)
        out[idx] = vals
        return out

    rows = []
    for _ in range(B):
        db = replace(
            d,
            passive_F=(pas_hat * np.exp(draw(pas_r, pas_hat.size)) if pas_log
                       else pas_hat + draw(pas_r, pas_hat.size)),
            fa_F=fa_hat + draw(fa_r, fa_hat.size),
            fl_F=fl_hat + draw(fl_r, fl_hat.size),
            qr_step=_with(se_hat, se_idx, se_hat[se_idx] + draw(se_r, se_idx.size)),
            qr_v=v_hat * (1.0 + draw(v_rel, v_hat.size)),
        )
        cb = fit_chain(db, settings.k3_source, use_cvxpy=False, c_neg_min=settings.c_neg_min,
                       lengthening_reference=settings.lengthening_reference, passive_fit=settings.passive_fit)
        rows.append([cb.params[k] for k in PARAMETER_NAMES])
    return pd.DataFrame(rows, columns=list(PARAMETER_NAMES))


# ---------------------------------------------------------------------------------------------
# one animal end to end


@dataclass
class AnimalFit:
    animal: str
    chain: ChainFit
    parameters: pd.DataFrame  # parameter, value, unit, ci_low, ci_high
    quality: pd.DataFrame  # curve, status, reason, n_points, r2
    intermediate: pd.DataFrame  # quantity, activation, value, unit
    replicates: pd.DataFrame | None = None

    def hill_parameters(self) -> HillParameters:
        return parameters_from_table(self.parameters, f"fit of animal {self.animal}")


def fit_animal(points: pd.DataFrame, animal: str, settings: FitSettings | None = None,
               design: Design | None = None, bootstrap=None) -> AnimalFit:
    """The thesis's chain on ``points``; ``design`` replaces the arrays read from them (the corrected
    estimators of :mod:`insectmodel.fitting.corrected`), ``bootstrap(d, chain, settings, animal)`` the residual
    bootstrap (default :func:`bootstrap_chain`)."""
    settings = settings or FitSettings()
    d = Design.from_points(points) if design is None else design
    chain = fit_chain(d, settings.k3_source, c_neg_min=settings.c_neg_min,
                      lengthening_reference=settings.lengthening_reference, passive_fit=settings.passive_fit)
    boot = bootstrap_chain if bootstrap is None else bootstrap
    reps = boot(d, chain, settings, animal) if settings.bootstrap_replicates > 0 else None
    alpha = (1.0 - settings.ci_level) / 2.0
    rows = []
    for k in PARAMETER_NAMES:
        v = chain.params[k]
        lo = hi = math.nan
        if reps is not None and math.isfinite(v):
            x = reps[k].to_numpy(float)
            x = x[np.isfinite(x)]
            if x.size >= max(10, 0.5 * len(reps)):
                lo, hi = (float(q) for q in np.quantile(x, [alpha, 1.0 - alpha]))
        if k == "c_pos":
            lo = hi = v
        rows.append({"parameter": k, "value": v, "unit": UNITS[k], "ci_low": lo, "ci_high": hi})
    params = pd.DataFrame(rows)

    order = ["passive", "series_elastic_analytic", "series_elastic_linear", "force_activation", "force_length",
             *sorted((c for c in chain.results if c.startswith("force_velocity_") and c.endswith("Hz")),
                     key=lambda c: float(c.split("_")[-1][:-2])),
             "vmax_activation", "force_velocity_lengthening"]
    q = []
    for c in order:
        r = chain.results[c]
        reason = r.reason
        if c == f"series_elastic_{settings.k3_source}" and r.ok:
            reason = (reason + "; " if reason else "") + "feeds k3 of the model"
        q.append({"curve": c, "status": r.status, "reason": reason, "n_points": r.n_points, "r2": r.r2})
        if c == "force_length" and r.ok:
            # Section 3.3.4: eq 3.29 fitted to each activation level's points alone, by that level's own
            # curv_hyp: the fits whose R^2 the thesis reports (0.83 and 0.91 for the two levels of
            # Fig 3.12, mean 0.96 +- 0.03); the row above is the final model with one curv_hyp (eq 3.28).
            ex = r.extra
            for lev, r2_lev, n_lev in zip(ex["levels"], ex["r2_each"], ex["n_each"]):
                q.append({"curve": f"{FORCE_LENGTH_LEVEL_PREFIX}{lev * FULL_ACTIVATION_FREQUENCY_HZ:g}Hz",
                          "status": "ok", "n_points": int(n_lev), "r2": float(r2_lev),
                          "reason": "eq 3.29 fitted to this activation level alone (its own curv_hyp), "
                                    "section 3.3.4"})
    quality = pd.DataFrame(q, columns=["curve", "status", "reason", "n_points", "r2"])

    inter = []
    R = chain.results
    for name in ("series_elastic_analytic", "series_elastic_linear"):
        if R[name].ok:
            inter.append({"quantity": f"k3_{name.split('_')[-1]}", "activation": math.nan,
                          "value": R[name].params["k3"], "unit": UNITS["k3"]})
    if R["force_length"].ok:
        ex = R["force_length"].extra
        for a, f, c, r2 in zip(ex["levels"], ex["freq_act"], ex["curv_each"], ex["r2_each"]):
            inter += [{"quantity": "freq_act", "activation": a, "value": f, "unit": "1/mm"},
                      {"quantity": "curv_hyp_level", "activation": a, "value": c, "unit": "1"},
                      {"quantity": "r2_force_length_level", "activation": a, "value": r2, "unit": "1"}]
    for lev, r in chain.fv_levels.items():
        if r.ok:
            inter += [{"quantity": "s", "activation": lev, "value": r.params["s"], "unit": "1"},
                      {"quantity": "vmax", "activation": lev, "value": r.params["vmax"], "unit": "mm/s"}]
    if reps is not None:
        for k in PARAMETER_NAMES[:-1]:
            inter.append({"quantity": f"bootstrap_failed_fraction_{k}", "activation": math.nan,
                          "value": float(np.mean(~np.isfinite(reps[k].to_numpy(float)))), "unit": "1"})
    intermediate = pd.DataFrame(inter, columns=["quantity", "activation", "value", "unit"])
    intermediate = intermediate.sort_values(["quantity", "activation"], kind="mergesort").reset_index(drop=True)
    return AnimalFit(animal, chain, params, quality, intermediate, reps)


# ---------------------------------------------------------------------------------------------
# files


def _write(df: pd.DataFrame, path: Path | str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, sep="\t", index=False, float_format="%.6g", lineterminator="\n")


def write_fit(fit: AnimalFit, folder: Path | str) -> dict[str, Path]:
    folder = Path(folder)
    out = {"parameters": folder / "parameters.tsv", "quality": folder / "quality.tsv",
           "intermediate": folder / "intermediate.tsv"}
    _write(fit.parameters, out["parameters"])
    _write(fit.quality, out["quality"])
    _write(fit.intermediate, out["intermediate"])
    return out
