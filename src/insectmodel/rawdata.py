"""The raw-recording format: reading and writing animal folders (see docs/raw-data-format.md).

In-memory objects:

* :class:`Trace` - one recorded trial: time (s), length (mm, relative to rest length),
  force (mN), stimulation channel (V), plus the sample rate.
* :class:`Animal` - metadata, trial sheet and the folder an animal lives in.

Every error raised while reading is a :class:`RawDataError` that names the file, the row or
line, and what is wrong.
"""

from __future__ import annotations

import gzip
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

TRACE_COLUMNS = ("time_s", "length_mm", "force_mN", "stim_V")
TRIAL_COLUMNS = (
    "trial_id",
    "order",
    "file",
    "protocol",
    "stim_kind",
    "stim_onset_s",
    "stim_frequency_hz",
    "stim_pulse_width_ms",
    "stim_duration_s",
    "stim_pattern",
    "length_offset_mm",
    "counter_force_rel",
    "counter_force_mN",
    "release_time_s",
    "notes",
)
NUMERIC_TRIAL_COLUMNS = (
    "order",
    "stim_onset_s",
    "stim_frequency_hz",
    "stim_pulse_width_ms",
    "stim_duration_s",
    "length_offset_mm",
    "counter_force_rel",
    "counter_force_mN",
    "release_time_s",
)
PROTOCOLS = (
    "passive_stretch",
    "isometric_twitch",
    "isometric_train",
    "force_length",
    "quick_release",
    "physiological_isometric",
    "physiological_isotonic",
)
STIM_KINDS = ("none", "single_pulse", "train", "pattern")
METADATA_REQUIRED = ("animal_id", "species", "leg", "date", "experimenter", "rest_length_mm", "source")
STIM_THRESHOLD_V = 0.5  # stimulation channel above this = pulse on
TEMPLATE_MARK = "FILL IN"  # a value starting with this is an unfilled template field (insectmodel import-ddf)
TRACE_SUFFIXES = (".csv", ".csv.gz", ".ddf")


class RawDataError(ValueError):
    """A problem in an animal folder; the message names file, place and problem."""

    def __init__(self, path: Path | str, where: str | None, problem: str):
        self.path = str(path)
        self.where = where
        self.problem = problem
        place = f", {where}" if where else ""
        super().__init__(f"{self.path}{place}: {problem}")


@dataclass
class Trace:
    """One trial's recording. Arrays share one length; ``time_s`` is strictly increasing."""

    time_s: np.ndarray
    length_mm: np.ndarray
    force_mN: np.ndarray
    stim_V: np.ndarray
    source: str = ""
    settings: dict[str, Any] = field(default_factory=dict)  # e.g. parsed .ddf protocol

    @property
    def n(self) -> int:
        return len(self.time_s)

    @property
    def dt(self) -> float:
        """Median sample interval in s."""
        return float(np.median(np.diff(self.time_s)))

    @property
    def sample_rate_hz(self) -> float:
        return 1.0 / self.dt

    def stim_pulse_times(self, threshold_V: float = STIM_THRESHOLD_V) -> np.ndarray:
        """Times (s) of the rising edges of the stimulation channel."""
        on = self.stim_V > threshold_V
        rising = np.flatnonzero(on[1:] & ~on[:-1]) + 1
        if on.size and on[0]:
            rising = np.r_[0, rising]
        return self.time_s[rising]

    def window(self, t0: float, t1: float) -> "Trace":
        """The samples with t0 <= t < t1, as a new Trace."""
        m = (self.time_s >= t0) & (self.time_s < t1)
        return Trace(self.time_s[m], self.length_mm[m], self.force_mN[m], self.stim_V[m], self.source,
                     dict(self.settings))

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame({c: getattr(self, c) for c in TRACE_COLUMNS})


