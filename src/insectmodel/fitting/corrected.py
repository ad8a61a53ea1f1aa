"""Corrected estimators beside the thesis's procedure (issue 13; beyond the thesis, never its default).

The thesis's chain (:mod:`insectmodel.fitting.animal`) reads every parameter from single read-outs and assumes a
fresh muscle, an instantaneous series-elastic step and a stable force sensor. Three of its systematic errors can be
estimated from the recording itself, without any knowledge of the generating muscle:

1. **Session fatigue** (forces): the repeated isometric measurements at one frequency (the train, the force-length
   trial at rest length and the isometric phase before each quick release, all read at the same time after onset)
   give the trend of active force over the session. Model: F = F_fresh (1 - phi x), x = the stimulus pulses delivered
   before the middle of the trial / all pulses of the session (from the trial sheet and the patterns; an assumption:
   fatigue grows with the stimulation received). phi is fitted in log force with one fresh force per frequency; every
   active force of the force-activation, force-length and force-velocity fits is divided by its trial's 1 - phi x.
   The series-elastic fits keep the measured forces (the spring is not fatigued).
2. **CE shortening during the release recoil** (k3): the thesis's step L1 - L2 holds the CE's shortening while
   the lever recoils (faster than the slow phase's line assumes). :func:`insectmodel.extraction.steps.
   recoil_se_stiffness` reads k3 from the recoil oscillation itself (length against sqrt force, the CE a smooth
   curve per release), with the force deconvolved by the transducer's bandwidth (``force_bandwidth_hz``, an
   instrument property the experimenter must supply); each shortening release's step is replaced by the step that
   k3 implies for its F1, F2 (eq 3.6), so eqs 3.7/3.9 return it.
3. **Passive drift** (k1, k2; opt-in, off by default): the passive stretch trial lasts minutes and its sensor
   drifts; the force-length trials hold the same four lengths, each trial zeroed on its own and seconds long. With
   ``passive_drift`` the passive points are their pre-stimulus forces (median per length) when every length has one.
   Measured on the virtual lab this is not better: those forces are read 30 s into a hold that follows
   contractions (a viscoelastic element slackened by the shortening), not 40-100 s after a stretch, and bias k1/k2
   more than the drift does (docs/errata.md "Corrected estimators"); so the thesis's read-outs stay the default.

Intervals: the residual bootstrap of the thesis's chain (noise) on the corrected points, each replicate shifted by
one draw of the corrections' own uncertainty (phi from its regression standard error; the recoil correction scaled
from its leave-one-release-out jackknife, the CE curve's truncation (degree 4 vs 3) and the bandwidth's
``force_bandwidth_rel_sd``; the passive points' spread between the two frequencies). Percentile intervals of the sum.

Analysis code: reads the recording and the extraction's tables only, never the virtual lab's ground truth.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from insectmodel.extraction.animal import MEASURE_AT_RELEASE_TIME, MEASURE_BEFORE_RELEASE, rejected_trials
from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.extraction.steps import ExtractionError, analyse_release, recoil_se_stiffness
from insectmodel.fitting.animal import (
    PARAMETER_NAMES,
    AnimalFit,
    Design,
    FitSettings,
    bootstrap_chain,
    fit_animal,
    fit_chain,
)
from insectmodel.fitting.points import used
from insectmodel.rawdata import RawDataError, read_animal

ESTIMATORS = ("thesis", "corrected")
PARAMETER_FILES = {"thesis": "parameters.tsv", "corrected": "parameters_corrected.tsv"}
CORRECTION_COLUMNS = ("item", "trial_id", "value", "unit", "note")
LENGTH_GROUP_MM = 0.02  # the protocol's lengths are >= 0.1 mm apart


@dataclass(frozen=True)
class CorrectionSettings:
    fatigue: bool = True
    recoil: bool = True
    passive_drift: bool = False  # opt-in: biased by the viscoelastic state (docs/errata.md)
    force_bandwidth_hz: float | None = 800.0  # first-order force transducer bandwidth (None: not deconvolved)
    force_bandwidth_rel_sd: float = 0.05  # its relative uncertainty
    ce_degree: int = 4  # polynomial degree of the CE length during the recoil window
    errors_in_variables: bool = True  # recoil k3: correct the sqrt F regressor's sensor-noise attenuation (Fuller 1987)

    @classmethod
    def from_config(cls, cfg: dict | None) -> "CorrectionSettings":
        cfg = dict(cfg or {})
        keys = {"fatigue", "recoil", "passive_drift", "force_bandwidth_hz", "force_bandwidth_rel_sd", "ce_degree",
                "errors_in_variables"}
        unknown = sorted(set(cfg) - keys)
        if unknown:
            raise ValueError(f"fits.corrected: unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(keys))}")
        bw = cfg.get("force_bandwidth_hz", 800.0)
        s = cls(fatigue=bool(cfg.get("fatigue", True)), recoil=bool(cfg.get("recoil", True)),
                passive_drift=bool(cfg.get("passive_drift", False)),
                force_bandwidth_hz=None if bw is None else float(bw),
                force_bandwidth_rel_sd=float(cfg.get("force_bandwidth_rel_sd", 0.05)),
                ce_degree=int(cfg.get("ce_degree", 4)),
                errors_in_variables=bool(cfg.get("errors_in_variables", cls.errors_in_variables)))
        if s.force_bandwidth_hz is not None and not s.force_bandwidth_hz > 0:
            raise ValueError(f"fits.corrected.force_bandwidth_hz must be > 0 or null, got {bw!r}")
        if not s.force_bandwidth_rel_sd >= 0:
            raise ValueError(f"fits.corrected.force_bandwidth_rel_sd must be >= 0, got {s.force_bandwidth_rel_sd!r}")
        if not 1 <= s.ce_degree <= 6:
            raise ValueError(f"fits.corrected.ce_degree must be 1..6, got {s.ce_degree!r}")
        return s


def parameter_file(estimator: str) -> str:
    """File name of the per-animal parameter table that ``fits.estimator`` selects."""
    if estimator not in PARAMETER_FILES:
        raise ValueError(f"fits.estimator must be one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    return PARAMETER_FILES[estimator]


# ---------------------------------------------------------------------------------------------
# 1. session fatigue


def session_dose(pulses_per_trial: dict[str, int], order: dict[str, int]) -> dict[str, float]:
    """Share of the session's stimulus pulses delivered before the middle of each trial (0 .. 1)."""
    ids = sorted(pulses_per_trial, key=lambda k: order[k])
    n = np.array([pulses_per_trial[k] for k in ids], float)
    total = n.sum()
    if total <= 0:
        return dict.fromkeys(ids, 0.0)
    mid = (np.cumsum(n) - 0.5 * n) / total
    return {k: float(x) for k, x in zip(ids, mid)}


