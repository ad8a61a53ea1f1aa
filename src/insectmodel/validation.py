"""Validation of an animal folder: the first step of every animal in the workflow.

``validate_animal(folder)`` checks the folder against the raw-recording format
(docs/raw-data-format.md): required files and columns, every path inside the folder, resource
limits, types and values of the metadata, every setting of every trial against its protocol and
against its trace (stimulus onset and pulses, release time, length offset, .ddf protocol array),
units (time in ms, force in uN, length in um where the data decide it), monotonic time and a
consistent sample rate, NaN/inf, empty or truncated files, trials without a file and files that
no trial names; and it decides which analyses the animal's trials are sufficient for.

It never raises: every problem, including an unexpected exception of a reader, becomes a row of
the returned table (``severity`` = ``error`` or ``warning``) naming the file, the place in it
(line and column, trial id and sample, or .ddf line and channel) and the problem. A problem of a
trial rejects that trial; only problems of the folder as a whole (unreadable metadata or trial
sheet, a folder name the workflow cannot carry) or a folder left without the trials of any
analysis reject the animal. :func:`validate_animal_guarded` adds a hard time limit and survives a
crash of the reader process (the workflow uses it).

Command line: ``insectmodel validate raw_data/<animal> [--out table.tsv] [--config config/config.yaml]``.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import stat
import time
import traceback
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd

from insectmodel import rawdata
from insectmodel.rawdata import DEFAULT_LIMITS, Limits, RawDataError

VALIDATION_COLUMNS = ("animal", "severity", "check", "file", "where", "trial_id", "message")

# Which trials each analysis needs (thesis sections 3.2.4 and 5.2.1).
# name -> (description, predicate on the list of valid trial rows)
ANALYSES = {
    "passive_force": "one passive_stretch trial (eq 3.1)",
    "force_activation": "an isometric twitch or >= 3 isometric trains at distinct frequencies (eq 3.25)",
    "force_length": ">= 3 force_length lengths at each of >= 2 frequencies (eqs 3.26-3.29)",
    "series_elasticity": ">= 2 shortening quick releases (eqs 3.7/3.9)",
    "force_velocity": ">= 2 shortening quick releases at each of >= 2 frequencies (eqs 3.34/3.35)",
    "lengthening": ">= 1 lengthening quick release (counter_force_rel > 1, eq 3.33)",
    "physiological_isometric": ">= 1 physiological_isometric trial (chapter 5)",
    "physiological_isotonic": ">= 1 physiological_isotonic trial (chapter 5)",
}


@dataclass(frozen=True)
class Plausibility:
    """Bounds of the semantic checks (config ``validation.plausibility``); each message states its bound.

    Defaults from the thesis's preparation (section 3.2): forces of the extensor tibiae stay far below
    1000 mN (the shipped animals: at most 287 mN), the lever works within a few tenths of a mm of rest
    length (shipped: at most 0.47 mm), stimulation trains of 40-200 Hz with 0.5 ms pulses, lever
    recordings sampled at 200 Hz-10 kHz.
    """

    max_abs_force_mN: float = 1000.0
    max_abs_length_mm: float = 5.0
    min_sample_rate_hz: float = 50.0
    max_sample_rate_hz: float = 1.0e6
    max_stim_frequency_hz: float = 1000.0
    max_pulse_width_ms: float = 10.0
    stim_onset_tolerance_s: float = 0.002  # first stimulus pulse vs the sheet's onset (plus 2 samples)
    length_offset_tolerance_mm: float = 0.05  # lever length during stimulation vs length_offset_mm


@dataclass(frozen=True)
class ValidationSettings:
    """Everything ``validate_animal`` can be told (config section ``validation``)."""

    sample_interval_rtol: float = 0.01
    limits: Limits = DEFAULT_LIMITS
    plausibility: Plausibility = Plausibility()

    @classmethod
    def from_config(cls, section: dict | None) -> "ValidationSettings":
        section = dict(section or {})
        plaus = dict(section.get("plausibility") or {})
        unknown = set(plaus) - {f.name for f in fields(Plausibility)}
        if unknown:
            raise ValueError(f"unknown validation.plausibility key(s): {', '.join(sorted(unknown))}")
        return cls(sample_interval_rtol=float(section.get("sample_interval_rtol", 0.01)),
                   limits=Limits.from_config(section.get("limits")), plausibility=Plausibility(**plaus))


def _settings(s) -> ValidationSettings:
    if s is None:
        return ValidationSettings()
    if isinstance(s, ValidationSettings):
        return s
    if isinstance(s, dict):
        return ValidationSettings.from_config(s)
    return ValidationSettings(sample_interval_rtol=float(s))


@dataclass
class ValidationResult:
    animal: str
    rows: list[dict] = field(default_factory=list)
    sufficient: dict[str, bool] = field(default_factory=dict)
    rejected_trials: list[str] = field(default_factory=list)
    n_trials: int = 0
    folder: str = ""

    @property
    def valid(self) -> bool:
        """An animal is valid when its folder could be read and no error blocks every analysis."""
        folder_errors = [r for r in self.rows if r["severity"] == "error" and not r["trial_id"]]
        return not folder_errors and any(self.sufficient.values())

    def add(self, severity: str, check: str, file: str = "", where: str = "", message: str = "",
            trial_id: str = "") -> None:
        self.rows.append(dict(animal=self.animal, severity=severity, check=check, file=str(file), where=where or "",
                              trial_id=trial_id, message=message))

    def add_error(self, exc: RawDataError, check: str, trial_id: str = "") -> None:
        self.add("error", check, exc.path, exc.where or "", exc.problem, trial_id)

    def reject(self, trial_id: str) -> None:
        if trial_id not in self.rejected_trials:
            self.rejected_trials.append(trial_id)

    def table(self) -> pd.DataFrame:
        """All findings plus one `info` row per analysis saying whether the trials suffice."""
        rows = list(self.rows)
        for name, ok in self.sufficient.items():
            rows.append(dict(animal=self.animal, severity="info", check=f"sufficient:{name}", file="", where="",
                             trial_id="", message=("yes" if ok else "no") + f" - needs {ANALYSES[name]}"))
        return pd.DataFrame(rows, columns=list(VALIDATION_COLUMNS))

    def reasons(self, limit: int = 20) -> list[str]:
        """The errors as one line each: '[trial] file, where: problem' (file relative to the folder)."""
        out = []
        for r in self.rows:
            if r["severity"] != "error":
                continue
            f = r["file"]
            if self.folder and f.startswith(self.folder.rstrip("/") + "/"):
                f = f[len(self.folder.rstrip("/")) + 1:]
            place = ", ".join(x for x in (f, r["where"]) if x)
            who = f"trial {r['trial_id']}: " if r["trial_id"] else ""
            out.append(f"{who}{place}: {r['message']}" if place else f"{who}{r['message']}")
        if len(out) > limit:
            out = out[:limit] + [f"... and {len(out) - limit} more (see the validation table)"]
        return out

    def status(self) -> dict:
        return {
            "animal": self.animal,
            "valid": self.valid,
            "n_trials": self.n_trials,
            "n_errors": sum(r["severity"] == "error" for r in self.rows),
            "n_warnings": sum(r["severity"] == "warning" for r in self.rows),
            "rejected_trials": sorted(self.rejected_trials),
            "sufficient": dict(self.sufficient),
            "reasons": self.reasons(),
        }

    def to_dict(self) -> dict:
        return {"animal": self.animal, "rows": self.rows, "sufficient": self.sufficient,
                "rejected_trials": self.rejected_trials, "n_trials": self.n_trials, "folder": self.folder}

    @classmethod
    def from_dict(cls, d: dict) -> "ValidationResult":
        return cls(**d)


def check_trace(trace: rawdata.Trace, path: str, sample_interval_rtol: float = 0.01,
                plausibility: Plausibility | None = None) -> list[tuple[str, str, str]]:
    """Problems of one trace as (check, where, message); empty list = fine.

    ``where`` names the file line (CSV: line = sample + 2) or, for a .ddf trace, the sample
    (the .ddf reader names its own lines).
    """
    pl = plausibility or Plausibility()
    problems = []
    ddf = str(path).lower().endswith(".ddf")
    first_line = _ddf_first_data_line(path) if ddf else None

    def at(i: int, col: str) -> str:
        if ddf:
            line = f"line {first_line + i}, " if first_line else ""
            return f"{line}sample {i}, channel {DDF_CHANNEL_OF.get(col, col)}"
        return f"line {i + 2}, column {col!r}"

    if trace.n < 2:
        return [("samples", "", f"only {trace.n} sample(s); a trace needs at least 2")]
    for col in rawdata.TRACE_COLUMNS:
        a = getattr(trace, col)
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            problems.append(("finite", at(int(bad[0]), col),
                             f"{bad.size} non-finite value(s) (NaN/inf), first at sample {int(bad[0])}"))
    t = trace.time_s
    if np.all(np.isfinite(t)):
        d = np.diff(t)
        bad = np.flatnonzero(d <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            problems.append(("monotonic_time", at(i, "time_s"),
                             f"time does not increase ({t[i - 1]:.6g} s -> {t[i]:.6g} s)"))
        else:
            med = float(np.median(d))
            dec = trace.settings.get("time_decimals")
            resolution = 10.0 ** -dec if isinstance(dec, int) else 0.0  # two rounded values: +- 1 digit
            allowed = sample_interval_rtol * med + resolution * (1 + 1e-9)
            dev = np.abs(d - med)
            irregular = np.flatnonzero(dev > allowed)
            if irregular.size:
                j = int(irregular[np.argmax(dev[irregular])])  # the largest jump
                i = j + 1
                first = int(irregular[0]) + 1
                also = f"; first at {at(first, 'time_s').split(',')[0]}" if first != i else ""
                problems.append(("sample_rate", at(i, "time_s"),
                                 f"{irregular.size} sample interval(s) differ from the median {med * 1e3:.4g} ms by "
                                 f"more than {sample_interval_rtol:.0%}; the largest is {d[j] * 1e3:.4g} ms "
                                 f"({t[j]:.6g} s -> {t[i]:.6g} s){also}"))
            rate = 1.0 / med if med > 0 else math.inf
            if rate < pl.min_sample_rate_hz:
                hint = "the file's 'Sample Frequency (Hz)' is wrong?" if ddf else "time in ms instead of s?"
                problems.append(("units", "column 'time_s'" if not ddf else "header 'Sample Frequency (Hz)'",
                                 f"sample interval {med:.4g} s ({rate:.4g} Hz) is below the minimum sample rate "
                                 f"{pl.min_sample_rate_hz:g} Hz (validation.plausibility): {hint}"))
            elif rate > pl.max_sample_rate_hz:
                problems.append(("units", "column 'time_s'",
                                 f"sample rate {rate:.4g} Hz is above the maximum {pl.max_sample_rate_hz:g} Hz "
                                 "(validation.plausibility)"))
    f = trace.force_mN[np.isfinite(trace.force_mN)]
    if f.size and np.max(np.abs(f)) > pl.max_abs_force_mN:
        i = int(np.argmax(np.abs(np.where(np.isfinite(trace.force_mN), trace.force_mN, 0))))
        problems.append(("units", at(i, "force_mN"),
                         f"|force| up to {np.max(np.abs(f)):.4g}: implausible for mN (limit {pl.max_abs_force_mN:g} mN, "
                         "validation.plausibility; stick insect extensor well below): force in uN instead of mN?"))
    length = trace.length_mm[np.isfinite(trace.length_mm)]
    if length.size and np.max(np.abs(length)) > pl.max_abs_length_mm:
        i = int(np.argmax(np.abs(np.where(np.isfinite(trace.length_mm), trace.length_mm, 0))))
        problems.append(("units", at(i, "length_mm"),
                         f"|length| up to {np.max(np.abs(length)):.4g}: implausible for mm relative to rest length "
                         f"(limit {pl.max_abs_length_mm:g} mm, validation.plausibility; working range about +-0.3 mm): "
                         "length in um instead of mm, or an absolute length?"))
    return problems


# trace column -> the .ddf channel it is read from (insectmodel.ddf)
DDF_CHANNEL_OF = {"time_s": "Sample", "length_mm": "AI0", "force_mN": "AI1", "stim_V": "AI2"}


def _ddf_first_data_line(path) -> int | None:
    """1-based line of the first sample of a .ddf file (the line after the 'Sample ...' header)."""
    try:
        with open(path, "rb") as fh:
            seen_block = False
            for n, raw in enumerate(fh, start=1):
                text = raw.strip()
                if text.startswith(b"Test Data in Volts:"):
                    seen_block = True
                elif seen_block and text.startswith(b"Sample"):
                    return n + 1
    except OSError:
        return None
    return None


def _blank(v) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v)) or (isinstance(v, str) and v.strip() == "")


def _settings_problems(row: pd.Series, pl: Plausibility) -> list[tuple[str, str]]:
    """Plausibility of one row's settings on their own: (column, message)."""
    out = []
    f, w = row["stim_frequency_hz"], row["stim_pulse_width_ms"]
    if not _blank(f) and f > pl.max_stim_frequency_hz:
        out.append(("stim_frequency_hz", f"{f:g} Hz is above the maximum stimulation frequency "
                                         f"{pl.max_stim_frequency_hz:g} Hz (validation.plausibility)"))
    if not _blank(w) and w > pl.max_pulse_width_ms:
        out.append(("stim_pulse_width_ms", f"{w:g} ms is above the maximum pulse width {pl.max_pulse_width_ms:g} ms "
                                           "(validation.plausibility; thesis 0.5 ms): given in us?"))
    lo = row["length_offset_mm"]
    if not _blank(lo) and abs(lo) > pl.max_abs_length_mm:
        out.append(("length_offset_mm", f"|{lo:g}| mm is beyond {pl.max_abs_length_mm:g} mm "
                                        "(validation.plausibility): given in um?"))
    return out


