"""Simulated transducers and data acquisition.

* force: first-order transducer bandwidth, white noise, a residual baseline offset (after the
  experimenter zeroed the amplifier) and a random-walk baseline drift;
* length: white noise, offset and random-walk drift of the position signal;
* both: a 16-bit converter over a fixed range (quantisation);
* stimulation monitor: the stimulator's pulses (amplitude ``stim_amplitude_V``), high for samples
  inside a pulse.

``noise=False`` switches off noise, offsets and drift (the "ideal" recording); bandwidth and
quantisation remain, they are deterministic properties of the instrument.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from .filters import lfilter


@dataclass(frozen=True)
class SensorSettings:
    force_bandwidth_hz: float
    force_noise_mN: float
    force_drift_mN_per_sqrt_s: float
    force_offset_mN: float
    force_adc_range_mN: float
    length_noise_mm: float
    length_drift_mm_per_sqrt_s: float
    length_offset_mm: float
    length_adc_range_mm: float
    adc_bits: int
    stim_amplitude_V: float

    @classmethod
    def from_settings(cls, s: Mapping[str, Any]) -> "SensorSettings":
        sv = s["sensors"]
        vals = {}
        for k, f in cls.__dataclass_fields__.items():
            if k not in sv:
                raise ValueError(f"virtual lab settings: sensors.{k} is missing")
            vals[k] = int(sv[k]) if f.type in (int, "int") else float(sv[k])
        return cls(**vals)

    def lsb(self, full_range: float) -> float:
        return 2.0 * full_range / 2 ** self.adc_bits


def _random_walk(rng: np.random.Generator, n: int, dt: float, sigma_per_sqrt_s: float) -> np.ndarray:
    steps = rng.standard_normal(n) * sigma_per_sqrt_s * np.sqrt(dt)
    steps[0] = 0.0
    return np.cumsum(steps)


def record(t: np.ndarray, length_mm: np.ndarray, force_mN: np.ndarray, pulse_onsets: np.ndarray,
           pulse_width_s: float, sensors: SensorSettings, rng: np.random.Generator | None) -> dict[str, np.ndarray]:
    """Turn true lever position and hook force on the sample grid ``t`` into the recorded channels.

    ``rng=None`` = noise-free recording.
    """
    t = np.asarray(t, float)
    n = t.size
    dt = float(t[1] - t[0]) if n > 1 else 1.0
    # transducer bandwidth (first order, exact for piecewise-linear input is not needed at these rates)
    a = np.exp(-2.0 * np.pi * sensors.force_bandwidth_hz * dt)
    f = lfilter([1.0 - a], [1.0, -a], force_mN - force_mN[0]) + force_mN[0]
    x = np.asarray(length_mm, float).copy()
    if rng is not None:
        f = (f + sensors.force_offset_mN * rng.standard_normal()
             + _random_walk(rng, n, dt, sensors.force_drift_mN_per_sqrt_s)
             + sensors.force_noise_mN * rng.standard_normal(n))
        x = (x + sensors.length_offset_mm * rng.standard_normal()
             + _random_walk(rng, n, dt, sensors.length_drift_mm_per_sqrt_s)
             + sensors.length_noise_mm * rng.standard_normal(n))
    qf = sensors.lsb(sensors.force_adc_range_mN)
    qx = sensors.lsb(sensors.length_adc_range_mm)
    f = np.clip(np.round(f / qf) * qf, -sensors.force_adc_range_mN, sensors.force_adc_range_mN)
    x = np.clip(np.round(x / qx) * qx, -sensors.length_adc_range_mm, sensors.length_adc_range_mm)
    stim = np.zeros(n)
    if len(pulse_onsets):
        i0 = np.searchsorted(t, np.asarray(pulse_onsets) - 1e-9, side="left")
        i1 = np.searchsorted(t, np.asarray(pulse_onsets) + pulse_width_s - 1e-9, side="left")
        diff = np.zeros(n + 1)
        np.add.at(diff, np.minimum(i0, n), 1)
        np.add.at(diff, np.minimum(i1, n), -1)
        stim = (np.cumsum(diff)[:n] > 0) * sensors.stim_amplitude_V
    return {"time_s": t, "length_mm": x, "force_mN": f, "stim_V": stim}
