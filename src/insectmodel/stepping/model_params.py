"""The stepping model's modelling choices (``data/stepping_model.yaml``) merged with a config's overrides.

Kept apart from :mod:`insectmodel.stepping.body` so that the workflow can check a config's ``stepping: model:``
overrides when Snakemake parses it without importing MuJoCo (issue 16); ``body`` re-exports these names.
"""

from __future__ import annotations

import copy
from functools import lru_cache
from importlib import resources
from typing import Any

import yaml


@lru_cache(maxsize=1)
def _default_model_params() -> dict[str, Any]:
    text = resources.files("insectmodel.data").joinpath("stepping_model.yaml").read_text()
    return yaml.safe_load(text)


def _merge(base: dict, over: dict, where: str = "model") -> dict:
    """A new dict: ``base`` with ``over`` merged in, recursively; neither argument is modified.

    Each value is copied once (a sub-dict that is merged is not first copied whole, as a deepcopy of
    ``base`` would: ``setup`` merges per leg and per run, issue 16).  Key order is ``base``'s, new keys after."""
    merged = {}
    for k, v in (over or {}).items():
        # per-leg / per-condition override sets may add keys: checked when they are applied
        if k not in base and "leg_overrides" not in where.split(".") and not where.startswith("model.condition_overrides"):
            raise KeyError(f"stepping {where}: unknown key {k!r}; known keys: {sorted(base)}")
        if k in base and isinstance(base[k], dict) and isinstance(v, dict) and base[k]:
            merged[k] = _merge(base[k], v, f"{where}.{k}")
        else:
            merged[k] = copy.deepcopy(v)
    out = {k: merged[k] if k in merged else copy.deepcopy(v) for k, v in base.items()}
    out.update((k, v) for k, v in merged.items() if k not in base)
    return out


def model_params(overrides: dict | None = None, condition: str | None = None) -> dict[str, Any]:
    """The modelling choices (data/stepping_model.yaml) with optional overrides (config).

    With `condition`, the yaml's ``condition_overrides[condition]`` are merged in first (after the
    config's own ``condition_overrides``, if it sets any), then the other config overrides.
    """
    overrides = dict(overrides or {})
    base = _default_model_params()
    if condition is not None:
        cond_over = _merge(base.get("condition_overrides") or {}, overrides.pop("condition_overrides", None) or {},
                           "model.condition_overrides") if "condition_overrides" in base else {}
        base = _merge(base, cond_over.get(condition) or {}, f"model (condition_overrides[{condition}])")
    return _merge(base, overrides)
