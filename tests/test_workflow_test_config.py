"""The `.test` configuration: the whole workflow on two small virtual-lab animals, and what a finished run must
keep: every rule ran and logged its resources, a copy of the finished run elsewhere is complete (dry run: nothing
to do), `snakemake --report` builds, and every PNG has its SVG twin."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import REPO

TEST_DIR = REPO / ".test"
GENERATED = ("results", "reports", "logs", ".snakemake")


def snakemake(workdir: Path, *args: str, check: bool = True, env: dict | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg", MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"), **(env or {}))
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory",
                           str(workdir), *args], capture_output=True, text=True, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} in {workdir} failed ({proc.returncode}):\n"
                             f"{proc.stdout[-5000:]}\n{proc.stderr[-5000:]}")
    return proc


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory) -> Path:
    """.test copied to a temporary folder and run to the end (the whole default target)."""
    run = tmp_path_factory.mktemp("dottest") / "project"
    shutil.copytree(TEST_DIR, run, ignore=shutil.ignore_patterns(*GENERATED))
    snakemake(run, "--cores", "2")
    return run


def rules_of_workflow() -> set[str]:
    proc = snakemake(TEST_DIR, "--list-rules")
    # one rule per line: its name, then its docstring in parentheses where it has one
    names = {line.split()[0] for line in proc.stdout.splitlines() if line.strip()}
    return names - {"all"}


def test_the_test_config_is_small():
    size = sum(p.stat().st_size for p in TEST_DIR.rglob("*") if p.is_file()
               and not any(part in GENERATED for part in p.relative_to(TEST_DIR).parts))
    assert size < 2_000_000, f".test holds {size / 1e6:.2f} MB of committed files (keep it below 2 MB)"
    assert sorted(p.name for p in (TEST_DIR / "raw_data").iterdir() if p.is_dir()) == ["A", "B"]


# opt-in targets that the default run must not make (their own tests: tests/test_population_study.py)
OPT_IN_PREFIXES = ("population_study",)


@pytest.mark.slow
def test_every_rule_ran_and_logged_its_resources(finished_run):
    """Every job's log ends with its measured resources (insectmodel.logs.script_logging), the record the SLURM
    profile's requests are measured from (benchmarks/measure_rule_resources.py). The rules write no Snakemake
    benchmark: record (its psutil sampling thread cost CPU in the Snakemake process, issue 16)."""
    from insectmodel.cluster import read_job_records

    jobs = read_job_records(finished_run)
    rules = sorted(r for r in rules_of_workflow() if not r.startswith(OPT_IN_PREFIXES))
    missing = sorted(set(rules) - set(jobs["rule"]))
    assert not missing, f"rules without a finished job after the whole .test run: {missing}"
    unmeasured = jobs[jobs["rule"].isin(rules) & ~(jobs["cpu_s"] > 0)]
    assert unmeasured.empty, f"job logs without a resources line: {unmeasured[['rule', 'log']].values.tolist()}"
    assert (jobs.loc[jobs["rule"].isin(rules), "rss_mib"] > 0).all()
    assert not (finished_run / "logs" / "benchmark").exists()


@pytest.mark.slow
def test_a_copied_finished_run_is_complete(finished_run, tmp_path):
    """Relocatable: every path in the workflow's rules, params and inputs is relative to the run directory."""
    copy = tmp_path / "elsewhere" / "project"
    shutil.copytree(finished_run, copy, symlinks=True)  # copy2: modification times kept, as cp -a / rsync -a
    proc = snakemake(copy, "-n")
    out = proc.stdout + proc.stderr
    assert "Nothing to be done" in out, f"the copied run would re-run jobs:\n{out[-4000:]}"


@pytest.mark.slow
def test_snakemake_report_builds(finished_run):
    report = finished_run / "reports" / "snakemake-report.zip"
    snakemake(finished_run, "--report", str(report))
    with zipfile.ZipFile(report) as z:
        names = z.namelist()
    assert any(n.endswith("report.html") for n in names), names[:20]
    # the report() items are in it: a chapter-3 figure, a chapter-4 table, a stepping figure
    for stem in ("fig_3_4.png", "table_4_1.tsv", "fig_2_2.png"):
        assert any(n.endswith(stem) for n in names), f"{stem} missing from the Snakemake report"


