"""Per-rule resource requests of the SLURM profile, measured from job logs (insectmodel.cluster), and the
profile itself: every rule of the workflow has a measured request, and the groups name real rules."""

from __future__ import annotations

import base64
import json
import logging
import math
import subprocess
import sys

import pandas as pd
import pytest
import yaml

from conftest import REPO
from insectmodel.cluster import RequestPolicy, derive_requests, parse_resources_line, read_job_records, rule_table
from insectmodel.logs import script_logging

PROFILE = REPO / "profiles" / "slurm" / "config.yaml"


def test_the_resources_line_a_script_writes_is_parsed_back(tmp_path):
    log = tmp_path / "job.log"
    with script_logging(log):
        blob = bytearray(64 * 1024 * 1024)  # 64 MiB touched: the peak must show it
        blob[::4096] = b"x" * len(blob[::4096])
        logging.getLogger("insectmodel").info("work done")
    rec = parse_resources_line(log.read_text())
    assert rec is not None
    assert rec["rss_mib"] >= 64 and rec["cpu_s"] >= rec["body_cpu_s"] >= 0
    assert rec["body_wall_s"] >= 0 and rec["startup_cpu_s"] >= 0 and rec["child_rss_mib"] >= 0


def test_a_log_from_before_peak_memory_was_logged_has_nan_memory_and_none_without_the_line():
    old = "INFO insectmodel: resources: script body 27.49 s wall, 2.37 CPU-s; whole process 3.40 CPU-s " \
          "(start-up and imports 1.03 CPU-s)"
    rec = parse_resources_line("INFO x\n" + old + "\n")
    assert rec["body_wall_s"] == 27.49 and rec["cpu_s"] == 3.40 and math.isnan(rec["rss_mib"])
    assert parse_resources_line("Traceback ...\nValueError") is None


def _record(tmp_path, output, rule, log, start, end, text):
    meta = tmp_path / ".snakemake" / "metadata"
    meta.mkdir(parents=True, exist_ok=True)
    (meta / base64.b64encode(output.encode()).decode()).write_text(json.dumps(
        {"rule": rule, "log": [log], "starttime": start, "endtime": end, "incomplete": False}))
    (tmp_path / log).parent.mkdir(parents=True, exist_ok=True)
    (tmp_path / log).write_text(text)


def _line(wall, cpu, rss, child=0.0):
    return (f"INFO insectmodel: resources: script body {wall} s wall, {cpu} CPU-s; whole process {cpu + 1} CPU-s "
            f"(start-up and imports 1.00 CPU-s); peak RSS {rss} MiB, children {child} MiB\n")


def test_jobs_are_found_through_snakemake_metadata_and_reduced_per_rule(tmp_path):
    # two outputs of one job share its log: one job; a second job of the same rule; a job of another rule
    _record(tmp_path, "results/a/x.tsv", "fit_animal", "logs/fits/A.log", 100.0, 130.0, _line(25.0, 20.0, 300.0))
    _record(tmp_path, "results/a/y.tsv", "fit_animal", "logs/fits/A.log", 100.0, 131.0, _line(25.0, 20.0, 300.0))
    _record(tmp_path, "results/b/x.tsv", "fit_animal", "logs/fits/B.log", 0.0, 10.0, _line(8.0, 5.0, 450.0))
    _record(tmp_path, "results/v.mp4", "stepping_video", "logs/v.log", 0.0, 61.0, _line(50.0, 30.0, 200.0, 900.0))
    jobs = read_job_records(tmp_path)
    assert list(jobs["log"]) == ["logs/fits/A.log", "logs/fits/B.log", "logs/v.log"]
    assert jobs.loc[0, "job_wall_s"] == 31.0  # the later stamp of the job's two outputs
    table = rule_table(jobs).set_index("rule")
    assert table.loc["fit_animal", "jobs"] == 2 and table.loc["fit_animal", "max_rss_mib"] == 450.0
    assert table.loc["fit_animal", "max_job_wall_s"] == 31.0 and table.loc["fit_animal", "sum_job_wall_s"] == 41.0
    policy = RequestPolicy(mem_factor=1.5, overhead_mib=320.0, mem_step_mib=100, mem_min_mib=500, runtime_factor=2.0,
                           runtime_overhead_s=60.0, runtime_min_min=5)
    req = derive_requests(table.reset_index(), policy).set_index("rule")
    assert req.loc["fit_animal", "mem_mb"] == 1000  # 1.5 * 450 + 320 = 995 -> 1000
    assert req.loc["stepping_video", "mem_mb"] == 2000  # 1.5 * (200 + 900 of the child) + 320 = 1970 -> 2000
    assert req.loc["fit_animal", "runtime"] == 5  # 2 * 31 + 60 = 122 s -> 3 min -> the 5-minute floor
    assert req.loc["stepping_video", "runtime"] == 5  # 2 * 61 + 60 = 182 s
    assert (req["threads"] == 1).all()