@dataclass
class FatigueTrend:
    phi: float  # fractional loss of active force over the whole session's stimulation
    se: float
    n_points: int
    n_groups: int
    note: str = ""

    def factor(self, dose: float, phi: float | None = None) -> float:
        p = self.phi if phi is None else phi
        return 1.0 - p * float(dose)


def fatigue_trend(force_mN, group, dose) -> FatigueTrend:
    """Fit ln F = ln F_g + ln(1 - phi x) (one fresh force F_g per group, common phi) to repeated measurements."""
    F = np.asarray(force_mN, float)
    g = np.asarray(group)
    x = np.asarray(dose, float)
    ok = np.isfinite(F) & (F > 0) & np.isfinite(x)
    F, g, x = F[ok], g[ok], x[ok]
    groups = [k for k in sorted(set(g.tolist())) if (g == k).sum() >= 2 and np.ptp(x[g == k]) > 0]
    keep = np.isin(g, groups)
    F, g, x = F[keep], g[keep], x[keep]
    n, G = F.size, len(groups)
    if G == 0 or n < G + 2:
        return FatigueTrend(0.0, 0.0, n, G, "fewer than two repeated isometric measurements per frequency: "
                                             "no fatigue correction")
    gi = np.array([groups.index(k) for k in g])
    y = np.log(F)

    def res(p):
        return y - p[gi] - np.log(np.clip(1.0 - p[-1] * x, 1e-6, None))

    p0 = np.r_[[y[gi == j].max() for j in range(G)], 0.0]
    sol = least_squares(res, p0, bounds=(np.r_[np.full(G, -np.inf), -0.5], np.r_[np.full(G, np.inf), 0.9]))
    J = sol.jac
    dof = max(n - G - 1, 1)
    s2 = float(sol.fun @ sol.fun) / dof
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
        se = float(math.sqrt(max(cov[-1, -1], 0.0)))
    except np.linalg.LinAlgError:
        se = math.nan
    return FatigueTrend(float(sol.x[-1]), se, n, G)


# ---------------------------------------------------------------------------------------------
# the corrected points


@dataclass
class Corrections:
    trend: FatigueTrend
    dose: dict[str, float]  # trial_id -> dose of the trials with points
    k3: dict  # recoil_se_stiffness result + k3_sd (total standard uncertainty), trial_ids of its releases
    passive: pd.DataFrame | None  # length_mm, force_mN, spread_mN of the drift-robust passive points
    notes: list[str]


