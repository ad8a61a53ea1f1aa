"""Population model of the fitted animals and synthetic populations drawn from it (issue 17).

The model (docs/population-study.md) describes the ten Table 4.1 parameters of a muscle as a random vector:

* **marginals**: log-normal, ``log|x_k| ~ N(mu_k, sigma_k^2)`` with ``mu_k``, ``sigma_k`` the mean and sample
  SD (ddof 1) of ``log|x_k|`` over the fitted animals; the sign of ``x_k`` is that of every fitted animal
  (``c_neg`` < 0; a parameter whose fitted values change sign is an error); ``x_k = s_k exp(mu_k + s_k sigma_k z_k)``
  increases with the latent normal ``z_k`` for either sign;
* **dependence**: a Gaussian copula. Its correlation matrix comes from the animals' Spearman matrix
  ``rho_s`` through ``r = 2 sin(pi rho_s / 6)`` (the Pearson correlation of a bivariate normal whose
  Spearman correlation is ``rho_s``), projected to the nearest correlation matrix (Higham 2002) where it is
  not positive definite. ``pairs="significant"`` keeps only the pairs that the chapter-4 Spearman test of
  the fitted animals calls significant (section 4.2.2, alpha of :func:`insectmodel.population.tables.spearman_alpha`)
  and sets every other pair independent; ``pairs="all"`` keeps all 45 rank correlations.

The *generating* rank correlation of a pair is that of the final copula, ``(6/pi) asin(r/2)``: the "true"
correlation against which a synthetic study's Spearman findings are scored.
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from insectmodel.muscle.parameters import TABLE_4_1_COLUMNS

PAIRS_MODES = ("significant", "all")
ANIMAL_PREFIX = "S"


def spearman_to_pearson(rho_s: np.ndarray | float) -> np.ndarray | float:
    """Pearson correlation of the bivariate normal with Spearman correlation ``rho_s``: 2 sin(pi rho_s / 6)."""
    return 2.0 * np.sin(np.pi * np.asarray(rho_s, float) / 6.0)


def pearson_to_spearman(r: np.ndarray | float) -> np.ndarray | float:
    """Inverse of :func:`spearman_to_pearson`: (6/pi) arcsin(r / 2)."""
    return 6.0 / np.pi * np.arcsin(np.asarray(r, float) / 2.0)


def nearest_correlation(a: np.ndarray, min_eigenvalue: float = 1e-6, max_iter: int = 200,
                        tol: float = 1e-10) -> np.ndarray:
    """Nearest correlation matrix (unit diagonal, eigenvalues >= ``min_eigenvalue``) in the Frobenius norm,
    by Higham's (2002) alternating projections with Dykstra's correction. A matrix that already qualifies
    is returned unchanged (copied)."""
    a = np.array(a, float)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"nearest_correlation: expected a square matrix, got shape {a.shape}")
    if not np.allclose(a, a.T, atol=1e-12):
        raise ValueError("nearest_correlation: the matrix is not symmetric")
    if np.allclose(np.diag(a), 1.0) and np.linalg.eigvalsh(a).min() >= min_eigenvalue:
        return a.copy()
    y = a.copy()
    ds = np.zeros_like(a)
    for _ in range(max_iter):
        r = y - ds
        w, v = np.linalg.eigh((r + r.T) / 2.0)
        x = (v * np.maximum(w, min_eigenvalue)) @ v.T
        ds = x - r
        y_new = x.copy()
        np.fill_diagonal(y_new, 1.0)
        if np.linalg.norm(y_new - y, "fro") < tol * max(1.0, np.linalg.norm(y, "fro")):
            y = y_new
            break
        y = y_new
    # the unit-diagonal projection can leave the smallest eigenvalue just below the bound: shrink towards I
    lam = np.linalg.eigvalsh(y).min()
    if lam < min_eigenvalue:
        t = (min_eigenvalue - lam) / (1.0 - lam)
        y = (1.0 - t) * y + t * np.eye(len(y))
    return (y + y.T) / 2.0


def spearman_matrix(m: pd.DataFrame) -> pd.DataFrame:
    """Spearman rank correlation of every pair of columns of ``m`` over the rows where both are finite."""
    # here, not at the top: Snakemake imports this module whenever it parses the workflow
    # (population_study_helpers.smk), where scipy.stats alone cost 0.8 CPU-s (issue 16)
    from scipy.stats import spearmanr

    cols = list(m.columns)
    out = np.eye(len(cols))
    for i, j in itertools.combinations(range(len(cols)), 2):
        x, y = m.iloc[:, i].to_numpy(float), m.iloc[:, j].to_numpy(float)
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < 3:
            raise ValueError(f"population model: fewer than 3 animals with both {cols[i]} and {cols[j]}")
        rho = float(spearmanr(x[ok], y[ok])[0])
        out[i, j] = out[j, i] = 0.0 if not math.isfinite(rho) else rho
    return pd.DataFrame(out, index=cols, columns=cols)


@dataclass(frozen=True)
class PopulationModel:
    """Log-normal marginals + Gaussian copula of the Table 4.1 parameters (see the module docstring)."""

    parameters: tuple[str, ...]
    sign: tuple[float, ...]
    log_mean: tuple[float, ...]
    log_sd: tuple[float, ...]
    source_spearman: np.ndarray  # rank correlations of the fitted animals
    copula: np.ndarray  # Gaussian-copula correlation actually used (positive definite)
    source_animals: tuple[str, ...]
    pairs: str
    nearest_pd_applied: bool

    @property
    def generating_spearman(self) -> np.ndarray:
        """Rank correlation of every pair under the model: (6/pi) asin(r/2) of the copula."""
        g = pearson_to_spearman(self.copula)
        np.fill_diagonal(g, 1.0)
        return g

    def pair_table(self, alpha: float | None = None) -> pd.DataFrame:
        """One row per parameter pair: fitted animals' rho, the copula's Pearson r and generating rho."""
        from insectmodel.population.tables import spearman_pairs

        g = self.generating_spearman
        rows = []
        for i, j in itertools.combinations(range(len(self.parameters)), 2):
            rows.append(dict(parameter_a=self.parameters[i], parameter_b=self.parameters[j],
                             source_rho=float(self.source_spearman[i, j]), copula_r=float(self.copula[i, j]),
                             generating_rho=float(g[i, j])))
        return pd.DataFrame(rows)

    def marginal_table(self) -> pd.DataFrame:
        return pd.DataFrame(dict(parameter=list(self.parameters), sign=list(self.sign),
                                 log_mean=list(self.log_mean), log_sd=list(self.log_sd),
                                 median=[s * math.exp(m) for s, m in zip(self.sign, self.log_mean)]))

    def to_dict(self) -> dict:
        return {"parameters": list(self.parameters), "sign": list(self.sign), "log_mean": list(self.log_mean),
                "log_sd": list(self.log_sd), "source_spearman": self.source_spearman.tolist(),
                "copula": self.copula.tolist(), "source_animals": list(self.source_animals), "pairs": self.pairs,
                "nearest_pd_applied": self.nearest_pd_applied}

    @classmethod
    def from_dict(cls, d: Mapping) -> "PopulationModel":
        return cls(tuple(d["parameters"]), tuple(float(x) for x in d["sign"]),
                   tuple(float(x) for x in d["log_mean"]), tuple(float(x) for x in d["log_sd"]),
                   np.asarray(d["source_spearman"], float), np.asarray(d["copula"], float),
                   tuple(d["source_animals"]), str(d["pairs"]), bool(d["nearest_pd_applied"]))

    def draw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` x parameters array: z ~ N(0, copula), x_k = s_k exp(mu_k + s_k sigma_k z_k) with s_k the sign.
        x_k increases with z_k for either sign, so the ranks of x are those of z and the copula's rank
        correlations are those of the signed parameters (what the chapter-4 Spearman test sees)."""
        if n < 1:
            raise ValueError(f"PopulationModel.draw: n must be >= 1, got {n}")
        chol = np.linalg.cholesky(self.copula)
        z = rng.standard_normal((int(n), len(self.parameters))) @ chol.T
        s = np.asarray(self.sign)
        return s * np.exp(np.asarray(self.log_mean) + s * np.asarray(self.log_sd) * z)


