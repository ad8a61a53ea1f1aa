"""Aurora Scientific DMC v5.x ``.ddf`` data files (the Aurora 300B lever of thesis section 3.2.2).

Layout (tab-separated text; the order below is the order in the file, blank lines are allowed
between blocks)::

    DMCv5.3 Data File
    Sample Frequency (Hz): 10000
    Reference Area: NaN sq. mm
    Reference Force: NaN mN
    Reference Length: NaN mm
    Calibration Data:
    Channel          AI0  AI1  AI2  ... AI7  AO0  AO1
    Units            mm   mN   V    ...      mm   mN
    Scale (units/V)  1.0  50.0 1.0  ...
    Offset (volts)   0.0  0.0  0.0  ...
    TADs             0.0  0.0  0.0  ...       (optional row, kept but not applied)
    Test Comments:
    <free text lines>
    Protocol Array:
    <wait (s)> <action> <port> <comma-separated parameters>
    ...
    Test Data in Volts:
    Sample  AI0  AI1  ...  AO0  AO1  Stim
    0       ...

Conversion: a channel's physical value is ``(volts - offset) * scale`` with ``scale`` in
units/V and ``offset`` in volts (the "Offset (volts)" row is a voltage, so it is removed before
scaling). AI0 is the lever position (length, mm), AI1 the force (mN); the stimulation channel
(``stim_V``, volts) is AI2 by default, taken as recorded volts. Time = sample number / sample
frequency. Non-standard length/force units are converted explicitly with a warning
(:data:`LENGTH_UNITS`, :data:`FORCE_UNITS`; ``Lo``/``Ref`` need the file's reference length/force).

The protocol array is parsed into :class:`ProtocolStep` objects. A step's wait counts from the
*end* of the previous step: stimulator actions (twitch, tetanus, train) run on the stimulator
and take no protocol time, a ``Sine Wave`` takes ``cycles / frequency`` and a ``Ramp`` its
duration; so ``start = previous start + previous duration + own wait``. Evidence: the three DMC
v5.3 files of workloopR end (``Stop``) at sample 4000 (twitch: 0.4 s), 7500 (tetanus: 0.75 s,
although its tetanus lasts until 0.181 s) and 3243 (work loop: 0.01 + 6/28 + 0.1 s, the sine
wave's 0.2143 s counted). Protocol time 0 = sample 0.

Lever frame (real rigs). AI0 is the *absolute* lever position. The trace's ``length_mm`` is
the muscle length relative to rest length::

    length_mm = sign * (AI0_mm - rest_position_mm) / gear_ratio      sign = -1 if inverted
    force_mN  = AI1_mN * gear_ratio

(the gear-ratio correction of workloopR's ``fix_GR``: position / GR, force * GR; ``invert``
as its ``invert_position``). ``rest_position_mm`` is the AI0 position at rest length as the
file records it; the default rule (``"start"``) takes the mean AI0 over the samples before the
protocol's first action (first stimulus pulse or first lever command). On the three workloopR
files this is the position the twitch and tetanus are recorded at and the centre of the work
loop's sine wave. A file whose first action is a lever command at 0 s has no such samples and
needs the rest position given (an error says so).

The DMC writes one all-zero sample after the last recorded one (every channel 0 V, at the
``Stop`` time); it is dropped and ``DdfFile.notes`` says so.
"""

from __future__ import annotations

import io
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np
import pandas as pd

from insectmodel.rawdata import STIM_THRESHOLD_V, RawDataError, Trace

CHANNELS = ("AI0", "AI1", "AI2", "AI3", "AI4", "AI5", "AI6", "AI7", "AO0", "AO1")
CALIBRATION_ROWS = ("Units", "Scale (units/V)", "Offset (volts)")
LENGTH_CHANNEL = "AI0"
FORCE_CHANNEL = "AI1"
STIM_CHANNEL = "AI2"

# factor to mm; None = relative to the reference length (needs "Reference Length: <x> mm")
LENGTH_UNITS: dict[str, float | None] = {
    "mm": 1.0, "m": 1000.0, "cm": 10.0, "um": 1e-3, "µm": 1e-3, "μm": 1e-3, "microns": 1e-3,
    "Lo": None, "L0": None,
}
# factor to mN; None = relative to the reference force (needs "Reference Force: <x> mN")
FORCE_UNITS: dict[str, float | None] = {
    "mN": 1.0, "N": 1000.0, "uN": 1e-3, "µN": 1e-3, "μN": 1e-3,
    "g": 9.80665, "gf": 9.80665, "mg": 9.80665e-3, "kg": 9806.65, "Ref": None, "Po": None, "P0": None,
}

