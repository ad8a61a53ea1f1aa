"""A corpus of damaged and hostile animal folders (issue 11), made from the small good animal of
conftest.write_small_animal by one damage function per case; nothing large is committed.

Each :class:`Case` says what the validator must answer: ``scope`` "trial" (only ``trial`` is
rejected, the animal stays valid), "animal" (the animal is invalid) or "accept" (valid, nothing
rejected; optionally a warning); ``check``/``file``/``where``/``message`` must appear in one finding.
``limits`` replaces resource limits for the case (small limits keep the bomb cases fast).
docs/raw-data-format.md ("Damaged and hostile input") has the table of these cases.
"""

from __future__ import annotations

import gzip
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from insectmodel import ddf, rawdata

TRACE_HEADER = "time_s,length_mm,force_mN,stim_V"


@dataclass
class Case:
    name: str
    group: str
    damage: Callable[[Path], None]
    scope: str  # trial | animal | accept
    check: str | None = None
    trial: str | None = None
    file: str | None = None  # the finding's file ends with this
    where: str | None = None  # ... its place contains this
    message: str | None = None  # ... its message contains this
    limits: dict = field(default_factory=dict)
    plausibility: dict = field(default_factory=dict)
    severity: str = "error"
    rejected: tuple[str, ...] | None = None  # the rejected trials (default: just ``trial``)
    folder_name: str = "X1"
    note: str = ""  # what the class is, for the docs table


# ---------------------------------------------------------------------------------------- helpers
def trace_text(folder: Path, tid: str) -> str:
    return gzip.decompress((folder / f"traces/{tid}.csv.gz").read_bytes()).decode()


def put_gz(folder: Path, tid: str, data: bytes | str) -> None:
    if isinstance(data, str):
        data = data.encode()
    (folder / f"traces/{tid}.csv.gz").write_bytes(gzip.compress(data, mtime=0))


def as_plain(folder: Path, tid: str, data: bytes | str) -> None:
    """Replace trial ``tid``'s trace by an uncompressed .csv holding ``data``."""
    if isinstance(data, str):
        data = data.encode()
    (folder / f"traces/{tid}.csv.gz").unlink()
    (folder / f"traces/{tid}.csv").write_bytes(data)
    sheet(folder, tid, file=f"traces/{tid}.csv")


def lines_of(folder: Path, tid: str) -> list[str]:
    return trace_text(folder, tid).splitlines()


def edit_line(folder: Path, tid: str, lineno: int, fn) -> None:
    lines = lines_of(folder, tid)
    lines[lineno - 1] = fn(lines[lineno - 1])
    put_gz(folder, tid, "\n".join(lines) + "\n")


def sheet(folder: Path, tid: str | None = None, **values) -> None:
    df = pd.read_csv(folder / "trials.csv", dtype=str, keep_default_na=False)
    for col, v in values.items():
        df.loc[df.trial_id == tid, col] = str(v)
    df.to_csv(folder / "trials.csv", index=False, lineterminator="\n")


def sheet_text(folder: Path, fn) -> None:
    p = folder / "trials.csv"
    p.write_bytes(fn(p.read_bytes()))


def meta_text(folder: Path, fn) -> None:
    p = folder / "metadata.yaml"
    p.write_text(fn(p.read_text()))


def meta_replace(key: str, value: str):
    def fn(text):
        out = [(f"{key}: {value}" if ln.startswith(f"{key}:") else ln) for ln in text.splitlines()]
        return "\n".join(out) + "\n"
    return fn


def retrace(folder: Path, tid: str, fn) -> None:
    path = folder / f"traces/{tid}.csv.gz"
    tr = rawdata.read_trace(path)
    fn(tr)
    rawdata.write_trace(tr, path)


def to_ddf(folder: Path, tid: str = "T02", fn=None) -> Path:
    """Trial ``tid`` as a .ddf file (protocol array from its sheet settings); ``fn`` edits its lines."""
    animal = rawdata.read_animal(folder)
    row = animal.trial(tid)
    path = folder / f"traces/{tid}.ddf"
    ddf.write_ddf(animal.trace(tid), path, stimulation=dict(row))
    (folder / f"traces/{tid}.csv.gz").unlink()
    sheet(folder, tid, file=f"traces/{tid}.ddf")
    if fn is not None:
        lines = path.read_text().split("\n")
        fn(lines)
        path.write_text("\n".join(lines))
    return path


def ddf_data_line(lines: list[str], sample: int) -> int:
    """0-based index of sample ``sample`` in a .ddf file's lines."""
    return next(i for i, ln in enumerate(lines) if ln.startswith("Sample\t")) + 1 + sample


def set_ddf_cell(sample: int, channel_index: int, value: str):
    def fn(lines):
        i = ddf_data_line(lines, sample)
        cells = lines[i].split("\t")
        cells[channel_index] = value
        lines[i] = "\t".join(cells)
    return fn