def _ratio_hint(measured: float, declared: float, what: str) -> str:
    """A unit hint where the trace and the sheet differ by a factor of about 1000."""
    if not declared or not measured:
        return ""
    r = abs(measured / declared)
    if 500 <= r <= 2000:
        return f"; the trace's value is about 1000 times the sheet's: {what.replace('SIDE', 'the trace')}"
    if 1 / 2000 <= r <= 1 / 500:
        return f"; the sheet's value is about 1000 times the trace's: {what.replace('SIDE', 'the sheet')}"
    return ""


def _ddf_problems(trace: rawdata.Trace, row: pd.Series, path: str, tol: float) -> list[tuple[str, str, str]]:
    """A .ddf trace: its protocol array against the trial sheet (``check``, where, message)."""
    out = []
    for step in trace.settings.get("protocol", []):
        if step.get("wait_s", 0) < 0:
            out.append(("ddf_protocol", f"line {step['line']}",
                        f"protocol step {step['action']!r} has a negative wait of {step['wait_s']:g} s"))
    stim = trace.settings.get("stimulation")
    if stim is None:
        # a physiological pattern is a series of stimulus steps in a DMC protocol (insectmodel import-ddf);
        # its pulse times are checked against the stimulation channel like any pattern trial
        if trace.settings.get("stimulation_error") and row["stim_kind"] != "pattern":
            out.append(("ddf_protocol", "protocol array", trace.settings["stimulation_error"]))
        return out
    line = next((s["line"] for s in trace.settings.get("protocol", []) if str(s["action"]).startswith("Stimulus")),
                None)
    where = f"protocol array line {line}" if line else "protocol array"
    kind = row["stim_kind"]
    if kind in ("single_pulse", "train", "none") and stim["stim_kind"] != kind:
        out.append(("ddf_protocol", where, f"the trial sheet says stim_kind {kind!r}, the .ddf protocol array "
                                           f"{stim['stim_kind']!r}"))
        return out
    checks = (("stim_onset_s", tol, "s"), ("stim_frequency_hz", 1e-6, "Hz"), ("stim_pulse_width_ms", 1e-6, "ms"),
              ("stim_duration_s", tol, "s"))
    for col, atol, unit in checks:
        a, b = row[col], stim.get(col, math.nan)
        if _blank(a) or b is None or (isinstance(b, float) and math.isnan(b)):
            continue
        if abs(float(a) - float(b)) > atol + 1e-6 * abs(float(b)):
            out.append(("ddf_protocol", where, f"the trial sheet says {col} = {float(a):g} {unit}, the .ddf protocol "
                                               f"array {float(b):g} {unit}"))
    return out


