"""The chapter-5 experiments of one animal as simulation inputs (section 5.2.1.1).

Paradigms (section 5.2.1.1):

* ``IM_fixed`` - isometric, fixed-frequency train at rest length (protocol ``isometric_train``,
  ``length_offset_mm`` empty or 0), one per frequency in ``simulation.fixed_frequencies_hz``;
* ``IM_phys``  - isometric, physiological pattern (protocol ``physiological_isometric``);
* ``IT_phys``  - isotonic, physiological pattern against the counter-force (``physiological_isotonic``).

Each trial is cut to a comparison window ``[first pulse - pre_s, last pulse + post_s]`` (clipped
to the trace); the simulation starts at the window start from the passive equilibrium at rest
length.  The compared channel is the lever force (isometric) or the lever position relative to rest
length (isotonic), sampled on a fixed comparison grid (``compare_interval_s``) by linear
interpolation of the recording, so that the error does not depend on the simulation step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from insectmodel.rawdata import Animal, RawDataError, read_animal

PARADIGMS = ("IM_fixed", "IM_phys", "IT_phys")
ISOMETRIC_PARADIGMS = ("IM_fixed", "IM_phys")


@dataclass
class SimTrial:
    animal: str
    trial_id: str
    paradigm: str
    label: str  # "40 Hz", "pattern 2", ...
    order: int
    frequency_hz: float  # NaN for patterns
    pattern: str  # "" for trains
    isotonic: bool
    counter_force_mN: float
    rest_length_mm: float  # absolute rest length (mm)
    window_start_s: float  # trace time of simulation t = 0
    duration_s: float
    stim_s: np.ndarray  # pulse onsets, relative to the window start
    pulse_width_s: float
    compare_t_s: np.ndarray  # comparison grid, relative to window start
    recorded: np.ndarray  # force (mN) or length relative to rest (mm) on compare_t_s
    channel: str  # "force_mN" or "length_mm"
    source: str = ""

    @property
    def key(self) -> str:
        return f"{self.animal}:{self.trial_id}"


def _is_blank(v) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v)) or (isinstance(v, str) and v.strip() == "")


def pattern_number(name: str) -> str:
    digits = "".join(ch for ch in str(name) if ch.isdigit())
    return digits or str(name)


def load_trials(folder: Path | str, settings: dict, default_rest_length_mm: float,
                rejected: "set[str] | frozenset[str]" = frozenset()) -> list[SimTrial]:
    """All chapter-5 trials of the animal in ``folder``, in paradigm order then session order.

    ``settings`` is the config section ``simulation`` (keys ``fixed_frequencies_hz``,
    ``counter_force_mN``, ``window_pre_s``, ``window_post_s``, ``compare_interval_s``,
    ``pulse_width_s``).
    """
    animal = read_animal(folder)
    rest, _ = animal.rest_length_or(default_rest_length_mm, "default rest length (not measured)")
    freqs = [float(f) for f in settings["fixed_frequencies_hz"]]
    out: list[SimTrial] = []
    sheet = animal.folder / "trials.csv"

    def build(row, paradigm, label, freq, pattern):
        tid = str(row["trial_id"])
        if tid in rejected:  # rejected by validation (listed there with the reason): not simulated
            return None
        where = f"trial {tid!r}"
        trace = animal.trace(tid)
        stim = np.asarray(animal.stimulus_times(tid), float)
        if stim.size == 0:
            raise RawDataError(sheet, where, "chapter-5 trial has no stimulus pulses")
        t0 = max(float(stim[0]) - float(settings["window_pre_s"]), float(trace.time_s[0]))
        t1 = min(float(stim[-1]) + float(settings["window_post_s"]), float(trace.time_s[-1]))
        if t1 <= stim[-1]:
            raise RawDataError(trace.source, None, f"{where}: the trace ends before the last stimulus pulse")
        dc = float(settings["compare_interval_s"])
        tc = np.arange(0.0, t1 - t0 + 1e-12, dc)
        isotonic = paradigm == "IT_phys"
        if isotonic:
            rec = np.interp(t0 + tc, trace.time_s, trace.length_mm)
            channel = "length_mm"
            fc = row["counter_force_mN"]
            fc = float(settings["counter_force_mN"]) if _is_blank(fc) else float(fc)
        else:
            rec = np.interp(t0 + tc, trace.time_s, trace.force_mN)
            channel = "force_mN"
            fc = float("nan")
        # section 5.3.1: the simulation input is always 1 ms unit pulses at the recorded pulse times
        width = float(settings["pulse_width_s"])
        return SimTrial(animal.animal_id, tid, paradigm, label, int(row["order"]), freq, pattern, isotonic, fc, rest,
                        t0, float(tc[-1]), stim - t0, width, tc, rec, channel, trace.source)

    trains = animal.trials_of("isometric_train")
    for f in freqs:
        rows = trains[np.isclose(trains["stim_frequency_hz"].astype(float), f)]
        rows = rows[[_is_blank(v) or float(v) == 0.0 for v in rows["length_offset_mm"]]]
        for _, row in rows.iterrows():
            out.append(build(row, "IM_fixed", f"{f:g} Hz", f, ""))
    for protocol, paradigm in (("physiological_isometric", "IM_phys"), ("physiological_isotonic", "IT_phys")):
        for _, row in animal.trials_of(protocol).iterrows():
            name = str(row["stim_pattern"])
            out.append(build(row, paradigm, f"pattern {pattern_number(name)}", float("nan"), name))
    return [t for t in out if t is not None]


def has_physiological_data(folder: Path | str) -> bool:
    """Whether the animal folder has any physiological (chapter-5) trials."""
    animal = read_animal(folder)
    return bool(len(animal.trials_of("physiological_isometric")) or len(animal.trials_of("physiological_isotonic")))
