"""Run many simulations of recorded trials as one vectorised batch and score them (NRMSD).

A batch element is (trial, Hill parameters, activation time constant, scaling).  All elements
share one time grid: uniform steps of ``dt_s`` from the common start (each trial's window start)
to the longest window, plus every pulse edge of every trial in the batch (so that inside each
step every element's activation is one smooth exponential piece).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from insectmodel.simulation.activation import unit_activation
from insectmodel.simulation.contraction import SimulationResult, simulate, stage_times, step_grid
from insectmodel.simulation.experiments import SimTrial
from insectmodel.simulation.model import Damping, ModelParams
from insectmodel.simulation.nrmsd import nrmsd


@dataclass
class BatchResult:
    nrmsd: np.ndarray  # (n_el,) percent
    simulated: list[np.ndarray]  # per element: the compared channel on its trial's comparison grid
    steps: int
    result: SimulationResult | None = None


def run_batch(trials: list[SimTrial], trial_index: np.ndarray, params: ModelParams, tau_s: np.ndarray,
              scaling: np.ndarray, damping: Damping, dt_s: float, align_pulses: bool = True,
              keep_result: bool = False, score: bool = True, engine: str = "compiled") -> BatchResult:
    """Simulate element i = (trials[trial_index[i]], params[i], tau_s[i], scaling[i]);
    ``engine`` as in :func:`insectmodel.simulation.contraction.simulate`."""
    trial_index = np.asarray(trial_index, int)
    n = trial_index.size
    tau_s = np.broadcast_to(np.asarray(tau_s, float), (n,))
    scaling = np.broadcast_to(np.asarray(scaling, float), (n,))
    if params.size != n:
        raise ValueError(f"{params.size} parameter sets for {n} batch elements")
    used = np.unique(trial_index)
    duration = max(trials[i].duration_s for i in used)
    width = trials[int(used[0])].pulse_width_s
    edges = np.concatenate([trials[i].stim_s for i in used]) if align_pulses else np.empty(0)
    t = step_grid(duration, dt_s, edges, width)
    ts = stage_times(t)
    both = np.empty(t.size + ts.size)
    both[0::2] = t
    both[1::2] = ts
    act = np.empty((n, t.size))
    act_st = np.empty((n, ts.size))
    # unit activation per (trial, tau) pair, then scaled
    keys = np.stack([trial_index.astype(float), tau_s], axis=1)
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    inv = inv.ravel()
    for tr in np.unique(uniq[:, 0]).astype(int):
        rows = np.flatnonzero(uniq[:, 0] == tr)
        u = unit_activation(both, trials[tr].stim_s, uniq[rows, 1], trials[tr].pulse_width_s)
        for j, r in enumerate(rows):
            el = np.flatnonzero(inv == r)
            act[el] = scaling[el, None] * u[j, 0::2][None, :]
            act_st[el] = scaling[el, None] * u[j, 1::2][None, :]
    rest = np.array([trials[i].rest_length_mm for i in trial_index])
    iso = np.array([trials[i].isotonic for i in trial_index])
    fc = np.array([trials[i].counter_force_mN if trials[i].isotonic else 0.0 for i in trial_index])
    res = simulate(params, damping, t, act, act_st, rest, iso, fc, engine)
    sims = []
    err = np.empty(n)
    for e in range(n):
        tr = trials[trial_index[e]]
        y = res.length_mm[e] if tr.isotonic else res.force_mN[e]
        s = np.interp(tr.compare_t_s, t, y)
        sims.append(s)
        err[e] = nrmsd(s, tr.recorded) if score else np.nan
    return BatchResult(err, sims, res.steps, res if keep_result else None)