def _sufficiency(ok_rows: pd.DataFrame) -> dict[str, bool]:
    by = ok_rows.groupby("protocol")

    def rows(p):
        return by.get_group(p) if p in by.groups else ok_rows.iloc[0:0]

    trains = rows("isometric_train")
    fl = rows("force_length")
    qr = rows("quick_release")
    shortening = qr[qr["counter_force_rel"] < 1]
    fl_per_freq = fl.groupby("stim_frequency_hz")["length_offset_mm"].nunique()
    sh_per_freq = shortening.groupby("stim_frequency_hz").size()
    return {
        "passive_force": len(rows("passive_stretch")) >= 1,
        "force_activation": len(rows("isometric_twitch")) + trains["stim_frequency_hz"].nunique() >= 3,
        "force_length": int((fl_per_freq >= 3).sum()) >= 2,
        "series_elasticity": len(shortening) >= 2,
        "force_velocity": int((sh_per_freq >= 2).sum()) >= 2,
        "lengthening": int((qr["counter_force_rel"] > 1).sum()) >= 1,
        "physiological_isometric": len(rows("physiological_isometric")) >= 1,
        "physiological_isotonic": len(rows("physiological_isotonic")) >= 1,
    }


class _Deadline(Exception):
    pass


def validate_animal(folder: Path | str, settings: ValidationSettings | float | dict | None = None) -> ValidationResult:
    """Validate one animal folder; never raises (see the module docstring).

    ``settings``: :class:`ValidationSettings`, the config section ``validation`` as a dict, or (as
    before) just the sample-interval tolerance.
    """
    folder = Path(folder)
    result = ValidationResult(animal=folder.name, folder=str(folder))
    try:
        s = _settings(settings)
        _validate(folder, s, result)
    except Exception as exc:  # a bug or an unforeseen input: a finding, never a traceback
        result.add("error", "internal", str(folder), "", f"validation stopped by an unexpected "
                   f"{type(exc).__name__}: {exc} (at {_where_raised(exc)})")
    if not result.sufficient:
        result.sufficient = {k: False for k in ANALYSES}
    return result


