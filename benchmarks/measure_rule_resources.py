"""Measure every rule's CPU time, wall time and peak memory from a finished run and write the SLURM
profile's per-rule requests from them (issue 17; docs/cluster.md).

    .venv/bin/snakemake --cores 2 --forceall          # a complete run whose logs carry peak memory
    .venv/bin/python benchmarks/measure_rule_resources.py [--workdir .] [--write]

Reads the job logs (their last "resources:" line) and Snakemake's metadata of the run in --workdir,
measures the memory of one Snakemake process on this workflow (a dry run's peak RSS: a SLURM job runs
two of them around its script), and prints per rule: jobs, longest job, most CPU time, largest peak
memory, and the threads / mem_mb / runtime that follow by insectmodel.cluster.RequestPolicy.
--write stores the table as profiles/slurm/measured_resources.tsv and replaces the block between the
"BEGIN measured" / "END measured" markers of profiles/slurm/config.yaml. A rule without a measured job
makes the script fail (nothing is guessed); with --partial it is listed as not measured, without a
request, so that the profile's default-resources apply to it until a complete run is measured.
--only PREFIX measures just the rules whose names start with PREFIX (e.g. population_study, an opt-in target
that a default run does not make) from the run in --workdir and merges them into the existing table and
block, leaving every other rule's measurement as it was.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from insectmodel.cluster import RequestPolicy, derive_requests, read_job_records, rule_table  # noqa: E402

PROFILE = ROOT / "profiles" / "slurm" / "config.yaml"
TABLE = ROOT / "profiles" / "slurm" / "measured_resources.tsv"
BEGIN, END = "# BEGIN measured", "# END measured"


def snakemake_rss_mib(workdir: Path) -> float:
    """Peak RSS of one `snakemake -n` of the whole workflow (the parse and DAG a job step repeats)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    subprocess.run([sys.executable, "-m", "snakemake", "-n", "--nolock", "--quiet", "all"], cwd=workdir,
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if after <= before:
        raise RuntimeError("could not measure the Snakemake process (its peak RSS is not above this script's)")
    return after / 1024.0


def all_rules(workdir: Path) -> list[str]:
    out = subprocess.run([sys.executable, "-m", "snakemake", "--list-rules", "--nolock"], cwd=workdir, check=True,
                         capture_output=True, text=True).stdout
    # one rule a line, its docstring (if any) after the name
    return sorted({line.split()[0] for line in out.splitlines() if line.strip()} - {"all"})


def profile_block(req, provenance: list[str]) -> str:
    lines = [BEGIN + " (written by benchmarks/measure_rule_resources.py --write; do not edit by hand)"]
    lines += [f"# {p}" for p in provenance]
    done = req[req["mem_mb"].notna()]
    missing = list(req.loc[req["mem_mb"].isna(), "rule"])
    if missing:
        lines.append(f"# NOT MEASURED (no finished job in the measured run; default-resources apply): {', '.join(missing)}")
    lines.append("set-threads:")
    lines += [f"  {r.rule}: {int(r.threads)}" for r in done.itertuples()]
    lines.append("set-resources:")
    lines += [f"  {r.rule}: {{mem_mb: {int(r.mem_mb)}, runtime: {int(r.runtime)}}}" for r in done.itertuples()]
    lines.append(END)
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workdir", default=str(ROOT), help="directory of the finished run (logs/, .snakemake/)")
    ap.add_argument("--write", action="store_true", help="write the table and the profile block")
    ap.add_argument("--partial", action="store_true",
                    help="allow rules without a measured job: they are listed as not measured, without a request")
    ap.add_argument("--only", default=None, metavar="PREFIX",
                    help="measure only the rules starting with PREFIX and merge them into the existing table")
    args = ap.parse_args()
    workdir = Path(args.workdir).resolve()

    jobs = read_job_records(workdir)
    table = rule_table(jobs)
    rules = all_rules(workdir)
    if args.only:
        rules = [r for r in rules if r.startswith(args.only)]
        jobs = jobs[jobs["rule"].isin(rules)]
    table = table[table["rule"].isin(rules)]
    measured = set(table.loc[(table["measured"] > 0) & table["max_rss_mib"].notna(), "rule"])
    missing = sorted(set(rules) - measured)
    if missing and not args.partial:
        print(f"rules without a measured job (or only logs from before peak memory was logged): {missing}. "
              f"Run the whole workflow (--forceall) in {workdir} first, or pass --partial.", file=sys.stderr)
        return 1
    sm_rss = snakemake_rss_mib(workdir)
    policy = RequestPolicy(overhead_mib=2.0 * sm_rss)
    req = derive_requests(table[table["rule"].isin(measured)], policy)
    # unmeasured rules: listed with no request (they fall back to the profile's default-resources)
    req = pd.concat([req, pd.DataFrame({"rule": missing, "jobs": 0})], ignore_index=True).sort_values(
        "rule", kind="mergesort").reset_index(drop=True)
    cols = ["rule", "jobs", "max_job_wall_s", "sum_job_wall_s", "max_cpu_s", "max_cpu_per_wall", "max_rss_mib",
            "max_child_rss_mib", "threads", "mem_mb", "runtime"]
    print(req[cols].to_string(index=False, float_format=lambda v: f"{v:.1f}", na_rep="-"))
    print(f"\nSnakemake process: {sm_rss:.0f} MiB (x2 per SLURM job = {policy.overhead_mib:.0f} MiB overhead); "
          f"{len(jobs)} jobs; total job wall {jobs['job_wall_s'].sum():.0f} s, CPU {jobs['cpu_s'].sum():.0f} s")
    if args.write:
        stamp = time.strftime("%Y-%m-%d", time.gmtime(max(p.stat().st_mtime for p in (workdir / "logs").rglob("*.log"))))
        provenance = [
            f"measured {stamp} on {platform.node()} ({os.cpu_count()} cores, shared) from the {len(jobs)} finished jobs of one run",
            f"of the default config; Snakemake process {sm_rss:.0f} MiB. Policy: mem_mb = {policy.mem_factor} x peak RSS "
            f"(script + child) + {policy.overhead_mib:.0f} MiB,",
            f"rounded up to {policy.mem_step_mib}, >= {policy.mem_min_mib}; runtime = {policy.runtime_factor} x longest job "
            f"+ {policy.runtime_overhead_s:.0f} s, in minutes, >= {policy.runtime_min_min}.",
            "Per-job numbers: profiles/slurm/measured_resources.tsv",
        ]
        out = req[cols].astype({"jobs": int})
        text = PROFILE.read_text()
        if BEGIN not in text or END not in text:
            raise SystemExit(f"{PROFILE}: no '{BEGIN}' ... '{END}' block to replace")
        head, rest = text.split(BEGIN, 1)
        block, tail = rest.split(END, 1)
        tail = tail.lstrip("\n")
        if args.only:
            # keep every other rule's measurement and the block's own provenance; add this one's
            old = pd.read_csv(TABLE, sep="\t")
            old = old[~old["rule"].str.startswith(args.only)]
            out = pd.concat([old, out], ignore_index=True).sort_values("rule", kind="mergesort")
            out = out.astype({"jobs": int}).reset_index(drop=True)
            prev = [ln[2:] for ln in block.splitlines()[1:] if ln.startswith("# ") and not ln.startswith("# NOT MEASURED")
                    and not ln.startswith(f"# {args.only}* ")]
            provenance = prev + [f"{args.only}* rules: measured {stamp} on {platform.node()} from the {len(jobs)} jobs of "
                                 f"one run in {Path(args.workdir).name}/ (rules {args.only}*; same policy)"]
            req = out
        TABLE.write_text(out.to_csv(sep="\t", index=False, float_format="%.6g", lineterminator="\n"))
        PROFILE.write_text(head + profile_block(req, provenance) + tail)
        print(f"wrote {TABLE.relative_to(ROOT)} and the measured block of {PROFILE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
