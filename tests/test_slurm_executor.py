"""The workflow on a real SLURM (issue 17): a private single-node cluster (munged, slurmctld, slurmd;
.ci/slurm-up.sh) runs a small target through `--executor slurm` with the project's profile, and the
outputs are compared byte for byte with a local run of the same target.

The target: two animals (A, B) through validation, extraction and fits, and one stepping run, with a
small config (20 bootstrap replicates, 3 s of stepping) so that it takes about a minute. Skipped, with
the reason, only where the daemons cannot start (slurm-wlm/munge not installed, or slurm-up.sh fails);
under CI (CI=true, as .ci/run is run) or with INSECTMODEL_REQUIRE_SLURM=1 that is a failure instead.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

from conftest import REPO

pytestmark = pytest.mark.slow

ANIMALS = ("A", "B")
TARGETS = [f"results/fits/{a}/parameters.tsv" for a in ANIMALS] + ["results/stepping/middle_sideways/run.tsv"]
SMALL_CONFIG = {"fits": {"bootstrap_replicates": 20}, "stepping": {"duration_s": 3.0}}
# measured run times: the only content of an output that differs between two runs of the same job
TIMING_KEYS = {"run_info.json": {"wall_s", "realtime_factor", "us_per_step"}}
DAEMONS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue")


def _required() -> bool:
    return os.environ.get("CI", "").lower() == "true" or os.environ.get("INSECTMODEL_REQUIRE_SLURM") == "1"


def _unavailable(reason: str):
    if _required():
        pytest.fail(f"the SLURM test must run here (CI / INSECTMODEL_REQUIRE_SLURM=1), but {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    """A running private SLURM for this module; its daemons are stopped again afterwards."""
    path = os.environ.get("PATH", "") + ":/usr/sbin:/sbin"
    missing = [d for d in DAEMONS if shutil.which(d, path=path) is None]
    if missing:
        _unavailable(f"SLURM daemons cannot start: {', '.join(missing)} not installed "
                     "(bash .ci/install-system-deps.sh installs Debian's slurm-wlm and munge)")
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        _unavailable("snakemake-executor-plugin-slurm is not installed (pip install -e '.[test]')")
    cluster = tmp_path_factory.mktemp("slurm")
    env = dict(os.environ, PATH=path)
    down = ["bash", str(REPO / ".ci" / "slurm-down.sh"), str(cluster)]
    try:
        up = subprocess.run(["bash", str(REPO / ".ci" / "slurm-up.sh"), str(cluster)], capture_output=True, text=True,
                            env=env, timeout=400)
    except subprocess.TimeoutExpired as exc:
        subprocess.run(down, env=env, timeout=120)
        _unavailable(f"SLURM daemons did not come up within {exc.timeout} s (.ci/slurm-up.sh):\n{exc.stderr}")
    if up.returncode != 0:
        _unavailable(f"SLURM daemons could not start (.ci/slurm-up.sh):\n{up.stdout}\n{up.stderr}")
    env = dict(env, SLURM_CONF=str(cluster / "slurm.conf"), PATH=f"{cluster / 'bin'}:{path}")
    pids = {n: int((cluster / f).read_text()) for n, f in
            (("slurmctld", "slurmctld.pid"), ("slurmd", "slurmd.pid"), ("munged", "munge/munged.pid"))}
    try:
        yield SimpleNamespace(dir=cluster, env=env)
    finally:
        subprocess.run(down, env=env, timeout=120)
        alive = [n for n, pid in pids.items() if Path(f"/proc/{pid}").exists()]
        assert not alive, f"SLURM daemons still running after slurm-down.sh: {alive}"


def _workdir(root: Path) -> Path:
    """A run directory with the workflow and the config (symlinks), copies of the two animals' raw data
    (validation refuses symlinked animal folders) and the small config: both runs see the same relative
    paths, so their outputs can be compared byte for byte."""
    root.mkdir(parents=True)
    for name in ("Snakefile", "workflow", "config", "src"):
        (root / name).symlink_to(REPO / name)
    (root / "raw_data").mkdir()
    for a in ANIMALS:
        shutil.copytree(REPO / "raw_data" / a, root / "raw_data" / a)
    (root / "small.yaml").write_text(yaml.safe_dump(SMALL_CONFIG))
    return root


def _snakemake(workdir: Path, *args, env) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "snakemake", "--nolock", "--configfile", "config/config.yaml", "small.yaml",
           *args, "--", *TARGETS]
    return subprocess.Popen(cmd, cwd=workdir, env=dict(env, MPLBACKEND="Agg"), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def _jobcomp(path: Path) -> dict[str, dict[str, str]]:
    """SLURM's own record of every finished job (jobcomp/filetxt): job id -> its fields."""
    records = {}
    for line in path.read_text().splitlines():
        fields = dict(re.findall(r"(\w+)=(\S*)", line))
        if "JobId" in fields:
            records[fields["JobId"]] = fields
    return records