def replace_ddf_line(prefix: str, new: str):
    def fn(lines):
        i = next(i for i, ln in enumerate(lines) if ln.startswith(prefix))
        lines[i] = new
    return fn


def gzip_bomb(folder: Path, tid: str, n_bytes: int) -> None:
    """A valid-looking CSV trace of ``n_bytes`` (highly repetitive: compresses about 1000:1)."""
    row = b"0.000000,0.00000,2.0000,0.00\n"
    body = TRACE_HEADER.encode() + b"\n" + row * (n_bytes // len(row))
    (folder / f"traces/{tid}.csv.gz").write_bytes(gzip.compress(body, compresslevel=9, mtime=0))


def yaml_alias_bomb(levels: int = 9, width: int = 9) -> str:
    out = ['a0: &a0 ["lol"]']
    for k in range(1, levels + 1):
        out.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]")
    return "\n".join(out) + "\n"


def symlink(target, link: Path) -> None:
    link.unlink() if link.exists() or link.is_symlink() else None
    os.symlink(target, link)


def copy_animal(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst, symlinks=True)
    return dst


# ------------------------------------------------------------------------------------------ cases
def _bad_folder_names():
    return ["A B", "Äffchen", "a<b", "cost$", "back`tick", "-dash", "x" * 65, "semi;colon", "new\nline", "br{ace}"]


