"""The virtual lab's recordings as Aurora DMC ``.ddf`` files, as a real rig would write them.

``write_session_ddf(plans, csv_folder, out_dir, lever)`` writes one ``<trial_id>.ddf`` per trial of a
generated animal: the same samples as the CSV traces (read back from them, so at the CSV files'
recording resolution), in a real lever's frame (absolute AI0 position with the rest position,
sign and gear ratio of ``lever``; see :mod:`insectmodel.ddf`), the DMC's terminal all-zero row,
the trial's notes as the DMC test comments, and a protocol array with the commands of the trial:

* stimulus: ``Stimulus-Twitch`` (single pulse; one per spike of a physiological pattern) or
  ``Stimulus-Tetanus`` (train), first in the array (wait 0; the offset is the pulse time);
* passive stretch: one ``Ramp`` on ``Length Out`` per ramp of the lever programme;
* force-length: ``Step`` on ``Length Out`` to the holding length at 0 s (the CSV trace starts at
  that length: the hold began before the recording);
* quick release: ``Step`` on ``Force Out`` (counter-force) at the release time, ``Step`` of 0 on
  ``Length Out`` where length control resumes; the return ramp to rest length after the
  stimulation is not written (its amplitude is the muscle's shortening, not a command);
* physiological isotonic: ``Step`` on ``Force Out`` at 0 s (force control from the start);
* ``Stop`` at the end of the recording (samples / rate: the terminal zero row, as a DMC writes it).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Mapping

from insectmodel import rawdata
from insectmodel.ddf import FORCE_PORT, LENGTH_PORT, lever_frame, write_ddf

from .protocols import TrialPlan

STIMULATOR = "Stimulator"


def plan_protocol(plan: TrialPlan, lever: Mapping[str, Any],
                  end_s: float | None = None) -> list[tuple[float, str, str, tuple[float, ...]]]:
    """The DMC protocol rows (wait, action, port, values) of one trial, in the lever frame of ``lever``.

    ``end_s``: time of the ``Stop`` (default the plan's duration); a DMC file's ``Stop`` is at the
    sample after the last recorded one (the terminal zero row), i.e. samples / rate.
    """
    lv = lever_frame(**dict(lever), where="virtual lab DMC writer")
    sign = -1.0 if lv["invert_position"] else 1.0
    gr = lv["gear_ratio"]
    pw = float(plan.stim_pulse_width_ms)
    rows: list[tuple[float, str, str, tuple[float, ...]]] = []
    if plan.stim_kind == "single_pulse":
        rows.append((0.0, "Stimulus-Twitch", STIMULATOR, (float(plan.stim_onset_s), pw)))
    elif plan.stim_kind == "train":
        rows.append((0.0, "Stimulus-Tetanus", STIMULATOR, (float(plan.stim_onset_s), float(plan.stim_frequency_hz),
                                                           pw, float(plan.stim_duration_s))))
    elif plan.stim_kind == "pattern":
        rows += [(0.0, "Stimulus-Twitch", STIMULATOR, (float(t), pw)) for t in plan.pulses]
    # lever commands: (start, action, port, values, duration)
    cmds: list[tuple[float, str, str, tuple[float, ...], float]] = []
    if plan.protocol == "passive_stretch":
        kt, kx = plan.length_knots
        for t0, t1, x0, x1 in zip(kt[:-1], kt[1:], kx[:-1], kx[1:]):
            if x1 != x0:
                cmds.append((float(t0), "Ramp", LENGTH_PORT, (sign * (x1 - x0) * gr, t1 - t0), t1 - t0))
    elif plan.protocol == "force_length":
        cmds.append((0.0, "Step", LENGTH_PORT, (sign * float(plan.length_offset_mm) * gr,), 0.0))
    if plan.lever_mode == "release":
        cmds.append((float(plan.release_time_s), "Step", FORCE_PORT, (float(plan.counter_force_mN) / gr,), 0.0))
        cmds.append((float(plan.clamp_end_s), "Step", LENGTH_PORT, (0.0,), 0.0))
    elif plan.lever_mode == "isotonic":
        cmds.append((float(plan.release_time_s or 0.0), "Step", FORCE_PORT, (float(plan.counter_force_mN) / gr,), 0.0))
    clock = 0.0  # protocol time at which the next wait starts (end of the previous action)
    for start, action, port, values, duration in sorted(cmds, key=lambda c: c[0]):
        wait = start - clock
        if wait < -1e-9:
            raise ValueError(f"{plan.trial_id}: lever commands overlap at {start:g} s")
        rows.append((max(wait, 0.0), action, port, values))
        clock = start + duration
    end = float(plan.duration_s) if end_s is None else float(end_s)
    rows.append((max(end - clock, 0.0), "Stop", "", ()))
    return rows


def write_session_ddf(plans: Iterable[TrialPlan], csv_folder: str | Path, out_dir: str | Path,
                      lever: Mapping[str, Any]) -> list[Path]:
    """One DMC file per trial of the generated animal folder ``csv_folder`` (module docstring)."""
    csv_folder, out_dir = Path(csv_folder), Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for plan in sorted(plans, key=lambda p: p.order):
        src = csv_folder / "traces" / f"{plan.trial_id}.csv.gz"
        if not src.is_file():
            continue
        trace = rawdata.read_trace(src)
        path = out_dir / f"{plan.trial_id}.ddf"
        end = round(trace.n / trace.sample_rate_hz, 9)
        write_ddf(trace, path, protocol=plan_protocol(plan, lever, end), comments=plan.notes, lever=dict(lever),
                  terminal_zero_row=True)
        written.append(path)
    return written


def plans_of_folder(folder: str | Path, settings: Mapping[str, Any] | None = None) -> list[TrialPlan]:
    """The session plans of an animal folder the virtual lab generated (its trial sheet and the settings).

    The plans are rebuilt from the settings; the counter-forces (set during the simulation from the
    isometric force) are taken from the trial sheet. A sheet whose trials differ from the plans
    (another generator version or settings) is an error.
    """
    from .patterns import all_patterns
    from .protocols import build_session
    from .settings import load_settings

    folder = Path(folder)
    settings = settings or load_settings()
    animal = rawdata.read_animal(folder)
    sheet = animal.trials.set_index("trial_id")
    physiological = bool(sheet["protocol"].str.startswith("physiological").any())
    plans = build_session(settings, physiological, all_patterns(settings["patterns"]))
    out = []
    for p in plans:
        if p.trial_id not in sheet.index:
            continue
        row = sheet.loc[p.trial_id]
        mine = p.sheet_row()
        for col in ("protocol", "stim_kind", "stim_onset_s", "stim_frequency_hz", "stim_duration_s"):
            a, b = mine[col], row[col]
            same = (a == "" and (b == "" or (isinstance(b, float) and b != b))) or a == b or (
                isinstance(b, float) and a != "" and abs(float(a) - b) < 1e-9)
            if not same:
                raise ValueError(f"{folder / 'trials.csv'}: trial {p.trial_id} {col} {b!r} differs from the virtual "
                                 f"lab's plan ({a!r}); the folder was made with other settings")
        if p.lever_mode in ("release", "isotonic"):
            p.counter_force_mN = float(row["counter_force_mN"])
        out.append(p)
    return out
