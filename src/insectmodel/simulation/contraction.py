"""Mechanical simulation of chapter 5 (section 5.2.1.3): CE || PE in series with SE (Fig 3.3).

Formulation (see docs/simulation.md for the reasoning and the numbers)
--------------------------------------------------------------------
The thesis integrates Newton's law for a 0.2 mg mass between the series-elastic spring (SE) and
the contractile element (CE) with its parallel elasticity (PE).  With the quadratic SE spring
(eq 3.11, stiffness 2 sqrt(k3 F) ~ 2-3 N/mm at working forces) that mass gives a resonance of order
10-20 kHz, and the force-velocity curve acts as very strong damping; an explicit integrator then
needs microsecond steps.  The inertial force m a of the muscle is, however, below 1e-4 mN for any
contraction the model produces, i.e. six orders of magnitude below the forces it is compared with.
We therefore use the *equilibrium* (massless, singular-perturbation) limit of the same mechanics:
at every instant the force in the SE equals the force of CE || PE (eq 5.6 + passive damping)::

    F_SE(L_SE) = Fmax fl(act, L_CE) fv(v_CE) + pf(L_CE) - d(v_CE) v_CE       (eq 5.6, 3.11)

which is solved for the CE shortening velocity in closed form (:func:`model.ce_velocity`), leaving
one ODE per simulated muscle, ``dL_CE/dt = -v_CE``.  It is stiff where the activation is ~0 (only
the small passive damping resists the PE/SE springs, time constant d / k_SE ~ 0.1 ms), so it is
integrated with the L-stable, second-order linearly implicit Rosenbrock method ROS2 (Verwer et al.
1999), whose scalar "linear solve" is one division: stable for any step, second-order accurate,
three right-hand-side evaluations per step.

Conditions
----------
* isometric: the total length L_CE + L_SE is held at the rest length, so ``L_SE = L_rest - L_CE``.
* isotonic servo (section 5.3.1): the lever holds the muscle at rest length while the force is
  below the counter-force and lets it shorten at constant counter-force once it exceeds it; it
  never stretches the muscle beyond rest length.  In the equilibrium formulation this is one
  continuous rule, ``F_SE = min(F_SE(L_rest - L_CE), F_counter)``: while L_CE is longer than
  ``L_rest - L_SE(F_counter)`` the muscle is held at rest length (isometric), otherwise the SE carries
  exactly the counter-force and the total length is ``L_CE + L_SE(F_counter) < L_rest``.
Both start from the passive equilibrium at rest length (PE force = SE force, zero activation).

Engines
-------
``engine="compiled"`` (the default, used by the whole pipeline) runs the integration loop in machine
code (:mod:`.kernels`, numba); ``engine="numpy"`` runs the vectorised numpy loop
(:meth:`Simulator._integrate`), the reference the compiled path is tested against
(tests/test_simulation_compiled.py).  Both evaluate the same formulas
(:mod:`insectmodel.muscle.formulas`) with the same stages and Newton rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from insectmodel.simulation.model import Curves, Damping, ModelParams, StageModel, ce_velocity

GAMMA_SDIRK = 1.0 - 1.0 / np.sqrt(2.0)  # Alexander's L-stable SDIRK2
MAX_NEWTON = 80
BISECT_AFTER = 8
NEWTON_TOL_MM = 1e-10
ENGINES = ("compiled", "numpy")


@dataclass
class SimulationResult:
    """Outputs on the simulation grid: SE force (mN, = force at the lever) and total length relative to rest."""

    t_s: np.ndarray  # (n_t,) time since the start of the simulation
    force_mN: np.ndarray  # (n_el, n_t)
    length_mm: np.ndarray  # (n_el, n_t), relative to rest length (0 = rest, negative = shorter)
    ce_length_mm: np.ndarray  # (n_el, n_t), absolute CE length
    steps: int


def passive_equilibrium(c: Curves, rest_length_mm: np.ndarray) -> np.ndarray:
    """CE length at which PE force equals SE force with the total length at rest (act = 0).

    ``g(L) = pf(L) - F_SE(L_rest - L)`` is strictly increasing in L, bracketed by
    [L_rest - L_SE(F_max-ish), L_rest]; vectorised bisection to machine precision.
    """
    rest = np.asarray(rest_length_mm, float)
    hi = rest.copy()
    lo = rest - c.se_length(np.maximum(c.passive(rest), 1e-12)) - 1e-9
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        g = c.passive(mid) - c.se_force(rest - mid)
        hi = np.where(g > 0, mid, hi)
        lo = np.where(g > 0, lo, mid)
    return 0.5 * (lo + hi)


class Simulator:
    """Batched simulation of n elements (each with its own parameters, condition and activation)."""

    def __init__(self, params: ModelParams, damping: Damping, rest_length_mm, isotonic, counter_force_mN,
                 engine: str = "compiled"):
        if engine not in ENGINES:
            raise ValueError(f"unknown simulation engine {engine!r}; expected one of {ENGINES}")
        self.engine = engine
        n = params.size
        self.p = params
        self.c = Curves(params)
        self.d = damping
        self.rest = np.broadcast_to(np.asarray(rest_length_mm, float), (n,)).copy()
        self.isotonic = np.broadcast_to(np.asarray(isotonic, bool), (n,)).copy()
        fc = np.broadcast_to(np.asarray(counter_force_mN, float), (n,)).copy()
        if np.any(self.isotonic & ~(fc > 0)):
            raise ValueError("isotonic elements need a positive counter-force")
        # SE length at the counter-force (isometric elements: never limited)
        self.lse_counter = np.where(self.isotonic, self.c.se_length(np.where(self.isotonic, fc, 1.0)), np.inf)

    def se_length(self, L_ce):
        """SE length implied by the condition (isometric: rest - L_CE; isotonic: capped, eq servo rule)."""
        return np.minimum(self.rest - L_ce, self.lse_counter)

    def rhs(self, L_ce, act):
        """dL_CE/dt = -v_CE with v_CE from eq 5.6 at the SE force the condition imposes."""
        F = self.c.se_force(self.se_length(L_ce))
        return -ce_velocity(self.c, self.d, L_ce, act, F)

    def _solve_stage(self, base, hg, sm: StageModel, guess):
        """Solve ``Y = base - hg * v(Y, act)`` for the CE length Y (one implicit stage).

        ``G(Y) = Y - base + hg v(Y)`` is strictly increasing (v grows with the CE length: G' >= 1),
        so it has one root.  Newton's method with the analytic derivative starts from the
        extrapolated guess; every iterate narrows a bracket [lo, hi] (by the sign of G), and a
        Newton step that leaves a closed bracket is replaced by bisection.  Returns Y and the stage
        velocity ``(base - Y) / hg``.
        """
        n = base.size
        lo = np.full(n, -np.inf)
        hi = np.full(n, np.inf)
        Y = guess
        for k in range(MAX_NEWTON):
            v, dv = sm.velocity(Y)
            G = Y - base + hg * v
            neg = G < 0
            np.copyto(lo, Y, where=neg)
            np.copyto(hi, Y, where=~neg)
            Yn = Y - G / (1.0 + hg * np.maximum(dv, 0.0))
            bad = (Yn < lo) | (Yn > hi)
            if k >= BISECT_AFTER:  # Newton stagnating (kinks of the servo / branch switch): bisect
                bad |= np.isfinite(lo) & np.isfinite(hi) & (np.abs(Yn - Y) >= NEWTON_TOL_MM)
            if bad.any():
                mid = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), Yn)
                Yn = np.where(bad, mid, Yn)
            step = np.abs(Yn - Y).max()
            Y = Yn
            if step < NEWTON_TOL_MM:
                break
        else:
            raise FloatingPointError(f"implicit stage did not converge in {MAX_NEWTON} Newton iterations "
                                     f"(largest step {step:.3g} mm)")
        return Y, (base - Y) / hg

    def run(self, t_s: np.ndarray, act: np.ndarray, act_stage: np.ndarray) -> SimulationResult:
        """Integrate over the grid ``t_s`` (strictly increasing, may be non-uniform).

        ``act`` (n_el, n_t) is the activation at the grid points and ``act_stage`` (n_el, n_t - 1)
        at the first stage time ``t_n + GAMMA_SDIRK * (t_{n+1} - t_n)`` of every step.
        """
        t = np.asarray(t_s, float)
        n = self.p.size
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("the time grid must be 1-D and strictly increasing")
        if act.shape != (n, t.size) or act_stage.shape != (n, t.size - 1):
            raise ValueError(f"activation must have shapes {(n, t.size)} and {(n, t.size - 1)}")
        L = passive_equilibrium(self.c, self.rest)
        Lce = np.empty((n, t.size))
        Lce[:, 0] = L
        v = np.zeros(n)
        g = GAMMA_SDIRK
        with np.errstate(all="ignore"):
            if self.engine == "compiled":
                self._integrate_compiled(t, act, act_stage, L, Lce)
            else:
                self._integrate(t, act, act_stage, L, v, Lce)
        lse = np.minimum(self.rest[:, None] - Lce, self.lse_counter[:, None])
        force = self.c.se_force(lse) if n == 1 else Curves(self.p).se_force(lse.T).T  # broadcast over rows
        return SimulationResult(t, force, Lce + lse - self.rest[:, None], Lce, t.size - 1)

    def _integrate_compiled(self, t, act, act_stage, L, Lce):
        from insectmodel.simulation import kernels  # imports numba: only where the compiled path runs

        sm = StageModel(self.c, self.d, act[:, 0], self.rest, self.lse_counter)
        f_stage = np.ascontiguousarray(np.stack(sm.activation_factors(np.ascontiguousarray(act_stage.T))))
        f_end = np.ascontiguousarray(np.stack(sm.activation_factors(np.ascontiguousarray(act.T))))
        p = self.p
        n = p.size
        arr = lambda x: np.ascontiguousarray(np.broadcast_to(np.asarray(x, float), (n,)))  # noqa: E731
        failed, step = kernels.integrate(
            np.ascontiguousarray(t, float), f_stage, f_end, np.ascontiguousarray(L, float), Lce,
            arr(p.Fmax), arr(sm.k1), arr(p.k2), arr(sm.ks), arr(p.c_pos), arr(sm.c_l), arr(sm.cw_l), arr(sm.c1w_l),
            arr(sm.v_j), arr(sm.f_j), arr(sm.w_j), float(sm.f_max), arr(self.rest), arr(self.lse_counter), float(sm.ds), float(sm.dl), float(sm.L0),
            float(GAMMA_SDIRK), MAX_NEWTON, BISECT_AFTER, NEWTON_TOL_MM)
        if failed:
            raise FloatingPointError(f"implicit stage did not converge in {MAX_NEWTON} Newton iterations "
                                     f"(largest step {step:.3g} mm)")

    def _integrate(self, t, act, act_stage, L, v, Lce):
        g = GAMMA_SDIRK
        # the activation-dependent factors of every stage at once (rows = stages), then one row per stage
        sm = StageModel(self.c, self.d, act[:, 0], self.rest, self.lse_counter)
        f_stage = sm.activation_factors(np.ascontiguousarray(act_stage.T))
        f_end = sm.activation_factors(np.ascontiguousarray(act.T))
        for i in range(t.size - 1):
            h = t[i + 1] - t[i]
            # SDIRK2 (Alexander 1977): L-stable, stiffly accurate, second order
            sm.set_factors([f[i] for f in f_stage])
            Y1, v1 = self._solve_stage(L, g * h, sm, L - g * h * v)
            base2 = L - (1.0 - g) * h * v1
            sm.set_factors([f[i + 1] for f in f_end])
            L, v = self._solve_stage(base2, g * h, sm, Y1 - (1.0 - g) * h * v1)
            Lce[:, i + 1] = L


def step_grid(duration_s: float, dt_s: float, stim_s: np.ndarray, pulse_width_s: float) -> np.ndarray:
    """Simulation grid: uniform steps of ``dt_s`` plus every pulse edge (on and off).

    With the pulse edges on the grid the activation is smooth (one exponential piece) inside
    every step, so the integrator keeps its second order however the pulses fall.
    """
    if not (dt_s > 0 and duration_s > 0):
        raise ValueError("need a positive step and duration")
    n = int(math.ceil(duration_s / dt_s - 1e-9))
    base = np.linspace(0.0, n * dt_s, n + 1)
    edges = np.concatenate([stim_s, np.asarray(stim_s) + pulse_width_s])
    edges = edges[(edges > 0) & (edges < base[-1])]
    t = np.unique(np.concatenate([base, edges]))
    keep = np.r_[True, np.diff(t) > 1e-9]
    return t[keep]


def stage_times(t_s: np.ndarray) -> np.ndarray:
    """First-stage times of every step of the grid (where the activation must be known too)."""
    t = np.asarray(t_s, float)
    return t[:-1] + GAMMA_SDIRK * np.diff(t)


def simulate(params: ModelParams, damping: Damping, t_s: np.ndarray, act: np.ndarray, act_stage: np.ndarray,
             rest_length_mm, isotonic=False, counter_force_mN=0.0, engine: str = "compiled") -> SimulationResult:
    """Simulate a batch on grid ``t_s``; activation at the grid points (n_el, n_t) and at the stage
    times :func:`stage_times` (n_el, n_t - 1); ``engine``: "compiled" (numba) or "numpy" (reference)."""
    act = np.atleast_2d(np.asarray(act, float))
    act_stage = np.atleast_2d(np.asarray(act_stage, float))
    if act.shape[0] != params.size:
        raise ValueError(f"activation has {act.shape[0]} rows but there are {params.size} parameter sets")
    sim = Simulator(params, damping, rest_length_mm, isotonic, counter_force_mN, engine)
    return sim.run(t_s, act, act_stage)