def build_cases() -> list[Case]:
    C = Case
    cases = [
        # ---- trace bytes and encoding
        C("gz_binary_bytes", "trace bytes", lambda f: put_gz(f, "T03", TRACE_HEADER.encode() + b"\n" +
          bytes(range(256)) * 4), "trial", "trace_read", "T03", "T03.csv.gz", "line 2, column", "binary byte",
          note="gzip trace holding binary bytes"),
        C("plain_binary_bytes", "trace bytes", lambda f: as_plain(f, "T03", "\n".join(lines_of(f, "T03")[:4]) +
          "\n0.0015,0\x00\x01,2,0\n"), "trial", "trace_read", "T03", "T03.csv", "line 5, column 9", "binary byte 0x00",
          note="plain trace holding a NUL byte"),
        C("non_utf8_trace", "trace bytes", lambda f: put_gz(f, "T03", "\n".join(lines_of(f, "T03")[:9]).encode() +
          b"\n0.0045,0,2\xff,0\n"), "trial", "trace_read", "T03", "T03.csv.gz", "line 10, column 11", "not UTF-8",
          note="non-UTF-8 byte in a trace"),
        C("binary_trace_not_gzip", "trace bytes", lambda f: (f / "traces/T03.csv.gz").write_bytes(os.urandom(4096)),
          "trial", "trace_read", "T03", "T03.csv.gz", None, "corrupt compressed file",
          note="random bytes named .csv.gz"),
        C("truncated_gzip", "trace bytes", lambda f: (f / "traces/T03.csv.gz").write_bytes(
          (f / "traces/T03.csv.gz").read_bytes()[:300]), "trial", "trace_read", "T03", "T03.csv.gz", None, "truncated",
          note="gzip stream cut short"),
        C("bom_header", "trace bytes", lambda f: put_gz(f, "T03", "\ufeff" + trace_text(f, "T03")), "accept",
          "encoding", "T03", "T03.csv.gz", "line 1", "byte-order mark", severity="warning",
          note="UTF-8 byte-order mark before the header (accepted, warning)"),
        C("empty_trace", "trace bytes", lambda f: (f / "traces/T03.csv.gz").write_bytes(b""), "trial", "trace_read",
          "T03", "T03.csv.gz", None, "empty"),
        C("header_only", "trace bytes", lambda f: put_gz(f, "T03", TRACE_HEADER + "\n"), "trial", "trace_read",
          "T03", "T03.csv.gz", None, "no samples"),
        C("single_sample", "trace bytes", lambda f: put_gz(f, "T03", "\n".join(lines_of(f, "T03")[:2]) + "\n"),
          "trial", "samples", "T03", "T03.csv.gz", None, "at least 2"),
        # ---- trace structure
        C("duplicated_column", "trace columns", lambda f: put_gz(f, "T03", "\n".join(
          ln + ",0" if i else TRACE_HEADER + ",force_mN" for i, ln in enumerate(lines_of(f, "T03"))) + "\n"),
          "trial", "trace_read", "T03", "T03.csv.gz", "header (line 1)", "duplicated column(s) force_mN"),
        C("missing_column", "trace columns", lambda f: put_gz(f, "T03", "\n".join(
          ",".join(ln.split(",")[:3]) for ln in lines_of(f, "T03")) + "\n"), "trial", "trace_read", "T03",
          "T03.csv.gz", "header (line 1)", "missing column(s) stim_V"),
        C("not_a_number", "trace columns", lambda f: edit_line(f, "T03", 10, lambda ln: ln.replace(",2.0000,", ",x1,")),
          "trial", "trace_read", "T03", "T03.csv.gz", "line 10, column 'force_mN'", "not a number: 'x1'"),
        C("quoted_field", "trace columns", lambda f: edit_line(f, "T03", 12, lambda ln: ln.replace(",2.0000,",
          ',"2.0,', 1)), "trial", "trace_read", "T03", "T03.csv.gz", "line 12, column 'force_mN'", "not a number"),
        C("row_too_many_fields", "trace columns", lambda f: edit_line(f, "T03", 20, lambda ln: ln + ",7"), "trial",
          "trace_read", "T03", "T03.csv.gz", "line 20", "5 fields"),
        C("row_too_few_fields", "trace columns", lambda f: edit_line(f, "T03", 20, lambda ln: ln.rsplit(",", 1)[0]),
          "trial", "trace_read", "T03", "T03.csv.gz", "line 20", "row has 3 fields, the header 4"),
        C("blank_line_inside", "trace columns", lambda f: edit_line(f, "T03", 30, lambda ln: ln + "\n"), "trial",
          "trace_read", "T03", "T03.csv.gz", "line 31", "blank line"),
        C("nan_value", "trace values", lambda f: edit_line(f, "T03", 52, lambda ln: ln.replace(",2.0000,", ",nan,")),
          "trial", "finite", "T03", "T03.csv.gz", "line 52, column 'force_mN'", "NaN"),
        C("inf_value", "trace values", lambda f: retrace(f, "T03", lambda tr: tr.length_mm.__setitem__(7, np.inf)),
          "trial", "finite", "T03", "T03.csv.gz", "line 9, column 'length_mm'", "non-finite"),
        C("time_not_increasing", "trace values", lambda f: retrace(f, "T03", lambda tr: tr.time_s.__setitem__(
          100, tr.time_s[98])), "trial", "monotonic_time", "T03", "T03.csv.gz", "line 102", "does not increase"),
        C("uneven_interval_at_jump", "trace values", lambda f: retrace(f, "T03", lambda tr: (
          tr.time_s.__setitem__(slice(1500, None), tr.time_s[1500:] + 0.003),
          tr.time_s.__setitem__(slice(400, None), tr.time_s[400:] + 0.0001))), "trial", "sample_rate", "T03",
          "T03.csv.gz", "line 1502, column 'time_s'", "largest is 3.5 ms",
          note="irregular sampling reported at the largest jump (line of the jump), the first one named too"),
        C("time_in_ms", "units", lambda f: retrace(f, "T04", lambda tr: tr.time_s.__setitem__(slice(None),
          tr.time_s * 1000)), "trial", "units", "T04", "T04.csv.gz", "column 'time_s'", "time in ms instead of s"),
        C("force_in_uN", "units", lambda f: retrace(f, "T04", lambda tr: tr.force_mN.__setitem__(slice(None),
          tr.force_mN * 1000)), "trial", "units", "T04", "T04.csv.gz", "column 'force_mN'", "uN instead of mN"),
        C("length_in_um", "units", lambda f: retrace(f, "T06", lambda tr: tr.length_mm.__setitem__(slice(None),
          tr.length_mm * 1000)), "trial", "units", "T06", "T06.csv.gz", "column 'length_mm'", "um instead of mm"),
        C("length_offset_in_um", "units", lambda f: sheet(f, "T06", length_offset_mm=-100), "trial", "settings",
          "T06", "trials.csv", "column 'length_offset_mm'", "um?"),
        C("stim_channel_always_zero", "stimulus", lambda f: retrace(f, "T04", lambda tr: tr.stim_V.__setitem__(
          slice(None), 0.0)), "trial", "stimulus_channel", "T04", "T04.csv.gz", "column 'stim_V'", "no pulse",
          note="declared train, stimulation channel always 0 V"),
        C("stim_onset_disagrees", "stimulus", lambda f: sheet(f, "T04", stim_onset_s=0.3), "trial", "stimulus_onset",
          "T04", "T04.csv.gz", "column 'stim_V'", "first stimulus pulse at 0.1 s"),
        C("stim_onset_in_ms", "stimulus", lambda f: sheet(f, "T02", stim_onset_s=100), "trial", "stimulus_onset",
          "T02", "T02.csv.gz", "column 'stim_V'", "in ms instead of s?", note="onset written in ms (100 for 0.1 s)"),
        C("release_outside_trace", "settings vs trace", lambda f: sheet(f, "T07", release_time_s=5.0), "trial",
          "settings", "T07", "trials.csv", "column 'release_time_s'", "lies outside the trace"),
        C("train_past_trace_end", "settings vs trace", lambda f: sheet(f, "T05", stim_duration_s=3.0), "trial",
          "settings", "T05", "trials.csv", "column 'stim_duration_s'", "after the end of the trace"),
        C("length_offset_disagrees", "settings vs trace", lambda f: sheet(f, "T06", length_offset_mm=-0.2), "trial",
          "length_offset", "T06", "T06.csv.gz", "column 'length_mm'", "holds -0.1 mm"),
        # ---- resource limits (small configured limits: fast)
        C("gzip_bomb", "limits", lambda f: gzip_bomb(f, "T03", 4 * 2**20), "trial", "trace_read", "T03",
          "T03.csv.gz", None, "decompresses to more than the limit of 1048576 bytes",
          limits={"max_decompressed_bytes": 2**20}, note="4 MiB of CSV in 4 kB of gzip; limit 1 MiB"),
        C("too_many_rows", "limits", lambda f: put_gz(f, "T03", TRACE_HEADER + "\n" + "".join(
          f"{i / 2000:.6f},0.00000,2.0000,0.00\n" for i in range(4000))), "trial", "trace_read", "T03",
          "T03.csv.gz", None, "4000 rows, more than the limit of 3000", limits={"max_rows_per_trace": 3000}),
        C("file_too_large", "limits", lambda f: put_gz(f, "T03", TRACE_HEADER + "\n" + "".join(
          f"{i / 2000:.6f},0.00000,{v:.4f},0.00\n" for i, v in enumerate(np.random.default_rng(1).random(20000)))),
          "trial", "trace_read", "T03", "T03.csv.gz", None, "more than the limit of 50000 bytes",
          limits={"max_file_bytes": 50000}, note="a trace file above max_file_bytes (here 50 kB)"),
        C("sheet_too_large", "limits", lambda f: sheet_text(f, lambda b: b + b"# " + b"x" * 5000 + b"\n"), "animal",
          "trial_sheet", None, "trials.csv", None, "more than the limit of 4096 bytes",
          limits={"max_text_file_bytes": 4096}),
        C("yaml_alias_bomb", "limits", lambda f: meta_text(f, lambda t: t + yaml_alias_bomb()), "animal", "metadata",
          None, "metadata.yaml", "line", "alias", note="billion laughs: 9 levels of 9 aliases"),
        C("yaml_expansion_bomb", "limits", lambda f: meta_text(f, lambda t: t + yaml_alias_bomb(4, 8)), "animal",
          "metadata", None, "metadata.yaml", "line", "expands to more than 100 nodes",
          limits={"yaml_max_aliases": 1000, "yaml_max_nodes": 100},
          note="few aliases, large expansion (node bound)"),
        C("yaml_deep_nesting", "limits", lambda f: meta_text(f, lambda t: t + "deep: " + "[" * 5000 + "]" * 5000 +
          "\n"), "animal", "metadata", None, "metadata.yaml", "line", "nested deeper than 16 levels"),
        C("yaml_recursive_alias", "limits", lambda f: meta_text(f, lambda t: t + "loop: &x [1, *x]\n"), "animal",
          "metadata", None, "metadata.yaml", "line", "recursive alias"),
        C("time_limit_per_folder", "limits", lambda f: None, "animal", "time_limit", "T01", "trials.csv",
          "trial 'T01'", "took more than", limits={"max_seconds_per_folder": 1e-9},
          note="time per folder exceeded: the remaining trials are rejected"),
        # ---- paths
        C("absolute_path", "paths", lambda f: sheet(f, "T03", file=str((f / "traces/T03.csv.gz").resolve())),
          "trial", "trial_file", "T03", "trials.csv", "column 'file'", "absolute path"),
        C("dotdot_path", "paths", lambda f: sheet(f, "T03", file="traces/../traces/T03.csv.gz"), "trial",
          "trial_file", "T03", "trials.csv", "column 'file'", "contains '..'"),
        C("other_animals_trace", "paths", lambda f: (copy_animal(f, f.parent / "Y1"),
          sheet(f, "T03", file="../Y1/traces/T03.csv.gz")), "trial", "trial_file", "T03", "trials.csv", None,
          "stay inside the animal folder", note="file of another animal via ../Y1/..."),
        C("backslash_path", "paths", lambda f: sheet(f, "T03", file="traces\\T03.csv.gz"), "trial", "trial_file",
          "T03", "trials.csv", None, "backslash"),
        C("symlinked_trace", "paths", lambda f: ((f / "traces/T03.csv.gz").rename(f.parent / "elsewhere.csv.gz"),
          symlink(f.parent / "elsewhere.csv.gz", f / "traces/T03.csv.gz")), "trial", "trial_file", "T03",
          "T03.csv.gz", None, "symbolic link"),
        C("symlinked_traces_folder", "paths", lambda f: ((f / "traces").rename(f.parent / "traces_elsewhere"),
          symlink(f.parent / "traces_elsewhere", f / "traces")), "animal", "trial_file", "T01", "traces", None,
          "symbolic link", note="traces/ is a symlink: every trial rejected, so the animal"),
        C("directory_as_trace", "paths", lambda f: ((f / "traces/T03.csv.gz").unlink(),
          (f / "traces/T03.csv.gz").mkdir()), "trial", "trace_read", "T03", "T03.csv.gz", None, "is a directory"),
        C("fifo_as_trace", "paths", lambda f: ((f / "traces/T03.csv.gz").unlink(),
          os.mkfifo(f / "traces/T03.csv.gz")), "trial", "trace_read", "T03", "T03.csv.gz", None,
          "not a regular file", note="a named pipe (device-like file) as trace: never opened"),
        C("missing_trace", "paths", lambda f: (f / "traces/T03.csv.gz").unlink(), "trial", "trial_file", "T03",
          "T03.csv.gz", None, "does not exist"),
        C("unsupported_suffix", "paths", lambda f: sheet(f, "T03", file="traces/T03.xlsx"), "trial", "trial_sheet",
          "T03", "trials.csv", "column 'file'", "unsupported trace file type"),
        C("two_trials_one_file", "paths", lambda f: sheet(f, "T04", file="traces/T03.csv.gz"), "trial",
          "trial_sheet", "T04", "trials.csv", "column 'file'", "duplicate trace file",
          rejected=("T03", "T04"), note="both trials naming the file are rejected"),
        C("orphan_fifo", "paths", lambda f: os.mkfifo(f / "traces/extra.csv"), "accept", "orphan_file", None,
          "extra.csv", None, "not a regular file", severity="warning"),
        # ---- trial sheet rows: each rejects its trial only
        C("unknown_protocol", "trial sheet", lambda f: sheet(f, "T03", protocol="isometric_trian"), "trial",
          "trial_sheet", "T03", "trials.csv", "line 4, column 'protocol'", "unknown protocol"),
        C("unknown_stim_kind", "trial sheet", lambda f: sheet(f, "T03", stim_kind="burst"), "trial", "trial_sheet",
          "T03", "trials.csv", "line 4, column 'stim_kind'", "unknown stimulation kind"),
        C("missing_setting", "trial sheet", lambda f: sheet(f, "T07", release_time_s=""), "trial", "trial_sheet",
          "T07", "trials.csv", "line 8, column 'release_time_s'", "required for protocol"),
        C("stim_kind_wrong_for_protocol", "trial sheet", lambda f: sheet(f, "T02", stim_kind="train",
          stim_frequency_hz=50, stim_duration_s=0.2), "trial", "trial_sheet", "T02", "trials.csv", "column 'stim_kind'",
          "needs stim_kind single_pulse"),
        C("order_zero", "trial sheet", lambda f: sheet(f, "T03", order=0), "trial", "trial_sheet", "T03", "trials.csv",
          "column 'order'", "integer >= 1, got 0"),
        C("order_negative", "trial sheet", lambda f: sheet(f, "T03", order=-2), "trial", "trial_sheet", "T03",
          "trials.csv", "column 'order'", "got -2"),
        C("order_fractional", "trial sheet", lambda f: sheet(f, "T03", order=3.5), "trial", "trial_sheet", "T03",
          "trials.csv", "column 'order'", "got 3.5"),
        C("order_duplicate", "trial sheet", lambda f: sheet(f, "T04", order=3), "trial", "trial_sheet", "T04",
          "trials.csv", "column 'order'", "duplicate session order 3", rejected=("T03", "T04"),
          note="both rows rejected"),
        C("trial_id_duplicate", "trial sheet", lambda f: sheet(f, "T04", trial_id="T03"), "trial", "trial_sheet", "T03",
          "trials.csv", "column 'trial_id'", "duplicate trial id 'T03'"),
        C("trial_id_empty", "trial sheet", lambda f: sheet(f, "T03", trial_id=""), "trial", "trial_sheet", "line 4",
          "trials.csv", "line 4, column 'trial_id'", "empty trial id", note="rejected as 'line 4'"),
        C("setting_not_a_number", "trial sheet", lambda f: sheet(f, "T04", stim_frequency_hz="sixty"), "trial",
          "trial_sheet", "T04", "trials.csv", "column 'stim_frequency_hz'", "not a number: 'sixty'"),
        C("setting_inf", "trial sheet", lambda f: sheet(f, "T04", stim_frequency_hz="inf"), "trial", "trial_sheet",
          "T04", "trials.csv", "column 'stim_frequency_hz'", "not a finite number"),
        C("counter_force_rel_zero", "trial sheet", lambda f: sheet(f, "T07", counter_force_rel=0), "trial",
          "trial_sheet", "T07", "trials.csv", "column 'counter_force_rel'", "must be > 0"),
        C("counter_force_rel_negative", "trial sheet", lambda f: sheet(f, "T07", counter_force_rel=-0.25), "trial",
          "trial_sheet", "T07", "trials.csv", "column 'counter_force_rel'", "must be > 0, got -0.25"),
        C("negative_pulse_width", "trial sheet", lambda f: sheet(f, "T04", stim_pulse_width_ms=-0.5), "trial",
          "trial_sheet", "T04", "trials.csv", "column 'stim_pulse_width_ms'", "must be > 0"),
        C("negative_onset", "trial sheet", lambda f: sheet(f, "T04", stim_onset_s=-0.1), "trial", "trial_sheet",
          "T04", "trials.csv", "column 'stim_onset_s'", "must be >= 0"),
        C("train_1e9_hz", "trial sheet", lambda f: sheet(f, "T04", stim_frequency_hz=1e9), "trial", None, "T04",
          "trials.csv", "column 'stim_", "Hz", note="1e9 Hz: overlapping pulses and above max_stim_frequency_hz"),
        C("frequency_above_maximum", "trial sheet", lambda f: sheet(f, "T04", stim_frequency_hz=1500,
          stim_pulse_width_ms=0.1), "trial", "settings", "T04", "trials.csv", "column 'stim_frequency_hz'",
          "above the maximum stimulation frequency 1000 Hz"),
        C("pulse_width_in_us", "trial sheet", lambda f: sheet(f, "T02", stim_pulse_width_ms=500), "trial", "settings",
          "T02", "trials.csv", "column 'stim_pulse_width_ms'", "given in us?"),
        C("row_wrong_field_count", "trial sheet", lambda f: sheet_text(f, lambda b: b.replace(
          b"\nT05,5,", b"\nT05,5,extra,", 1)), "trial", "trial_sheet", "T05", "trials.csv", "line 6", "fields"),
        C("bad_trial_id", "trial sheet", lambda f: sheet(f, "T03", trial_id="T 03/x"), "trial", "trial_sheet",
          "T 03/x", "trials.csv", "column 'trial_id'", "outside the pattern"),
        # ---- trial sheet as a whole: the animal
        C("sheet_missing", "trial sheet (whole)", lambda f: (f / "trials.csv").unlink(), "animal", "trial_sheet", None,
          "trials.csv", None, "trial sheet is missing"),
        C("sheet_missing_column", "trial sheet (whole)", lambda f: pd.read_csv(f / "trials.csv", dtype=str).drop(
          columns=["protocol"]).to_csv(f / "trials.csv", index=False), "animal", "trial_sheet", None, "trials.csv",
          "header (line 1)", "missing column(s): protocol"),
        C("sheet_duplicated_column", "trial sheet (whole)", lambda f: sheet_text(f, lambda b: b.replace(b"notes",
          b"order", 1)), "animal", "trial_sheet", None, "trials.csv", "header (line 1)", "duplicated column(s): order"),
        C("sheet_non_utf8", "trial sheet (whole)", lambda f: sheet_text(f, lambda b: b.replace(b"T09", b"T\xe909")),
          "animal", "trial_sheet", None, "trials.csv", "line 10, column 2", "not UTF-8"),
        C("sheet_binary", "trial sheet (whole)", lambda f: (f / "trials.csv").write_bytes(os.urandom(2000)), "animal",
          "trial_sheet", None, "trials.csv", "line", None),
        C("sheet_header_only", "trial sheet (whole)", lambda f: sheet_text(f, lambda b: b.split(b"\n")[0] + b"\n"),
          "animal", "trial_sheet", None, "trials.csv", None, "no trials"),
        C("sheet_unclosed_quote", "trial sheet (whole)", lambda f: sheet_text(f, lambda b: b.replace(b"\nT05,", b'\n"T05,', 1)),
          "animal", None, None, "trials.csv", None, None,
          note="an unclosed quote swallows the rest of the sheet: what is left cannot serve an analysis"),
        C("every_row_bad", "trial sheet (whole)", lambda f: sheet_text(f, lambda b: b.replace(b",train,", b",tr,")
          .replace(b",single_pulse,", b",sp,").replace(b",pattern,", b",pt,")), "animal", "sufficiency", None, None,
          None, "no analysis can run", note="every row rejected: nothing left for any analysis"),
        # ---- stimulation patterns
        C("pattern_path_traversal", "patterns", lambda f: sheet(f, "T08", stim_pattern="../../metadata"), "trial",
          "trial_sheet", "T08", "trials.csv", "column 'stim_pattern'", "a name, not a path"),
        C("pattern_missing", "patterns", lambda f: sheet(f, "T08", stim_pattern="pattern9"), "trial", "pattern", "T08",
          "pattern9.csv", None, "missing"),
        C("pattern_negative", "patterns", lambda f: (f / "patterns/pattern1.csv").write_text(
          "spike_time_s\n-0.01\n0.02\n"), "trial", "pattern", "T08", "pattern1.csv", "line 2", "negative", rejected=("T08", "T09")),
        C("pattern_unsorted", "patterns", lambda f: (f / "patterns/pattern1.csv").write_text(
          "spike_time_s\n0.0\n0.05\n0.02\n"), "trial", "pattern", "T08", "pattern1.csv", "line 4", "strictly increasing", rejected=("T08", "T09")),
        C("pattern_empty", "patterns", lambda f: (f / "patterns/pattern1.csv").write_text("spike_time_s\n"), "trial",
          "pattern", "T08", "pattern1.csv", None, "no spike times", rejected=("T08", "T09")),
        C("pattern_beyond_trace", "patterns", lambda f: (f / "patterns/pattern1.csv").write_text(
          "spike_time_s\n0.0\n0.02\n0.05\n5.0\n"), "trial", "pattern", "T08", "pattern1.csv", "line 5",
          "beyond the end", rejected=("T08", "T09")),
        C("pattern_binary", "patterns", lambda f: (f / "patterns/pattern1.csv").write_bytes(b"\x89PNG\r\n\x1a\n" +
          os.urandom(64)), "trial", "pattern", "T08", "pattern1.csv", "line", None, rejected=("T08", "T09")),
        C("pattern_symlink", "patterns", lambda f: ((f / "patterns/pattern1.csv").rename(f.parent / "p.csv"),
          symlink(f.parent / "p.csv", f / "patterns/pattern1.csv")), "trial", "pattern", "T08", "pattern1.csv", None,
          "symbolic link", rejected=("T08", "T09")),
        # ---- metadata: the animal
        C("metadata_missing", "metadata", lambda f: (f / "metadata.yaml").unlink(), "animal", "metadata", None,
          "metadata.yaml", None, "metadata file is missing"),
        C("metadata_syntax", "metadata", lambda f: meta_text(f, lambda t: t + "bad: [1, 2\n"), "animal", "metadata",
          None, "metadata.yaml", "line", "not valid YAML"),
        C("metadata_non_utf8", "metadata", lambda f: (f / "metadata.yaml").write_bytes(
          (f / "metadata.yaml").read_bytes().replace(b"test", b"t\xe9st")), "animal", "metadata", None,
          "metadata.yaml", "column", "not UTF-8"),
        C("metadata_binary", "metadata", lambda f: (f / "metadata.yaml").write_bytes(b"\x00\x01" * 50), "animal",
          "metadata", None, "metadata.yaml", "line 1, column 1", "binary byte"),
        C("metadata_not_mapping", "metadata", lambda f: (f / "metadata.yaml").write_text("- a\n- b\n"), "animal",
          "metadata", None, "metadata.yaml", None, "mapping"),
        C("impossible_date_unquoted", "metadata", lambda f: meta_text(f, meta_replace("date", "2009-13-45")),
          "animal", "metadata", None, "metadata.yaml", "key 'date'", "impossible date"),
        C("impossible_date_feb30", "metadata", lambda f: meta_text(f, meta_replace("date", "'2009-02-30'")),
          "animal", "metadata", None, "metadata.yaml", "key 'date'", "impossible date"),
        C("future_date", "metadata", lambda f: meta_text(f, meta_replace("date", "'2999-01-01'")), "animal",
          "metadata", None, "metadata.yaml", "key 'date'", "outside"),
        C("date_not_iso", "metadata", lambda f: meta_text(f, meta_replace("date", "12.05.2009")), "animal",
          "metadata", None, "metadata.yaml", "key 'date'", "ISO date"),
        C("rest_length_inf", "metadata", lambda f: meta_text(f, meta_replace("rest_length_mm", ".inf")), "animal",
          "metadata", None, "metadata.yaml", "key 'rest_length_mm'", "positive finite number"),
        C("rest_length_true", "metadata", lambda f: meta_text(f, meta_replace("rest_length_mm", "true")), "animal",
          "metadata", None, "metadata.yaml", "key 'rest_length_mm'", "got True"),
        C("rest_length_in_um", "metadata", lambda f: meta_text(f, meta_replace("rest_length_mm", "1410")), "animal",
          "metadata", None, "metadata.yaml", "key 'rest_length_mm'", "wrong unit (um?)"),
        C("species_not_string", "metadata", lambda f: meta_text(f, meta_replace("species", "42")), "animal",
          "metadata", None, "metadata.yaml", "key 'species'", "non-empty string, got int"),
        C("leg_not_string", "metadata", lambda f: meta_text(f, meta_replace("leg", "[right, middle]")), "animal",
          "metadata", None, "metadata.yaml", "key 'leg'", "got list"),
        C("experimenter_null", "metadata", lambda f: meta_text(f, meta_replace("experimenter", "null")), "animal",
          "metadata", None, "metadata.yaml", "key 'experimenter'", "got NoneType"),
        C("animal_id_mismatch", "metadata", lambda f: meta_text(f, meta_replace("animal_id", "Y9")), "animal",
          "metadata", None, "metadata.yaml", "key 'animal_id'", "does not match the folder name"),
        C("metadata_missing_key", "metadata", lambda f: meta_text(f, lambda t: "\n".join(
          ln for ln in t.splitlines() if not ln.startswith("leg:")) + "\n"), "animal", "metadata", None,
          "metadata.yaml", None, "missing required key(s): leg"),
        C("source_seed_not_int", "metadata", lambda f: meta_text(f, lambda t: t.replace("seed: 1", "seed: one")),
          "animal", "metadata", None, "metadata.yaml", "key 'source'", "seed must be an integer"),
        # ---- Aurora .ddf traces
        C("ddf_good", "ddf", lambda f: to_ddf(f), "accept", note="a well-formed .ddf trace (control case)"),
        C("ddf_nan", "ddf", lambda f: to_ddf(f, fn=set_ddf_cell(40, 2, "NaN")), "trial", None, "T02", "T02.ddf",
          "line ", "NaN", note="NaN in the data block: named by .ddf line and channel AI1"),
        C("ddf_sample_rate_tiny", "ddf", lambda f: to_ddf(f, fn=replace_ddf_line("Sample Frequency",
          "Sample Frequency (Hz): 1e-300")), "trial", None, "T02", "T02.ddf", "line 2", "sample frequency 1e-300 Hz is not plausible"),
        C("ddf_negative_wait", "ddf", lambda f: to_ddf(f, fn=lambda ls: ls.__setitem__(
          next(i for i, ln in enumerate(ls) if "\tStop\t" in ln), "-1.000000\tStop\t\t\t")), "trial", None,
          "T02", "T02.ddf", "line", "wait time must be a finite number >= 0 s, got '-1.000000'"),
        C("ddf_onset_disagrees", "ddf", lambda f: (to_ddf(f), sheet(f, "T02", stim_onset_s=0.2)), "trial", None,
          "T02", None, None, "0.2", note="trial sheet onset vs the .ddf protocol array"),
        C("ddf_not_a_number", "ddf", lambda f: to_ddf(f, fn=set_ddf_cell(10, 1, "abc")), "trial", "trace_read",
          "T02", "T02.ddf", "line", "not a number"),
        C("ddf_bad_first_line", "ddf", lambda f: to_ddf(f, fn=lambda ls: ls.__setitem__(0, "Hello")), "trial",
          "trace_read", "T02", "T02.ddf", "line 1", "not a DMC"),
        C("ddf_too_many_rows", "ddf", lambda f: to_ddf(f), "trial", "trace_read", "T02", "T02.ddf", None,
          "2000 samples, more than the limit of 1000", limits={"max_rows_per_trace": 1000},
          rejected=("T02", "T03", "T04", "T05", "T06", "T07", "T08", "T09"),
          note="row limit on a .ddf (limit 1000: every 2000-sample trace, .ddf or CSV, is rejected)"),
        C("ddf_binary", "ddf", lambda f: (to_ddf(f), (f / "traces/T02.ddf").write_bytes(os.urandom(3000))), "trial",
          None, "T02", "T02.ddf", None, None),
    ]
    for name in _bad_folder_names():
        cases.append(C(f"folder_name_{_slug(name)}", "folder names", lambda f: None, "animal", "folder_name", None,
                       None, None, "outside the allowed pattern", folder_name=name,
                       note=f"folder named {name!r}"))
    cases.append(C("folder_is_symlink", "folder names", lambda f: None, "animal", "folder", None, None, None,
                   "symbolic link", folder_name="LINK", note="the animal folder itself is a symlink"))
    return cases


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name.encode("ascii", "replace").decode())[:20] or "x"


def make_case_folder(case: Case, good: Path, tmp: Path) -> Path:
    """A copy of the good animal ``good`` damaged by ``case``, inside ``tmp``."""
    if case.name == "folder_is_symlink":
        real = copy_animal(good, tmp / "real_LINK")
        meta_text(real, meta_replace("animal_id", "LINK"))
        os.symlink(real, tmp / "LINK")
        return tmp / "LINK"
    folder = copy_animal(good, tmp / case.folder_name)
    if case.folder_name != good.name:
        meta_text(folder, meta_replace("animal_id", repr(case.folder_name) if "\n" not in case.folder_name
                                       else '"new\\nline"'))
    case.damage(folder)
    return folder