def _where_raised(exc: BaseException) -> str:
    tb = traceback.extract_tb(exc.__traceback__)
    if not tb:
        return "?"
    fr = tb[-1]
    return f"{Path(fr.filename).name}:{fr.lineno}"


def _validate(folder: Path, s: ValidationSettings, result: ValidationResult) -> None:
    pl, limits = s.plausibility, s.limits
    start = time.monotonic()
    name_problem = rawdata.animal_name_problem(folder.name)
    if name_problem:
        result.add("error", "folder_name", str(folder), "", name_problem)
    if folder.is_symlink():
        result.add("error", "folder", str(folder), "", "animal folder is a symbolic link; symlinks are not followed")
        return
    if not folder.is_dir():
        result.add("error", "folder", str(folder), "", "animal folder does not exist" if not folder.exists()
                   else "not a folder")
        return
    # metadata: every problem
    meta_path = folder / "metadata.yaml"
    lever = None  # the metadata's lever frame of .ddf traces, where it is well-formed
    try:
        meta, problems = rawdata.load_metadata(meta_path, limits)
        for exc in problems:
            result.add_error(exc, "metadata")
        if isinstance(meta.get("lever"), dict):
            try:
                rawdata.check_lever(meta["lever"], meta_path)
                lever = meta["lever"]
            except RawDataError:
                pass  # already a metadata finding
        aid = meta.get("animal_id")
        if aid is not None and str(aid) != folder.name:
            result.add("error", "metadata", str(meta_path), "key 'animal_id'",
                       f"animal_id {aid!r} does not match the folder name {folder.name!r}")
    except RawDataError as exc:
        result.add_error(exc, "metadata")
    # trial sheet: every row problem rejects its trial
    sheet = folder / "trials.csv"
    try:
        trials, sheet_problems = rawdata.parse_trials(sheet, limits)
    except RawDataError as exc:
        result.add_error(exc, "trial_sheet")
        return
    result.n_trials = len(trials)
    bad_rows = set(trials.attrs.get("row_problems", {}))
    label = {i: (r["trial_id"] or f"line {r['line']}") for i, r in trials.iterrows()}
    line_to_index = {int(r["line"]): i for i, r in trials.iterrows()}
    for p in sheet_problems:
        i = line_to_index.get(p.line)
        tid = label[i] if i is not None else (p.trial_id or f"line {p.line}")
        result.add("error", "trial_sheet", str(sheet), p.where, p.problem, tid)
        result.reject(tid)
    unfilled = [p for p in sheet_problems if p.problem.startswith("template field not filled in")]
    if unfilled:  # an unfinished `insectmodel import-ddf` template: the folder is not ready, not one trial
        result.add("error", "trial_sheet", str(sheet), "",
                   f"{len(unfilled)} template field(s) not filled in (first: {unfilled[0].where}); "
                   "fill in every FILL IN field that insectmodel import-ddf left")
    ok_ids = []
    referenced: set[str] = set()
    patterns_used: set[str] = set()
    order = trials.sort_values(["order", "line"], na_position="last").index
    for i in order:
        row = trials.loc[i]
        tid = label[i]
        rel = row["file"]
        if rel:
            referenced.add(os.path.normpath(rel))
        if row["stim_kind"] == "pattern" and row["stim_pattern"]:
            patterns_used.add(row["stim_pattern"])
        if i in bad_rows:
            continue
        if time.monotonic() - start > limits.max_seconds_per_folder:
            result.add("error", "time_limit", str(sheet), f"trial {tid!r}",
                       f"not checked: validating the folder took more than {limits.max_seconds_per_folder:g} s "
                       "(validation.limits.max_seconds_per_folder)", tid)
            result.reject(tid)
            continue
        try:
            ok = _validate_trial(folder, row, tid, s, result, lever)
        except Exception as exc:
            result.add("error", "internal", str(folder / rel), f"trial {tid!r}",
                       f"reading or checking the trial raised an unexpected {type(exc).__name__}: {exc} "
                       f"(at {_where_raised(exc)})", tid)
            ok = False
        if ok:
            ok_ids.append(tid)
        else:
            result.reject(tid)
    _folder_walk(folder, referenced, patterns_used, result)
    ok_rows = trials[trials.index.isin([i for i in trials.index if label[i] in ok_ids])]
    result.sufficient = _sufficiency(ok_rows)
    if not any(result.sufficient.values()):
        result.add("error", "sufficiency", str(folder), "", "no analysis can run: no usable trial of any protocol")


