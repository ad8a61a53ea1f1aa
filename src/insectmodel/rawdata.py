"""The raw-recording format: reading and writing animal folders (see docs/raw-data-format.md).

In-memory objects:

* :class:`Trace` - one recorded trial: time (s), length (mm, relative to rest length),
  force (mN), stimulation channel (V), plus the sample rate.
* :class:`Animal` - metadata, trial sheet and the folder an animal lives in.

Every error raised while reading is a :class:`RawDataError` that names the file, the row or
line, and what is wrong.
"""

from __future__ import annotations

import csv
import datetime
import gzip
import io
import math
import os
import re
import stat
import zlib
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
MAX_REST_LENGTH_MM = 20.0  # longer "fibre lengths" are taken as a wrong unit (um for mm)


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
    trials: pd.DataFrame  # the usable rows of the trial sheet
    sheet_problems: list["SheetProblem"] = field(default_factory=list)  # rows left out, and why
    limits: "Limits | None" = None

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

    def trace_path(self, trial_id: str) -> Path:
        """The trial's trace file, checked to lie inside the animal folder (:func:`resolve_inside`)."""
        row = self.trial(trial_id)
        return resolve_inside(self.folder, row["file"], f"trial {trial_id!r} file", f"trial {trial_id!r}, column 'file'")

    def trace(self, trial_id: str) -> Trace:
        return read_trace(self.trace_path(trial_id), self.limits or DEFAULT_LIMITS, lever=self.lever)

    def pattern_path(self, name: str) -> Path:
        if not _PATTERN_NAME_RE.fullmatch(str(name)):
            raise RawDataError(self.folder / "trials.csv", None,
                               f"pattern name {name!r} is outside the pattern {PATTERN_NAME_PATTERN}")
        return resolve_inside(self.folder, f"patterns/{name}.csv", f"stimulation pattern {name!r}")

    def pattern(self, name: str) -> np.ndarray:
        return read_pattern(self.pattern_path(name), self.limits or DEFAULT_LIMITS)

    def stimulus_times(self, trial_id: str) -> np.ndarray:
        """Stimulus pulse times (s, trace time base) as written down in the trial sheet."""
        return stimulus_times_from_settings(self.trial(trial_id), self.pattern)


# ----------------------------------------------------------------------------------------------
# resource limits and safe names


@dataclass(frozen=True)
class Limits:
    """Resource limits of the readers (config ``validation.limits``; docs/raw-data-format.md).

    The defaults are about 100 times the largest file of the shipped animals (58 401 rows, 1.8 MB
    decompressed) and keep one reader below about 0.5 GiB of memory.
    """

    max_file_bytes: int = 64 * 2**20  # any one file of an animal folder, as stored
    max_decompressed_bytes: int = 128 * 2**20  # a .csv.gz trace after decompression
    max_rows_per_trace: int = 2_000_000
    max_text_file_bytes: int = 4 * 2**20  # metadata.yaml, trials.csv, patterns/*.csv
    yaml_max_depth: int = 16  # nesting of mappings/sequences in metadata.yaml
    yaml_max_aliases: int = 32  # alias (*name) uses in metadata.yaml
    yaml_max_nodes: int = 10_000  # nodes of metadata.yaml after alias expansion
    max_seconds_per_folder: float = 300.0  # validation time of one folder

    @classmethod
    def from_config(cls, section: dict | None) -> "Limits":
        section = dict(section or {})
        unknown = set(section) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown validation limit(s): {', '.join(sorted(unknown))}")
        return cls(**section)


DEFAULT_LIMITS = Limits()

# Folder (animal) names the workflow can carry: Snakemake wildcards, file names, HTML ids.
ANIMAL_NAME_PATTERN = r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}"
_ANIMAL_NAME_RE = re.compile(ANIMAL_NAME_PATTERN)
# Names of stimulation patterns (patterns/<name>.csv)
PATTERN_NAME_PATTERN = r"[A-Za-z0-9][A-Za-z0-9_.-]{0,127}"
_PATTERN_NAME_RE = re.compile(PATTERN_NAME_PATTERN)
_CONTROL_BYTES = re.compile(rb"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")


def animal_name_problem(name: str) -> str | None:
    """Why ``name`` cannot be an animal folder name (None = fine)."""
    if _ANIMAL_NAME_RE.fullmatch(name):
        return None
    return (f"folder name {name!r} is outside the allowed pattern {ANIMAL_NAME_PATTERN} (ASCII letters, digits, "
            "'_' and '-', starting with a letter or digit, at most 64 characters): the workflow cannot carry it "
            "in file names and wildcards; rename the folder")


def _line_col(data: bytes, offset: int) -> str:
    line = data.count(b"\n", 0, offset) + 1
    col = offset - (data.rfind(b"\n", 0, offset) + 1) + 1
    return f"line {line}, column {col}"


