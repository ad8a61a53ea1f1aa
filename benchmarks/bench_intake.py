"""Memory and time of the validator on hostile inputs with the DEFAULT limits (issue 11), and the
table of the damage corpus for docs/raw-data-format.md.

Run:  .venv/bin/python benchmarks/bench_intake.py            # bombs: peak RSS and CPU per case
      .venv/bin/python benchmarks/bench_intake.py --table    # markdown table of tests/intake_corpus.py

Each bomb case runs `validate_animal` in a fresh child process; the peak resident memory (ru_maxrss)
and user+sys CPU time of that child are measured with os.wait4. The baseline row is the good folder.
"""

from __future__ import annotations

import argparse
import gzip
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))

CHILD = """
import sys, json
from insectmodel.validation import validate_animal
r = validate_animal(sys.argv[1])
t = r.table()
f = t[t.severity == 'error']
print(json.dumps({'valid': r.valid, 'rejected': r.rejected_trials,
                  'first': (f.iloc[0]['message'][:110] if len(f) else '')}))
"""


def _measure(folder: Path) -> tuple[float, float, float, str]:
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(folder)], stdout=subprocess.PIPE, text=True)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    out = proc.stdout.read().strip()
    proc.stdout.close()
    return usage.ru_maxrss / 1024, usage.ru_utime + usage.ru_stime, wall, out


def bombs() -> None:
    from conftest import write_small_animal
    from intake_corpus import TRACE_HEADER, yaml_alias_bomb

    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        good = write_small_animal(d / "X1")
        cases = {}

        def case(name, fn):
            import shutil

            f = d / name / "X1"
            shutil.copytree(good, f)
            fn(f)
            cases[name] = f

        row = b"0.000000,0.00000,2.0000,0.00\n"

        def gz_bomb(f, n_bytes):
            # streamed so that the benchmark itself stays small: ~1 GiB of CSV in ~1 MB of gzip
            with gzip.open(f / "traces/T03.csv.gz", "wb", compresslevel=9) as gz:
                gz.write(TRACE_HEADER.encode() + b"\n")
                block = row * (2**20 // len(row))
                for _ in range(n_bytes // len(block)):
                    gz.write(block)

        def rows_just_under(f):
            n = 1_999_000  # just below max_rows_per_trace (2 000 000): the largest trace accepted
            with gzip.open(f / "traces/T03.csv.gz", "wb", compresslevel=1) as gz:
                gz.write(TRACE_HEADER.encode() + b"\n")
                for k in range(0, n, 100_000):
                    gz.write("".join(f"{i / 2000:.6f},0.00000,2.0000,0.00\n"
                                     for i in range(k, min(n, k + 100_000))).encode())

        def big_plain(f):
            (f / "traces/T03.csv.gz").unlink()
            with open(f / "traces/T03.csv", "wb") as fh:
                fh.truncate(65 * 2**20)  # sparse file just above max_file_bytes
            import intake_corpus as ic
            ic.sheet(f, "T03", file="traces/T03.csv")

        case("good folder (baseline)", lambda f: None)
        case("gzip bomb: 1 GiB of CSV in a .csv.gz", lambda f: gz_bomb(f, 2**30))
        case("largest accepted trace: 1.999e6 rows", rows_just_under)
        case("plain trace of 65 MiB (> max_file_bytes)", big_plain)
        case("YAML alias bomb (9 levels x 9 aliases)",
             lambda f: (f / "metadata.yaml").write_text((f / "metadata.yaml").read_text() + yaml_alias_bomb()))
        case("YAML alias bomb (30 levels x 2 aliases)",
             lambda f: (f / "metadata.yaml").write_text((f / "metadata.yaml").read_text() + yaml_alias_bomb(30, 2)))
        print(f"{'case':48s} {'peak RSS MiB':>12s} {'CPU s':>7s} {'wall s':>7s}  verdict / first error")
        for name, f in cases.items():
            rss, cpu, wall, out = _measure(f)
            print(f"{name:48s} {rss:12.0f} {cpu:7.2f} {wall:7.2f}  {out}")


def table() -> None:
    from dataclasses import replace

    from conftest import write_small_animal
    from intake_corpus import build_cases, make_case_folder
    from insectmodel.validation import Plausibility, ValidationSettings, validate_animal

    print("| class | damage | outcome | place | finding (check: message, abridged) |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as d:
        good = write_small_animal(Path(d) / "good" / "X1")
        for k, c in enumerate(build_cases()):
            tmp = Path(d) / f"c{k}"
            tmp.mkdir()
            folder = make_case_folder(c, good, tmp)
            s = ValidationSettings()
            s = replace(s, limits=replace(s.limits, **c.limits), plausibility=replace(Plausibility(), **c.plausibility))
            r = validate_animal(folder, s)
            t = r.table()
            sev = "error" if c.scope != "accept" else "warning"
            f = t[t.severity == sev]
            if c.check:
                f = f[f.check == c.check] if (f.check == c.check).any() else f
            msg = f"{f.iloc[0]['check']}: {f.iloc[0]['message']}" if len(f) else "-"
            place = ", ".join(x for x in (Path(f.iloc[0]["file"]).name if len(f) else "", f.iloc[0]["where"]
                                          if len(f) else "") if x) or "-"
            place = place.replace("|", "\\|").replace("\n", "\\n")
            msg = msg.replace(str(Path(d)), "...").replace("|", "\\|").replace("\n", "\\n")
            if len(msg) > 120:
                msg = msg[:117] + "..."
            if not r.valid:
                outcome = "animal invalid"
            elif r.rejected_trials:
                outcome = "trial " + ", ".join(sorted(r.rejected_trials)) + " rejected"
            else:
                outcome = "accepted" + (" (warning)" if len(t[t.severity == "warning"]) else "")
            note = (c.note or c.name.replace("_", " ")).replace("|", "\\|")
            print(f"| {c.group} | `{c.name}`: {note} | {outcome} | {place} | {msg} |")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args()
    table() if a.table else bombs()