# Known protocol actions and the names of their comma-separated parameters (None = kept as an
# unnamed list). Times in s, frequencies in Hz, pulse widths in ms (DMC convention).
PROTOCOL_ACTIONS: dict[str, tuple[str, ...] | None] = {
    "Stimulus-Twitch": ("offset_s", "pulse_width_ms"),
    "Stimulus-Tetanus": ("offset_s", "frequency_hz", "pulse_width_ms", "duration_s"),
    "Stimulus-Train": ("offset_s", "frequency_hz", "pulse_width_ms", "pulses", "train_frequency_hz"),
    "Sine Wave": ("frequency_hz", "amplitude", "cycles"),
    "Ramp": ("amplitude", "duration_s"),
    "Step": ("amplitude",),
    "Stop": (),
}
STIMULUS_ACTIONS = ("Stimulus-Twitch", "Stimulus-Tetanus", "Stimulus-Train")
# Lever commands: on port "Length Out" the amplitude is a length change (mm, lever frame,
# relative to the position before the command); on port "Force Out" a Step is a force command
# (mN, lever frame) that puts the lever into force control from its start time.
LEVER_ACTIONS = ("Sine Wave", "Ramp", "Step")
LENGTH_PORT = "Length Out"
FORCE_PORT = "Force Out"
MIN_SAMPLE_RATE_HZ = 1.0  # plausible DMC sample frequencies
MAX_SAMPLE_RATE_HZ = 1e6


@dataclass
class ProtocolStep:
    """One row of the protocol array."""

    line: int  # 1-based line in the file
    wait_s: float
    start_s: float  # protocol time at which the action starts (see the module docstring)
    action: str
    port: str
    values: tuple[float, ...]
    params: dict[str, float] = field(default_factory=dict)
    duration_s: float = 0.0  # protocol time the action takes before the next wait starts

    def as_dict(self) -> dict[str, Any]:
        return {"line": self.line, "wait_s": self.wait_s, "start_s": self.start_s, "duration_s": self.duration_s,
                "action": self.action, "port": self.port, "values": list(self.values), **self.params}


@dataclass
class DdfFile:
    """A parsed DMC data file."""

    path: Path
    version: str
    sample_rate_hz: float
    reference: dict[str, float]  # area_mm2, force_mN, length_mm (NaN where the file says NaN)
    calibration: pd.DataFrame  # index = channel; columns units, scale, offset_V (+ tad)
    comments: str
    protocol: list[ProtocolStep]
    data_volts: pd.DataFrame  # Sample, AI0..AO1, Stim as in the file (volts; terminal zero row dropped)
    trace: Trace
    conversions: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # e.g. the dropped terminal zero row
    lever: dict[str, Any] = field(default_factory=dict)  # rest_position_mm, rest_rule, invert_position, gear_ratio

    def active_stimuli(self) -> list[ProtocolStep]:
        return [s for s in self.protocol if s.action in STIMULUS_ACTIONS and _stim_active(s)]

    def lever_commands(self) -> list[ProtocolStep]:
        return [s for s in self.protocol if s.action in LEVER_ACTIONS]

    def stimulus_pulse_times(self) -> "np.ndarray":
        """Pulse times (s) the protocol array commands, in order (every active stimulus step)."""
        out: list[float] = []
        for s in self.active_stimuli():
            p = s.params
            t0 = s.start_s + p["offset_s"]
            if s.action == "Stimulus-Twitch":
                out.append(t0)
            elif s.action == "Stimulus-Tetanus":
                n = int(round(p["duration_s"] * p["frequency_hz"]))
                out.extend(t0 + np.arange(n) / p["frequency_hz"])
            else:
                out.extend(t0 + np.arange(int(p["pulses"])) / p["frequency_hz"])
        return np.asarray(out, dtype=float)

    def stimulation_settings(self) -> dict[str, Any]:
        """The protocol array as trial-sheet stimulation settings (docs/raw-data-format.md).

        Returns ``stim_kind`` (``none``, ``single_pulse`` or ``train``), ``stim_onset_s``,
        ``stim_frequency_hz``, ``stim_pulse_width_ms``, ``stim_duration_s`` (NaN where not
        applicable). Stimulus steps with zero pulses / zero frequency are disabled steps and
        ignored. More than one active stimulus step cannot be written as one trial-sheet row and
        raises :class:`RawDataError`.
        """
        nan = math.nan
        active = [s for s in self.protocol if s.action in STIMULUS_ACTIONS and _stim_active(s)]
        if not active:
            return {"stim_kind": "none", "stim_onset_s": nan, "stim_frequency_hz": nan,
                    "stim_pulse_width_ms": nan, "stim_duration_s": nan}
        if len(active) > 1:
            lines = ", ".join(str(s.line) for s in active)
            raise RawDataError(self.path, f"protocol array lines {lines}",
                               "more than one active stimulus step; a trial-sheet row holds one stimulation")
        s = active[0]
        p = s.params
        onset = s.start_s + p["offset_s"]
        if s.action == "Stimulus-Twitch":
            return {"stim_kind": "single_pulse", "stim_onset_s": onset, "stim_frequency_hz": nan,
                    "stim_pulse_width_ms": p["pulse_width_ms"], "stim_duration_s": nan}
        if s.action == "Stimulus-Tetanus":
            return {"stim_kind": "train", "stim_onset_s": onset, "stim_frequency_hz": p["frequency_hz"],
                    "stim_pulse_width_ms": p["pulse_width_ms"], "stim_duration_s": p["duration_s"]}
        # Stimulus-Train: `pulses` pulses at `frequency_hz`, repeated at `train_frequency_hz`
        if p.get("train_frequency_hz", 0.0) and any(t.action == "Sine Wave" for t in self.protocol):
            raise RawDataError(self.path, f"line {s.line}",
                               "Stimulus-Train repeated with a sine wave (work loop) has no trial-sheet equivalent")
        return {"stim_kind": "train", "stim_onset_s": onset, "stim_frequency_hz": p["frequency_hz"],
                "stim_pulse_width_ms": p["pulse_width_ms"], "stim_duration_s": p["pulses"] / p["frequency_hz"]}