@dataclass
class Animal:
    """An animal folder: metadata, trial sheet, and lazy access to traces and patterns."""

    folder: Path
    metadata: dict[str, Any]
    trials: pd.DataFrame

    @property
    def animal_id(self) -> str:
        return str(self.metadata["animal_id"])

    @property
    def rest_length_mm(self) -> float | None:
        v = self.metadata.get("rest_length_mm")
        return None if v is None else float(v)

    def rest_length_or(self, default_mm: float, default_source: str) -> tuple[float, str]:
        """Absolute rest length (mm) and where it comes from: the metadata if measured, else ``default_mm``."""
        if self.rest_length_mm is not None:
            return self.rest_length_mm, "metadata rest_length_mm"
        return float(default_mm), default_source

    def trial(self, trial_id: str) -> pd.Series:
        rows = self.trials[self.trials["trial_id"] == trial_id]
        if rows.empty:
            raise RawDataError(self.folder / "trials.csv", None, f"no trial {trial_id!r}")
        return rows.iloc[0]

    def trials_of(self, protocol: str) -> pd.DataFrame:
        """Trials of one protocol kind, in session order."""
        return self.trials[self.trials["protocol"] == protocol].sort_values("order")

    @property
    def lever(self) -> dict[str, Any] | None:
        """The optional ``lever`` mapping of the metadata (rest position, sign, gear ratio of .ddf traces)."""
        return self.metadata.get("lever")

    def trace(self, trial_id: str) -> Trace:
        row = self.trial(trial_id)
        return read_trace(self.folder / row["file"], lever=self.lever)

    def pattern(self, name: str) -> np.ndarray:
        return read_pattern(self.folder / "patterns" / f"{name}.csv")

    def stimulus_times(self, trial_id: str) -> np.ndarray:
        """Stimulus pulse times (s, trace time base) as written down in the trial sheet."""
        return stimulus_times_from_settings(self.trial(trial_id), self.pattern)


# ----------------------------------------------------------------------------------------------
# discovery


def discover_animals(raw_dir: Path | str) -> list[str]:
    """Animal ids = sub-folders of ``raw_dir`` (hidden folders and files ignored), sorted."""
    raw_dir = Path(raw_dir)
    if not raw_dir.is_dir():
        return []
    return sorted(p.name for p in raw_dir.iterdir() if p.is_dir() and not p.name.startswith((".", "_")))


# ----------------------------------------------------------------------------------------------
# reading


def _open_text(path: Path) -> io.TextIOBase:
    if path.name.endswith(".gz"):
        return io.TextIOWrapper(gzip.open(path, "rb"), encoding="utf-8")
    return open(path, encoding="utf-8")


def read_metadata(path: Path | str) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise RawDataError(path, None, "metadata file is missing")
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else None
        raise RawDataError(path, where, f"not valid YAML ({getattr(exc, 'problem', exc)})") from exc
    if not isinstance(meta, dict):
        raise RawDataError(path, None, "expected a mapping of keys to values")
    missing = [k for k in METADATA_REQUIRED if k not in meta]
    if missing:
        raise RawDataError(path, None, f"missing required key(s): {', '.join(missing)}")
    lever = meta.get("lever")
    nested = [(f"lever.{k}", v) for k, v in lever.items()] if isinstance(lever, dict) else []
    for key, value in list(meta.items()) + nested:
        if isinstance(value, str) and value.startswith(TEMPLATE_MARK):
            raise RawDataError(path, f"key {key!r}", f"template field not filled in ({value})")
    src = meta["source"]
    if not isinstance(src, dict) or src.get("kind") not in ("recorded", "synthetic"):
        raise RawDataError(path, "key 'source'", "must be a mapping with kind 'recorded' or 'synthetic'")
    if src["kind"] == "synthetic":
        lacking = [k for k in ("generator", "version", "seed") if k not in src]
        if lacking:
            raise RawDataError(path, "key 'source'", f"synthetic source lacks {', '.join(lacking)}")
    rl = meta["rest_length_mm"]
    if rl is not None and (not isinstance(rl, (int, float)) or not rl > 0):
        raise RawDataError(path, "key 'rest_length_mm'", f"must be a positive number or null, got {rl!r}")
    if "lever" in meta:
        check_lever(meta["lever"], path)
    return meta


LEVER_KEYS = ("rest_position_mm", "invert_position", "gear_ratio")