@pytest.mark.slow
def test_every_png_of_the_run_has_its_svg(finished_run):
    pngs = sorted((finished_run / "results").rglob("*.png")) + sorted((finished_run / "reports").rglob("*.png"))
    assert len(pngs) > 40
    missing = [str(p.relative_to(finished_run)) for p in pngs if not p.with_suffix(".svg").is_file()]
    assert not missing, f"PNG figures without an SVG beside them: {missing}"


def planned_jobs(dry_run_output: str) -> list[tuple[str, str]]:
    """(rule, animal wildcard or "") of every job a `snakemake -n` run lists."""
    jobs, rule = [], None
    for line in dry_run_output.splitlines():
        s = line.strip()
        head = s.split(" ", 1)
        if s.endswith(":") and len(head) == 2 and head[0] in ("rule", "localrule", "checkpoint", "localcheckpoint"):
            if rule is not None:
                jobs.append((rule, ""))
            rule = head[1][:-1]
        elif rule is not None and s.startswith("wildcards:"):
            wc = dict(kv.split("=", 1) for kv in s[len("wildcards:"):].strip().split(", ") if "=" in kv)
            jobs.append((rule, wc.get("animal", "")))
            rule = None
        elif rule is not None and s == "":
            continue
        elif rule is not None and s.startswith(("jobid:", "resources:", "input:", "output:", "log:", "reason:",
                                                 "benchmark:", "threads:", "priority:", "conda-env:")):
            continue
    if rule is not None:
        jobs.append((rule, ""))
    return jobs


def test_planned_jobs_reads_rule_and_animal():
    out = ("rule extract_animal:\n    input: a\n    jobid: 3\n    wildcards: animal=C\n    resources: tmpdir=/tmp\n\n"
           "checkpoint fit_animal:\n    jobid: 4\n    wildcards: animal=C\n\n"
           "rule simulation_population_models:\n    jobid: 5\n    resources: tmpdir=/tmp\n\n"
           "localrule all:\n    jobid: 0\n")
    assert planned_jobs(out) == [("extract_animal", "C"), ("fit_animal", "C"), ("simulation_population_models", ""),
                                 ("all", "")]


# Per-animal jobs that read a pooled file by definition: the averaged and leave-one-out configurations
# (Fig 5.1; chapter 5 and the Hill-muscle stepping) change when an animal joins the mean, and the
# animal's report page shows them. Everything else of another animal must not rerun; in particular the
# individual model's stepping runs (hill_stepping_animal) of a chapter-5 animal read its own files only.
POOLED_PER_ANIMAL = {"simulation_models", "hill_stepping_configurations", "report_animal_page"}


@pytest.mark.slow
def test_adding_an_animal_reruns_only_its_own_and_the_pooled_jobs(finished_run, tmp_path):
    copy = tmp_path / "added" / "project"
    shutil.copytree(finished_run, copy, symlinks=True)  # modification times kept
    new = copy / "raw_data" / "C"
    shutil.copytree(copy / "raw_data" / "A", new)
    meta = new / "metadata.yaml"
    meta.write_text(meta.read_text().replace("animal_id: A", "animal_id: C"))
    # C's checkpoints (validation verdict, whether its fit needs the others' means) decide which of its jobs
    # exist: run them, then plan the rest
    snakemake(copy, "--cores", "1", "results/validation/C.status.json", "results/fits/C/parameters.tsv")
    proc = snakemake(copy, "-n")
    jobs = planned_jobs(proc.stdout + proc.stderr)
    # an animal whose own fit lacks a parameter takes the mean of the others (C now among them): its
    # chapter-5 jobs depend on every animal, and only then
    from insectmodel.simulation.pipeline import needs_fallback

    borrowing = {a for a in ("A", "B") if needs_fallback(copy / "results" / "fits" / a / "parameters.tsv")}
    assert borrowing != {"A", "B"}, "no animal of .test has a complete fit: the check below would test nothing"
    # (its own_models.json changes, and with it its individual-model stepping, hill_stepping_animal)
    fallback_rules = {"simulation_activation", "simulation_own_models", "hill_stepping_animal"}
    others = sorted({(r, a) for r, a in jobs if a and a != "C" and r not in POOLED_PER_ANIMAL
                     and not (a in borrowing and r in fallback_rules)})
    assert not others, f"adding animal C reruns other animals' own jobs: {others}"
    mine = {r for r, a in jobs if a == "C"}
    # positive control: C itself goes through every per-animal stage, and the pooled chapter-5 jobs rerun
    for rule in ("kinetics_animal", "report_animal_traces", "simulation_activation", "simulation_own_models",
                 "simulation_models", "hill_stepping_animal", "hill_stepping_configurations", "report_animal_page"):
        assert rule in mine, f"{rule} of the new animal C is not planned: {sorted(mine)}"
    pooled = {r for r, a in jobs if not a}
    for rule in ("simulation_population_models", "simulation_summary", "hill_stepping_population", "population_tables",
                 "report_index"):
        assert rule in pooled, f"pooled rule {rule} is not re-planned after adding C: {sorted(pooled)}"