def _stim_active(step: ProtocolStep) -> bool:
    p = step.params
    if step.action == "Stimulus-Train":
        return p.get("pulses", 0) > 0 and p.get("frequency_hz", 0) > 0
    if step.action == "Stimulus-Tetanus":
        return p.get("frequency_hz", 0) > 0 and p.get("duration_s", 0) > 0
    return True


# ----------------------------------------------------------------------------------------------
# reading


def _decode(raw: bytes) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")  # DMC writes Windows code page text (e.g. µm)


def _header_number(path: Path, lineno: int, line: str, label: str) -> float:
    _, _, rest = line.partition(":")
    token = rest.strip().split(" ")[0] if rest.strip() else ""
    try:
        return float(token)
    except ValueError:
        raise RawDataError(path, f"line {lineno}", f"{label}: expected a number, got {rest.strip()!r}") from None


def lever_frame(rest_position_mm: float | str | None = "start", invert_position: bool = False,
                gear_ratio: float = 1.0, *, where: Path | str = "read_ddf", place: str | None = None) -> dict[str, Any]:
    """Checked lever options (see the module docstring); errors name ``where``/``place``."""
    if rest_position_mm is None:
        rest_position_mm = "start"
    if isinstance(rest_position_mm, str):
        if rest_position_mm != "start":
            raise RawDataError(where, place, f"rest_position_mm must be a number (mm, the AI0 position at rest "
                                             f"length) or 'start', got {rest_position_mm!r}")
    elif isinstance(rest_position_mm, bool) or not isinstance(rest_position_mm, (int, float)) \
            or not math.isfinite(rest_position_mm):
        raise RawDataError(where, place, f"rest_position_mm must be a finite number or 'start', got {rest_position_mm!r}")
    if not isinstance(invert_position, bool):
        raise RawDataError(where, place, f"invert_position must be true or false, got {invert_position!r}")
    if isinstance(gear_ratio, bool) or not isinstance(gear_ratio, (int, float)) or not (math.isfinite(gear_ratio)
                                                                                         and gear_ratio > 0):
        raise RawDataError(where, place, f"gear_ratio must be a positive number, got {gear_ratio!r}")
    rp = rest_position_mm if isinstance(rest_position_mm, str) else float(rest_position_mm)
    return {"rest_position_mm": rp, "invert_position": invert_position, "gear_ratio": float(gear_ratio)}


