"""The four model configurations of Fig 5.1 (section 5.2.1.4) and the leave-one-animal-out variant.

Each simulated model combines five parameter sets: muscle mass and passive damping (constant for
all), activation dynamics (AD: tau and scaling, separately for isometric = IM_all and isotonic =
IT_phys simulations), the Hill model (the seven curve parameters plus k1/k2/A/B that the
chapter-3 curves need; everything of Table 4.1 except F_max) and F_max:

=====================  ==================  ==================  =================
configuration          AD                  Hill model          F_max
=====================  ==================  ==================  =================
``muscle_specific``    own                 own                 own
``all_averaged``       mean of all         mean of all         mean of all
``fmax_specific``      mean of all         mean of all         own
``fmax_averaged``      own                 own                 mean of all
=====================  ==================  ==================  =================

Means are over the muscles of the study (section 5.2.1.4); AD time constants are averaged as
rates (see :mod:`optimise`).  Absolute forces follow from F_max in eq 5.6 (section 5.2.1.5).

Leave-one-animal-out (section 5.4.5's open question): the "mean" entries are computed from the
*other* muscles only (``loo_all_averaged``, ``loo_fmax_specific``, ``loo_fmax_averaged``), so the
configuration predicts a muscle whose own data did not enter the averages (for ``loo_fmax_averaged``
only F_max is borrowed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from insectmodel.muscle import HillParameters
from insectmodel.simulation.model import ALL_FIELDS

CONFIGURATIONS = ("muscle_specific", "all_averaged", "fmax_specific", "fmax_averaged")
LOO_CONFIGURATIONS = ("loo_all_averaged", "loo_fmax_specific", "loo_fmax_averaged")
LABELS = {
    "muscle_specific": "muscle specific",
    "all_averaged": "all averaged",
    "fmax_specific": "Fmax specific",
    "fmax_averaged": "Fmax averaged",
    "loo_all_averaged": "all averaged (leave one out)",
    "loo_fmax_specific": "Fmax specific (leave one out)",
    "loo_fmax_averaged": "Fmax averaged (leave one out)",
    "se_compensated": "muscle specific, SE-compensated force-length",
}


@dataclass(frozen=True)
class ActivationDynamics:
    """tau (s) and scaling for isometric (IM_all) and isotonic (IT_phys) simulations."""

    tau_im_s: float
    scaling_im: float
    tau_it_s: float
    scaling_it: float

    def for_condition(self, isotonic: bool) -> tuple[float, float]:
        return (self.tau_it_s, self.scaling_it) if isotonic else (self.tau_im_s, self.scaling_im)


@dataclass(frozen=True)
class MuscleModel:
    hill: HillParameters
    ad: ActivationDynamics


def mean_hill(models: list[HillParameters]) -> HillParameters:
    """Parameter-wise arithmetic mean (every Table 4.1 field, c_pos included; it is fixed anyway)."""
    if not models:
        raise ValueError("cannot average an empty set of muscles")
    return HillParameters(**{f: float(np.mean([getattr(m, f) for m in models])) for f in ALL_FIELDS})


def mean_ad(ads: list[ActivationDynamics]) -> ActivationDynamics:
    """Mean activation dynamics: rates 1/tau and scalings averaged, IM and IT separately."""
    if not ads:
        raise ValueError("cannot average an empty set of muscles")
    return ActivationDynamics(
        tau_im_s=float(1.0 / np.mean([1.0 / a.tau_im_s for a in ads])),
        scaling_im=float(np.mean([a.scaling_im for a in ads])),
        tau_it_s=float(1.0 / np.mean([1.0 / a.tau_it_s for a in ads])),
        scaling_it=float(np.mean([a.scaling_it for a in ads])),
    )


def with_fmax(h: HillParameters, fmax: float) -> HillParameters:
    d = h.to_dict()
    d["Fmax"] = float(fmax)
    return HillParameters(**d)


def averaged_configurations(m: MuscleModel | None, population: dict[str, MuscleModel]) -> dict[str, MuscleModel]:
    """The averaged configurations (Fig 5.1) of a muscle whose own model is ``m``, the means taken over the
    muscles of ``population`` (sorted by name; ``m`` need not be one of them). ``m`` None: all_averaged only."""
    names = sorted(population)
    h_all = mean_hill([population[a].hill for a in names])
    ad_all = mean_ad([population[a].ad for a in names])
    out = {"all_averaged": MuscleModel(h_all, ad_all)}
    if m is not None:
        out["fmax_specific"] = MuscleModel(with_fmax(h_all, m.hill.Fmax), ad_all)
        out["fmax_averaged"] = MuscleModel(with_fmax(m.hill, h_all.Fmax), m.ad)
    return out


def configuration_models(own: dict[str, MuscleModel], animal: str, include_loo: bool = True) -> dict[str, MuscleModel]:
    """The model of ``animal`` in every configuration, given all muscles' own models."""
    if animal not in own:
        raise KeyError(f"no model for animal {animal!r}")
    names = sorted(own)
    m = own[animal]
    out = {"muscle_specific": m, **averaged_configurations(m, own)}
    others = [a for a in names if a != animal]
    if include_loo and others:
        h_o = mean_hill([own[a].hill for a in others])
        ad_o = mean_ad([own[a].ad for a in others])
        out["loo_all_averaged"] = MuscleModel(h_o, ad_o)
        out["loo_fmax_specific"] = MuscleModel(with_fmax(h_o, m.hill.Fmax), ad_o)
        out["loo_fmax_averaged"] = MuscleModel(with_fmax(m.hill, h_o.Fmax), m.ad)
    return out
