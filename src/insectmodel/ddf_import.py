"""``insectmodel import-ddf DIR --out raw_data/<id>``: an animal folder from a directory of DMC files.

Every ``*.ddf`` file in ``DIR`` becomes one trial (trial id = file name without ``.ddf``, session
order = order of the file names). The traces are kept as ``.ddf`` files (``traces/<name>.ddf``);
the trial sheet and the stimulation patterns are made from each file's protocol array
(:mod:`insectmodel.ddf`), the metadata from the command line. What the files do not carry is
written as a template field whose value starts with ``FILL IN`` (:data:`FILL_IN`); the folder
does not validate until every such field is replaced (``insectmodel validate`` names them).

Trial kind from the protocol array (ports ``Length Out`` / ``Force Out``, see :mod:`insectmodel.ddf`):

===========================================================  ===========================================
protocol array                                               trial
===========================================================  ===========================================
``Ramp`` on ``Length Out`` (+ at most one stimulus)           ``passive_stretch``
one ``Stimulus-Twitch``, no lever command                     ``isometric_twitch``
one tetanus/train, no lever command                           ``isometric_train``
one tetanus/train, ``Step`` on ``Length Out`` before it        ``force_length`` (offset = the steps' sum)
one tetanus/train, ``Step`` on ``Force Out``                   ``quick_release`` (counter-force, release
                                                             time; ``counter_force_rel`` FILL IN: the
                                                             DMC holds only the absolute command)
two or more ``Stimulus-Twitch`` (a spike pattern)             ``physiological_isometric``, with a
                                                             ``Force Out`` step ``physiological_isotonic``;
                                                             the pulse times become ``patterns/<name>.csv``
===========================================================  ===========================================

A line ``protocol: <kind>`` in the DMC test comments names the kind explicitly (it must agree with
the stimulus the array holds). Anything else - a work loop (``Sine Wave``), an unknown port, a
file without a stimulus and without ramps - gets ``protocol`` FILL IN and the reason.

Lever frame: ``--rest-position-mm`` (the AI0 position at rest length), ``--invert-position``,
``--gear-ratio`` go to ``metadata.yaml`` as ``lever:``. Without ``--rest-position-mm`` the default
rule of :func:`insectmodel.ddf.read_ddf` (``start``: the position before the first action) is
used if every file allows it; a file whose lever moves at 0 s does not, and the rest position is
then a FILL IN field.
"""

from __future__ import annotations

import argparse
import math
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from insectmodel import rawdata
from insectmodel.ddf import FORCE_PORT, LENGTH_PORT, DdfFile, read_ddf
from insectmodel.rawdata import RawDataError

FILL_IN = "FILL IN"
METADATA_TEMPLATE = {  # required keys the DMC files do not carry, and what to write
    "species": "species, e.g. Carausius morosus",
    "leg": "leg, e.g. right middle",
    "date": "recording date YYYY-MM-DD (the DMC header has none)",
    "experimenter": "who recorded",
    "rest_length_mm": "absolute muscle length at rest (mm), or null if not measured",
}
_PROTOCOL_COMMENT = re.compile(r"^\s*protocol\s*[:=]\s*([A-Za-z_]+)\s*$", re.MULTILINE)


def fill_in(what: str) -> str:
    return f"{FILL_IN}: {what}"


@dataclass
class ImportResult:
    folder: Path
    trials: pd.DataFrame
    metadata: dict[str, Any]
    todo: list[str] = field(default_factory=list)  # template fields left to fill, with the reason
    notes: list[str] = field(default_factory=list)  # what the reader noted (dropped rows, conversions)

    @property
    def complete(self) -> bool:
        return not self.todo


def _blank_row(tid: str, order: int, name: str) -> dict[str, Any]:
    row = {c: "" for c in rawdata.TRIAL_COLUMNS}
    row.update(trial_id=tid, order=order, file=f"traces/{name}")
    return row


def _stim_columns(d: DdfFile) -> dict[str, Any]:
    st = d.stimulation_settings()
    out = {"stim_kind": st["stim_kind"]}
    for k in ("stim_onset_s", "stim_frequency_hz", "stim_pulse_width_ms", "stim_duration_s"):
        out[k] = "" if (isinstance(st[k], float) and math.isnan(st[k])) else st[k]
    return out