def read_ddf(path: Path | str, stim_channel: str = STIM_CHANNEL, *, rest_position_mm: float | str | None = "start",
             invert_position: bool = False, gear_ratio: float = 1.0) -> DdfFile:
    """Read an Aurora DMC v5.x ``.ddf`` file; errors name file, line and problem.

    ``rest_position_mm``: the AI0 position (mm) at rest length, or ``"start"`` (default: the mean
    position before the protocol's first action); ``invert_position``: the lever's position
    increases when the muscle shortens; ``gear_ratio``: lever gear ratio (position / GR, force *
    GR). See the module docstring.
    """
    path = Path(path)
    opts = lever_frame(rest_position_mm, invert_position, gear_ratio, where=path)
    if not path.is_file():
        raise RawDataError(path, None, "trace file is missing")
    raw = path.read_bytes()
    if not raw.strip():
        raise RawDataError(path, None, "trace file is empty")
    lines = _decode(raw).lstrip("\ufeff").splitlines()
    first = lines[0].strip()
    if not (first.startswith("DMCv5.") and first.endswith("Data File")):
        raise RawDataError(path, "line 1", f"not a DMC v5.x data file: first line is {first!r}, "
                                           "expected 'DMCv5.x Data File'")
    version = first.split()[0][4:]  # "DMCv5.3" -> "5.3"

    def find(label: str, start: int = 0, required: bool = True) -> int | None:
        for i in range(start, len(lines)):
            if lines[i].strip().startswith(label):
                return i
        if required:
            raise RawDataError(path, None, f"missing the {label!r} line")
        return None

    i_freq = find("Sample Frequency (Hz)")
    rate = _header_number(path, i_freq + 1, lines[i_freq], "Sample Frequency (Hz)")
    if not (math.isfinite(rate) and MIN_SAMPLE_RATE_HZ <= rate <= MAX_SAMPLE_RATE_HZ):
        raise RawDataError(path, f"line {i_freq + 1}", f"sample frequency {rate:g} Hz is not plausible for a DMC "
                                                      f"recording (expected {MIN_SAMPLE_RATE_HZ:g} Hz to "
                                                      f"{MAX_SAMPLE_RATE_HZ:g} Hz)")
    reference = {}
    for key, label in (("area_mm2", "Reference Area"), ("force_mN", "Reference Force"),
                       ("length_mm", "Reference Length")):
        i = find(label, required=False)
        reference[key] = math.nan if i is None else _header_number(path, i + 1, lines[i], label)

    i_cal = find("Calibration Data:")
    i_com = find("Test Comments:", i_cal)
    i_prot = find("Protocol Array:", i_com)
    i_data = find("Test Data in Volts:", i_prot)
    calibration = _parse_calibration(path, lines, i_cal, i_com)
    comments = "\n".join(lines[i_com + 1:i_prot]).strip("\n")
    protocol = _parse_protocol(path, lines, i_prot, i_data)
    data, first_line = _parse_data(path, lines, i_data)
    notes: list[str] = []
    data = _drop_terminal_zero_row(data, first_line, protocol, rate, notes)

    conversions: list[str] = []
    position = _convert(path, data, calibration, LENGTH_CHANNEL, "length", "mm", LENGTH_UNITS,
                        reference["length_mm"], "Reference Length", conversions)
    force = _convert(path, data, calibration, FORCE_CHANNEL, "force", "mN", FORCE_UNITS,
                     reference["force_mN"], "Reference Force", conversions)
    if stim_channel not in data.columns:
        raise RawDataError(path, "data header", f"no stimulation column {stim_channel!r}")
    stim = data[stim_channel].to_numpy(dtype=float)
    if stim_channel == "Stim":  # the DMC TTL flag column (0/1): map to a 5 V TTL level
        stim = stim * 5.0
    time = data["Sample"].to_numpy(dtype=float) / rate
    rest, rule = _rest_position(path, opts["rest_position_mm"], position, time, protocol)
    sign = -1.0 if opts["invert_position"] else 1.0
    gr = opts["gear_ratio"]
    length = sign * (position - rest) / gr
    if gr != 1.0:
        force = force * gr
    lever = {"rest_position_mm": rest, "rest_rule": rule, "invert_position": opts["invert_position"],
             "gear_ratio": gr}
    settings = {"ddf_version": version, "protocol": [s.as_dict() for s in protocol], "lever": dict(lever),
                "notes": list(notes)}
    trace = Trace(time, length, force, stim, str(path), settings)
    ddf = DdfFile(path, version, rate, reference, calibration, comments, protocol, data, trace, conversions,
                  notes, lever)
    try:
        trace.settings["stimulation"] = ddf.stimulation_settings()
    except RawDataError as exc:  # a valid recording; only the one-row summary is impossible
        trace.settings["stimulation_error"] = str(exc)
    return ddf


def _first_action(protocol: list[ProtocolStep]) -> tuple[float, ProtocolStep] | None:
    """(time, step) of the protocol's first action: a stimulus pulse or a lever command."""
    times = []
    for st in protocol:
        if st.action in STIMULUS_ACTIONS and _stim_active(st):
            times.append((st.start_s + st.params["offset_s"], st.line, st))
        elif st.action in LEVER_ACTIONS:
            times.append((st.start_s, st.line, st))
    if not times:
        return None
    t, _, st = min(times, key=lambda x: (x[0], x[1]))
    return t, st


