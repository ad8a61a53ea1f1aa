"""Per-animal Hill-type fits of thesis section 3.3 from extracted points (see :mod:`.points`).

Output contract (``results/fits/<animal>/``): ``parameters.tsv`` (parameter, value, unit, ci_low,
ci_high; parameter names = :class:`~insectmodel.muscle.HillParameters` fields), ``quality.tsv``
(curve, status, reason, n_points, r2), ``intermediate.tsv``. Read back with :func:`load_parameters`.
"""

import importlib

# The names below are loaded on first use (PEP 562), so that importing the light
# ``insectmodel.fitting.points`` (as the extraction does) does not load scipy.optimize.
_WHERE = {
    **dict.fromkeys(("PARAMETER_NAMES", "AnimalFit", "Design", "FitSettings", "fit_animal", "fit_chain",
                     "write_fit"), "animal"),
    **dict.fromkeys(("load_parameter_table", "load_parameters"), "parameter_table"),  # without scipy.optimize
    **dict.fromkeys(("FitFailed", "FitResult", "r_squared"), "curve_fits"),
    **dict.fromkeys(("POINT_COLUMNS", "read_points", "write_points"), "points"),
}


def __getattr__(name):
    if name in _WHERE:
        value = getattr(importlib.import_module(f"insectmodel.fitting.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'insectmodel.fitting' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_WHERE))


__all__ = [
    "PARAMETER_NAMES",
    "POINT_COLUMNS",
    "AnimalFit",
    "Design",
    "FitFailed",
    "FitResult",
    "FitSettings",
    "fit_animal",
    "fit_chain",
    "load_parameter_table",
    "load_parameters",
    "r_squared",
    "read_points",
    "write_fit",
    "write_points",
]
