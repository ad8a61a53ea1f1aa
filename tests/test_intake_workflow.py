"""The workflow survives any folder (issue 11): damaged and hostile folders beside good ones, a run
finishes with exit code 0, lists each damaged folder with its reasons in the validation summary and the
report index, and leaves the per-animal results of the good animals byte-identical to a run without
the damaged folders; an interrupted run resumes with a plain `snakemake` (profiles/default)."""

from __future__ import annotations

import html
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

import intake_corpus as ic
from conftest import REPO, write_small_animal
from test_workflow import SNAKEMAKE, run_snakemake

DAMAGED = {  # folder -> (damage, a phrase of the reason the summary must give)
    "D1": (lambda f: (f / "metadata.yaml").write_text((f / "metadata.yaml").read_text() + ic.yaml_alias_bomb()),
           "alias"),
    "D2": (lambda f: ((f / "traces").rename(f.parent.parent / "D2_traces"),
                      os.symlink(f.parent.parent / "D2_traces", f / "traces")), "symbolic link"),
    "D5": (lambda f: ic.put_gz(f, "T03", ic.TRACE_HEADER.encode() + b"\n" + bytes(range(256)) * 4), "binary byte"),
}
BAD_NAMES = ["bad name", "Äx1"]


def _cfg(tmp_path, results):
    return ["--config", f"raw_data_dir={tmp_path / 'raw'}", f"results_dir={tmp_path / results}",
            f"reports_dir={tmp_path / results / 'reports'}", 'report={"wait_for_stages": ["report"]}']


def _targets(tmp_path, results, animals):
    res = tmp_path / results
    return [str(res / "validation" / "summary.tsv"), str(res / "reports" / "index.html"),
            *[str(res / "extraction" / a / "points.tsv") for a in animals]]


def _per_animal_files(res: Path, animal: str) -> dict[str, bytes]:
    files = [res / "validation" / f"{animal}.tsv", res / "validation" / f"{animal}.status.json",
             *sorted((res / "extraction" / animal).iterdir()), *sorted((res / "report" / animal).rglob("*"))]
    return {str(p.relative_to(res)): p.read_bytes() for p in files if p.is_file()}


def test_damaged_folders_beside_good_ones(tmp_path):
    raw = tmp_path / "raw"
    write_small_animal(raw / "G1")
    clean = tmp_path / "clean"
    run_snakemake("--cores", "2", "--nolock", *_cfg(tmp_path, "clean"), "--",
                  str(clean / "validation" / "G1.status.json"), str(clean / "extraction" / "G1" / "points.tsv"),
                  str(clean / "report" / "G1" / "raw_traces"))
    for name, (damage, _) in DAMAGED.items():
        damage(write_small_animal(raw / name))
    for name in BAD_NAMES:
        f = ic.copy_animal(raw / "G1", raw / name)
        ic.meta_text(f, ic.meta_replace("animal_id", repr(name)))
    # a dry run with names Snakemake cannot carry does not fail
    run_snakemake("-n", "--nolock", *_cfg(tmp_path, "mixed"), "--", *_targets(tmp_path, "mixed", ["G1"]))
    proc = run_snakemake("--cores", "2", "--nolock", *_cfg(tmp_path, "mixed"), "--",
                         *_targets(tmp_path, "mixed", ["G1", "D5"]))
    assert proc.returncode == 0
    res = tmp_path / "mixed"
    summary = pd.read_csv(res / "validation" / "summary.tsv", sep="\t", keep_default_na=False)
    rows = summary.set_index("animal")
    assert sorted(rows.index) == sorted(["G1", *DAMAGED, *BAD_NAMES])
    assert rows.loc["G1", "valid"] and rows.loc["G1", "reasons"] == ""
    # a bad trial rejects that trial only; the folder stays an animal and is analysed
    assert rows.loc["D5", "valid"] and rows.loc["D5", "rejected_trials"] == "T03"
    assert (res / "extraction" / "D5" / "points.tsv").is_file()
    for name in ("D1", "D2", *BAD_NAMES):
        assert not rows.loc[name, "valid"], name
    page = html.unescape((res / "reports" / "index.html").read_text())
    for name, (_, phrase) in DAMAGED.items():
        assert phrase in rows.loc[name, "reasons"], (name, rows.loc[name, "reasons"])
        assert name in page
    for name in BAD_NAMES:
        assert "outside the allowed pattern" in rows.loc[name, "reasons"]
        assert name in page
    assert "alias" in page and "outside the allowed pattern" in page
    # the good animal's per-animal results do not depend on the damaged folders beside it
    before, after = _per_animal_files(clean, "G1"), _per_animal_files(res, "G1")
    assert before.keys() == after.keys() and len(before) > 5
    assert [k for k in before if before[k] != after[k]] == []


def test_interrupted_run_resumes_without_a_flag(tmp_path):
    raw = tmp_path / "raw"
    folder = write_small_animal(raw / "S1")
    # a trace long enough that plotting it takes seconds: the run is killed while the job runs
    ic.put_gz(folder, "T01", ic.TRACE_HEADER + "\n" + "".join(
        f"{i / 100:.6f},0.00000,2.0000,{5.0 if i == 50 else 0.0:.2f}\n" for i in range(400_000)))
    out = tmp_path / "results" / "report" / "S1" / "raw_traces"
    cfg = ["--nolock", "--cores", "1", "--config", f"raw_data_dir={raw}", f"results_dir={tmp_path / 'results'}",
           f"reports_dir={tmp_path / 'reports'}", "--", str(out)]
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.Popen([*SNAKEMAKE, *cfg], cwd=REPO, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not out.is_dir() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # like a killed terminal: no clean-up
    proc.wait()
    assert out.is_dir() and not (out / "passive_stretch.png").is_file(), "the job finished before the kill"
    # without the workflow profile Snakemake refuses to go on ...
    stuck = run_snakemake(*cfg[:-2], "--workflow-profile", "none", "--", str(out), check=False)
    assert stuck.returncode != 0 and "IncompleteFilesException" in stuck.stdout + stuck.stderr
    # ... with profiles/default (picked up on its own) the plain command resumes
    run_snakemake(*cfg)
    assert (out / "passive_stretch.png").is_file()