def fit_population_model(m: pd.DataFrame, pairs: str = "significant", alpha: float | None = None,
                         parameters: Sequence[str] = TABLE_4_1_COLUMNS) -> PopulationModel:
    """The population model of the animals x parameters matrix ``m`` (e.g. from
    :func:`insectmodel.population.tables.parameter_matrix`). A parameter a fit did not give (NaN) is left out of
    that parameter's marginal and of its pairs' rank correlations; at least three animals per parameter."""
    from scipy.stats import spearmanr  # here, not at the top: see spearman_matrix

    if pairs not in PAIRS_MODES:
        raise ValueError(f"population model: pairs must be one of {', '.join(PAIRS_MODES)}, got {pairs!r}")
    missing = [p for p in parameters if p not in m.columns]
    if missing:
        raise ValueError(f"population model: the parameter matrix has no column(s) {', '.join(missing)}")
    m = m[list(parameters)].astype(float)
    sign, mu, sd = [], [], []
    for p in parameters:
        x = m[p].to_numpy(float)
        ok = np.isfinite(x)
        if ok.sum() < 3:
            raise ValueError(f"population model: parameter {p} is fitted for {int(ok.sum())} animal(s); need >= 3")
        s = np.sign(x[ok])
        if not (np.all(s > 0) or np.all(s < 0)):
            bad = ", ".join(f"{a}={v:g}" for a, v in zip(m.index[ok], x[ok]))
            raise ValueError(f"population model: parameter {p} changes sign or is zero across animals ({bad}); "
                             "a log-normal marginal needs one sign")
        lx = np.log(np.abs(x[ok]))
        sign.append(float(s[0]))
        mu.append(float(lx.mean()))
        sd.append(float(lx.std(ddof=1)))
    rho = spearman_matrix(m).to_numpy()
    keep = np.ones_like(rho, bool)
    if pairs == "significant":
        from insectmodel.population.tables import spearman_alpha

        a = spearman_alpha() if alpha is None else float(alpha)
        keep = np.eye(len(parameters), dtype=bool)
        for i, j in itertools.combinations(range(len(parameters)), 2):
            x, y = m.iloc[:, i].to_numpy(float), m.iloc[:, j].to_numpy(float)
            ok = np.isfinite(x) & np.isfinite(y)
            p_value = float(spearmanr(x[ok], y[ok])[1])
            keep[i, j] = keep[j, i] = math.isfinite(p_value) and p_value < a
    r = np.where(keep, spearman_to_pearson(rho), 0.0)
    np.fill_diagonal(r, 1.0)
    r_pd = nearest_correlation(r)
    return PopulationModel(tuple(parameters), tuple(sign), tuple(mu), tuple(sd), rho, r_pd, tuple(m.index),
                           pairs, bool(not np.array_equal(r_pd, r)))