def _decode_utf8(path: Path, data: bytes, what: str) -> str:
    """Strict UTF-8 (a leading byte-order mark is dropped); errors name line and column of the byte."""
    m = _CONTROL_BYTES.search(data)
    if m:
        raise RawDataError(path, _line_col(data, m.start()),
                           f"{what} holds binary byte 0x{data[m.start()]:02x}; expected UTF-8 text (not a text file, "
                           "or a corrupt one?)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RawDataError(path, _line_col(data, exc.start),
                           f"{what} is not UTF-8 text: byte 0x{data[exc.start]:02x} cannot be decoded "
                           "(save the file as UTF-8)") from None
    return text[1:] if text.startswith("\ufeff") else text


def check_file(path: Path, limit: int, what: str) -> int:
    """Size of ``path`` after checking that it is a regular file of at most ``limit`` bytes."""
    try:
        st = path.stat()
    except OSError as exc:
        raise RawDataError(path, None, f"{what} cannot be read ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = "a directory" if stat.S_ISDIR(st.st_mode) else "not a regular file (device, pipe or socket)"
        raise RawDataError(path, None, f"{what} is {kind}; expected a file")
    if st.st_size > limit:
        raise RawDataError(path, None, f"{what} is {st.st_size} bytes, more than the limit of {limit} bytes "
                                       "(validation.limits)")
    return st.st_size


def _read_limited(path: Path, limit: int, what: str) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes."""
    check_file(path, limit, what)
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise RawDataError(path, None, f"{what} cannot be read ({exc.strerror or exc})") from None
    if len(data) > limit:
        raise RawDataError(path, None, f"{what} is more than the limit of {limit} bytes (validation.limits)")
    return data


def resolve_inside(folder: Path | str, relative: str, what: str = "file", where: str | None = None) -> Path:
    """``folder / relative`` after checking that it stays inside ``folder``.

    Refused: empty, absolute paths, ``..`` components, backslashes, and a symlink anywhere on the
    way (a symlinked file or sub-folder could leave the folder, and Snakemake would not track it).
    """
    folder = Path(folder)
    rel = str(relative)
    sheet = folder / "trials.csv"
    if rel.strip() == "":
        raise RawDataError(sheet, where, f"{what}: empty path")
    if "\\" in rel or "\x00" in rel:
        raise RawDataError(sheet, where, f"{what} {rel!r}: backslash or NUL in the path; use '/' separators")
    p = Path(rel)
    if p.is_absolute():
        raise RawDataError(sheet, where, f"{what} {rel!r} is an absolute path; paths must be relative to the animal "
                                         "folder")
    if ".." in p.parts:
        raise RawDataError(sheet, where, f"{what} {rel!r} contains '..'; paths must stay inside the animal folder")
    cur = folder
    for part in p.parts:
        cur = cur / part
        if cur.is_symlink():
            try:
                target = os.readlink(cur)
            except OSError:
                target = "?"
            raise RawDataError(cur, None, f"{what} {rel!r}: {cur.relative_to(folder)} is a symbolic link "
                                          f"(to {target!r}); symlinks are not followed, copy the file into the folder")
    return cur


# ----------------------------------------------------------------------------------------------
# discovery


def _folder_candidates(raw_dir: Path) -> list[Path]:
    return sorted(p for p in raw_dir.iterdir() if not p.name.startswith((".", "_"))
                  and (p.is_dir() or p.is_symlink()))


def discover_animals(raw_dir: Path | str) -> list[str]:
    """Animal ids = sub-folders of ``raw_dir`` with a name the workflow can carry, sorted.

    Hidden (``.``/``_``) folders and files are ignored; folders with other names and symlinked
    folders are not animals: :func:`discover_rejected_folders` lists them with the reason.
    """
    raw_dir = Path(raw_dir)
    if not raw_dir.is_dir():
        return []
    return sorted(p.name for p in _folder_candidates(raw_dir)
                  if not p.is_symlink() and animal_name_problem(p.name) is None)


def discover_rejected_folders(raw_dir: Path | str) -> list[tuple[str, str]]:
    """(name, reason) of the sub-folders of ``raw_dir`` that :func:`discover_animals` leaves out."""
    raw_dir = Path(raw_dir)
    if not raw_dir.is_dir():
        return []
    out = []
    for p in _folder_candidates(raw_dir):
        problem = animal_name_problem(p.name)
        if problem is None and p.is_symlink():
            problem = (f"folder {p.name!r} is a symbolic link (to {os.readlink(p)!r}); animal folders must be real "
                       "folders inside the raw-data folder")
        if problem is not None:
            out.append((p.name, problem))
    return out


# ----------------------------------------------------------------------------------------------
# reading: metadata


class _LimitedLoader(yaml.SafeLoader):
    """Safe YAML loader with bounded nesting and alias expansion; dates stay strings."""

    limits: Limits = DEFAULT_LIMITS

    def __init__(self, stream, limits: Limits):
        super().__init__(stream)
        self.limits = limits
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > self.limits.yaml_max_aliases:
                mark = self.peek_event().start_mark
                raise _YamlLimit(mark, f"more than {self.limits.yaml_max_aliases} aliases (*name); refused "
                                       "(alias bomb?)")
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > self.limits.yaml_max_depth:
                mark = self.peek_event().start_mark
                raise _YamlLimit(mark, f"nested deeper than {self.limits.yaml_max_depth} levels; refused")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


# plain scalars that look like dates stay strings (the date check below reports impossible dates;
# PyYAML's own constructor raises a bare ValueError on 2009-13-45)
_LimitedLoader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:timestamp"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}


class _YamlLimit(Exception):
    def __init__(self, mark, problem):
        super().__init__(problem)
        self.mark = mark
        self.problem = problem


def _expanded_size(node, limit: int) -> int:
    """Number of nodes of the document with every alias expanded (stops counting past ``limit``)."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(n) -> int:
        key = id(n)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise _YamlLimit(n.start_mark, "recursive alias (an anchor used inside itself); refused")
        active.add(key)
        total = 1
        if isinstance(n, yaml.SequenceNode):
            for c in n.value:
                total += size(c)
                if total > limit:
                    break
        elif isinstance(n, yaml.MappingNode):
            for k, v in n.value:
                total += size(k) + size(v)
                if total > limit:
                    break
        active.discard(key)
        sizes[key] = min(total, limit + 1)
        return sizes[key]

    return size(node)


def safe_yaml_load(text: str, path: Path | str, limits: Limits = DEFAULT_LIMITS) -> Any:
    """``yaml.safe_load`` with bounded nesting, aliases and expanded size; errors are RawDataError."""
    path = Path(path)
    loader = _LimitedLoader(text, limits)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        n = _expanded_size(node, limits.yaml_max_nodes)
        if n > limits.yaml_max_nodes:
            raise _YamlLimit(node.start_mark, f"expands to more than {limits.yaml_max_nodes} nodes through aliases; "
                                              "refused (alias bomb?)")
        return loader.construct_document(node)
    except _YamlLimit as exc:
        raise RawDataError(path, f"line {exc.mark.line + 1}, column {exc.mark.column + 1}",
                           f"YAML {exc.problem} (validation.limits)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else None
        raise RawDataError(path, where, f"not valid YAML ({getattr(exc, 'problem', None) or exc})") from None
    except (ValueError, TypeError, RecursionError) as exc:  # constructor errors PyYAML does not wrap
        raise RawDataError(path, None, f"YAML value cannot be constructed ({type(exc).__name__}: {exc})") from None
    finally:
        loader.dispose()


_DATE_RE = re.compile(r"(\d{4})-(\d{2})-(\d{2})")
EARLIEST_RECORDING_DATE = datetime.date(1900, 1, 1)


def metadata_problems(meta: dict[str, Any], path: Path | str) -> list[RawDataError]:
    """Every problem of a parsed metadata mapping (types and values; see docs/raw-data-format.md)."""
    path = Path(path)
    out: list[RawDataError] = []

    def err(key, problem):
        out.append(RawDataError(path, f"key {key!r}", problem))

    missing = [k for k in METADATA_REQUIRED if k not in meta]
    if missing:
        out.append(RawDataError(path, None, f"missing required key(s): {', '.join(missing)}"))
    for k in meta:
        if not isinstance(k, str):
            out.append(RawDataError(path, None, f"key {k!r} is not a string"))
    aid = meta.get("animal_id")
    if "animal_id" in meta and (isinstance(aid, bool) or not isinstance(aid, (str, int)) or str(aid).strip() == ""):
        err("animal_id", f"must be a non-empty string, got {aid!r}")
    for k in ("species", "leg", "experimenter"):
        if k in meta and (not isinstance(meta[k], str) or meta[k].strip() == ""):
            err(k, f"must be a non-empty string, got {type(meta[k]).__name__} {meta[k]!r}")
    for k in ("muscle", "notes"):
        if meta.get(k) is not None and not isinstance(meta[k], str):
            err(k, f"must be a string, got {type(meta[k]).__name__} {meta[k]!r}")
    if "date" in meta:
        d = meta["date"]
        m = _DATE_RE.fullmatch(d) if isinstance(d, str) else None
        if m is None:
            err("date", f"must be an ISO date YYYY-MM-DD, got {d!r}")
        else:
            try:
                day = datetime.date(int(m[1]), int(m[2]), int(m[3]))
            except ValueError as exc:
                err("date", f"impossible date {d!r} ({exc})")
            else:
                today = datetime.date.today()
                if not (EARLIEST_RECORDING_DATE <= day <= today):
                    err("date", f"date {d} lies outside {EARLIEST_RECORDING_DATE} .. today ({today})")
    if "rest_length_mm" in meta:
        rl = meta["rest_length_mm"]
        if rl is not None and (isinstance(rl, bool) or not isinstance(rl, (int, float))
                               or not math.isfinite(rl) or not rl > 0):
            err("rest_length_mm", f"must be a positive finite number (mm) or null, got {rl!r}")
        elif rl is not None and rl > MAX_REST_LENGTH_MM:
            err("rest_length_mm", f"{rl:g} mm is implausible for a muscle fibre length (> {MAX_REST_LENGTH_MM:g} mm; "
                                  "stick insect extensor about 1.4 mm): wrong unit (um?)")
    if "source" in meta:
        src = meta["source"]
        if not isinstance(src, dict) or src.get("kind") not in ("recorded", "synthetic"):
            err("source", "must be a mapping with kind 'recorded' or 'synthetic'")
        elif src["kind"] == "synthetic":
            lacking = [k for k in ("generator", "version", "seed") if k not in src]
            if lacking:
                err("source", f"synthetic source lacks {', '.join(lacking)}")
            else:
                if not isinstance(src["generator"], str):
                    err("source", f"generator must be a string, got {src['generator']!r}")
                if isinstance(src["seed"], bool) or not isinstance(src["seed"], int):
                    err("source", f"seed must be an integer, got {src['seed']!r}")
    lever = meta.get("lever")
    nested = [(f"lever.{k}", v) for k, v in lever.items()] if isinstance(lever, dict) else []
    for key, value in list(meta.items()) + nested:
        if isinstance(value, str) and value.startswith(TEMPLATE_MARK):
            err(key, f"template field not filled in ({value})")
    if "lever" in meta and not any(isinstance(v, str) and v.startswith(TEMPLATE_MARK) for _, v in nested):
        try:
            check_lever(meta["lever"], path)
        except RawDataError as exc:
            out.append(exc)
    return out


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


def load_metadata(path: Path | str, limits: Limits = DEFAULT_LIMITS) -> tuple[dict[str, Any], list[RawDataError]]:
    """Parse metadata.yaml: (mapping, every problem). Raises RawDataError only if it cannot be parsed."""
    path = Path(path)
    if not path.exists() and not path.is_symlink():
        raise RawDataError(path, None, "metadata file is missing")
    if path.is_symlink():
        raise RawDataError(path, None, "metadata file is a symbolic link; symlinks are not followed")
    data = _read_limited(path, limits.max_text_file_bytes, "metadata file")
    meta = safe_yaml_load(_decode_utf8(path, data, "metadata file"), path, limits)
    if not isinstance(meta, dict):
        raise RawDataError(path, None, "expected a mapping of keys to values")
    return meta, metadata_problems(meta, path)


def read_metadata(path: Path | str, limits: Limits = DEFAULT_LIMITS) -> dict[str, Any]:
    meta, problems = load_metadata(path, limits)
    if problems:
        raise problems[0]
    return meta


# ----------------------------------------------------------------------------------------------
# reading: trial sheet


@dataclass
class SheetProblem:
    """One problem of a trial-sheet row (the row's trial is rejected) or of the whole sheet."""

    line: int  # 1-based line of the file (0 = the whole sheet)
    trial_id: str  # the row's trial id ('' where there is none)
    where: str
    problem: str

    def error(self, path: Path | str) -> RawDataError:
        return RawDataError(path, self.where, self.problem)


def parse_trials(path: Path | str, limits: Limits = DEFAULT_LIMITS) -> tuple[pd.DataFrame, list[SheetProblem]]:
    """Read a trial sheet: (every row, typed; every problem).

    Raises :class:`RawDataError` only when the sheet as a whole cannot be read (missing, not text,
    not CSV, no header). Row problems (unknown protocol, missing or impossible setting, duplicate
    id/order/file) are returned with the row's line and trial id; a row with problems keeps NaN in
    the columns that could not be read. The sheet's row ``i`` is file line ``line_of[i]``.
    """
    path = Path(path)
    if not path.exists() and not path.is_symlink():
        raise RawDataError(path, None, "trial sheet is missing")
    if path.is_symlink():
        raise RawDataError(path, None, "trial sheet is a symbolic link; symlinks are not followed")
    data = _read_limited(path, limits.max_text_file_bytes, "trial sheet")
    if not data.strip():
        raise RawDataError(path, None, "trial sheet is empty")
    text = _decode_utf8(path, data, "trial sheet")
    problems: list[SheetProblem] = []
    records, lines, field_problems = [], [], []
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    header = None
    prev = 0
    try:
        for rec in reader:
            line = prev + 1  # physical line where the record starts (quoted fields may span lines)
            prev = reader.line_num
            if header is None:
                header = [h.strip() for h in rec]
                dup = sorted({h for h in header if header.count(h) > 1 and h})
                if dup:
                    raise RawDataError(path, "header (line 1)", f"duplicated column(s): {', '.join(dup)}")
                missing = [c for c in TRIAL_COLUMNS if c not in header and c != "notes"]
                if missing:
                    raise RawDataError(path, "header (line 1)", f"missing column(s): {', '.join(missing)}")
                continue
            if not rec or all(c.strip() == "" for c in rec):
                continue
            if len(rec) != len(header):
                field_problems.append((len(records), f"row has {len(rec)} fields, the header {len(header)}"))
                rec = (rec + [""] * len(header))[:len(header)]
            records.append(rec)
            lines.append(line)
    except csv.Error as exc:
        raise RawDataError(path, f"line {reader.line_num}", f"cannot be parsed as CSV ({exc})") from None
    if not records:
        raise RawDataError(path, None, "trial sheet has a header but no trials")
    df = pd.DataFrame(records, columns=header, dtype=str)
    if "notes" not in df.columns:
        df["notes"] = ""
    out = df[list(TRIAL_COLUMNS)].copy().reset_index(drop=True)
    for c in TRIAL_COLUMNS:
        out[c] = out[c].str.strip() if c != "notes" else out[c]
    out["line"] = lines
    row_problem: dict[int, list[SheetProblem]] = {}

    def bad(i, where, problem):
        p = SheetProblem(lines[i], out.at[i, "trial_id"], where, problem)
        problems.append(p)
        row_problem.setdefault(i, []).append(p)

    for i, problem in field_problems:
        bad(i, f"line {lines[i]}", problem)
    for col in TRIAL_COLUMNS:  # unfilled template fields of insectmodel import-ddf
        for i, v in enumerate(out[col]):
            if isinstance(v, str) and v.strip().startswith(TEMPLATE_MARK):
                bad(i, f"line {lines[i]}, column {col!r}", f"template field not filled in ({v.strip()})")
    for col in NUMERIC_TRIAL_COLUMNS:
        values = []
        for i, v in enumerate(out[col]):
            if v == "":
                values.append(math.nan)
                continue
            try:
                x = float(v)
            except ValueError:
                bad(i, f"line {lines[i]}, column {col!r}", f"not a number: {v!r}")
                x = math.nan
            else:
                if not math.isfinite(x):
                    bad(i, f"line {lines[i]}, column {col!r}", f"not a finite number: {v!r}")
                    x = math.nan
            values.append(x)
        out[col] = np.array(values, dtype=float)
    for i, row in out.iterrows():
        _row_problems(i, row, lambda col, problem, i=i: bad(i, f"line {lines[i]}" + (f", column {col!r}" if col
                                                                                      else ""), problem))
    for col, what in (("trial_id", "trial id"), ("order", "session order"), ("file", "trace file")):
        vals = out[col]
        ok = vals.notna() & (vals.astype(str) != "") & (vals.astype(str) != "nan")
        if col == "file":
            vals = vals.map(lambda s: os.path.normpath(s) if s else s)
        dupl = vals[ok & vals.duplicated(keep=False)]
        for v, idx in dupl.groupby(dupl).groups.items():
            idx = list(idx)
            ids = ", ".join(f"{out.at[j, 'trial_id']!r} (line {lines[j]})" for j in idx)
            shown = f"{v:g}" if isinstance(v, float) else repr(v)
            for j in idx:
                bad(j, f"line {lines[j]}, column {col!r}", f"duplicate {what} {shown}: named by the rows {ids}")
    out.attrs["row_problems"] = {i: [p.problem for p in ps] for i, ps in row_problem.items()}
    problems.sort(key=lambda p: p.line)
    return out, problems


def _row_problems(i: int, row: pd.Series, bad) -> None:
    """Format and protocol checks of one trial-sheet row (see the table in docs/raw-data-format.md)."""
    if row["trial_id"] == "":
        bad("trial_id", "empty trial id")
    elif not _PATTERN_NAME_RE.fullmatch(row["trial_id"]):
        bad("trial_id", f"trial id {row['trial_id']!r} is outside the pattern {PATTERN_NAME_PATTERN}")
    o = row["order"]
    if math.isnan(o):
        bad("order", "session order is required (an integer >= 1)")
    elif o < 1 or o != int(o):
        bad("order", f"session order must be an integer >= 1, got {o:g}")
    if row["file"] == "":
        bad("file", "trace file is required")
    elif not row["file"].lower().endswith(TRACE_SUFFIXES):
        bad("file", f"unsupported trace file type {row['file']!r}; expected one of {', '.join(TRACE_SUFFIXES)}")
    protocol, kind = row["protocol"], row["stim_kind"]
    if protocol not in PROTOCOLS:
        bad("protocol", f"unknown protocol {protocol!r}; expected one of {', '.join(PROTOCOLS)}")
    if kind not in STIM_KINDS:
        bad("stim_kind", f"unknown stimulation kind {kind!r}; expected one of {', '.join(STIM_KINDS)}")

    def blank(c):
        v = row[c]
        return (isinstance(v, float) and math.isnan(v)) or (isinstance(v, str) and v == "")

    def need(*cols):
        for c in cols:
            if blank(c):
                bad(c, f"required for protocol {protocol!r} with stim_kind {kind!r}")

    def positive(*cols):
        for c in cols:
            if not blank(c) and not row[c] > 0:
                bad(c, f"must be > 0, got {row[c]:g}")

    for c in ("stim_onset_s", "stim_duration_s", "release_time_s", "counter_force_mN"):
        if not blank(c) and row[c] < 0:
            bad(c, f"must be >= 0, got {row[c]:g}")
    positive("stim_pulse_width_ms", "stim_frequency_hz", "stim_duration_s", "counter_force_rel")
    if kind == "single_pulse":
        need("stim_onset_s", "stim_pulse_width_ms")
    elif kind == "train":
        need("stim_onset_s", "stim_frequency_hz", "stim_pulse_width_ms", "stim_duration_s")
        f, w = row["stim_frequency_hz"], row["stim_pulse_width_ms"]
        if f > 0 and w > 0 and w * 1e-3 * f >= 1:
            bad("stim_pulse_width_ms", f"pulses of {w:g} ms at {f:g} Hz overlap (width x frequency = "
                                       f"{w * 1e-3 * f:.3g} >= 1)")
    elif kind == "pattern":
        need("stim_onset_s", "stim_pattern", "stim_pulse_width_ms")
        name = row["stim_pattern"]
        if name and not _PATTERN_NAME_RE.fullmatch(name):
            bad("stim_pattern", f"pattern name {name!r} is outside the pattern {PATTERN_NAME_PATTERN} (a name, not a "
                                "path: the file is patterns/<name>.csv)")
    expected = {
        "isometric_twitch": ("single_pulse",),
        "isometric_train": ("train",),
        "force_length": ("train",),
        "quick_release": ("train",),
        "physiological_isometric": ("pattern",),
        "physiological_isotonic": ("pattern",),
        "passive_stretch": ("train", "none", "single_pulse"),
    }.get(protocol)
    if expected is not None and kind in STIM_KINDS and kind not in expected:
        bad("stim_kind", f"protocol {protocol!r} needs stim_kind {' or '.join(expected)}, got {kind!r}")
    if protocol == "force_length":
        need("length_offset_mm")
    if protocol == "quick_release":
        need("counter_force_rel", "release_time_s")
    if protocol == "physiological_isotonic":
        need("counter_force_mN", "release_time_s")


def read_trials(path: Path | str, limits: Limits = DEFAULT_LIMITS) -> pd.DataFrame:
    """Read and type-check a trial sheet; raises the first problem. Row numbers are 1-based file lines."""
    path = Path(path)
    out, problems = parse_trials(path, limits)
    if problems:
        raise problems[0].error(path)
    out = out.drop(columns=["line"])
    out["order"] = out["order"].astype(int)
    return out


def usable_trials(trials: pd.DataFrame) -> pd.DataFrame:
    """The rows of :func:`parse_trials` without problems, typed as :func:`read_trials` returns them."""
    bad_rows = set(trials.attrs.get("row_problems", {}))
    out = trials[[i not in bad_rows for i in trials.index]].drop(columns=["line"]).reset_index(drop=True)
    out.attrs = {}
    out["order"] = out["order"].astype(int)
    return out


# ----------------------------------------------------------------------------------------------
# reading: traces and patterns


def _trace_bytes(path: Path, limits: Limits) -> bytes:
    """The (decompressed) bytes of a CSV trace, within the size limits."""
    raw = _read_limited(path, limits.max_file_bytes, "trace file")
    if not raw:
        raise RawDataError(path, None, "trace file is empty")
    if not path.name.endswith(".gz"):
        return raw
    cap = limits.max_decompressed_bytes
    try:
        d = zlib.decompressobj(wbits=16 + zlib.MAX_WBITS)
        out = bytearray()
        data = raw
        while data:
            out += d.decompress(data, cap + 1 - len(out))
            if len(out) > cap:
                raise RawDataError(path, None, f"decompresses to more than the limit of {cap} bytes "
                                               "(validation.limits.max_decompressed_bytes); gzip bomb?")
            data = d.unconsumed_tail
            if not data and d.eof and d.unused_data:  # a multi-member gzip file
                data, d = d.unused_data, zlib.decompressobj(wbits=16 + zlib.MAX_WBITS)
        if not d.eof:
            raise RawDataError(path, None, "cannot be read (compressed stream ends early); truncated or corrupt "
                                           "compressed file?")
    except zlib.error as exc:
        raise RawDataError(path, None, f"cannot be read ({exc}); truncated or corrupt compressed file?") from None
    return bytes(out)


def read_csv_trace(path: Path | str, limits: Limits = DEFAULT_LIMITS) -> Trace:
    path = Path(path)
    if not path.exists() and not path.is_symlink():
        raise RawDataError(path, None, "trace file is missing")
    data = _trace_bytes(path, limits)
    if not data.strip():
        raise RawDataError(path, None, "trace file is empty")
    _decode_utf8(path, data, "trace")  # binary bytes / non-UTF-8 named by line and column
    bom = data.startswith(b"\xef\xbb\xbf")
    if bom:
        data = data[3:]
    n_rows = data.rstrip(b"\r\n").count(b"\n")  # data rows below the header
    if n_rows > limits.max_rows_per_trace:
        raise RawDataError(path, None, f"{n_rows} rows, more than the limit of {limits.max_rows_per_trace} "
                                       "(validation.limits.max_rows_per_trace)")
    end = data.find(b"\n")
    header_line = (data if end < 0 else data[:end]).decode("utf-8").rstrip("\r")
    header = [h.strip() for h in header_line.split(",")]
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise RawDataError(path, "header (line 1)", f"duplicated column(s) {', '.join(dup)}; each column once: "
                                                    f"{','.join(TRACE_COLUMNS)}")
    missing = [c for c in TRACE_COLUMNS if c not in header]
    if missing:
        raise RawDataError(path, "header (line 1)",
                           f"missing column(s) {', '.join(missing)}; expected {','.join(TRACE_COLUMNS)} "
                           f"(found {header_line[:200]!r})")
    body = b"" if end < 0 else data[end + 1:]
    if not body.strip():
        raise RawDataError(path, None, "trace has a header but no samples")
    blank = re.search(rb"\n[ \t\r]*\n", b"\n" + body.rstrip(b" \t\r\n"))
    if blank:
        line = body.count(b"\n", 0, blank.start()) + 2
        raise RawDataError(path, f"line {line}", "blank line inside the samples")
    kw = dict(header=0, quoting=csv.QUOTE_NONE, skip_blank_lines=True, engine="c")
    try:
        df = pd.read_csv(io.BytesIO(data), dtype=np.float64, keep_default_na=False, na_values=["nan", "NaN"], **kw)
        numeric = True
    except (ValueError, pd.errors.ParserError) as exc:
        m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(exc))
        if m:  # pandas counts file lines from the header (line 1)
            raise RawDataError(path, f"line {m[2]}", f"row has {m[3]} fields, the header {m[1]}") from None
        try:
            df = pd.read_csv(io.BytesIO(data), dtype=str, keep_default_na=False, **kw)
        except (ValueError, pd.errors.ParserError) as exc2:
            raise RawDataError(path, None, f"cannot be parsed as CSV ({exc2})") from None
        short = np.flatnonzero(df.isna().to_numpy().any(axis=1))  # a missing field (an empty one is '')
        if short.size:
            raise RawDataError(path, f"line {int(short[0]) + 2}",
                               f"row has fewer fields than the header ({len(header)})")
        numeric = False
    df.columns = header
    if len(df) != n_rows:
        raise RawDataError(path, None, f"{len(df)} samples parsed from {n_rows} lines; rows with too few fields?")
    if df.empty:
        raise RawDataError(path, None, "trace has a header but no samples")
    if numeric:
        arrays = {col: df[col].to_numpy(dtype=float, copy=True) for col in TRACE_COLUMNS}
    else:
        arrays = {}
        for col in TRACE_COLUMNS:
            s = df[col].fillna("").astype(str)
            values = pd.to_numeric(s, errors="coerce").to_numpy(dtype=float, copy=True)
            nan = np.isnan(values)
            bad = np.flatnonzero(nan & (s.str.strip().str.lower() != "nan").to_numpy()) if nan.any() else nan[:0]
            if bad.size:
                i = int(bad[0])
                if s.iloc[i] == "":
                    k = _nth_line(data, i + 2).count(b",") + 1
                    if k != len(header):
                        raise RawDataError(path, f"line {i + 2}", f"row has {k} fields, the header {len(header)}")
                raise RawDataError(path, f"line {i + 2}, column {col!r}",
                                   f"not a number: {s.iloc[i][:40]!r}" + (f" ({bad.size} such values)"
                                                                         if bad.size > 1 else ""))
            arrays[col] = values
    tr = Trace(arrays["time_s"], arrays["length_mm"], arrays["force_mN"], arrays["stim_V"], str(path))
    tr.settings["time_decimals"] = _decimals(body)
    if bom:
        tr.settings["bom"] = True
    return tr


def _nth_line(data: bytes, n: int) -> bytes:
    """Line ``n`` (1-based) of ``data`` (error path only: linear scan)."""
    start = 0
    for _ in range(n - 1):
        start = data.find(b"\n", start) + 1
        if start == 0:
            return b""
    end = data.find(b"\n", start)
    return data[start:end if end >= 0 else len(data)].rstrip(b"\r")


def _decimals(body: bytes) -> int | None:
    """Decimals printed in the first time value (the time resolution of the file)."""
    first = body[:body.find(b"\n") if b"\n" in body else len(body)].split(b",")[0].strip()
    if b"e" in first.lower():
        return None
    return len(first.split(b".")[1]) if b"." in first else 0


def read_trace(path: Path | str, limits: Limits = DEFAULT_LIMITS, lever: dict[str, Any] | None = None) -> Trace:
    """Read a trace file of any supported kind (.csv, .csv.gz, .ddf) within ``limits``.

    ``lever`` (the animal metadata's ``lever`` mapping) applies to .ddf files only: CSV traces
    already hold length relative to rest length.
    """
    path = Path(path)
    if path.suffix.lower() == ".ddf":
        from insectmodel.ddf import read_ddf  # local import: ddf depends on this module

        if not path.exists() and not path.is_symlink():
            raise RawDataError(path, None, "trace file is missing")
        check_file(path, limits.max_file_bytes, "trace file")
        trace = read_ddf(path, **(lever or {})).trace
        if trace.n > limits.max_rows_per_trace:
            raise RawDataError(path, None, f"{trace.n} samples, more than the limit of {limits.max_rows_per_trace} "
                                           "(validation.limits.max_rows_per_trace)")
        return trace
    if path.name.endswith(".csv") or path.name.endswith(".csv.gz"):
        return read_csv_trace(path, limits)
    raise RawDataError(path, None, f"unsupported trace file type; expected one of {', '.join(TRACE_SUFFIXES)}")


def read_pattern(path: Path | str, limits: Limits = DEFAULT_LIMITS) -> np.ndarray:
    """Spike times (s) of a pattern file: finite, >= 0, strictly increasing, at least one."""
    path = Path(path)
    if not path.exists() and not path.is_symlink():
        raise RawDataError(path, None, "stimulation pattern file is missing")
    data = _read_limited(path, limits.max_text_file_bytes, "stimulation pattern file")
    text = _decode_utf8(path, data, "stimulation pattern file")
    lines = text.splitlines()
    if not lines or lines[0].strip() != "spike_time_s":
        raise RawDataError(path, "header (line 1)", "missing column 'spike_time_s' (expected exactly that header)")
    times = []
    for i, s in enumerate(lines[1:], start=2):
        s = s.strip()
        if s == "":
            continue
        try:
            t = float(s)
        except ValueError:
            raise RawDataError(path, f"line {i}", f"spike time is not a number: {s[:40]!r}") from None
        if not math.isfinite(t):
            raise RawDataError(path, f"line {i}", f"spike time is not a finite number: {s!r}")
        if t < 0:
            raise RawDataError(path, f"line {i}", f"spike time {t:g} s is negative; times count from the pattern start")
        if times and t <= times[-1][0]:
            raise RawDataError(path, f"line {i}", f"spike times must be strictly increasing ({times[-1][0]:g} s on "
                                                  f"line {times[-1][1]}, then {t:g} s)")
        times.append((t, i))
    if not times:
        raise RawDataError(path, None, "pattern has a header but no spike times")
    return np.array([t for t, _ in times], dtype=float)


def read_animal(folder: Path | str, limits: Limits = DEFAULT_LIMITS) -> Animal:
    """Read metadata and trial sheet of one animal folder (traces are read on demand).

    Trial-sheet rows with problems are left out of ``Animal.trials`` and listed in
    ``Animal.sheet_problems`` (validation rejects their trials and says why); a folder whose
    metadata or sheet as a whole cannot be used raises :class:`RawDataError`.
    """
    folder = Path(folder)
    if folder.is_symlink():
        raise RawDataError(folder, None, "animal folder is a symbolic link; symlinks are not followed")
    if not folder.is_dir():
        raise RawDataError(folder, None, "animal folder does not exist")
    meta = read_metadata(folder / "metadata.yaml", limits)
    if str(meta["animal_id"]) != folder.name:
        raise RawDataError(folder / "metadata.yaml", "key 'animal_id'",
                           f"animal_id {meta['animal_id']!r} does not match the folder name {folder.name!r}")
    parsed, problems = parse_trials(folder / "trials.csv", limits)
    return Animal(folder, meta, usable_trials(parsed), problems, limits)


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


def write_trace(trace: Trace, path: Path | str, decimals: dict[str, int] | None = None,
                compresslevel: int = 9) -> None:
    """Write a trace as CSV (gzip if the name ends in .gz), byte-reproducibly.

    ``decimals`` sets the printed precision per column (defaults: time 6, length 5, force 4,
    stim 2), which is the recording resolution of the file.  ``compresslevel`` (gzip only): 9 for
    recordings (raw_data); a lower level gives the same decompressed bytes at a fraction of the CPU
    (the workflow's own intermediate recordings, issue 16).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    dec = {"time_s": 6, "length_mm": 5, "force_mN": 4, "stim_V": 2}
    dec.update(decimals or {})
    cols = [np.asarray(getattr(trace, c), dtype=float) for c in TRACE_COLUMNS]
    fmt = ",".join(f"%.{dec[c]}f" for c in TRACE_COLUMNS)
    # the rows exactly as np.savetxt(fmt=fmt) prints them (the same %-format of the same floats), without
    # its per-row numpy overhead (issue 16: half the CPU of writing a recording)
    rows = np.column_stack(cols).tolist()
    data = (",".join(TRACE_COLUMNS) + "\n" + "".join([fmt % tuple(r) + "\n" for r in rows])).encode()
    if path.name.endswith(".gz"):
        # mtime=0 and no file name in the header: identical bytes for identical data
        with open(path, "wb") as raw, gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0,
                                                    compresslevel=compresslevel) as gz:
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


def raw_file_manifest(folder: Path | str) -> str:
    """Manifest of one animal folder: every regular file (symlinks are not followed, as the workflow's
    raw-file list), sorted, one line ``path<TAB>bytes<TAB>sha256`` with the path relative to the folder.
    The workflow's validation writes it; the animal's later jobs take it as their one raw-data input
    (issue 16). A file that cannot be read gets ``unreadable: <reason>`` as its hash."""
    import hashlib

    folder = Path(folder)
    lines = ["path\tbytes\tsha256"]
    for p in sorted(q for q in folder.rglob("*") if q.is_file() and not q.is_symlink()):
        rel = p.relative_to(folder).as_posix()
        try:
            h = hashlib.sha256()
            with open(p, "rb") as fh:
                for block in iter(lambda: fh.read(1 << 20), b""):
                    h.update(block)
            lines.append(f"{rel}\t{p.stat().st_size}\t{h.hexdigest()}")
        except OSError as exc:
            lines.append(f"{rel}\t\tunreadable: {exc.strerror or exc}")
    return "\n".join(lines) + "\n"
