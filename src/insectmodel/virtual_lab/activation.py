"""Nerve pulses -> activation of the two fibre populations (exact on any time grid).

Each stimulus pulse (0.5 ms, section 3.2.3) elicits one action potential in the motor axons at
the pulse onset.  In each fibre population the pulse adds a unit-area kernel

    h(t) = (exp(-t/tau_decay) - exp(-t/tau_rise)) / (tau_decay - tau_rise),   t >= 0,

and the population's activation is ``act(t) = sum_i h(t - t_i) / 200 Hz``.  The kernel has unit area,
so the mean activation of a long train of f Hz is f / 200: the thesis's convention that
act = stimulation frequency / 200 Hz (section 3.3.3) holds on average, while a single pulse or an
irregular (physiological) pattern gives the time course a real muscle's activation has.  The sum of
exponentials is evaluated exactly at the grid times (no discretisation error), also for pulses
between grid points.
"""

from __future__ import annotations

import numpy as np

from insectmodel.muscle import FULL_ACTIVATION_FREQUENCY_HZ
from insectmodel.virtual_lab.filters import lfilter


def exponential_trace(t: np.ndarray, pulses: np.ndarray, tau: float) -> np.ndarray:
    """y(t_n) = sum over pulses t_p <= t_n of exp(-(t_n - t_p)/tau), exactly, on the grid ``t``."""
    t = np.asarray(t, float)
    pulses = np.sort(np.asarray(pulses, float))
    n = t.size
    y = np.zeros(n)
    if n == 0 or pulses.size == 0:
        return y
    # input of step n: pulses in (t_{n-1}, t_n], decayed to t_n
    idx = np.searchsorted(t, pulses, side="left")  # first grid point >= pulse
    keep = idx < n
    idx, p = idx[keep], pulses[keep]
    x = np.zeros(n)
    np.add.at(x, idx, np.exp(-(t[idx] - p) / tau))
    dt = np.diff(t)
    if dt.size and np.allclose(dt, dt[0], rtol=1e-9, atol=0.0):
        return lfilter([1.0], [1.0, -np.exp(-dt[0] / tau)], x)
    decay = np.exp(-dt / tau)
    y[0] = x[0]
    for i in range(1, n):  # non-uniform grid (passive protocol): plain recursion
        y[i] = y[i - 1] * decay[i - 1] + x[i]
    return y


def kernel_activation(t: np.ndarray, pulses: np.ndarray, rise_s: float, decay_s: float) -> np.ndarray:
    """Activation (fraction of 200 Hz) of one population: sum of unit-area kernels / 200 Hz."""
    yd = exponential_trace(t, pulses, decay_s)
    yr = exponential_trace(t, pulses, rise_s)
    return (yd - yr) / (decay_s - rise_s) / FULL_ACTIVATION_FREQUENCY_HZ


def population_activations(t: np.ndarray, pulses: np.ndarray, dyn) -> tuple[np.ndarray, np.ndarray]:
    """(fast, slow) activations on grid ``t`` for pulse onsets ``pulses`` and :class:`ActivationDynamics` ``dyn``."""
    fast = kernel_activation(t, pulses, dyn.fast_rise_s, dyn.fast_decay_s)
    slow = kernel_activation(t, pulses, dyn.slow_rise_s, dyn.slow_decay_s)
    return fast, slow