@pytest.mark.slow
def test_a_library_change_reruns_the_jobs_that_run_it_and_only_those(finished_run, tmp_path):
    from insectmodel.provenance import package_root

    # the library as the jobs would import it, from a copy put first on the path
    lib = tmp_path / "lib"
    shutil.copytree(package_root(), lib / "insectmodel", ignore=shutil.ignore_patterns("__pycache__"))
    env = {"PYTHONPATH": os.pathsep.join([str(lib), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
    proc = snakemake(finished_run, "-n", env=env)
    assert "Nothing to be done" in proc.stdout + proc.stderr, "an unchanged copy of the library reruns jobs"
    changed = lib / "insectmodel" / "stepping" / "analysis.py"
    changed.write_text(changed.read_text() + "\n# an edit\n")
    proc = snakemake(finished_run, "-n", env=env)
    rules = {r for r, _ in planned_jobs(proc.stdout + proc.stderr)}
    for rule in ("stepping_run", "stepping_state_table", "stepping_robustness", "hill_stepping_animal", "report_index"):
        assert rule in rules, f"{rule} runs stepping/analysis.py but is not planned after its change: {sorted(rules)}"
    untouched = {"validate_animal", "extract_animal", "kinetics_animal", "fit_animal", "simulation_activation",
                 "simulation_models", "population_tables", "report_animal_page"} & rules
    assert not untouched, f"jobs that do not run stepping/analysis.py rerun after its change: {sorted(untouched)}"


@pytest.mark.slow
def test_the_index_waits_for_every_table_and_figure_it_lists(finished_run):
    """The index lists every table and figure of results/tables and results/figures, the registry's items and
    the others ("Other results": the working-point map, the recovery tables, ...), read from disk when it is
    built: each must be one of its inputs, or the page would show whichever of them happened to be finished."""
    proc = snakemake(finished_run, "-n", "--forcerun", "report_index", "--", "reports/index.html")
    out = proc.stdout + proc.stderr
    block = out[out.index("rule report_index:"):]
    inputs = set(block[block.index("input:") + len("input:"):].splitlines()[0].replace(",", " ").split())
    listed = sorted(str(p.relative_to(finished_run)) for d in ("tables", "figures")
                    for p in (finished_run / "results" / d).iterdir() if p.is_file())
    assert "results/figures/stepping_working_point.png" in listed and "results/tables/recovery.tsv" in listed
    # an SVG twin is written by the job that writes its PNG (insectmodel.plotting.save_figure): waiting for the PNG
    # waits for it
    missing = [p for p in listed if p not in inputs and not (p.endswith(".svg") and p[:-4] + ".png" in inputs)]
    assert not missing, f"the index lists these but does not wait for them: {missing}"


@pytest.mark.slow
def test_the_default_run_does_not_make_the_opt_in_population_study(finished_run):
    assert not (finished_run / "results" / "population_study").exists()
    assert not list((finished_run / "logs").glob("population_study*"))
    assert "Population study (opt-in" not in (finished_run / "reports" / "index.html").read_text()