# ---------------------------------------------------------------------------------------------- seeds, draws
def animal_ids(n: int) -> list[str]:
    """Synthetic animal ids S001, S002, ... (the nested subsample of size N is the first N)."""
    width = max(3, len(str(int(n))))
    return [f"{ANIMAL_PREFIX}{i + 1:0{width}d}" for i in range(int(n))]


def replicate_streams(seed: int) -> tuple[np.random.Generator, list[int]]:
    """(generator of the parameter draw, per-animal virtual-lab seeds) of one replicate's seed."""
    draw_seq, animal_seq = np.random.SeedSequence(int(seed)).spawn(2)
    return np.random.default_rng(draw_seq), animal_seq


def draw_population(model: PopulationModel, n: int, seed: int) -> pd.DataFrame:
    """One replicate: ``n`` synthetic animals (ids :func:`animal_ids`), their drawn Table 4.1 parameters and a
    virtual-lab seed each (for the non-Hill properties and the sensor noise). Same seed -> same table."""
    rng, animal_seq = replicate_streams(seed)
    x = model.draw(n, rng)
    seeds = [int(s) for s in animal_seq.generate_state(int(n), dtype=np.uint32)]
    df = pd.DataFrame(x, columns=list(model.parameters))
    df.insert(0, "virtual_lab_seed", seeds)
    df.insert(0, "animal", animal_ids(n))
    return df


def write_population(df: pd.DataFrame, path: Path | str) -> Path:
    """The drawn population as TSV (17 significant digits: the virtual lab reads back the exact draw)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, sep="\t", index=False, float_format="%.17g", lineterminator="\n")
    return path


def read_population(path: Path | str) -> pd.DataFrame:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: drawn population table is missing")
    df = pd.read_csv(path, sep="\t", dtype={"animal": str})
    need = ["animal", "virtual_lab_seed", *TABLE_4_1_COLUMNS]
    lacking = [c for c in need if c not in df.columns]
    if lacking:
        raise ValueError(f"{path}: missing column(s) {', '.join(lacking)}")
    return df


def write_model(model: PopulationModel, path: Path | str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(model.to_dict(), indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return path


def read_model(path: Path | str) -> PopulationModel:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: population model file is missing")
    try:
        return PopulationModel.from_dict(json.loads(path.read_text(encoding="utf-8")))
    except (KeyError, ValueError, TypeError) as exc:
        raise ValueError(f"{path}: not a population model ({exc})") from exc


def subsample_sizes(sizes: Iterable[int], n_max: int | None = None) -> list[int]:
    """Sorted, distinct sizes; each >= 3 (Spearman needs three animals)."""
    s = sorted({int(n) for n in sizes})
    if not s or s[0] < 3:
        raise ValueError(f"population_study.sizes: every size must be >= 3, got {list(sizes)!r}")
    if n_max is not None and s[-1] > n_max:
        raise ValueError(f"population_study.sizes: {s[-1]} > {n_max}")
    return s