def _rest_position(path: Path, given: float | str, position: np.ndarray, time: np.ndarray,
                   protocol: list[ProtocolStep]) -> tuple[float, str]:
    if not isinstance(given, str):
        return float(given), "given"
    first = _first_action(protocol)
    if first is None:
        return float(np.mean(position)), f"start: mean AI0 of all {position.size} samples (no protocol action)"
    t_first, st = first
    before = time < t_first - 1e-12
    n = int(before.sum())
    if n == 0:
        raise RawDataError(path, f"protocol array line {st.line}",
                           f"cannot take the rest position from the start of the recording: the first action "
                           f"({st.action} on {st.port or 'the stimulator'}) is at {t_first:g} s, before any sample; "
                           "give the lever's rest position (read_ddf rest_position_mm, metadata "
                           "lever.rest_position_mm)")
    return float(np.mean(position[before])), (f"start: mean AI0 of the {n} samples before the first action "
                                              f"({st.action}, line {st.line}, at {t_first:g} s)")


def _drop_terminal_zero_row(data: pd.DataFrame, first_line: int, protocol: list[ProtocolStep], rate: float,
                            notes: list[str]) -> pd.DataFrame:
    """Drop the all-zero sample the DMC writes after the last recorded one (noted)."""
    if len(data) < 2:
        return data
    chans = [c for c in data.columns if c != "Sample"]
    last = data[chans].iloc[-1].to_numpy(dtype=float)
    prev = data[chans].iloc[-2].to_numpy(dtype=float)
    if np.any(last != 0.0) or np.all(prev == 0.0):
        return data
    sample = int(data["Sample"].iloc[-1])
    stop = [s for s in protocol if s.action == "Stop"]
    at = f"; the protocol's Stop is at {stop[-1].start_s:.6g} s = sample {stop[-1].start_s * rate:.6g}" if stop else ""
    notes.append(f"line {first_line + len(data) - 1}: dropped the terminal all-zero sample {sample} "
                 f"(every channel 0 V: the DMC's end-of-recording row, not a measurement{at})")
    return data.iloc[:-1].reset_index(drop=True)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.rstrip("\r\n").split("\t")]


def _parse_calibration(path: Path, lines: list[str], i_cal: int, i_end: int) -> pd.DataFrame:
    rows: dict[str, tuple[int, list[str]]] = {}
    for i in range(i_cal + 1, i_end):
        cells = _cells(lines[i])
        if cells and cells[0]:
            rows[cells[0]] = (i + 1, cells[1:])
    if "Channel" not in rows:
        raise RawDataError(path, f"line {i_cal + 2}", "calibration block lacks the 'Channel' row")
    ln, channels = rows["Channel"]
    channels = [c for c in channels if c]
    missing = [c for c in CHANNELS if c not in channels]
    if missing:
        raise RawDataError(path, f"line {ln}", f"calibration 'Channel' row lacks {', '.join(missing)}")
    table: dict[str, list[Any]] = {}
    for label, col in (("Units", "units"), ("Scale (units/V)", "scale"), ("Offset (volts)", "offset_V"),
                       ("TADs", "tad")):
        if label not in rows:
            if label == "TADs":
                continue
            raise RawDataError(path, f"lines {i_cal + 2}-{i_end}", f"calibration block lacks the {label!r} row")
        ln, cells = rows[label]
        cells = cells + [""] * (len(channels) - len(cells))
        if col == "units":
            table[col] = cells[:len(channels)]
            continue
        vals = []
        for ch, c in zip(channels, cells):
            try:
                vals.append(float(c))
            except ValueError:
                raise RawDataError(path, f"line {ln}, channel {ch}", f"{label}: not a number: {c!r}") from None
        table[col] = vals
    cal = pd.DataFrame(table, index=pd.Index(channels, name="channel"))
    cal.attrs["lines"] = {label: ln for label, (ln, _) in rows.items()}
    if "tad" in cal.columns and (cal["tad"] != 0).any():
        warnings.warn(f"{path}: calibration row 'TADs' has non-zero entries; they are kept in "
                      ".calibration but not applied to the data", stacklevel=3)
    return cal