def infer_trial(d: DdfFile, tid: str) -> tuple[dict[str, Any], np.ndarray | None, list[str]]:
    """Trial-sheet columns from one file's protocol array; (columns, pattern pulse times or None, todo)."""
    todo: list[str] = []
    stims = d.active_stimuli()
    lever = d.lever_commands()
    sign = -1.0 if d.lever["invert_position"] else 1.0
    gr = d.lever["gear_ratio"]
    bad_ports = sorted({s.port for s in lever if s.port not in (LENGTH_PORT, FORCE_PORT)})
    ramps = [s for s in lever if s.action == "Ramp" and s.port == LENGTH_PORT]
    sines = [s for s in lever if s.action == "Sine Wave"]
    force_steps = [s for s in lever if s.action == "Step" and s.port == FORCE_PORT]
    length_steps = [s for s in lever if s.action == "Step" and s.port == LENGTH_PORT]
    cols: dict[str, Any] = {}
    pattern = None

    def undecided(why: str) -> None:
        cols["protocol"] = fill_in(f"one of {', '.join(rawdata.PROTOCOLS)} ({why})")
        todo.append(f"{tid}: protocol - {why}")

    if bad_ports:
        undecided(f"lever commands on unknown port(s) {', '.join(map(repr, bad_ports))}")
    elif sines:
        undecided(f"a Sine Wave (work loop, line {sines[0].line}) is none of the thesis's protocols")
    elif ramps:
        if len(stims) > 1:
            undecided(f"ramps with {len(stims)} stimulus steps")
        else:
            cols.update(protocol="passive_stretch", **_stim_columns(d))
    elif len(stims) >= 2 and all(s.action == "Stimulus-Twitch" for s in stims):
        pulses = d.stimulus_pulse_times()
        if np.any(np.diff(pulses) <= 0):
            undecided("the twitch times of the pattern are not increasing")
        else:
            pattern = pulses - pulses[0]
            iso = bool(force_steps)
            cols.update(protocol="physiological_isotonic" if iso else "physiological_isometric", stim_kind="pattern",
                        stim_onset_s=float(pulses[0]), stim_pulse_width_ms=stims[0].params["pulse_width_ms"],
                        length_offset_mm=0.0)
            if iso:
                cols.update(counter_force_mN=force_steps[0].params["amplitude"] * gr,
                            release_time_s=force_steps[0].start_s)
    elif len(stims) == 1 and stims[0].action == "Stimulus-Twitch":
        if lever:
            undecided(f"a twitch with lever commands (line {lever[0].line})")
        else:
            cols.update(protocol="isometric_twitch", length_offset_mm=0.0, **_stim_columns(d))
    elif len(stims) == 1:
        stim_cols = _stim_columns(d)
        onset = float(stim_cols["stim_onset_s"])
        if force_steps:
            f = force_steps[0]
            cols.update(protocol="quick_release", length_offset_mm=0.0, counter_force_mN=f.params["amplitude"] * gr,
                        release_time_s=f.start_s, **stim_cols,
                        counter_force_rel=fill_in("commanded counter-force as a multiple of the isometric force "
                                                  f"(the file holds only the absolute command, "
                                                  f"{f.params['amplitude'] * gr:g} mN)"))
            todo.append(f"{tid}: counter_force_rel - the DMC file holds only the absolute force command")
        elif length_steps:
            before = [s for s in length_steps if s.start_s <= onset]
            if len(before) != len(length_steps):
                undecided(f"a length step after the stimulus (line {length_steps[-1].line})")
            else:
                offset = sum(sign * s.params["amplitude"] / gr for s in before)
                cols.update(protocol="force_length", length_offset_mm=round(offset, 9), **stim_cols)
        else:
            cols.update(protocol="isometric_train", length_offset_mm=0.0, **stim_cols)
    elif not stims:
        undecided("no stimulus and no ramps")
    else:
        undecided(f"{len(stims)} stimulus steps of different kinds")
    named = _PROTOCOL_COMMENT.search(d.comments)
    if named:
        kind = named.group(1)
        if kind not in rawdata.PROTOCOLS:
            todo.append(f"{tid}: protocol - the test comments name an unknown protocol {kind!r}")
            cols["protocol"] = fill_in(f"one of {', '.join(rawdata.PROTOCOLS)} (comments say {kind!r})")
        elif cols.get("protocol") != kind:
            if not str(cols.get("protocol", "")).startswith(FILL_IN):
                todo.append(f"{tid}: protocol - the test comments say {kind!r}, the protocol array "
                            f"{cols['protocol']!r}")
                cols["protocol"] = fill_in(f"{kind} or {cols['protocol']} (comments and protocol array disagree)")
            else:
                todo[:] = [t for t in todo if not t.startswith(f"{tid}: protocol")]
                cols["protocol"] = kind
    return cols, pattern, todo


def _rest_rule_ok(path: Path, stim_channel: str, invert: bool, gear_ratio: float) -> str | None:
    """None if the default rest-position rule works on this file, else the reader's reason."""
    try:
        read_ddf(path, stim_channel, rest_position_mm="start", invert_position=invert, gear_ratio=gear_ratio)
    except RawDataError as exc:
        return str(exc)
    return None


