"""Access to the one file of published thesis values (``data/thesis_reference.yaml``).

Thesis numbers are typed in only there.  Code that needs a value the thesis prescribes as a
model input, or a published result to compare against, reads it through this module.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from typing import Any

import pandas as pd
import yaml

REFERENCE_FILE = "thesis_reference.yaml"
# libyaml's parser where PyYAML has it (the same constructors as yaml.safe_load, so the same values; every import of
# insectmodel.muscle reads the file: 0.09 -> 0.01 CPU-s), the pure-Python one otherwise
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@lru_cache(maxsize=1)
def load_reference() -> dict[str, Any]:
    """Return the whole reference-data file as a nested dict (cached)."""
    text = resources.files("insectmodel.data").joinpath(REFERENCE_FILE).read_text()
    return yaml.load(text, Loader=_LOADER)


def item(key: str) -> Any:
    """One top-level item of the reference file, with a clear error if it is missing."""
    ref = load_reference()
    if key not in ref:
        raise KeyError(f"{REFERENCE_FILE} has no item {key!r}; known items: {sorted(ref)}")
    return ref[key]


def table_4_1() -> pd.DataFrame:
    """Table 4.1 as a DataFrame indexed by animal, columns k1 ... c_neg (units in the file)."""
    t = item("table_4_1")
    df = pd.DataFrame.from_dict(t["rows"], orient="index", columns=t["columns"])
    df.index.name = "animal"
    return df.astype(float)
