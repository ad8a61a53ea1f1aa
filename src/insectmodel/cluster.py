"""Per-rule cluster resource requests measured from a finished run (issue 17; docs/cluster.md).

Every job log of the workflow ends with a resources line written by ``insectmodel.logs.script_logging``
(script wall and CPU time, the whole process's CPU time, its peak resident memory and that of its
largest child). Snakemake's metadata (``.snakemake/metadata/``) names the rule that wrote each log and
the job's start and end, i.e. the job's wall time including interpreter start-up and imports. From
the two, per rule: how many jobs, the longest job, the most CPU time, the largest memory, and from
those the ``threads``, ``mem_mb`` and ``runtime`` the SLURM profile requests (:func:`derive_requests`).

Importable without Snakemake; ``benchmarks/measure_rule_resources.py`` is its command line.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

RESOURCES_RE = re.compile(
    r"resources: script body (?P<body_wall_s>[\d.]+) s wall, (?P<body_cpu_s>[\d.]+) CPU-s; "
    r"whole process (?P<cpu_s>[\d.]+) CPU-s \(start-up and imports (?P<startup_cpu_s>[\d.]+) CPU-s\)"
    r"(?:; peak RSS (?P<rss_mib>[\d.]+) MiB, children (?P<child_rss_mib>[\d.]+) MiB)?"
)

JOB_COLUMNS = ["rule", "log", "job_wall_s", "body_wall_s", "body_cpu_s", "cpu_s", "startup_cpu_s", "rss_mib",
               "child_rss_mib"]


def parse_resources_line(text: str) -> dict | None:
    """The last resources line of a job log as numbers (``rss_mib``/``child_rss_mib`` NaN in logs written
    before peak memory was logged); None when the log has none (the job failed or is not a script)."""
    matches = list(RESOURCES_RE.finditer(text))
    if not matches:
        return None
    return {k: (float(v) if v is not None else math.nan) for k, v in matches[-1].groupdict().items()}


def read_job_records(workdir: str | Path) -> pd.DataFrame:
    """One row per finished job of the run in ``workdir``: rule, log, job wall time, and the log's
    resources line (NaN where the log has none).

    Jobs are found through Snakemake's metadata: one record per output file, all outputs of a job
    sharing its log, so rows are de-duplicated on the log path."""
    workdir = Path(workdir)
    meta_dir = workdir / ".snakemake" / "metadata"
    if not meta_dir.is_dir():
        raise FileNotFoundError(f"{meta_dir}: no Snakemake metadata (run the workflow in {workdir} first)")
    jobs: dict[str, dict] = {}
    for path in sorted(meta_dir.iterdir()):
        try:
            rec = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise ValueError(f"{path}: unreadable Snakemake metadata record ({exc})") from exc
        logs = rec.get("log") or []
        if not logs or rec.get("incomplete"):
            continue
        log = logs[0]
        start, end = rec.get("starttime"), rec.get("endtime")
        wall = float(end) - float(start) if start is not None and end is not None else math.nan
        row = jobs.setdefault(log, {"rule": rec["rule"], "log": log, "job_wall_s": wall})
        if not math.isnan(wall):  # the outputs of one job may carry slightly different stamps
            row["job_wall_s"] = wall if math.isnan(row["job_wall_s"]) else max(row["job_wall_s"], wall)
    rows = []
    for log, row in jobs.items():
        log_path = workdir / log
        parsed = parse_resources_line(log_path.read_text(errors="replace")) if log_path.is_file() else None
        rows.append({**row, **(parsed or {})})
    out = pd.DataFrame(rows, columns=JOB_COLUMNS)
    return out.sort_values(["rule", "log"], kind="mergesort").reset_index(drop=True)


def rule_table(jobs: pd.DataFrame) -> pd.DataFrame:
    """Per rule: number of jobs (and of jobs with a resources line), the largest value of each measure."""
    g = jobs.groupby("rule", sort=True)
    table = pd.DataFrame({
        "jobs": g.size(),
        "measured": g["cpu_s"].count(),
        "max_job_wall_s": g["job_wall_s"].max(),
        "sum_job_wall_s": g["job_wall_s"].sum(),
        "max_cpu_s": g["cpu_s"].max(),
        # parallelism of the script's own work (start-up is serial); scripts under 1 s too short to tell
        "max_cpu_per_wall": (jobs["body_cpu_s"] / jobs["body_wall_s"].where(jobs["body_wall_s"] >= 1.0)).groupby(
            jobs["rule"]).max(),
        "max_rss_mib": g["rss_mib"].max(),
        "max_child_rss_mib": g["child_rss_mib"].max(),
    })
    return table.reset_index()


@dataclass(frozen=True)
class RequestPolicy:
    """How a measured maximum becomes a request (documented in docs/cluster.md).

    memory: ``mem_factor`` x (script peak + child peak) + ``overhead_mib`` (the two Snakemake processes
    a SLURM job runs around the script: the job-step executor and the job it starts with srun), rounded
    up to ``mem_step_mib``; never below ``mem_min_mib``.
    runtime: ``runtime_factor`` x the longest job + ``runtime_overhead_s`` (the job's own Snakemake start-ups),
    in whole minutes, never below ``runtime_min_min``.
    threads: 1 unless a job's script used more CPU time than wall time (then the rounded-up ratio)."""

    mem_factor: float = 1.5
    overhead_mib: float = 350.0
    mem_step_mib: int = 100
    mem_min_mib: int = 500
    runtime_factor: float = 2.0
    runtime_overhead_s: float = 60.0
    runtime_min_min: int = 5
    threads_ratio: float = 1.2


def derive_requests(table: pd.DataFrame, policy: RequestPolicy = RequestPolicy()) -> pd.DataFrame:
    """The profile's threads / mem_mb / runtime per rule from :func:`rule_table` (rules without any
    memory measurement get NaN mem_mb: the caller must not silently fall back to a guess)."""
    out = table.copy()
    peak = out["max_rss_mib"] + out["max_child_rss_mib"].fillna(0.0)
    mem = policy.mem_factor * peak + policy.overhead_mib
    out["mem_mb"] = [
        math.nan if math.isnan(m) else max(policy.mem_min_mib, int(math.ceil(m / policy.mem_step_mib)) * policy.mem_step_mib)
        for m in mem
    ]
    minutes = (policy.runtime_factor * out["max_job_wall_s"] + policy.runtime_overhead_s) / 60.0
    out["runtime"] = [max(policy.runtime_min_min, int(math.ceil(m))) for m in minutes.fillna(0.0)]
    ratio = out["max_cpu_per_wall"].fillna(0.0)
    out["threads"] = [1 if r <= policy.threads_ratio else int(math.ceil(r)) for r in ratio]
    return out

