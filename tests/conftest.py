"""Shared test fixtures: a small, well-formed animal folder written with the library's writers."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from insectmodel import rawdata

REPO = Path(__file__).resolve().parents[1]
os.environ.setdefault("MPLBACKEND", "Agg")


def _pulses(t, times, width_s=0.5e-3):
    stim = np.zeros_like(t)
    for p in times:
        stim[(t >= p) & (t < p + width_s)] = 5.0
    return stim


def make_trace(duration_s=1.0, rate_hz=2000.0, pulses=(), force=None, length=None):
    t = np.arange(int(round(duration_s * rate_hz))) / rate_hz
    f = np.full_like(t, 2.0) if force is None else force(t)
    length_mm = np.zeros_like(t) if length is None else length(t)
    return rawdata.Trace(t, length_mm, f, _pulses(t, pulses))


def write_small_animal(folder: Path, animal_id: str | None = None) -> Path:
    """An animal with one trial of every protocol kind (short, low-rate traces)."""
    folder = Path(folder)
    animal_id = animal_id or folder.name
    (folder / "traces").mkdir(parents=True, exist_ok=True)
    rawdata.write_metadata({
        "animal_id": animal_id, "species": "Carausius morosus", "leg": "right middle",
        "muscle": "extensor tibiae", "date": "2009-05-12", "experimenter": "test",
        "rest_length_mm": 1.41, "source": {"kind": "synthetic", "generator": "tests", "version": "0", "seed": 1},
    }, folder / "metadata.yaml")
    rawdata.write_pattern(np.array([0.0, 0.02, 0.05, 0.1]), folder / "patterns" / "pattern1.csv")
    rows = []

    def add(tid, protocol, stim_kind, trace, **settings):
        fname = f"traces/{tid}.csv.gz"
        rawdata.write_trace(trace, folder / fname)
        rows.append(dict(trial_id=tid, order=len(rows) + 1, file=fname, protocol=protocol, stim_kind=stim_kind,
                         **settings))

    twitch = lambda t: 2 + 20 * np.clip(t - 0.1, 0, None) * np.exp(-np.clip(t - 0.1, 0, None) / 0.05) / 0.05
    add("T01", "passive_stretch", "train", make_trace(4.0, 100.0, pulses=[0.5]),
        stim_onset_s=0.5, stim_frequency_hz=100, stim_pulse_width_ms=0.5, stim_duration_s=0.1)
    add("T02", "isometric_twitch", "single_pulse", make_trace(pulses=[0.1], force=twitch),
        stim_onset_s=0.1, stim_pulse_width_ms=0.5, length_offset_mm=0)
    for i, f in enumerate((40, 60, 80)):
        add(f"T0{3 + i}", "isometric_train", "train", make_trace(pulses=0.1 + np.arange(0, 0.5, 1 / f)),
            stim_onset_s=0.1, stim_frequency_hz=f, stim_pulse_width_ms=0.5, stim_duration_s=0.5, length_offset_mm=0)
    add("T06", "force_length", "train", make_trace(pulses=[0.1], length=lambda t: np.full_like(t, -0.1)),
        stim_onset_s=0.1, stim_frequency_hz=40,
        stim_pulse_width_ms=0.5, stim_duration_s=0.5, length_offset_mm=-0.1)
    add("T07", "quick_release", "train", make_trace(pulses=[0.1]), stim_onset_s=0.1, stim_frequency_hz=80,
        stim_pulse_width_ms=0.5, stim_duration_s=0.8, length_offset_mm=0, counter_force_rel=0.25,
        counter_force_mN=30, release_time_s=0.5)
    add("T08", "physiological_isometric", "pattern", make_trace(pulses=[0.1]), stim_onset_s=0.1,
        stim_pattern="pattern1", stim_pulse_width_ms=0.5, length_offset_mm=0)
    add("T09", "physiological_isotonic", "pattern", make_trace(pulses=[0.1]), stim_onset_s=0.1,
        stim_pattern="pattern1", stim_pulse_width_ms=0.5, length_offset_mm=0, counter_force_mN=40,
        release_time_s=0)
    rawdata.write_trials(pd.DataFrame(rows), folder / "trials.csv")
    return folder


@pytest.fixture
def small_animal(tmp_path) -> Path:
    return write_small_animal(tmp_path / "X1")


# Modules whose fixtures or tests run the workflow (seconds to minutes each), costliest first. Under
# pytest-xdist (README's test command: `-n 2 --dist loadfile --no-loadscope-reorder`) each module runs
# whole on one worker (module fixtures such as the .test run are made once) and the workers take modules
# in collection order, so these go first: the long ones then overlap instead of one of them starting last
# while the other worker sits idle. xdist hands each worker two modules at the start, so the third module
# waits on the first worker until the .test run is done: a cheap one goes there. A serial run keeps
# pytest's own order.
_COSTLY_FIRST = ("test_workflow_test_config.py", "test_slurm_executor.py", "test_workflow_structure.py",
                 "test_report_workflow.py",
                 "test_intake_workflow.py", "test_simulation_pipeline.py", "test_fits_workflow.py",
                 "test_workflow.py", "test_workflow_conventions.py")


def pytest_collection_modifyitems(session, config, items):
    if not hasattr(config, "workerinput"):  # not an xdist worker
        return
    rank = {name: i for i, name in enumerate(_COSTLY_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: the rest keep their order
