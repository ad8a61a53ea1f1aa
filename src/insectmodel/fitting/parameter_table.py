"""Reading a fit's ``parameters.tsv`` back (pandas only): what the chapter-5 jobs need from the fits.

Kept apart from :mod:`insectmodel.fitting.animal`, which imports scipy.optimize for the fits
themselves, so that a job that only reads parameters does not load it (0.19 CPU-s where numba has
already loaded scipy.linalg, 0.41 CPU-s where nothing else loads scipy).
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from insectmodel.muscle.parameters import TABLE_4_1_COLUMNS, HillParameters

FORCE_LENGTH_LEVEL_PREFIX = "force_length_level_"  # quality.tsv rows of the per-level eq 3.29 fits


def parameters_from_table(df: pd.DataFrame, source: str) -> HillParameters:
    missing = [c for c in ("parameter", "value") if c not in df.columns]
    if missing:
        raise ValueError(f"{source}: missing column(s) {', '.join(missing)}")
    vals = dict(zip(df["parameter"].astype(str), pd.to_numeric(df["value"], errors="coerce")))
    nan = [k for k in TABLE_4_1_COLUMNS if k in vals and not math.isfinite(vals[k])]
    if nan:
        raise ValueError(f"{source}: parameter(s) {', '.join(nan)} have no value (their fit failed; "
                         "see quality.tsv next to it)")
    return HillParameters.from_dict({k: v for k, v in vals.items()}, source=source)


def load_parameters(path: Path | str) -> HillParameters:
    """Read ``results/fits/<animal>/parameters.tsv`` into :class:`HillParameters`."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: parameter table is missing")
    df = pd.read_csv(path, sep="\t")
    return parameters_from_table(df, str(path))


def load_parameter_table(path: Path | str) -> pd.DataFrame:
    """The full table (with intervals) of one animal."""
    return pd.read_csv(path, sep="\t")
