"""Per-rule job resources measured from a finished run's Snakemake benchmark records.

Every rule writes ``logs/benchmark/<rule>.tsv`` or ``logs/benchmark/<rule>/<wildcards>.tsv`` (Snakemake's
``benchmark:``: wall seconds ``s``, ``max_rss`` in MB, ``cpu_time`` in s, sampled by psutil). This prints, per rule,
the number of jobs, the largest wall time, CPU time and max RSS over its jobs, and the ``mem_mb`` and ``runtime``
that the rules declare, derived by the rule the workflow uses (docs/development.md, "Job resources"):

    mem_mb  = 1.5 x the largest max_rss, rounded up to 100 MB (at least 500 MB)
    runtime = 5 x the largest CPU time (the jobs are single-threaded, so CPU time is what an idle core needs;
              wall time on a loaded machine is not), in minutes rounded up, at least 2 minutes

    python benchmarks/job_resources.py [run_dir]        # default: the current directory
    python benchmarks/job_resources.py --check [run_dir] # also compare with what the rules declare (exit 1 if lower)
"""

from __future__ import annotations

import argparse
import csv
import math
import re
import sys
from pathlib import Path

MEM_FACTOR, MEM_STEP_MB, MEM_MIN_MB = 1.5, 100, 500
RUNTIME_FACTOR, RUNTIME_MIN = 5.0, 2


def _float(v: str) -> float | None:
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def measured(run_dir: Path) -> dict[str, dict]:
    root = run_dir / "logs" / "benchmark"
    if not root.is_dir():
        raise SystemExit(f"{root}: no benchmark records (run the workflow first)")
    rules: dict[str, dict] = {}
    for path in sorted(root.rglob("*.tsv")):
        rule = path.stem if path.parent == root else path.relative_to(root).parts[0]
        with open(path) as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))
        r = rules.setdefault(rule, {"jobs": 0, "wall_s": 0.0, "cpu_s": 0.0, "rss_mb": 0.0, "na": 0})
        for row in rows:
            r["jobs"] += 1
            wall, cpu, rss = _float(row.get("s")), _float(row.get("cpu_time")), _float(row.get("max_rss"))
            if wall is not None:
                r["wall_s"] = max(r["wall_s"], wall)
            if cpu is None or rss is None:
                r["na"] += 1  # job shorter than the sampling interval
                continue
            r["cpu_s"] = max(r["cpu_s"], cpu)
            r["rss_mb"] = max(r["rss_mb"], rss)
    for r in rules.values():
        r["mem_mb"] = max(MEM_MIN_MB, math.ceil(MEM_FACTOR * r["rss_mb"] / MEM_STEP_MB) * MEM_STEP_MB)
        r["runtime"] = max(RUNTIME_MIN, math.ceil(RUNTIME_FACTOR * r["cpu_s"] / 60))
    return rules


def declared(repo: Path) -> dict[str, dict]:
    """mem_mb and runtime as written in workflow/rules/*.smk (integers)."""
    out = {}
    for smk in sorted((repo / "workflow" / "rules").glob("*.smk")):
        text = smk.read_text()
        for m in re.finditer(r"^(?:rule|checkpoint) (\w+):\n(.*?)(?=^\S|\Z)", text, re.S | re.M):
            body = m.group(2)
            mem = re.search(r"mem_mb=(\d+)", body)
            rt = re.search(r"runtime=(\d+)", body)
            out[m.group(1)] = {"mem_mb": int(mem.group(1)) if mem else None, "runtime": int(rt.group(1)) if rt else None}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", nargs="?", default=".")
    ap.add_argument("--check", action="store_true", help="compare with the rules' declared resources")
    args = ap.parse_args(argv)
    rules = measured(Path(args.run_dir))
    print("| rule | jobs | max wall (s) | max CPU (s) | max RSS (MB) | mem_mb | runtime (min) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, r in sorted(rules.items()):
        print(f"| {name} | {r['jobs']} | {r['wall_s']:.1f} | {r['cpu_s']:.1f} | {r['rss_mb']:.0f} | {r['mem_mb']} | "
              f"{r['runtime']} |")
    if not args.check:
        return 0
    decl = declared(Path(__file__).resolve().parents[1])
    bad = [f"{n}: declares mem_mb={decl.get(n, {}).get('mem_mb')}, runtime={decl.get(n, {}).get('runtime')}; "
           f"measured needs {r['mem_mb']}, {r['runtime']}"
           for n, r in sorted(rules.items())
           if (decl.get(n, {}).get("mem_mb") or 0) < r["mem_mb"] or (decl.get(n, {}).get("runtime") or 0) < r["runtime"]]
    print("\n".join(bad) if bad else "every rule declares at least the measured resources")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
