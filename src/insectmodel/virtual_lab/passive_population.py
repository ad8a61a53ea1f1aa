"""The virtual lab's true passive curves: Table 4.1's eq 3.1 curves with the read-out scatter removed (issue 13).

Table 4.1's k1 and k2 are *estimates*, each from four read-outs (section 3.3.1), which the thesis's passive R^2
(0.94 +- 0.04) says scatter around the exponential.  The printed spread of (k1, k2) across A-J is therefore the
animals' true spread plus the fit's estimation scatter, and a virtual preparation that takes the printed values
as its true muscles and adds the read-out scatter again counts the scatter twice (docs/virtual-lab.md, "Passive
R²: what the printed numbers allow": no read-out error then meets the R^2 and the 12.9-fold k1 together).

This module removes it by the method of moments (variance-component deconvolution; e.g. Searle, Casella and
McCulloch 1992, *Variance Components*, ch. 3), in the coordinates in which a log-linear fit of eq 3.1 (the fit
the printed Table 4.1 shows the thesis used: docs/errata.md "Passive fit: log-linear") has uncorrelated errors:

* the level ``m = ln F(Lbar)`` at the mean read-out length Lbar, estimation variance ``sigma^2 / n``,
* the slope ``k2``, estimation variance ``sigma^2 / Sxx`` (``Sxx = sum (L_i - Lbar)^2``),

with ``sigma`` the sd of ln F of one read-out (``readout_sd_ln``).  The true variance of each coordinate is the
printed sample variance minus the estimation variance, truncated at zero (a variance component cannot be
negative).  Each animal keeps its place in the population: its printed coordinate is moved towards the printed
mean by the factor ``sqrt(true / printed variance)``, so the ten true curves have the deconvolved mean and
spread (the variance-matched, "constrained" empirical-Bayes estimate, Louis 1984, JASA 79:393, rather than the
posterior mean, whose spread is too small).  Nothing here reads a fit of the project's recordings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

UN_PER_MN = 1e3


@dataclass(frozen=True)
class PassiveDeconvolution:
    lengths_mm: tuple[float, ...]
    readout_sd_ln: float
    mean_length_mm: float
    level_mean: float  # mean of ln F(Lbar), F in mN
    level_var_printed: float
    level_var_estimation: float
    level_var_true: float
    k2_mean: float
    k2_var_printed: float
    k2_var_estimation: float
    k2_var_true: float

    @property
    def level_factor(self) -> float:
        return math.sqrt(self.level_var_true / self.level_var_printed) if self.level_var_printed > 0 else 0.0

    @property
    def k2_factor(self) -> float:
        return math.sqrt(self.k2_var_true / self.k2_var_printed) if self.k2_var_printed > 0 else 0.0


def deconvolve(k1_uN, k2_per_mm, lengths_mm, readout_sd_ln: float) -> tuple[pd.DataFrame, PassiveDeconvolution]:
    """True (k1 uN, k2 1/mm) of each printed curve, and the deconvolution's numbers.

    ``k1_uN``, ``k2_per_mm``: the printed estimates (a Series indexed by animal, or arrays); ``lengths_mm``: the
    read-out lengths of the protocol; ``readout_sd_ln``: the sd of ln F of one read-out (the preparation's
    relative read-out scatter)."""
    idx = k1_uN.index if isinstance(k1_uN, pd.Series) else None
    k1 = np.asarray(k1_uN, float) / UN_PER_MN
    k2 = np.asarray(k2_per_mm, float)
    L = np.asarray(lengths_mm, float)
    if k1.shape != k2.shape or k1.ndim != 1 or k1.size < 3:
        raise ValueError("deconvolve needs k1 and k2 of at least three curves, of equal length")
    if not (np.all(np.isfinite(k1)) and np.all(k1 > 0) and np.all(np.isfinite(k2))):
        raise ValueError("deconvolve needs finite k1 > 0 and finite k2")
    if L.size < 3 or np.ptp(L) <= 0:
        raise ValueError("deconvolve needs at least three distinct read-out lengths")
    if not (math.isfinite(readout_sd_ln) and readout_sd_ln >= 0):
        raise ValueError(f"readout_sd_ln must be >= 0, got {readout_sd_ln!r}")
    Lbar = float(L.mean())
    sxx = float(np.sum((L - Lbar) ** 2))
    m = np.log(k1) + k2 * Lbar  # ln F(Lbar), F in mN
    s2 = readout_sd_ln ** 2
    vm_p, vk_p = float(np.var(m, ddof=1)), float(np.var(k2, ddof=1))
    vm_e, vk_e = s2 / L.size, s2 / sxx
    d = PassiveDeconvolution(
        lengths_mm=tuple(float(x) for x in L), readout_sd_ln=float(readout_sd_ln), mean_length_mm=Lbar,
        level_mean=float(m.mean()), level_var_printed=vm_p, level_var_estimation=vm_e,
        level_var_true=max(vm_p - vm_e, 0.0), k2_mean=float(k2.mean()), k2_var_printed=vk_p,
        k2_var_estimation=vk_e, k2_var_true=max(vk_p - vk_e, 0.0))
    m_t = d.level_mean + d.level_factor * (m - d.level_mean)
    k2_t = d.k2_mean + d.k2_factor * (k2 - d.k2_mean)
    k1_t = np.exp(m_t - k2_t * Lbar) * UN_PER_MN
    out = pd.DataFrame({"k1": k1_t, "k2": k2_t}, index=idx)
    return out, d


def readout_lengths_mm(settings=None) -> np.ndarray:
    """The four passive read-out lengths (mm): rest length + the passive protocol's offsets
    (``session.force_length_offsets_mm`` of the virtual lab's settings; ``None`` = config/virtual_lab.yaml)."""
    from insectmodel.muscle import REST_LENGTH_MM

    from .settings import load_settings

    st = settings or load_settings()
    return REST_LENGTH_MM + np.asarray(st["session"]["force_length_offsets_mm"], float)


def table_4_1_true_passive(lengths_mm, readout_sd_ln: float) -> tuple[pd.DataFrame, PassiveDeconvolution]:
    """:func:`deconvolve` applied to the printed Table 4.1 (indexed by animal)."""
    from insectmodel.reference import table_4_1

    t = table_4_1()
    return deconvolve(t["k1"], t["k2"], lengths_mm, readout_sd_ln)