def _parse_protocol(path: Path, lines: list[str], i_prot: int, i_end: int) -> list[ProtocolStep]:
    steps: list[ProtocolStep] = []
    t = 0.0
    prev_duration = 0.0
    for i in range(i_prot + 1, i_end):
        cells = _cells(lines[i])
        if not any(cells):
            continue
        where = f"line {i + 1}"
        cells = cells + [""] * (4 - len(cells))
        wait_s, action, port, param_text = cells[0], cells[1], cells[2], ",".join(c for c in cells[3:] if c)
        try:
            wait = float(wait_s)
        except ValueError:
            raise RawDataError(path, where, f"protocol wait time is not a number: {wait_s!r}") from None
        if not (math.isfinite(wait) and wait >= 0):
            raise RawDataError(path, where, f"protocol wait time must be a finite number >= 0 s, got {wait_s!r}")
        if action not in PROTOCOL_ACTIONS:
            raise RawDataError(path, where, f"unknown protocol action {action!r}; known: "
                                            f"{', '.join(PROTOCOL_ACTIONS)}")
        values = []
        for tok in (p.strip() for p in param_text.split(",")):
            if tok == "":
                continue
            try:
                values.append(float(tok))
            except ValueError:
                raise RawDataError(path, where, f"{action}: parameter is not a number: {tok!r}") from None
        names = PROTOCOL_ACTIONS[action]
        params: dict[str, float] = {}
        if names is not None:
            optional = 1 if action == "Stimulus-Train" else 0  # train repetition frequency may be absent
            if not (len(names) - optional <= len(values) <= len(names)):
                raise RawDataError(path, where, f"{action} needs {len(names)} parameters "
                                                f"({', '.join(names) or 'none'}), got {len(values)}: {param_text!r}")
            params = dict(zip(names, values))
        bad = [f"{k}={v!r}" for k, v in params.items() if not math.isfinite(v)]
        if bad:
            raise RawDataError(path, where, f"{action}: parameter is not finite: {', '.join(bad)}")
        duration = 0.0
        if action == "Sine Wave":
            if not (params["frequency_hz"] > 0 and params["cycles"] >= 0):
                raise RawDataError(path, where, f"Sine Wave needs a frequency > 0 Hz and cycles >= 0, got "
                                                f"{params['frequency_hz']:g} Hz, {params['cycles']:g} cycles")
            duration = params["cycles"] / params["frequency_hz"]
        elif action == "Ramp":
            if not params["duration_s"] >= 0:
                raise RawDataError(path, where, f"Ramp duration must be >= 0 s, got {params['duration_s']:g}")
            duration = params["duration_s"]
        t += prev_duration + wait
        steps.append(ProtocolStep(i + 1, wait, t, action, port, tuple(values), params, duration))
        prev_duration = duration
    return steps