def _trial_pulses(animal, notes: list[str]) -> dict[str, int]:
    out = {}
    for tid in animal.trials["trial_id"].astype(str):
        try:
            out[tid] = int(len(animal.stimulus_times(tid)))
        except (RawDataError, ValueError, KeyError) as exc:
            notes.append(f"{animal.folder}: trial {tid}: stimulus pulses not countable ({exc}); counted as 0 in "
                         "the fatigue dose")
            out[tid] = 0
    return out


def estimate_corrections(points: pd.DataFrame, fatigue: pd.DataFrame, folder: Path | str,
                         ext: ExtractionSettings | None = None, settings: CorrectionSettings | None = None,
                         status_path: Path | str | None = None) -> Corrections:
    """Everything the corrected estimators need, from the points and fatigue tables and the recording."""
    ext = ext or ExtractionSettings()
    settings = settings or CorrectionSettings()
    animal = read_animal(folder)
    trials = animal.trials.copy()
    trials["trial_id"] = trials["trial_id"].astype(str)
    order = dict(zip(trials["trial_id"], trials["order"].astype(int)))
    notes: list[str] = []
    dose = session_dose(_trial_pulses(animal, notes), order)

    # fatigue trend from the measurements read at the release time (0.7 s after onset)
    fat = fatigue[fatigue["measure"].isin([MEASURE_AT_RELEASE_TIME, MEASURE_BEFORE_RELEASE])]
    if settings.fatigue and len(fat):
        trend = fatigue_trend(fat["force_mN"], fat["frequency_hz"].fillna(-1.0).to_numpy(),
                              [dose.get(str(t), math.nan) for t in fat["trial_id"]])
    else:
        trend = FatigueTrend(0.0, 0.0, 0, 0, "fatigue correction off" if not settings.fatigue else
                             "no repeated isometric measurements")
    if trend.note:
        notes.append(trend.note)

    # recoil: re-read the shortening releases the points use (same settings as the extraction)
    k3: dict = {"k3": math.nan, "k3_sd": math.nan, "trials": []}
    if settings.recoil:
        skip = rejected_trials(status_path)
        q = ext.quick_release
        rel, ids = [], []
        for r in used(points, "quick_release").itertuples():
            tid = str(r.trial_id)
            if tid in skip or not (float(r.counter_force_rel) < 1.0) or not np.isfinite(r.se_step_mm):
                continue
            row = animal.trial(tid)
            try:
                tr = animal.trace(tid)
                res = analyse_release(tr, float(row["release_time_s"]), q, search_s=q.settle_search_shortening_s)
            except (ExtractionError, RawDataError, ValueError) as exc:
                notes.append(f"recoil {tid}: {exc}")
                continue
            if abs(res["se_step_mm"] - float(r.se_step_mm)) > 1e-4:
                notes.append(f"recoil {tid}: re-read step {res['se_step_mm']:.5f} mm differs from the points' "
                             f"{float(r.se_step_mm):.5f} mm (other extraction settings?): left out")
                continue
            rel.append((tr, res))
            ids.append(tid)
        bw, deg, eiv = settings.force_bandwidth_hz, settings.ce_degree, settings.errors_in_variables
        k3 = recoil_se_stiffness(rel, bw, deg, errors_in_variables=eiv)
        k3["trials"] = ids
        if math.isfinite(k3["k3"]):
            lower = (recoil_se_stiffness(rel, bw, deg - 1, _jackknife=False, errors_in_variables=eiv)["k3"]
                     if deg > 1 else k3["k3"])
            parts = {"fit": k3["k3_se"], "jackknife": k3.get("k3_se_jackknife", math.nan),
                     "ce_curve": abs(k3["k3"] - lower)}
            if bw:
                d = settings.force_bandwidth_rel_sd
                hi = recoil_se_stiffness(rel, bw * (1 + d), deg, _jackknife=False, errors_in_variables=eiv)["k3"]
                lo = recoil_se_stiffness(rel, bw * (1 - d), deg, _jackknife=False, errors_in_variables=eiv)["k3"]
                parts["bandwidth"] = abs(hi - lo) / 2.0
            noise = max(v for k, v in parts.items() if k in ("fit", "jackknife") and math.isfinite(v))
            k3["k3_sd"] = math.sqrt(noise**2 + sum(v**2 for k, v in parts.items()
                                                  if k not in ("fit", "jackknife") and math.isfinite(v)))
            k3["parts"] = parts
        else:
            notes.append("recoil: no shortening release with a usable recoil window: k3 as the thesis reads it")

    # passive: the force-length trials' pre-stimulus forces (drift of seconds, not minutes)
    passive = None
    if settings.passive_drift:
        passive, note = drift_robust_passive(points)
        if note:
            notes.append(note)
    return Corrections(trend, dose, k3, passive, notes)


