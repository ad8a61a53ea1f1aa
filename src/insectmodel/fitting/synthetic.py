"""Points tables computed directly from the characteristic curves (no traces): the exact answer a
perfect extraction would give on a muscle that obeys every curve. Used by the tests of the fits and
to show that the fitting chain inverts the curves."""

from __future__ import annotations

import numpy as np
import pandas as pd

from insectmodel.fitting.points import normalise_points
from insectmodel.muscle.curves import REST_LENGTH_MM, activation_from_frequency
from insectmodel.muscle.parameters import HillParameters


def points_from_parameters(
    p: HillParameters,
    *,
    rest_length_mm: float = REST_LENGTH_MM,
    passive_offsets_mm=(-0.2, -0.1, 0.0, 0.15),
    fa_activations=None,
    fl_frequencies_hz=(40.0, 80.0),
    fl_offsets_mm=(-0.2, -0.1, 0.0, 0.15),
    qr_frequencies_hz=(40.0, 60.0, 80.0),
    qr_shortening_rel=(0.25, 0.5, 0.667),
    qr_lengthening_frequency_hz: float = 80.0,
    qr_lengthening_rel=(1.2, 1.8),  # section 3.2.4 (finite under eq 3.33 revisited)
    noise_rel: float = 0.0,
    seed: int = 0,
) -> pd.DataFrame:
    """One animal's points from its parameters. ``noise_rel`` adds relative Gaussian noise to each
    measured quantity (force, length step, velocity)."""
    rng = np.random.default_rng(seed)
    c = p.curves()

    def noisy(x):
        x = np.asarray(x, float)
        return x * (1.0 + noise_rel * rng.standard_normal(x.shape)) if noise_rel else x

    rows = []
    order = 0
    for off in passive_offsets_mm:
        order += 1
        L = rest_length_mm + off
        rows.append(dict(curve="passive", trial_id="P1", order=order, length_mm=L,
                         force_mN=float(noisy(c.passive.force(L)))))
    if fa_activations is None:
        fa_activations = [0.005, *activation_from_frequency([40.0, 60.0, 80.0, 100.0])]
    for a in fa_activations:
        order += 1
        rows.append(dict(curve="force_activation", trial_id=f"I{order}", order=order, activation=float(a),
                         frequency_hz=float(a) * 200.0, length_mm=rest_length_mm,
                         force_mN=float(noisy(c.activation.force(a)))))
    for f in fl_frequencies_hz:
        a = float(activation_from_frequency(f))
        for off in fl_offsets_mm:
            order += 1
            L = rest_length_mm + off
            rows.append(dict(curve="force_length", trial_id=f"L{order}", order=order, activation=a, frequency_hz=f,
                             length_mm=L, force_mN=float(noisy(c.isometric_active_force(L, a))),
                             passive_mN=c.passive.force(L)))

    def qr(f, ratios):
        nonlocal order
        a = float(activation_from_frequency(f))
        F1 = c.activation.force(a)
        for r in ratios:
            order += 1
            F2 = r * F1
            v = c.velocity.velocity(r, a)  # F2 / Fmax = F_A * fv  =>  fv = r
            step = c.series.length_step(F1, F2)
            rows.append(dict(curve="quick_release", trial_id=f"Q{order}", order=order, activation=a,
                             frequency_hz=f, length_mm=rest_length_mm, force_mN=F2, f1_mN=F1, f2_mN=F2,
                             se_step_mm=float(noisy(step)), velocity_mm_s=float(noisy(v)), counter_force_rel=r))

    for f in qr_frequencies_hz:
        qr(f, qr_shortening_rel)
    qr(qr_lengthening_frequency_hz, qr_lengthening_rel)
    df = pd.DataFrame(rows)
    df["used"] = 1
    return normalise_points(df)