def _files(root: Path) -> dict[str, Path]:
    return {str(p.relative_to(root)): p for p in sorted(root.rglob("*")) if p.is_file()}


def test_small_target_through_sbatch_is_byte_identical_to_a_local_run(slurm, tmp_path):
    local_dir, slurm_dir = _workdir(tmp_path / "local"), _workdir(tmp_path / "slurm")
    # both at once: the SLURM run spends most of its time waiting for the scheduler and status checks
    on_slurm = _snakemake(slurm_dir, "--profile", str(REPO / "profiles" / "slurm"),
                          # no slurmdbd here: follow jobs with squeue (MinJobAge=600 s in slurm-up.sh), soon
                          "--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks", "2",
                          env=slurm.env)
    local = _snakemake(local_dir, "--cores", "2", env=os.environ)
    try:
        local_log, _ = local.communicate(timeout=900)
        slurm_log, _ = on_slurm.communicate(timeout=900)
    finally:
        for proc in (local, on_slurm):
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert local.returncode == 0, local_log
    assert on_slurm.returncode == 0, slurm_log

    # the jobs went through sbatch: every submission's SLURM job id, and SLURM's record of it
    submitted = re.findall(r"has been submitted with SLURM jobid (\d+) \(log: (\S+)\)", slurm_log)
    assert submitted, slurm_log
    records = _jobcomp(slurm.dir / "jobcomp.txt")
    run_names = set()
    for jobid, slurm_logfile in submitted:
        rec = records.get(jobid)
        assert rec is not None, f"SLURM has no record of job {jobid}"
        assert rec["JobState"] == "COMPLETED", rec
        assert Path(rec["WorkDir"]).resolve() == slurm_dir.resolve(), rec
        run_names.add(rec["Name"])
    assert len(run_names) == 1, run_names  # all submitted by this one Snakemake run (its run id)
    # the profile's grouping: one submission for both validations, one for both animals' extraction
    # and fits, and the stepping run on its own
    kinds = sorted(Path(f).parent.name if "group_" in f else Path(f).parents[1].name for _, f in submitted)
    assert kinds == ["group_animal_validation_validate_animal", "group_per_animal_extract_animal_fit_animal",
                     "rule_stepping_run"], submitted
    finished = sorted(re.findall(r"Finished jobid: \d+ \(Rule: (\w+)\)", slurm_log))
    assert finished == sorted(["validate_animal"] * 2 + ["extract_animal"] * 2 + ["fit_animal"] * 2
                              + ["stepping_run"]), finished
    # the profile's measured request reached sbatch (the stepping job is submitted alone)
    profile = yaml.safe_load((REPO / "profiles" / "slurm" / "config.yaml").read_text())
    want = profile["set-resources"]["stepping_run"]
    (step_id,) = [j for j, f in submitted if "rule_stepping_run" in f]
    assert records[step_id]["TimeLimit"] == str(want["runtime"]), records[step_id]
    assert f"mem={want['mem_mb']}M" in records[step_id]["Tres"], records[step_id]
    # nothing left queued or running
    queue = subprocess.run(["squeue", "-h", "-t", "PENDING,RUNNING", "-o", "%i"], env=slurm.env, capture_output=True,
                           text=True, check=True)
    assert queue.stdout.strip() == ""

    # the outputs: the same files, byte for byte (run-time measurements aside)
    local_files, slurm_files = _files(local_dir / "results"), _files(slurm_dir / "results")
    assert sorted(local_files) == sorted(slurm_files)
    assert len(local_files) >= 29, sorted(local_files)
    for rel, path in local_files.items():
        timing = TIMING_KEYS.get(path.name)
        if timing:
            a, b = json.loads(path.read_text()), json.loads(slurm_files[rel].read_text())
            assert set(a) == set(b) and timing <= set(a), rel
            assert {k: v for k, v in a.items() if k not in timing} == {k: v for k, v in b.items() if k not in timing}, rel
        else:
            assert path.read_bytes() == slurm_files[rel].read_bytes(), f"{rel} differs between local and SLURM run"