def import_ddf_dir(src: Path | str, out: Path | str, *, rest_position_mm: float | None = None,
                   invert_position: bool = False, gear_ratio: float = 1.0, stim_channel: str = "AI2",
                   metadata: dict[str, Any] | None = None, trial_values: pd.DataFrame | None = None,
                   overwrite: bool = False) -> ImportResult:
    """Build the animal folder ``out`` from the DMC files in ``src`` (module docstring).

    ``metadata``: values of metadata keys (they replace template fields); ``trial_values``: a
    table with ``trial_id`` and trial-sheet columns whose non-empty cells replace the
    inferred or template values (e.g. ``counter_force_rel``). Raises :class:`RawDataError` for a
    file that cannot be read.
    """
    src, out = Path(src), Path(out)
    files = sorted(p for p in src.glob("*.ddf") if p.is_file()) if src.is_dir() else []
    if not src.is_dir():
        raise RawDataError(src, None, "not a directory")
    if not files:
        raise RawDataError(src, None, "holds no .ddf files")
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise RawDataError(out, None, "exists and is not empty; choose a new folder (or overwrite=True)")
    ids = [p.stem for p in files]
    bad_ids = [i for i in ids if not re.fullmatch(r"[A-Za-z0-9_.-]+", i)]
    if bad_ids:
        raise RawDataError(src / f"{bad_ids[0]}.ddf", None, "file name is not usable as a trial id "
                                                            "(letters, digits, _ . - only)")
    todo: list[str] = []
    notes: list[str] = []
    if rest_position_mm is None:
        why = [(p, r) for p in files if (r := _rest_rule_ok(p, stim_channel, invert_position, gear_ratio))]
        if why:
            rest: Any = fill_in("AI0 position (mm) of the lever at rest length, as the DMC displays it")
            p, r = why[0]
            todo.append(f"lever.rest_position_mm - the default rule (position before the first action) does not "
                        f"apply to {len(why)} file(s), e.g. {r}")
        else:
            rest = "start"
            notes.append("lever.rest_position_mm: 'start' (each file's position before its first action)")
    else:
        rest = float(rest_position_mm)
    read_rest = rest if not (isinstance(rest, str) and rest.startswith(FILL_IN)) else 0.0
    rows, patterns = [], {}
    for order, p in enumerate(files, start=1):
        tid = p.stem
        try:
            d = read_ddf(p, stim_channel, rest_position_mm=read_rest, invert_position=invert_position,
                         gear_ratio=gear_ratio)
        except RawDataError as exc:
            if "cannot take the rest position" in exc.problem:  # only the default rule failed: reported above
                d = read_ddf(p, stim_channel, rest_position_mm=0.0, invert_position=invert_position,
                             gear_ratio=gear_ratio)
            else:
                raise
        notes += [f"{p.name}: {n}" for n in d.notes + d.conversions]
        cols, pattern, t = infer_trial(d, tid)
        todo += t
        row = _blank_row(tid, order, p.name)
        row.update(cols)
        row["notes"] = " ".join(d.comments.split())
        if pattern is not None:
            key = tuple(np.round(pattern, 9))
            if key not in patterns:
                patterns[key] = (f"pattern_{tid}", pattern)
            row["stim_pattern"] = patterns[key][0]
        rows.append(row)
    trials = pd.DataFrame(rows, columns=list(rawdata.TRIAL_COLUMNS))
    if trial_values is not None:
        trials = _apply_trial_values(trials, trial_values, todo)
    meta: dict[str, Any] = {"animal_id": out.name}
    for k, what in METADATA_TEMPLATE.items():
        meta[k] = fill_in(what)
    meta.update({"muscle": "extensor tibiae", "source": {"kind": "recorded"}})
    meta["lever"] = {"rest_position_mm": rest, "invert_position": bool(invert_position),
                     "gear_ratio": float(gear_ratio)}
    meta["notes"] = f"imported from {len(files)} DMC files by insectmodel import-ddf"
    for k, v in (metadata or {}).items():
        if k == "animal_id" and str(v) != out.name:
            raise RawDataError(out, "metadata animal_id", f"{v!r} must equal the folder name {out.name!r}")
        meta[k] = v
    todo = [t for t in todo if not t.startswith("lever.") or _is_fill(meta["lever"].get("rest_position_mm"))]
    for k in METADATA_TEMPLATE:
        if _is_fill(meta.get(k)):
            todo.append(f"metadata {k} - {METADATA_TEMPLATE[k]}")
    # write
    (out / "traces").mkdir(parents=True, exist_ok=True)
    for p in files:
        shutil.copyfile(p, out / "traces" / p.name)
    for name, pat in sorted(patterns.values(), key=lambda x: x[0]):
        rawdata.write_pattern(pat, out / "patterns" / f"{name}.csv")
    rawdata.write_metadata(meta, out / "metadata.yaml")
    rawdata.write_trials(trials, out / "trials.csv")
    return ImportResult(out, trials, meta, todo, notes)


