"""Validation of an animal folder: the first step of every animal in the workflow.

``validate_animal(folder)`` checks required files and columns, units, monotonic time and a
consistent sample rate, NaN/inf, empty or truncated files, trials without a file and files
that no trial names, and decides which analyses the animal's trials are sufficient for.
It never raises for bad data: every problem becomes a row of the returned table
(``severity`` = ``error`` or ``warning``), naming the file, the place in it and the problem.

Command line: ``insectmodel validate raw_data/<animal> [--out table.tsv]``.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from insectmodel import rawdata
from insectmodel.rawdata import RawDataError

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


@dataclass
class ValidationResult:
    animal: str
    rows: list[dict] = field(default_factory=list)
    sufficient: dict[str, bool] = field(default_factory=dict)
    rejected_trials: list[str] = field(default_factory=list)
    n_trials: int = 0

    @property
    def valid(self) -> bool:
        """An animal is valid when its folder could be read and no error blocks every analysis."""
        folder_errors = [r for r in self.rows if r["severity"] == "error" and not r["trial_id"]]
        return not folder_errors and any(self.sufficient.values())

    def add(self, severity: str, check: str, file: str = "", where: str = "", message: str = "",
            trial_id: str = "") -> None:
        self.rows.append(dict(animal=self.animal, severity=severity, check=check, file=file, where=where or "",
                              trial_id=trial_id, message=message))

    def add_error(self, exc: RawDataError, check: str, trial_id: str = "") -> None:
        self.add("error", check, exc.path, exc.where or "", exc.problem, trial_id)

    def table(self) -> pd.DataFrame:
        """All findings plus one `info` row per analysis saying whether the trials suffice."""
        rows = list(self.rows)
        for name, ok in self.sufficient.items():
            rows.append(dict(animal=self.animal, severity="info", check=f"sufficient:{name}", file="", where="",
                             trial_id="", message=("yes" if ok else "no") + f" - needs {ANALYSES[name]}"))
        return pd.DataFrame(rows, columns=list(VALIDATION_COLUMNS))

    def status(self) -> dict:
        return {
            "animal": self.animal,
            "valid": self.valid,
            "n_trials": self.n_trials,
            "n_errors": sum(r["severity"] == "error" for r in self.rows),
            "n_warnings": sum(r["severity"] == "warning" for r in self.rows),
            "rejected_trials": sorted(self.rejected_trials),
            "sufficient": dict(self.sufficient),
        }


def check_trace(trace: rawdata.Trace, path: str, sample_interval_rtol: float = 0.01) -> list[tuple[str, str, str]]:
    """Problems of one trace as (check, where, message); empty list = fine."""
    problems = []
    if trace.n < 2:
        return [("samples", "", f"only {trace.n} sample(s); a trace needs at least 2")]
    for col in rawdata.TRACE_COLUMNS:
        a = getattr(trace, col)
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            problems.append(("finite", f"line {int(bad[0]) + 2}, column {col!r}",
                             f"{bad.size} non-finite value(s) (NaN/inf), first at sample {int(bad[0])}"))
    t = trace.time_s
    if np.all(np.isfinite(t)):
        d = np.diff(t)
        bad = np.flatnonzero(d <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            problems.append(("monotonic_time", f"line {i + 2}, column 'time_s'",
                             f"time does not increase ({t[i - 1]:.6g} s -> {t[i]:.6g} s)"))
        else:
            med = float(np.median(d))
            irregular = np.flatnonzero(np.abs(d - med) > sample_interval_rtol * med)
            if irregular.size:
                i = int(irregular[0]) + 1
                problems.append(("sample_rate", f"line {i + 2}, column 'time_s'",
                                 f"{irregular.size} sample interval(s) differ from the median {med * 1e3:.4g} ms "
                                 f"by more than {sample_interval_rtol:.0%} (first: {d[i - 1] * 1e3:.4g} ms)"))
    f = trace.force_mN[np.isfinite(trace.force_mN)]
    if f.size and (np.max(np.abs(f)) > 1e4):
        problems.append(("units", "column 'force_mN'",
                         f"|force| up to {np.max(np.abs(f)):.4g}: implausible for mN (stick insect extensor < 1000 mN); "
                         "wrong unit (uN?)"))
    length = trace.length_mm[np.isfinite(trace.length_mm)]
    if length.size and np.max(np.abs(length)) > 5:
        problems.append(("units", "column 'length_mm'",
                         f"|length| up to {np.max(np.abs(length)):.4g}: implausible for mm relative to rest length "
                         "(working range about +-0.3 mm); wrong unit (um?) or absolute length?"))
    return problems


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


def validate_animal(folder: Path | str, sample_interval_rtol: float = 0.01) -> ValidationResult:
    folder = Path(folder)
    result = ValidationResult(animal=folder.name)
    try:
        animal = rawdata.read_animal(folder)
    except RawDataError as exc:
        result.add_error(exc, "folder")
        result.sufficient = {k: False for k in ANALYSES}
        return result
    trials = animal.trials
    result.n_trials = len(trials)
    ok_ids = []
    referenced = set()
    for _, row in trials.sort_values("order").iterrows():
        tid = row["trial_id"]
        path = folder / row["file"]
        referenced.add(path.resolve())
        if not path.is_file():
            result.add("error", "trial_file", str(path), "", f"trial {tid!r} names a file that does not exist", tid)
            result.rejected_trials.append(tid)
            continue
        try:
            trace = rawdata.read_trace(path, lever=animal.lever)
        except RawDataError as exc:
            result.add_error(exc, "trace_read", tid)
            result.rejected_trials.append(tid)
            continue
        problems = check_trace(trace, str(path), sample_interval_rtol)
        for check, where, msg in problems:
            result.add("error", check, str(path), where, msg, tid)
        if problems:
            result.rejected_trials.append(tid)
            continue
        # settings consistent with the trace
        t0, t1 = float(trace.time_s[0]), float(trace.time_s[-1])
        for col in ("stim_onset_s", "release_time_s"):
            v = row[col]
            if not (isinstance(v, float) and math.isnan(v)) and not (t0 <= v <= t1):
                result.add("error", "settings", str(folder / "trials.csv"), f"trial {tid!r}, column {col!r}",
                           f"{col} = {v:g} s lies outside the trace ({t0:g} - {t1:g} s)", tid)
                problems.append(col)
        if row["stim_kind"] == "pattern":
            try:
                animal.pattern(row["stim_pattern"])
            except RawDataError as exc:
                result.add_error(exc, "pattern", tid)
                problems.append("pattern")
        if row["stim_kind"] != "none" and trace.stim_pulse_times().size == 0:
            result.add("warning", "stimulus_channel", str(path), "column 'stim_V'",
                       f"trial sheet says stim_kind {row['stim_kind']!r} but the stimulation channel shows no pulse", tid)
        if problems:
            result.rejected_trials.append(tid)
            continue
        ok_ids.append(tid)
    # files that no trial names
    for sub in ("traces",):
        d = folder / sub
        if d.is_dir():
            for p in sorted(d.iterdir()):
                if p.is_file() and p.resolve() not in referenced:
                    result.add("warning", "orphan_file", str(p), "", "file is not named by any trial in trials.csv")
    for p in sorted(folder.iterdir()):
        if p.is_file() and p.name not in ("metadata.yaml", "trials.csv") and p.resolve() not in referenced:
            result.add("warning", "orphan_file", str(p), "", "file is not named by any trial in trials.csv")
    ok_rows = trials[trials["trial_id"].isin(ok_ids)]
    result.sufficient = _sufficiency(ok_rows)
    if not any(result.sufficient.values()):
        result.add("error", "sufficiency", str(folder), "", "no analysis can run: no usable trial of any protocol")
    return result


def write_outputs(result: ValidationResult, table_path: Path | str, status_path: Path | str | None = None) -> None:
    table = result.table()
    table.to_csv(table_path, sep="\t", index=False, lineterminator="\n")
    if status_path is not None:
        Path(status_path).write_text(json.dumps(result.status(), indent=2, sort_keys=True) + "\n")


def summarize(status_files: list[Path | str]) -> pd.DataFrame:
    """One row per animal from the per-animal status files (for the pooled report)."""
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
        })
    cols = ["animal", "valid", "n_trials", "n_errors", "n_warnings", "rejected_trials", "insufficient_for"]
    return pd.DataFrame(rows, columns=cols).sort_values("animal").reset_index(drop=True)


# ----------------------------------------------------------------------------------------------
# command line


def _cmd_validate(args: argparse.Namespace) -> int:
    status = 0
    for folder in args.folders:
        result = validate_animal(folder, args.sample_interval_rtol)
        table = result.table()
        if args.out:
            write_outputs(result, args.out)
        findings = table[table["severity"] != "info"]
        print(f"{result.animal}: {'VALID' if result.valid else 'INVALID'} "
              f"({result.n_trials} trials, {len(result.rejected_trials)} rejected)")
        for _, r in findings.iterrows():
            place = ", ".join(x for x in (r["file"], r["where"]) if x)
            print(f"  {r['severity'].upper()}: {place}: {r['message']}")
        for name, ok in result.sufficient.items():
            print(f"  {'ok ' if ok else 'no '} {name}")
        if not result.valid:
            status = 1
    return status


def add_subcommands(sub) -> None:
    p = sub.add_parser("validate", help="check animal folders against the raw-recording format")
    p.add_argument("folders", nargs="+", type=Path, help="animal folder(s), e.g. raw_data/A")
    p.add_argument("--out", type=Path, help="write the validation table (TSV) here (single folder)")
    p.add_argument("--sample-interval-rtol", type=float, default=0.01,
                   help="allowed relative deviation of a sample interval from the median (default 0.01)")
    p.set_defaults(func=_cmd_validate)
