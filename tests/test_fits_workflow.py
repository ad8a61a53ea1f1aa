"""Workflow of the extraction/fits/population stage: adding an animal re-runs only that animal's
extraction and fits plus the pooled tables (dry run after a completed validation)."""

import os
import shutil
import subprocess
import sys

import yaml
from _extraction_traces import write_animal

from insectmodel.muscle import HillParameters

REPO = __import__("pathlib").Path(__file__).resolve().parents[1]


def _snakemake(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--nolock", *args], cwd=REPO, capture_output=True,
                          text=True, env=env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout + proc.stderr


def _clone(src, dst):
    shutil.copytree(src, dst)
    meta = yaml.safe_load((dst / "metadata.yaml").read_text())
    meta["animal_id"] = dst.name
    (dst / "metadata.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))


def test_adding_an_animal_schedules_only_its_own_jobs_and_the_pooled_ones(tmp_path):
    raw = tmp_path / "raw"
    src = write_animal(tmp_path / "src" / "A", HillParameters.from_table_4_1("A"))
    for a in ("A", "B"):
        _clone(src, raw / a)
    cfg = ["--config", f"raw_data_dir={raw}", f"results_dir={tmp_path / 'results'}",
           f"reports_dir={tmp_path / 'reports'}"]
    res = tmp_path / "results"
    target = str(res / "tables" / "table_4_1.tsv")
    # run the validation checkpoint for real, then mark everything downstream as done
    _snakemake("--cores", "1", *cfg, "--", *[str(res / "validation" / f"{a}.status.json") for a in "AB"])
    # placeholders for the downstream outputs (--touch only updates files that exist)
    for a in "AB":
        for f in ("points.tsv", "fatigue.tsv", "summary.json", *(f"{p}.png" for p in
                  ("passive", "force_activation", "force_length", "quick_release", "fatigue"))):
            (res / "extraction" / a).mkdir(parents=True, exist_ok=True)
            (res / "extraction" / a / f).write_text("")
        for f in ("parameters.tsv", "quality.tsv", "intermediate.tsv"):
            (res / "fits" / a).mkdir(parents=True, exist_ok=True)
            (res / "fits" / a / f).write_text("")
    (res / "tables").mkdir(parents=True, exist_ok=True)
    for t in ("table_4_1", "r2_summary_chapter_3", "spearman_chapter_4", "weak_correlations_4_4_1",
              "population_animals"):
        (res / "tables" / f"{t}.tsv").write_text("")
    _snakemake("--cores", "1", "--touch", *cfg, "--", target)
    _clone(src, raw / "C")
    out = _snakemake("-n", "--cores", "1", *cfg, "--", target)
    jobs = [line.split()[1].rstrip(":") for line in out.splitlines() if line.startswith(("rule ", "checkpoint "))]
    wild = [line.strip() for line in out.splitlines() if line.strip().startswith("wildcards:")]
    # C's validation (its extraction and fits follow once the checkpoint has run) and the pooled table;
    # nothing of A or B
    assert "validate_animal" in jobs and "population_tables" in jobs
    assert set(jobs) <= {"validate_animal", "extract_animal", "fit_animal", "population_tables"}, jobs
    assert wild and all("animal=C" in w for w in wild), wild
    # once C's checkpoint has run, the plan is C's extraction and fits and the pooled table only
    _snakemake("--cores", "1", *cfg, "--", str(res / "validation" / "C.status.json"))
    out = _snakemake("-n", "--cores", "1", *cfg, "--", target)
    # fit_animal is a checkpoint (its result decides the chapter-5 inputs, workflow/rules/common.smk)
    jobs = sorted(line.split()[1].rstrip(":") for line in out.splitlines() if line.startswith(("rule ", "checkpoint ")))
    wild = [line.strip() for line in out.splitlines() if line.strip().startswith("wildcards:")]
    assert jobs == ["extract_animal", "fit_animal", "population_tables"], jobs
    assert all("animal=C" in w for w in wild), wild