def _is_fill(v: Any) -> bool:
    return isinstance(v, str) and v.startswith(FILL_IN)


def _apply_trial_values(trials: pd.DataFrame, values: pd.DataFrame, todo: list[str]) -> pd.DataFrame:
    if "trial_id" not in values.columns:
        raise RawDataError("trial values", "header", "needs a trial_id column")
    unknown = [c for c in values.columns if c not in rawdata.TRIAL_COLUMNS]
    if unknown:
        raise RawDataError("trial values", "header", f"unknown column(s) {', '.join(unknown)}")
    out = trials.copy().astype(object)
    for _, v in values.iterrows():
        tid = str(v["trial_id"])
        hit = out.index[out["trial_id"] == tid]
        if len(hit) != 1:
            raise RawDataError("trial values", f"trial {tid!r}", "no such trial among the DMC files")
        for c in values.columns:
            if c == "trial_id" or pd.isna(v[c]) or str(v[c]).strip() == "":
                continue
            out.loc[hit[0], c] = v[c]
            todo[:] = [t for t in todo if not t.startswith(f"{tid}: {c} ")]
    return out


# ----------------------------------------------------------------------------------------------
# command line


def _parse_meta(items: list[str]) -> dict[str, Any]:
    out = {}
    for it in items or []:
        key, sep, value = it.partition("=")
        if not sep or not key.strip():
            raise SystemExit(f"import-ddf: --meta expects KEY=VALUE, got {it!r}")
        out[key.strip()] = yaml.safe_load(value)
    return out


def _cmd_import(args: argparse.Namespace) -> int:
    try:
        values = pd.read_csv(args.trial_values, dtype=str, keep_default_na=False) if args.trial_values else None
        if values is not None:
            for c in values.columns:
                if c in rawdata.NUMERIC_TRIAL_COLUMNS:
                    values[c] = [float(x) if x.strip() else math.nan for x in values[c]]
        res = import_ddf_dir(args.dir, args.out, rest_position_mm=args.rest_position_mm,
                             invert_position=args.invert_position, gear_ratio=args.gear_ratio,
                             stim_channel=args.stim_channel, metadata=_parse_meta(args.meta),
                             trial_values=values, overwrite=args.overwrite)
    except RawDataError as exc:
        print(f"import-ddf: ERROR: {exc}")
        return 2
    print(f"{res.folder}: {len(res.trials)} trials from {args.dir}")
    for n in res.notes:
        print(f"  note: {n}")
    if res.todo:
        print(f"  {len(res.todo)} template field(s) to fill in (marked '{FILL_IN}' in metadata.yaml / trials.csv):")
        for t in res.todo:
            print(f"    - {t}")
        print("  the folder does not validate until they are filled in")
        return 3
    from insectmodel.validation import validate_animal

    v = validate_animal(res.folder)
    print(f"  validation: {'VALID' if v.valid else 'INVALID'} ({len(v.rejected_trials)} trial(s) rejected)")
    for r in v.rows:
        print(f"    {r['severity'].upper()}: {r['file']} {r['where']}: {r['message']}")
    return 0 if v.valid else 1


def add_subcommands(sub) -> None:
    p = sub.add_parser("import-ddf", help="build an animal folder from a directory of Aurora DMC .ddf files")
    p.add_argument("dir", type=Path, help="directory of .ddf files (one trial each; session order = name order)")
    p.add_argument("--out", type=Path, required=True, help="animal folder to create, e.g. raw_data/K")
    p.add_argument("--rest-position-mm", type=float, default=None,
                   help="AI0 lever position (mm) at rest length (default: each file's position before its "
                        "first action, where that rule applies)")
    p.add_argument("--invert-position", action="store_true", help="the lever position grows when the muscle shortens")
    p.add_argument("--gear-ratio", type=float, default=1.0, help="lever gear ratio (position / GR, force * GR)")
    p.add_argument("--stim-channel", default="AI2", help="stimulation channel (AI2, or Stim for the TTL flag)")
    p.add_argument("--meta", action="append", default=[], metavar="KEY=VALUE",
                   help="metadata value (YAML), e.g. --meta species='Carausius morosus' --meta date=2010-05-04")
    p.add_argument("--trial-values", type=Path, default=None,
                   help="CSV with trial_id and trial-sheet columns to fill in (e.g. counter_force_rel)")
    p.add_argument("--overwrite", action="store_true", help="write into a non-empty --out folder")
    p.set_defaults(func=_cmd_import)