def check_lever(lever: Any, path: Path | str) -> dict[str, Any]:
    """The metadata's ``lever`` mapping checked (keys of ``insectmodel.ddf.read_ddf``)."""
    from insectmodel.ddf import lever_frame  # local import: ddf depends on this module

    if not isinstance(lever, dict):
        raise RawDataError(path, "key 'lever'", f"must be a mapping with keys {', '.join(LEVER_KEYS)}")
    unknown = [k for k in lever if k not in LEVER_KEYS]
    if unknown:
        raise RawDataError(path, "key 'lever'", f"unknown key(s) {', '.join(map(str, unknown))}; "
                                                f"expected {', '.join(LEVER_KEYS)}")
    return lever_frame(**lever, where=path, place="key 'lever'")


def read_trials(path: Path | str) -> pd.DataFrame:
    """Read and type-check a trial sheet. Row numbers in errors are 1-based file lines."""
    path = Path(path)
    if not path.is_file():
        raise RawDataError(path, None, "trial sheet is missing")
    if path.stat().st_size == 0:
        raise RawDataError(path, None, "trial sheet is empty")
    try:
        df = pd.read_csv(path, dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise RawDataError(path, None, f"cannot be parsed as CSV ({exc})") from exc
    missing = [c for c in TRIAL_COLUMNS if c not in df.columns and c != "notes"]
    if missing:
        raise RawDataError(path, "header (line 1)", f"missing column(s): {', '.join(missing)}")
    if "notes" not in df.columns:
        df["notes"] = ""
    if df.empty:
        raise RawDataError(path, None, "trial sheet has a header but no trials")
    out = df[list(TRIAL_COLUMNS)].copy()
    for col in TRIAL_COLUMNS:
        marked = [i for i, v in enumerate(out[col]) if v.strip().startswith(TEMPLATE_MARK)]
        if marked:
            i = marked[0]
            raise RawDataError(path, f"line {i + 2}, column {col!r}",
                               f"template field not filled in ({out[col].iloc[i].strip()})")
    for col in NUMERIC_TRIAL_COLUMNS:
        values = []
        for i, v in enumerate(out[col]):
            v = v.strip()
            if v == "":
                values.append(math.nan)
                continue
            try:
                values.append(float(v))
            except ValueError:
                raise RawDataError(path, f"line {i + 2}, column {col!r}", f"not a number: {v!r}") from None
        out[col] = values
    for i, row in out.iterrows():
        line = f"line {i + 2}"
        if row["trial_id"].strip() == "":
            raise RawDataError(path, f"{line}, column 'trial_id'", "empty trial id")
        if row["protocol"] not in PROTOCOLS:
            raise RawDataError(path, f"{line}, column 'protocol'",
                               f"unknown protocol {row['protocol']!r}; expected one of {', '.join(PROTOCOLS)}")
        if row["stim_kind"] not in STIM_KINDS:
            raise RawDataError(path, f"{line}, column 'stim_kind'",
                               f"unknown stimulation kind {row['stim_kind']!r}; expected one of {', '.join(STIM_KINDS)}")
        if math.isnan(row["order"]):
            raise RawDataError(path, f"{line}, column 'order'", "session order is required")
        _check_trial_settings(path, line, row)
    dup = out["trial_id"][out["trial_id"].duplicated()]
    if not dup.empty:
        i = int(dup.index[0])
        raise RawDataError(path, f"line {i + 2}", f"duplicate trial id {dup.iloc[0]!r}")
    dup = out["order"][out["order"].duplicated()]
    if not dup.empty:
        i = int(dup.index[0])
        raise RawDataError(path, f"line {i + 2}", f"duplicate session order {dup.iloc[0]:g}")
    out["order"] = out["order"].astype(int)
    return out


def _check_trial_settings(path: Path, line: str, row: pd.Series) -> None:
    """The settings each protocol needs (see the table in docs/raw-data-format.md)."""

    def need(*cols: str) -> None:
        for c in cols:
            v = row[c]
            if (isinstance(v, float) and math.isnan(v)) or (isinstance(v, str) and v.strip() == ""):
                raise RawDataError(path, f"{line}, column {c!r}",
                                   f"required for protocol {row['protocol']!r} with stim_kind {row['stim_kind']!r}")

    kind = row["stim_kind"]
    if kind == "single_pulse":
        need("stim_onset_s", "stim_pulse_width_ms")
    elif kind == "train":
        need("stim_onset_s", "stim_frequency_hz", "stim_pulse_width_ms", "stim_duration_s")
        if row["stim_frequency_hz"] <= 0 or row["stim_duration_s"] <= 0:
            raise RawDataError(path, line, "train frequency and duration must be positive")
    elif kind == "pattern":
        need("stim_onset_s", "stim_pattern", "stim_pulse_width_ms")
    protocol = row["protocol"]
    expected = {
        "isometric_twitch": ("single_pulse",),
        "isometric_train": ("train",),
        "force_length": ("train",),
        "quick_release": ("train",),
        "physiological_isometric": ("pattern",),
        "physiological_isotonic": ("pattern",),
        "passive_stretch": ("train", "none", "single_pulse"),
    }[protocol]
    if kind not in expected:
        raise RawDataError(path, f"{line}, column 'stim_kind'",
                           f"protocol {protocol!r} needs stim_kind {' or '.join(expected)}, got {kind!r}")
    if protocol == "force_length":
        need("length_offset_mm")
    if protocol == "quick_release":
        need("counter_force_rel", "release_time_s")
    if protocol == "physiological_isotonic":
        need("counter_force_mN", "release_time_s")


def read_csv_trace(path: Path | str) -> Trace:
    path = Path(path)
    if not path.is_file():
        raise RawDataError(path, None, "trace file is missing")
    if path.stat().st_size == 0:
        raise RawDataError(path, None, "trace file is empty")
    try:
        with _open_text(path) as fh:
            header = fh.readline().strip().split(",")
            missing = [c for c in TRACE_COLUMNS if c not in header]
            if missing:
                raise RawDataError(path, "header (line 1)",
                                   f"missing column(s) {', '.join(missing)}; expected {','.join(TRACE_COLUMNS)}")
            start = fh.tell()
            try:
                # fast path: the C parser straight to float64 (only the literal 'nan' is NaN)
                df = pd.read_csv(fh, names=header, dtype=np.float64, keep_default_na=False, na_values=["nan", "NaN"])
                numeric = True
            except ValueError:
                # a non-numeric field: re-read as text to name the line and column below
                fh.seek(start)
                df = pd.read_csv(fh, names=header, dtype=str, keep_default_na=False)
                numeric = False
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        raise RawDataError(path, None, f"cannot be read ({exc}); truncated or corrupt compressed file?") from exc
    except pd.errors.ParserError as exc:
        raise RawDataError(path, None, f"cannot be parsed as CSV ({exc})") from exc
    if df.empty:
        raise RawDataError(path, None, "trace has a header but no samples")
    if numeric:
        arrays = {col: df[col].to_numpy(dtype=float, copy=True) for col in TRACE_COLUMNS}
        return Trace(arrays["time_s"], arrays["length_mm"], arrays["force_mN"], arrays["stim_V"], str(path))
    arrays = {}
    for col in TRACE_COLUMNS:
        values = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float, copy=True)
        nan = np.isnan(values)
        # the string check is slow on long traces: only run it where parsing gave NaN
        bad = np.flatnonzero(nan & (df[col].str.strip().str.lower() != "nan").to_numpy()) if nan.any() else nan[:0]
        if bad.size:
            i = int(bad[0])
            raise RawDataError(path, f"line {i + 2}, column {col!r}", f"not a number: {df[col].iloc[i]!r}")
        arrays[col] = values
    return Trace(arrays["time_s"], arrays["length_mm"], arrays["force_mN"], arrays["stim_V"], str(path))