def _validate_trial(folder: Path, row: pd.Series, tid: str, s: ValidationSettings, result: ValidationResult,
                    lever: dict | None = None) -> bool:
    """Check one trial (its sheet row is well-formed); record findings; True = the trial is usable."""
    pl, limits = s.plausibility, s.limits
    sheet = str(folder / "trials.csv")
    n_before = sum(r["severity"] == "error" for r in result.rows)

    def err(check, file, where, msg):
        result.add("error", check, str(file), where, msg, tid)

    for col, msg in _settings_problems(row, pl):
        err("settings", sheet, f"trial {tid!r}, column {col!r}", msg)
    try:
        path = rawdata.resolve_inside(folder, row["file"], f"trial {tid!r} file", f"trial {tid!r}, column 'file'")
    except RawDataError as exc:
        result.add_error(exc, "trial_file", tid)
        return False
    if not path.exists():
        err("trial_file", path, "", f"trial {tid!r} names a file that does not exist")
        return False
    try:
        trace = rawdata.read_trace(path, limits, lever=lever)
    except RawDataError as exc:
        result.add_error(exc, "trace_read", tid)
        return False
    except MemoryError:
        err("trace_read", path, "", "not enough memory to read the trace (lower validation.limits)")
        return False
    if trace.settings.get("bom"):
        result.add("warning", "encoding", str(path), "line 1", "UTF-8 byte-order mark before the header; ignored", tid)
    problems = check_trace(trace, str(path), s.sample_interval_rtol, pl)
    for check, where, msg in problems:
        err(check, path, where, msg)
    if problems:
        return False
    dt = trace.dt
    tol = max(pl.stim_onset_tolerance_s, 2 * dt)
    if str(path).lower().endswith(".ddf"):
        for check, where, msg in _ddf_problems(trace, row, str(path), tol):
            err(check, path, where, msg)
    t0, t1 = float(trace.time_s[0]), float(trace.time_s[-1])
    for col in ("stim_onset_s", "release_time_s"):
        v = row[col]
        if not _blank(v) and not (t0 - dt <= v <= t1):
            hint = _ratio_hint(t1, v, "SIDE in ms instead of s?") if v > t1 else ""
            err("settings", sheet, f"trial {tid!r}, column {col!r}",
                f"{col} = {v:g} s lies outside the trace ({t0:g} - {t1:g} s){hint}")
    kind = row["stim_kind"]
    if kind == "train" and not _blank(row["stim_duration_s"]) and not _blank(row["stim_onset_s"]):
        end = row["stim_onset_s"] + row["stim_duration_s"]
        if end > t1 + tol and row["stim_onset_s"] <= t1:
            err("settings", sheet, f"trial {tid!r}, column 'stim_duration_s'",
                f"the train ends at {end:g} s, after the end of the trace ({t1:g} s)")
    expected = None
    if kind == "pattern":
        try:
            ppath = rawdata.resolve_inside(folder, f"patterns/{row['stim_pattern']}.csv",
                                           f"stimulation pattern {row['stim_pattern']!r}")
            spikes = rawdata.read_pattern(ppath, limits)
        except RawDataError as exc:
            result.add_error(exc, "pattern", tid)
            return False
        expected = row["stim_onset_s"] + spikes
        if expected[-1] > t1:
            err("pattern", ppath, f"line {len(spikes) + 1}",
                f"the last spike ({spikes[-1]:g} s after the onset {row['stim_onset_s']:g} s = {expected[-1]:g} s) "
                f"lies beyond the end of the trace of trial {tid!r} ({t1:g} s)")
    elif kind != "none" and not _blank(row["stim_onset_s"]):
        expected = rawdata.stimulus_times_from_settings(row)
    if kind != "none":
        pulses = trace.stim_pulse_times()
        if pulses.size == 0:
            err("stimulus_channel", path, "column 'stim_V'",
                f"the trial sheet says stim_kind {kind!r} but the stimulation channel never exceeds "
                f"{rawdata.STIM_THRESHOLD_V:g} V (no pulse; max {np.nanmax(trace.stim_V):.3g} V)")
        elif expected is not None and expected.size:
            first, want = float(pulses[0]), float(expected[0])
            if abs(first - want) > tol:
                hint = _ratio_hint(first, want, "SIDE in ms instead of s?")
                k = int(np.searchsorted(trace.time_s, first))
                where = (f"sample {k}, channel 'stim_V'" if str(path).lower().endswith(".ddf")
                         else f"line {k + 2}, column 'stim_V'")
                err("stimulus_onset", path, where,
                    f"first stimulus pulse at {first:g} s, the trial sheet's settings put it at {want:g} s "
                    f"(tolerance {tol:g} s){hint}")
            if kind == "train" and pulses.size >= 3 and not _blank(row["stim_frequency_hz"]):
                spacing = float(np.median(np.diff(pulses)))
                hint = _ratio_hint(spacing, 1.0 / row["stim_frequency_hz"], "time of SIDE in ms instead of s?")
                if hint:
                    err("units", path, "column 'time_s'",
                        f"stimulus pulses {spacing:g} apart, the sheet's {row['stim_frequency_hz']:g} Hz train needs "
                        f"{1 / row['stim_frequency_hz']:g} s{hint}")
    if row["protocol"] == "force_length" and not _blank(row["length_offset_mm"]) and expected is not None:
        on = float(expected[0])
        off = on + (float(row["stim_duration_s"]) if not _blank(row["stim_duration_s"]) else 0.1)
        m = (trace.time_s >= on) & (trace.time_s <= off)
        if m.any():
            held = float(np.median(trace.length_mm[m]))
            want = float(row["length_offset_mm"])
            if abs(held - want) > pl.length_offset_tolerance_mm:
                hint = _ratio_hint(held, want, "SIDE in um instead of mm?")
                err("length_offset", path, "column 'length_mm'",
                    f"the lever holds {held:.4g} mm during the stimulation, the sheet's length_offset_mm is {want:g} mm "
                    f"(tolerance {pl.length_offset_tolerance_mm:g} mm, validation.plausibility){hint}")
    return sum(r["severity"] == "error" for r in result.rows) == n_before


