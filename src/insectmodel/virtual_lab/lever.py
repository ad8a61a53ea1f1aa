"""The simulated Aurora 300B dual-mode lever.

* **Length control**: the lever position follows the commanded length.  The servo is stiff compared
  with the muscle (position error below the sensor resolution), so the position is the command
  passed through the servo's response: a critically damped second-order filter of bandwidth
  ``length_servo_hz``, which rounds the corners of ramps and steps.
* **Force control** (quick release, isotonic): the lever is a moving mass ``mass_kg`` with viscous
  damping, pulled by the muscle (SE force) and by the motor, whose force follows the commanded
  counter-force with the first-order time constant ``motor_time_constant_s``.  The lever inertia
  gives the brief oscillation after a quick release (the SE spring and the lever mass ring,
  Fig 3.2 inset) and the isotonic position overshoot (section 5.3.4).  A stop (stiffness
  ``stop_stiffness_mN_per_mm``) keeps the lever from lengthening the muscle beyond rest length in
  the isotonic mode (section 5.3.1) and beyond ``excursion_limit_mm`` after a quick release.

The integration of the force mode is in :mod:`.engine`; this module holds the settings and builds
length commands.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from .filters import lfilter


@dataclass(frozen=True)
class LeverSettings:
    mass_kg: float
    damping_mN_s_per_mm: float
    motor_time_constant_s: float
    stop_stiffness_mN_per_mm: float
    stop_damping_mN_s_per_mm: float
    length_servo_hz: float
    excursion_limit_mm: float

    @classmethod
    def from_settings(cls, s: Mapping[str, Any]) -> "LeverSettings":
        lv = s["lever"]
        try:
            return cls(**{k: float(lv[k]) for k in cls.__dataclass_fields__})
        except KeyError as exc:
            raise ValueError(f"virtual lab settings: lever.{exc.args[0]} is missing") from None


def piecewise_linear(t: np.ndarray, knots_t: Sequence[float], knots_x: Sequence[float]) -> np.ndarray:
    """Commanded length through the knots (constant before the first and after the last)."""
    return np.interp(t, np.asarray(knots_t, float), np.asarray(knots_x, float))


def servo_response(t: np.ndarray, command: np.ndarray, bandwidth_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity of the length servo following ``command`` on a uniform grid ``t``.

    Critically damped second-order system (natural frequency 2 pi bandwidth), discretised exactly for
    a piecewise-linear input (the command is linear between grid points).  Starts at rest at
    ``command[0]``.
    """
    t = np.asarray(t, float)
    c = np.asarray(command, float)
    if t.size < 2:
        return c.copy(), np.zeros_like(c)
    dt = float(t[1] - t[0])
    wn = 2.0 * np.pi * bandwidth_hz
    # two cascaded first-order lags with time constant 1/wn = critically damped 2nd order
    a = np.exp(-wn * dt)
    # exact first-order response to a linear ramp input between samples (ramp-invariant discretisation)
    b0 = 1.0 - (1.0 - a) / (wn * dt)
    b1 = (1.0 - a) / (wn * dt) - a
    y1 = lfilter([b0, b1], [1.0, -a], c - c[0]) + c[0]
    y2 = lfilter([b0, b1], [1.0, -a], y1 - c[0]) + c[0]
    vel = wn * (y1 - y2)  # d y2/dt = wn (y1 - y2)
    return y2, vel