def read_trace(path: Path | str, lever: dict[str, Any] | None = None) -> Trace:
    """Read a trace file of any supported kind (.csv, .csv.gz, .ddf).

    ``lever`` (the animal metadata's ``lever`` mapping) applies to .ddf files only: CSV traces
    already hold length relative to rest length.
    """
    path = Path(path)
    if path.suffix.lower() == ".ddf":
        from insectmodel.ddf import read_ddf  # local import: ddf depends on this module

        return read_ddf(path, **(lever or {})).trace
    if path.name.endswith(".csv") or path.name.endswith(".csv.gz"):
        return read_csv_trace(path)
    raise RawDataError(path, None, f"unsupported trace file type; expected one of {', '.join(TRACE_SUFFIXES)}")


def read_pattern(path: Path | str) -> np.ndarray:
    path = Path(path)
    if not path.is_file():
        raise RawDataError(path, None, "stimulation pattern file is missing")
    try:
        df = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise RawDataError(path, None, f"cannot be parsed as CSV ({exc})") from exc
    if "spike_time_s" not in df.columns:
        raise RawDataError(path, "header (line 1)", "missing column 'spike_time_s'")
    t = pd.to_numeric(df["spike_time_s"], errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise RawDataError(path, f"line {int(bad[0]) + 2}", "spike time is not a finite number")
    nonincreasing = np.flatnonzero(np.diff(t) <= 0)
    if nonincreasing.size:
        raise RawDataError(path, f"line {int(nonincreasing[0]) + 3}", "spike times must be strictly increasing")
    return t


def read_animal(folder: Path | str) -> Animal:
    """Read metadata and trial sheet of one animal folder (traces are read on demand)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise RawDataError(folder, None, "animal folder does not exist")
    meta = read_metadata(folder / "metadata.yaml")
    if str(meta["animal_id"]) != folder.name:
        raise RawDataError(folder / "metadata.yaml", "key 'animal_id'",
                           f"animal_id {meta['animal_id']!r} does not match the folder name {folder.name!r}")
    trials = read_trials(folder / "trials.csv")
    return Animal(folder, meta, trials)


def stimulus_times_from_settings(row: pd.Series, pattern_loader=None) -> np.ndarray:
    """Pulse times (s) implied by a trial sheet row (single pulse, train, or named pattern)."""
    kind = row["stim_kind"]
    if kind == "none":
        return np.empty(0)
    onset = float(row["stim_onset_s"])
    if kind == "single_pulse":
        return np.array([onset])
    if kind == "train":
        f = float(row["stim_frequency_hz"])
        n = int(round(float(row["stim_duration_s"]) * f))
        return onset + np.arange(n) / f
    if kind == "pattern":
        if pattern_loader is None:
            raise ValueError("a pattern loader is needed for stim_kind 'pattern'")
        return onset + pattern_loader(row["stim_pattern"])
    raise ValueError(f"unknown stim_kind {kind!r}")


# ----------------------------------------------------------------------------------------------
# writing (used by the virtual lab and by importers)


def write_trace(trace: Trace, path: Path | str, decimals: dict[str, int] | None = None) -> None:
    """Write a trace as CSV (gzip if the name ends in .gz), byte-reproducibly.

    ``decimals`` sets the printed precision per column (defaults: time 6, length 5, force 4,
    stim 2), which is the recording resolution of the file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    dec = {"time_s": 6, "length_mm": 5, "force_mN": 4, "stim_V": 2}
    dec.update(decimals or {})
    cols = [np.asarray(getattr(trace, c), dtype=float) for c in TRACE_COLUMNS]
    fmt = ",".join(f"%.{dec[c]}f" for c in TRACE_COLUMNS)
    buf = io.StringIO()
    buf.write(",".join(TRACE_COLUMNS) + "\n")
    np.savetxt(buf, np.column_stack(cols), fmt=fmt, delimiter=",")
    data = buf.getvalue().encode()
    if path.name.endswith(".gz"):
        # mtime=0 and no file name in the header: identical bytes for identical data
        with open(path, "wb") as raw, gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0, compresslevel=9) as gz:
            gz.write(data)
    else:
        path.write_bytes(data)


def write_trials(trials: pd.DataFrame, path: Path | str) -> None:
    path = Path(path)
    df = trials.copy()
    for c in TRIAL_COLUMNS:
        if c not in df.columns:
            df[c] = ""
    df = df[list(TRIAL_COLUMNS)]
    df.to_csv(path, index=False, float_format="%.6g", lineterminator="\n")


def write_metadata(meta: dict[str, Any], path: Path | str) -> None:
    Path(path).write_text(yaml.safe_dump(meta, sort_keys=False), encoding="utf-8")


def write_pattern(spike_times_s: np.ndarray, path: Path | str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame({"spike_time_s": np.asarray(spike_times_s, float)}).to_csv(
        path, index=False, float_format="%.6f", lineterminator="\n")