def _folder_walk(folder: Path, referenced: set[str], patterns_used: set[str], result: ValidationResult) -> None:
    """Files that no trial names, symlinks and special files anywhere in the folder (never followed)."""
    known = {"metadata.yaml", "trials.csv"} | {f"patterns/{p}.csv" for p in patterns_used}
    n = 0
    for root, dirs, files in os.walk(folder, followlinks=False):
        for name in sorted(dirs):
            p = Path(root) / name
            if p.is_symlink():
                result.add("warning", "symlink", str(p), "", f"folder is a symbolic link (to {os.readlink(p)!r}); "
                                                             "not followed, its files are not part of the animal")
        dirs[:] = sorted(d for d in dirs if not (Path(root) / d).is_symlink())
        for name in sorted(files):
            n += 1
            if n > 10000:
                result.add("warning", "orphan_file", str(folder), "", "more than 10000 files; the rest not listed")
                return
            p = Path(root) / name
            rel = p.relative_to(folder).as_posix()
            if rel in known or rel in referenced:
                continue
            try:
                mode = os.lstat(p).st_mode
            except OSError:
                continue
            if stat.S_ISLNK(mode):
                result.add("warning", "symlink", str(p), "", f"symbolic link (to {os.readlink(p)!r}), named by no "
                                                             "trial; not followed")
            elif not stat.S_ISREG(mode):
                result.add("warning", "orphan_file", str(p), "", "not a regular file (device, pipe or socket); "
                                                                 "named by no trial")
            elif rel.startswith("patterns/"):
                result.add("warning", "orphan_file", str(p), "", "pattern file is named by no trial in trials.csv")
            else:
                result.add("warning", "orphan_file", str(p), "", "file is not named by any trial in trials.csv")