def _parse_data(path: Path, lines: list[str], i_data: int) -> tuple[pd.DataFrame, int]:
    """The data block and the 1-based file line of its first sample."""
    i = i_data + 1
    while i < len(lines) and not lines[i].strip():
        i += 1
    if i >= len(lines):
        raise RawDataError(path, f"line {i_data + 1}", "data block is truncated: no column header after "
                                                      "'Test Data in Volts:'")
    header = [c for c in _cells(lines[i]) if c]
    need = ["Sample", LENGTH_CHANNEL, FORCE_CHANNEL]
    missing = [c for c in need if c not in header]
    if missing:
        raise RawDataError(path, f"line {i + 1}", f"data header lacks column(s) {', '.join(missing)}")
    first_row = i + 1
    df = _parse_data_fast(lines[first_row:], header)
    if df is None:  # something is wrong: the row-by-row parser finds and names it
        df = _parse_data_checked(path, lines, first_row, header)
    values = df.to_numpy(dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        r, c = (int(x[0]) for x in np.nonzero(bad))
        col = header[c]
        raise RawDataError(path, f"line {first_row + r + 1}, channel {col!r}",
                           f"sample {r} is not a finite number ({float(values[r, c])}); NaN/inf are not recordings "
                           f"({int(bad[:, c].sum())} such value(s) in this channel)")
    gaps = np.flatnonzero(np.diff(df["Sample"].to_numpy()) != 1)
    if gaps.size:
        b = int(gaps[0]) + 1
        raise RawDataError(path, f"line {first_row + b + 1}", "sample numbers are not consecutive "
                                                              f"({df['Sample'].iloc[b - 1]:g} then {df['Sample'].iloc[b]:g}); "
                                                              "missing rows?")
    return df, first_row + 1


def _parse_data_fast(rows: list[str], header: list[str]) -> pd.DataFrame | None:
    """C-parser path for well-formed blocks; None if any cell is missing or not a number."""
    while rows and not rows[-1].strip():
        rows = rows[:-1]
    if not rows:
        return None
    text = "\n".join(r.rstrip("\r\n").rstrip("\t") for r in rows)
    try:
        df = pd.read_csv(io.StringIO(text), sep="\t", header=None, names=header, index_col=False,
                         dtype=float, engine="c", na_filter=False)
    except (ValueError, pd.errors.ParserError):
        return None
    if len(df) != len(rows) or df.isna().to_numpy().any():
        return None
    return df


def _parse_data_checked(path: Path, lines: list[str], first_row: int, header: list[str]) -> pd.DataFrame:
    i = first_row - 1
    rows = []
    for j in range(first_row, len(lines)):
        cells = lines[j].rstrip("\r\n").rstrip("\t").split("\t")
        if len(cells) == 1 and not cells[0].strip():
            if any(x.strip() for x in lines[j:]):
                raise RawDataError(path, f"line {j + 1}", "blank line inside the data block")
            break
        if len(cells) != len(header):
            raise RawDataError(path, f"line {j + 1}", f"data block is truncated: row has {len(cells)} of "
                                                      f"{len(header)} columns")
        rows.append(cells)
    if not rows:
        raise RawDataError(path, f"line {i + 1}", "data block is truncated: header but no samples")
    arr = np.array(rows, dtype=object)
    out = {}
    for k, col in enumerate(header):
        s = pd.Series(arr[:, k]).str.strip()
        v = pd.to_numeric(s, errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(np.isnan(v) & (s.str.lower() != "nan").to_numpy())
        if bad.size:
            b = int(bad[0])
            raise RawDataError(path, f"line {first_row + b + 1}, column {col!r}", f"not a number: {s.iloc[b]!r}")
        out[col] = v
    return pd.DataFrame(out)


def _convert(path: Path, data: pd.DataFrame, cal: pd.DataFrame, channel: str, quantity: str, unit: str,
             table: dict[str, float | None], reference: float, ref_label: str, log: list[str]) -> np.ndarray:
    units = str(cal.loc[channel, "units"]).strip()
    scale = float(cal.loc[channel, "scale"])
    offset = float(cal.loc[channel, "offset_V"])
    lines = cal.attrs.get("lines", {})
    if scale == 0:
        raise RawDataError(path, f"line {lines.get('Scale (units/V)', '?')}, channel {channel}",
                           f"{quantity} scale is 0 units/V")
    where = f"line {lines.get('Units', '?')}, channel {channel}"
    values = (data[channel].to_numpy(dtype=float) - offset) * scale
    if units == unit:
        return values
    if units not in table:
        raise RawDataError(path, where,
                           f"{quantity} in unsupported units {units!r}; expected {unit} or one of "
                           f"{', '.join(table)}")
    factor = table[units]
    if factor is None:
        if not (math.isfinite(reference) and reference > 0):
            raise RawDataError(path, where,
                               f"{quantity} is relative ({units}) but '{ref_label}' is not a positive number "
                               f"({reference}); cannot convert to {unit}")
        factor = reference
        how = f"{units} x {ref_label} {reference:g} {unit}"
    else:
        how = f"{units} x {factor:g} {unit}/{units}"
    msg = f"{path}: channel {channel} {quantity} converted from {units} to {unit} ({how})"
    warnings.warn(msg, stacklevel=3)
    log.append(msg)
    return values * factor


# ----------------------------------------------------------------------------------------------
# writing


def protocol_for_settings(settings: dict[str, Any], total_s: float) -> list[tuple[float, str, str, tuple[float, ...]]]:
    """Protocol rows (wait, action, port, values) for trial-sheet stimulation settings."""
    kind = settings.get("stim_kind", "none")
    rows: list[tuple[float, str, str, tuple[float, ...]]] = []
    if kind == "single_pulse":
        rows.append((0.0, "Stimulus-Twitch", "Stimulator",
                     (float(settings["stim_onset_s"]), float(settings["stim_pulse_width_ms"]))))
    elif kind == "train":
        rows.append((0.0, "Stimulus-Tetanus", "Stimulator",
                     (float(settings["stim_onset_s"]), float(settings["stim_frequency_hz"]),
                      float(settings["stim_pulse_width_ms"]), float(settings["stim_duration_s"]))))
    elif kind != "none":
        raise ValueError(f"stim_kind {kind!r} has no DMC protocol action")
    rows.append((float(total_s), "Stop", "", ()))
    return rows


def write_ddf(trace: Trace, path: Path | str, *, protocol: Iterable[tuple[float, str, str, tuple[float, ...]]]
              | None = None, stimulation: dict[str, Any] | None = None, comments: str = "",
              scales: dict[str, float] | None = None, offsets: dict[str, float] | None = None,
              units: dict[str, str] | None = None, version: str = "5.3",
              reference: dict[str, float] | None = None, lever: dict[str, Any] | None = None,
              terminal_zero_row: bool = False) -> None:
    """Write a trace as a DMC v5.x ``.ddf`` file (byte-reproducible).

    ``lever`` (``rest_position_mm`` number, ``invert_position``, ``gear_ratio``) writes the trace
    in a real lever's frame, the inverse of :func:`read_ddf`'s: AI0 = rest + sign * length * GR,
    AI1 = force / GR. ``terminal_zero_row`` appends the all-zero sample a DMC writes at the end.

    ``protocol`` rows are ``(wait_s, action, port, values)``; alternatively ``stimulation`` takes
    trial-sheet settings (:func:`protocol_for_settings`). ``units`` may name non-standard units
    for AI0/AI1; the trace values (mm, mN) are then converted into those units before writing.
    Volts are written with 6 decimals: ``volts = value / scale + offset``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rate = trace.sample_rate_hz
    sc = {"AI0": 1.0, "AI1": 50.0, "AI2": 1.0, "AO0": 1.0, "AO1": 50.0}
    sc.update(scales or {})
    off = dict(offsets or {})
    un = {"AI0": "mm", "AI1": "mN", "AI2": "V", "AO0": "mm", "AO1": "mN"}
    un.update(units or {})
    ref = {"area_mm2": math.nan, "force_mN": math.nan, "length_mm": math.nan}
    ref.update(reference or {})
    if protocol is None:
        protocol = protocol_for_settings(stimulation or {"stim_kind": "none"}, trace.n / rate)

    def unit_factor(ch: str, table: dict[str, float | None], refval: float) -> float:
        if un[ch] not in table:
            raise ValueError(f"cannot write channel {ch} in units {un[ch]!r}")
        f = table[un[ch]]
        if f is None:
            if not (math.isfinite(refval) and refval > 0):
                raise ValueError(f"channel {ch} in relative units {un[ch]!r} needs a reference value")
            return refval
        return f

    lv = lever_frame(**(lever or {"rest_position_mm": 0.0}), where="write_ddf")
    if isinstance(lv["rest_position_mm"], str):
        raise ValueError("write_ddf: lever.rest_position_mm must be a number")
    sign = -1.0 if lv["invert_position"] else 1.0
    position = lv["rest_position_mm"] + sign * np.asarray(trace.length_mm, float) * lv["gear_ratio"]
    length = position / unit_factor("AI0", LENGTH_UNITS, ref["length_mm"])
    force = np.asarray(trace.force_mN, float) / lv["gear_ratio"] / unit_factor("AI1", FORCE_UNITS, ref["force_mN"])
    stim = np.asarray(trace.stim_V, float)
    n = trace.n
    volts = np.zeros((n, len(CHANNELS)))
    volts[:, 0] = length / sc["AI0"] + off.get("AI0", 0.0)
    volts[:, 1] = force / sc["AI1"] + off.get("AI1", 0.0)
    volts[:, 2] = stim / sc["AI2"] + off.get("AI2", 0.0)

    def fmt(x: float) -> str:
        return "NaN" if not math.isfinite(x) else f"{x:g}"

    out = [f"DMCv{version} Data File", f"Sample Frequency (Hz): {rate:.10g}",
           f"Reference Area: {fmt(ref['area_mm2'])} sq. mm", f"Reference Force: {fmt(ref['force_mN'])} mN",
           f"Reference Length: {fmt(ref['length_mm'])} mm", "Calibration Data:",
           "\t".join(("Channel",) + CHANNELS),
           "\t".join(["Units"] + [un.get(c, "") for c in CHANNELS]),
           "\t".join(["Scale (units/V)"] + [f"{sc.get(c, 0.0):.6f}" for c in CHANNELS]),
           "\t".join(["Offset (volts)"] + [f"{off.get(c, 0.0):.6f}" for c in CHANNELS]),
           "\t".join(["TADs"] + ["0.000000"] * len(CHANNELS)),
           "Test Comments:", comments, "", "Protocol Array:", ""]
    for wait, action, port, values in protocol:
        out.append(f"{wait:.6f}\t{action}\t{port}\t{','.join(f'{v:.10g}' for v in values)}\t")
    out += ["", "", "Test Data in Volts:", "", "\t".join(("Sample",) + CHANNELS + ("Stim",))]
    flag = (stim > STIM_THRESHOLD_V).astype(int)
    body = np.column_stack([np.arange(n), volts, flag])
    buf = io.StringIO()
    buf.write("\n".join(out) + "\n")
    np.savetxt(buf, body, fmt="\t".join(["%d"] + ["%.6f"] * len(CHANNELS) + ["%d"]), delimiter="\t", newline="\n")
    if terminal_zero_row:
        buf.write("\t".join([str(n)] + ["0.000000"] * len(CHANNELS) + ["0"]) + "\n")
    path.write_text(buf.getvalue(), encoding="utf-8", newline="\n")