def drift_robust_passive(points: pd.DataFrame) -> tuple[pd.DataFrame | None, str]:
    """Passive points robust to the drift of the minutes-long passive trial: per length (lengths closer than
    ``LENGTH_GROUP_MM`` are one: the lever's read length scatters by a few um between trials) the
    median pre-stimulus force of the force-length trials (each seconds long and zeroed on its own), with half the
    range between them as their spread; None (and why) unless they cover at least as many lengths as the passive
    read-outs and at least three."""
    fl = used(points, "force_length")
    fl = fl[np.isfinite(fl["passive_mN"].astype(float))]
    n_pas = int(len(used(points, "passive")))
    if not len(fl):
        return None, "no force-length pre-stimulus forces: the thesis's passive read-outs kept"
    L = fl["length_mm"].to_numpy(float)
    order = np.argsort(L, kind="mergesort")
    grp = np.empty(L.size, int)
    grp[order] = np.cumsum(np.r_[0, np.diff(L[order]) > LENGTH_GROUP_MM])  # one group per protocol length
    g = fl.assign(group=grp, L=L).groupby("group")
    passive = pd.DataFrame({"length_mm": g["L"].mean().to_numpy(float),
                            "force_mN": g["passive_mN"].median().to_numpy(float),
                            "spread_mN": (g["passive_mN"].max() - g["passive_mN"].min()).to_numpy(float) / 2.0})
    if len(passive) < max(n_pas, 3):
        return None, (f"only {len(passive)} force-length lengths for {n_pas} passive read-outs: the thesis's "
                      "passive read-outs kept")
    return passive, ""


@dataclass
class _DesignBase:
    """What :func:`corrected_design` reads from the points table (the same for every bootstrap draw): the thesis's
    design and the trial ids of each curve's used points."""

    design: Design
    ids: dict[str, list[str]]  # curve -> trial ids of its used points, in the design's order

    @classmethod
    def from_points(cls, points: pd.DataFrame) -> "_DesignBase":
        return cls(Design.from_points(points),
                   {curve: used(points, curve)["trial_id"].astype(str).tolist()
                    for curve in ("force_activation", "force_length", "quick_release")})


def corrected_design(points: pd.DataFrame, c: Corrections, phi: float | None = None, k3: float | None = None,
                     passive_shift: np.ndarray | None = None, _base: _DesignBase | None = None) -> Design:
    """The thesis's design with the corrections applied (``phi``, ``k3``, ``passive_shift``: one draw of their
    uncertainty for the intervals; default the point estimates). ``_base``: ``points`` read once
    (:class:`_DesignBase`, the bootstrap's replicates share it)."""
    base = _DesignBase.from_points(points) if _base is None else _base
    d = base.design
    phi = c.trend.phi if phi is None else phi

    def factors(curve):
        return np.array([c.trend.factor(c.dose.get(t, 0.0), phi) for t in base.ids[curve]], float)

    qr_ids = base.ids["quick_release"]
    fq = factors("quick_release")
    step = d.qr_step.copy()
    k = c.k3["k3"] if k3 is None else k3
    if math.isfinite(k) and k > 0:
        for i, t in enumerate(qr_ids):
            if t in c.k3["trials"]:
                step[i] = (math.sqrt(d.qr_f1[i]) - math.sqrt(d.qr_f2[i])) / math.sqrt(k * 1e3)  # eq 3.6
    new = replace(d, fa_F=d.fa_F / factors("force_activation"), fl_F=d.fl_F / factors("force_length"),
                  qr_f1=d.qr_f1 / fq, qr_f2=d.qr_f2 / fq, qr_step=step, se_f1=d.qr_f1, se_f2=d.qr_f2)
    if c.passive is not None:
        pf = c.passive["force_mN"].to_numpy(float)
        if passive_shift is not None:
            pf = pf + passive_shift
        new = replace(new, passive_L=c.passive["length_mm"].to_numpy(float), passive_F=pf)
    return new