def _guarded_child(folder: str, settings: ValidationSettings, conn) -> None:
    try:
        conn.send(validate_animal(folder, settings).to_dict())
    finally:
        conn.close()


def validate_animal_guarded(folder: Path | str, settings: ValidationSettings | float | dict | None = None,
                            timeout_s: float | None = None) -> ValidationResult:
    """:func:`validate_animal` in a child process: a hang past the time limit or a crash of the
    process (out of memory, a fault in a compiled reader) becomes a finding, never a failure."""
    folder = Path(folder)
    s = _settings(settings)
    timeout = timeout_s if timeout_s is not None else s.limits.max_seconds_per_folder * 1.5 + 30
    ctx = multiprocessing.get_context("fork") if hasattr(os, "fork") else multiprocessing.get_context()
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_guarded_child, args=(str(folder), s, send), daemon=True)
    proc.start()
    send.close()
    data = None
    try:
        if recv.poll(timeout):
            data = recv.recv()
    except (EOFError, OSError):
        data = None
    finally:
        if proc.is_alive() and data is None:
            proc.kill()
        proc.join(10)
        recv.close()
    if data is not None:
        return ValidationResult.from_dict(data)
    result = ValidationResult(animal=folder.name, folder=str(folder), sufficient={k: False for k in ANALYSES})
    if proc.exitcode is None or proc.exitcode == -9:
        msg = (f"validation did not finish within {timeout:g} s and was stopped "
               "(validation.limits.max_seconds_per_folder)")
    else:
        msg = f"the validation process ended without a result (exit code {proc.exitcode}; out of memory?)"
    result.add("error", "internal", str(folder), "", msg)
    return result