def test_threads_follow_cpu_time_above_wall_time():
    table = pd.DataFrame({"rule": ["serial", "parallel"], "max_job_wall_s": [10.0, 10.0], "max_rss_mib": [100.0, 100.0],
                          "max_child_rss_mib": [0.0, 0.0], "max_cpu_per_wall": [0.98, 3.4]})
    req = derive_requests(table).set_index("rule")
    assert req.loc["serial", "threads"] == 1 and req.loc["parallel", "threads"] == 4


def test_a_failed_job_without_a_resources_line_is_kept_unmeasured(tmp_path):
    _record(tmp_path, "results/a.tsv", "fit_animal", "logs/a.log", 0.0, 5.0, "Traceback\nValueError: bad\n")
    jobs = read_job_records(tmp_path)
    table = rule_table(jobs)
    assert table.loc[0, "jobs"] == 1 and table.loc[0, "measured"] == 0
    assert math.isnan(derive_requests(table).loc[0, "mem_mb"])


def test_missing_metadata_names_the_folder(tmp_path):
    with pytest.raises(FileNotFoundError, match="no Snakemake metadata"):
        read_job_records(tmp_path)


def test_every_rule_is_listed_and_every_measured_rule_has_its_measured_request():
    profile = yaml.safe_load(PROFILE.read_text())
    rules = subprocess.run([sys.executable, "-m", "snakemake", "--list-rules", "--nolock"], cwd=REPO, check=True,
                           capture_output=True, text=True).stdout.splitlines()
    rules = sorted({line.split()[0] for line in rules if line.strip()} - {"all"})  # name, then docstring
    assert set(profile["groups"]) <= set(rules)
    assert set(profile["group-components"]) == set(profile["groups"].values())
    measured = pd.read_csv(REPO / "profiles" / "slurm" / "measured_resources.tsv", sep="\t").set_index("rule")
    assert sorted(measured.index) == rules  # a new rule must be measured (or listed as not measured)
    with_request = sorted(measured.index[measured["mem_mb"].notna()])
    assert sorted(profile["set-resources"]) == with_request and sorted(profile["set-threads"]) == with_request
    for rule, req in profile["set-resources"].items():
        m = measured.loc[rule]
        assert m["jobs"] >= 1
        assert req["mem_mb"] == m["mem_mb"] and req["runtime"] == m["runtime"], rule
        assert profile["set-threads"][rule] == m["threads"], rule
        # a request is never below what its job was measured to use
        assert req["mem_mb"] > m["max_rss_mib"] + m["max_child_rss_mib"], rule
        assert req["runtime"] * 60 > m["max_job_wall_s"], rule
    # a rule without a measurement gets the documented defaults, not a typed-in number
    unmeasured = sorted(set(rules) - set(with_request))
    assert all(measured.loc[r, "jobs"] == 0 for r in unmeasured)
    assert "mem_mb" in profile["default-resources"] and "runtime" in profile["default-resources"]