def corrected_bootstrap(points: pd.DataFrame, c: Corrections, cs: CorrectionSettings):
    """Bootstrap callable for :func:`fit_animal`: noise replicates + draws of the corrections' uncertainty."""

    def boot(d: Design, chain, settings: FitSettings, animal: str) -> pd.DataFrame:
        noise = bootstrap_chain(d, chain, settings, animal)
        rng = np.random.default_rng([settings.bootstrap_seed, zlib.crc32(animal.encode()), 13])
        point = np.array([chain.params[k] for k in PARAMETER_NAMES], float)
        rows = []
        spread = c.passive["spread_mN"].to_numpy(float) if c.passive is not None else None
        base = _DesignBase.from_points(points)  # read once, not per replicate
        for _ in range(len(noise)):
            phi = c.trend.phi + (c.trend.se if math.isfinite(c.trend.se) else 0.0) * rng.standard_normal()
            k3 = c.k3["k3"] + (c.k3["k3_sd"] if math.isfinite(c.k3["k3_sd"]) else 0.0) * rng.standard_normal()
            shift = spread * rng.standard_normal(spread.size) if spread is not None else None
            db = corrected_design(points, c, phi, k3 if math.isfinite(k3) else None, shift, _base=base)
            cb = fit_chain(db, settings.k3_source, use_cvxpy=False, c_neg_min=settings.c_neg_min,
                           lengthening_reference=settings.lengthening_reference, passive_fit=settings.passive_fit)
            rows.append([cb.params[k] for k in PARAMETER_NAMES])
        sys_dev = np.array(rows, float) - point
        return pd.DataFrame(noise.to_numpy(float) + sys_dev, columns=list(PARAMETER_NAMES))

    return boot


def corrections_table(c: Corrections) -> pd.DataFrame:
    rows = [dict(item="fatigue_phi", trial_id="", value=c.trend.phi, unit="1",
                 note=f"active-force loss over the session's stimulation; {c.trend.n_points} measurements at "
                      f"{c.trend.n_groups} frequencies" + (f"; {c.trend.note}" if c.trend.note else "")),
            dict(item="fatigue_phi_se", trial_id="", value=c.trend.se, unit="1", note="regression standard error")]
    for t in sorted(c.dose):
        rows.append(dict(item="fatigue_factor", trial_id=t, value=c.trend.factor(c.dose[t]), unit="1",
                         note=f"dose {c.dose[t]:.4f} of the session's pulses"))
    k = c.k3
    rows.append(dict(item="k3_recoil", trial_id=" ".join(k["trials"]), value=k["k3"], unit="N/mm^2",
                     note=f"from the recoil oscillation of {k.get('n_releases', 0)} shortening releases "
                          f"({k.get('n_samples', 0)} samples)"))
    rows.append(dict(item="k3_recoil_sd", trial_id="", value=k["k3_sd"], unit="N/mm^2",
                     note="total standard uncertainty: " + ", ".join(f"{n} {v:.3g}" for n, v in
                                                                    k.get("parts", {}).items())))
    if c.passive is not None:
        for r in c.passive.itertuples():
            rows.append(dict(item="passive_force", trial_id="", value=r.force_mN, unit="mN",
                             note=f"at {r.length_mm:g} mm: median pre-stimulus force of the force-length trials "
                                  f"(half range {r.spread_mN:.3g} mN)"))
    for n in c.notes:
        rows.append(dict(item="note", trial_id="", value=math.nan, unit="", note=n))
    return pd.DataFrame(rows, columns=list(CORRECTION_COLUMNS))


def fit_animal_corrected(points: pd.DataFrame, fatigue: pd.DataFrame, folder: Path | str, animal: str,
                         settings: FitSettings | None = None, ext: ExtractionSettings | None = None,
                         cs: CorrectionSettings | None = None,
                         status_path: Path | str | None = None) -> tuple[AnimalFit, pd.DataFrame]:
    """The corrected estimates of one animal (same table layout as the thesis's) and the corrections applied."""
    settings = settings or FitSettings()
    cs = cs or CorrectionSettings()
    c = estimate_corrections(points, fatigue, folder, ext, cs, status_path)
    fit = fit_animal(points, animal, settings, design=corrected_design(points, c),
                     bootstrap=corrected_bootstrap(points, c, cs))
    return fit, corrections_table(c)


def write_corrected(fit: AnimalFit, corrections: pd.DataFrame, folder: Path | str) -> dict[str, Path]:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = {"parameters": folder / "parameters_corrected.tsv", "corrections": folder / "corrections.tsv"}
    for df, p in ((fit.parameters, out["parameters"]), (corrections, out["corrections"])):
        df.to_csv(p, sep="\t", index=False, float_format="%.6g", lineterminator="\n")
    return out