def write_outputs(result: ValidationResult, table_path: Path | str, status_path: Path | str | None = None) -> None:
    table = result.table()
    table.to_csv(table_path, sep="\t", index=False, lineterminator="\n")
    if status_path is not None:
        Path(status_path).write_text(json.dumps(result.status(), indent=2, sort_keys=True) + "\n")


SUMMARY_COLUMNS = ["animal", "valid", "n_trials", "n_errors", "n_warnings", "rejected_trials", "insufficient_for",
                   "reasons"]


def summarize(status_files: list[Path | str], rejected_folders: list[tuple[str, str]] = ()) -> pd.DataFrame:
    """One row per animal from the per-animal status files (for the pooled report), plus one row per
    folder the workflow could not take as an animal (``rejected_folders``: name, reason)."""
    rows = []
    for f in status_files:
        s = json.loads(Path(f).read_text())
        rows.append({
            "animal": s["animal"],
            "valid": s["valid"],
            "n_trials": s["n_trials"],
            "n_errors": s["n_errors"],
            "n_warnings": s["n_warnings"],
            "rejected_trials": " ".join(s["rejected_trials"]),
            "insufficient_for": " ".join(k for k, v in s["sufficient"].items() if not v),
            "reasons": " | ".join(s.get("reasons", [])),
        })
    for name, reason in rejected_folders:
        rows.append({"animal": name, "valid": False, "n_trials": 0, "n_errors": 1, "n_warnings": 0,
                     "rejected_trials": "", "insufficient_for": " ".join(ANALYSES), "reasons": reason})
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS).sort_values("animal").reset_index(drop=True)


# ----------------------------------------------------------------------------------------------
# command line


def _load_settings(config: Path | None) -> ValidationSettings:
    if config is None:
        return ValidationSettings()
    import yaml

    cfg = yaml.safe_load(Path(config).read_text()) or {}
    return ValidationSettings.from_config(cfg.get("validation"))


def _cmd_validate(args: argparse.Namespace) -> int:
    status = 0
    settings = _load_settings(args.config)
    if args.sample_interval_rtol is not None:
        settings = replace(settings, sample_interval_rtol=args.sample_interval_rtol)
    for folder in args.folders:
        result = validate_animal(folder, settings)
        table = result.table()
        if args.out:
            write_outputs(result, args.out)
        findings = table[table["severity"] != "info"]
        print(f"{result.animal}: {'VALID' if result.valid else 'INVALID'} "
              f"({result.n_trials} trials, {len(result.rejected_trials)} rejected"
              + (f": {', '.join(sorted(result.rejected_trials))}" if result.rejected_trials else "") + ")")
        for _, r in findings.iterrows():
            place = ", ".join(x for x in (r["file"], r["where"]) if x)
            who = f"trial {r['trial_id']}: " if r["trial_id"] else ""
            print(f"  {r['severity'].upper()}: {who}{place}: {r['message']}")
        for name, ok in result.sufficient.items():
            print(f"  {'ok ' if ok else 'no '} {name}")
        if not result.valid:
            status = 1
    return status


def add_subcommands(sub) -> None:
    p = sub.add_parser("validate", help="check animal folders against the raw-recording format")
    p.add_argument("folders", nargs="+", type=Path, help="animal folder(s), e.g. raw_data/A")
    p.add_argument("--out", type=Path, help="write the validation table (TSV) here (single folder)")
    p.add_argument("--config", type=Path, default=None,
                   help="take limits and bounds from this workflow config (section 'validation'; default: the "
                        "built-in defaults, which equal config/config.yaml)")
    p.add_argument("--sample-interval-rtol", type=float, default=None,
                   help="allowed relative deviation of a sample interval from the median (default 0.01)")
    p.set_defaults(func=_cmd_validate)
