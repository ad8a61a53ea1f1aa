"""Benchmark of the full reproduction and of the workflow's scaling with the number of animals (issue 16).

Run (from a checkout; ``--tree`` picks the code to measure, default: this checkout):

    .venv/bin/python benchmarks/bench_reproduction.py full    [--tree PATH] [--cores 2]
    .venv/bin/python benchmarks/bench_reproduction.py scaling [--tree PATH] [--n 10 30 100]

``full``: copies the tracked files of ``--tree`` (``git ls-files``: no results/, logs/, .snakemake/)
into a temporary folder and runs ``snakemake --cores N`` there from scratch.  Prints the wall time,
the total CPU time (user + sys) of the Snakemake process itself and of its jobs, the CPU per
stage (rule file) and of the costliest rules (by script).  Before that it compiles the numba kernels into an empty cache folder and reports
that cost separately ("compile"); the run then uses the warm cache (numba's ``cache=True``, paid once
per machine).  Last, the stepping physics: MuJoCo steps and the CPU of the loops that took them,
per model (``insectmodel.stepping.simulate.PHYSICS_TALLY`` of each job process), and the floor they
set with the cheapest job's start-up cost: the CPU and wall no change outside MuJoCo's step can go
below with this content.  Per-process CPU is recorded by a ``sitecustomize`` hook (on ``PYTHONPATH``) that
writes each Python process's own and children's rusage at exit; jobs are attributed to a stage by
their script name (``workflow/scripts/<name>.py`` -> the ``.smk`` file that names it).

``scaling``: N animals in the copy's raw_data/ (the committed ones plus synthetic copies of animal A's
folder under new ids, the traces folder linked, not copied) and times a dry run (``snakemake -n``: DAG building and job
selection, no job runs): CPU seconds, planned jobs, and both per animal.  From an empty results folder a
dry run stops at the validation checkpoints; ``--checkpoints-from RESULTS`` (a finished run's results/)
copies animal A's checkpoint outputs (results/validation/A.*, results/fits/A/*) to every animal under its
id first, so the dry run plans the whole DAG after the checkpoints (every per-animal and pooled job).

CPU seconds are robust to other load on the machine, wall time is not: report the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
from collections import defaultdict
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
SCRIPTS_SHOWN = 15  # rules (by script) listed after the stages
SCRIPT_RE = re.compile(r"tmp[^.]*\.([A-Za-z0-9_]+)\.py$")  # a job script as Snakemake runs it (.snakemake/scripts/)

HOOK = textwrap.dedent('''
    import atexit, json, os, resource, sys, time
    _log = os.environ.get("BENCH_CPU_LOG")
    if _log:
        def _write():
            s = resource.getrusage(resource.RUSAGE_SELF)
            c = resource.getrusage(resource.RUSAGE_CHILDREN)
            rec = {"pid": os.getpid(), "ppid": os.getppid(), "argv": sys.argv[:3],
                   "self_cpu": s.ru_utime + s.ru_stime, "children_cpu": c.ru_utime + c.ru_stime}
            sim = sys.modules.get("insectmodel.stepping.simulate")
            if sim is not None and getattr(sim, "PHYSICS_TALLY", None):
                rec["physics"] = sim.PHYSICS_TALLY
            with open(_log, "a") as fh:
                fh.write(json.dumps(rec) + "\\n")
        atexit.register(_write)
''')


def copy_tree(tree: Path, dest: Path) -> Path:
    files = subprocess.run(["git", "ls-files", "-z"], cwd=tree, capture_output=True, check=True).stdout.split(b"\0")
    for f in files:
        if not f:
            continue
        src = tree / f.decode()
        if src.is_file():
            out = dest / f.decode()
            out.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, out)
    return dest


def env_for(work: Path, cpu_log: Path, hook_dir: Path, numba_cache: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(hook_dir), str(work / "src")])
    env["BENCH_CPU_LOG"] = str(cpu_log)
    env["NUMBA_CACHE_DIR"] = str(numba_cache)
    env.setdefault("MPLBACKEND", "Agg")
    return env


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def stage_of_scripts(work: Path) -> dict[str, str]:
    out = {}
    for smk in sorted((work / "workflow" / "rules").glob("*.smk")):
        for name in re.findall(r'scripts/([A-Za-z0-9_]+)\.py', smk.read_text()):
            out.setdefault(name, smk.stem)
    return out


COMPILE = textwrap.dedent('''
    import time, resource
    t0 = time.process_time()
    try:
        from insectmodel.simulation import kernels as k1  # noqa: F401
        from insectmodel.virtual_lab import kernels as k2  # noqa: F401
    except ImportError:
        print("no compiled kernels in this tree"); raise SystemExit(0)
    import numpy as np, yaml
    from insectmodel.muscle import HillParameters
    from insectmodel.simulation import pipeline
    from insectmodel.simulation.batch import run_batch
    from insectmodel.simulation.model import ModelParams
    from insectmodel.virtual_lab.generate import make_animal, simulate_session
    from insectmodel.virtual_lab.settings import load_settings
    t_imp = time.process_time() - t0
    s = pipeline.settings(yaml.safe_load(open("config/config.yaml")))
    trials = pipeline.trials_of("raw_data/A", s)[:1]
    t1 = time.process_time()
    run_batch(trials, [0], ModelParams.from_hill(HillParameters.from_table_4_1("A")), 0.04, 6.0,
              pipeline.damping_of(s), 1e-2)
    t2 = time.process_time()
    st = load_settings()
    simulate_session(make_animal("A", 101, st), 101, noise=False, settings=st, trial_filter=["isometric_twitch"])
    t3 = time.process_time()
    t_step = float("nan")
    try:
        from insectmodel.stepping import loop_kernel  # noqa: F401  (issue 16: the compiled stepping loop)
    except ImportError:
        pass
    else:
        from insectmodel.stepping import simulate
        spec = {"geometry": {"moment_arm_mm": 0.4, "reference_angle_deg": 90.0}, "activation_paradigm": "IT_phys",
                "rate_cap_hz": 200.0, "max_level": 4.0}
        from insectmodel.simulation.configurations import ActivationDynamics, MuscleModel
        from insectmodel.simulation.model import Damping
        from insectmodel.stepping import hill_pipeline
        ext = hill_pipeline.extensor_spec(spec, "middle_sideways", MuscleModel(HillParameters.from_table_4_1("A"),
                                          ActivationDynamics(0.03, 6, 0.03, 6)), Damping(0.05, 0.2), 1.41, "A")
        simulate.run(simulate.RunConfig("middle_sideways", duration_s=0.01, extensor=ext))
        t_step = time.process_time() - t3
    print(f"compile: chapter-5 kernels {t2 - t1:.1f} CPU-s, virtual-lab kernels {t3 - t2:.1f} CPU-s, "
          f"stepping loop and Hill extensor {t_step:.1f} CPU-s "
          f"(imports {t_imp:.1f} CPU-s); a process with a warm cache loads them in well under a second")
''')


def full(tree: Path, cores: int, keep: bool) -> None:
    tmp = Path(tempfile.mkdtemp(prefix="bench_repro_"))
    work = copy_tree(tree, tmp / "work")
    hook = tmp / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(HOOK)
    cache = tmp / "numba_cache"
    cache.mkdir()
    print(f"tree {tree} ({subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=tree, capture_output=True, text=True).stdout.strip()}), "
          f"copy {work}, cores {cores}, load average {os.getloadavg()[0]:.1f}")
    env = env_for(work, tmp / "compile.jsonl", hook, cache)
    c0 = children_cpu()
    subprocess.run([sys.executable, "-c", COMPILE], cwd=work, env=env, check=True)
    print(f"compile step total {children_cpu() - c0:.1f} CPU-s (not part of the run below)")
    cpu_log = tmp / "cpu.jsonl"
    env = env_for(work, cpu_log, hook, cache)
    snakemake = str(Path(sys.executable).with_name("snakemake"))
    c0 = children_cpu()
    t0 = time.perf_counter()
    r = subprocess.run([snakemake, "--cores", str(cores), "--quiet", "all"], cwd=work, env=env,
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    total = children_cpu() - c0
    if r.returncode:
        print(r.stdout[-3000:], r.stderr[-3000:])
        raise SystemExit(f"snakemake failed (rc {r.returncode}); copy kept at {work}")
    recs = [json.loads(x) for x in cpu_log.read_text().splitlines()]
    main = [x for x in recs if x["ppid"] == os.getpid()]  # the Snakemake process (our direct child)
    smk_self = max((x["self_cpu"] for x in main), default=float("nan"))
    stages = stage_of_scripts(work)
    per_stage = defaultdict(float)
    per_stage_n = defaultdict(int)
    per_script = defaultdict(float)
    per_script_n = defaultdict(int)
    for x in recs:
        if x in main:
            continue
        m = SCRIPT_RE.search(x["argv"][0]) if x["argv"] else None
        name = m.group(1) if m else None
        st = stages.get(name, f"other ({os.path.basename(x['argv'][0]) if x['argv'] else '?'})")
        per_stage[st] += x["self_cpu"] + x["children_cpu"]
        per_stage_n[st] += 1
        if name:
            per_script[name] += x["self_cpu"] + x["children_cpu"]
            per_script_n[name] += 1
    jobs = total - smk_self
    print(f"wall {wall:.1f} s; total CPU {total:.1f} s = Snakemake process {smk_self:.1f} s + jobs {jobs:.1f} s "
          f"({sum(per_stage_n.values())} job processes)")
    print("per-stage CPU (s, job processes):")
    for st in sorted(per_stage, key=per_stage.get, reverse=True):
        print(f"  {st:32s} {per_stage[st]:8.1f}  ({per_stage_n[st]})")
    attributed = sum(per_stage.values())
    print(f"  {'(not attributed)':32s} {jobs - attributed:8.1f}")
    print(f"largest rules' scripts (CPU-s, jobs, CPU-s per job; {SCRIPTS_SHOWN} of {len(per_script)}):")
    for name in sorted(per_script, key=per_script.get, reverse=True)[:SCRIPTS_SHOWN]:
        print(f"  {name:32s} {per_script[name]:8.1f}  ({per_script_n[name]}, {per_script[name] / per_script_n[name]:.2f})")
    scripts = [x for x in recs if x not in main and x["argv"] and SCRIPT_RE.search(x["argv"][0])]
    print_physics_floor(recs, scripts, jobs, cores)
    if not keep:
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        print(f"kept {tmp}")


def print_physics_floor(recs: list[dict], job_recs: list[dict], jobs_cpu: float, cores: int) -> None:
    """The stepping physics of the run (``simulate.PHYSICS_TALLY`` of every job process) and the CPU and
    wall no change outside MuJoCo's step can go below with this content and these jobs."""
    tally: dict[str, list] = defaultdict(lambda: [0, 0.0, 0, 0.0])
    for x in recs:
        for kind, row in (x.get("physics") or {}).items():
            tally[kind] = [a + b for a, b in zip(tally[kind], row)]
    if not tally:
        print("stepping physics: none recorded")
        return
    print("stepping physics (MuJoCo steps; CPU-s of the loops; us per step where the loop was already loaded):")
    est = 0.0
    for kind in sorted(tally, key=lambda k: -tally[k][1]):
        steps, cpu, wsteps, wcpu = tally[kind]
        per = wcpu / wsteps if wsteps else cpu / steps
        est += steps * per
        print(f"  {kind:10s} {steps / 1e6:7.2f} M steps {cpu:8.1f} CPU-s  {1e6 * per:6.1f} us/step")
    steps = sum(r[0] for r in tally.values())
    # the cheapest job script of the run: interpreter, Snakemake's script preamble and imports
    floor_job = min((x["self_cpu"] + x["children_cpu"] for x in job_recs), default=0.0)
    floor = est + floor_job * len(job_recs)
    print(f"  total {steps / 1e6:.2f} M steps, {est:.1f} CPU-s at the loaded loops' cost per step "
          f"({100 * est / jobs_cpu:.0f} % of the jobs' CPU)")
    print(f"floor: physics {est:.1f} + {len(job_recs)} job scripts x {floor_job:.2f} CPU-s (the cheapest one) = "
          f"{floor:.1f} CPU-s, {floor / cores:.1f} s wall on {cores} cores if nothing else cost anything")


def make_animals(raw: Path, template: Path, committed: list[str], n: int) -> list[str]:
    """``raw`` holds the committed animals plus N - len(committed) synthetic ones: ``template``'s folder
    under new ids (trial sheet and patterns copied, traces folder linked, metadata rewritten)."""
    for d in list(raw.iterdir()):
        if d.is_dir() and d.name not in committed:
            shutil.rmtree(d)
    ids = []
    for i in range(max(n - len(committed), 0)):
        aid = f"S{i:03d}"
        dst = raw / aid
        dst.mkdir()
        for p in template.iterdir():
            if p.name == "metadata.yaml":
                (dst / p.name).write_text(re.sub(r"^animal_id:.*$", f"animal_id: {aid}", p.read_text(), flags=re.M))
            elif p.name == "traces":  # the bulk: linked (the workflow reads the trial sheet at parse time)
                (dst / p.name).symlink_to(p.resolve())
            elif p.is_dir():
                shutil.copytree(p, dst / p.name)
            else:
                shutil.copyfile(p, dst / p.name)
        ids.append(aid)
    return ids


CHECKPOINT_OUTPUTS = ("validation/{a}.tsv", "validation/{a}.status.json", "validation/{a}.manifest.tsv",
                      "extraction/{a}/*", "fits/{a}/parameters.tsv", "fits/{a}/quality.tsv", "fits/{a}/intermediate.tsv")


def fake_checkpoints(template: Path, results: Path, animals: list[str]) -> None:
    """Animal A's checkpoint outputs of a finished run (validation, extraction, fits), copied (id replaced)
    for every animal, in that order and newer than the raw files: the dry run then sees every checkpoint
    done and up to date."""
    stamp = time.time() + 10
    for pat in CHECKPOINT_OUTPUTS:
        stamp += 10
        for a in animals:
            sources = sorted(template.glob(pat.format(a="A"))) if "*" in pat else [template / pat.format(a="A")]
            for src in sources:
                _fake_one(src, results / (pat.format(a=a).replace("*", src.name)), a, stamp)


def _fake_one(src: Path, dst: Path, a: str, stamp: float) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    if not src.is_file():  # a template from main's tree has no manifest: the header is enough here
        dst.write_text("path\tbytes\tsha256\n")
    elif src.name.endswith("status.json"):
        dst.write_text(src.read_text().replace('"animal": "A"', f'"animal": "{a}"'))
    else:
        shutil.copyfile(src, dst)
    os.utime(dst, (stamp, stamp))  # future mtimes, in stage order: up to date for the dry run


def scaling(tree: Path, ns: list[int], checkpoints_from: Path | None = None) -> None:
    tmp = Path(tempfile.mkdtemp(prefix="bench_scale_"))
    work = copy_tree(tree, tmp / "work")
    keep_raw = tmp / "raw_template"
    shutil.copytree(work / "raw_data", keep_raw)
    committed = sorted(d.name for d in (work / "raw_data").iterdir() if d.is_dir())
    snakemake = str(Path(sys.executable).with_name("snakemake"))
    print(f"tree {tree}, load average {os.getloadavg()[0]:.1f}, checkpoint outputs from {checkpoints_from or '-'}")
    print(f"{'N':>5s} {'dry-run CPU s':>14s} {'wall s':>8s} {'jobs':>7s} {'CPU ms/animal':>14s} {'jobs/animal':>12s}")
    for n in ns:
        make_animals(work / "raw_data", keep_raw / "A", committed, n)
        shutil.rmtree(work / ".snakemake", ignore_errors=True)
        shutil.rmtree(work / "results", ignore_errors=True)
        if checkpoints_from:
            animals = sorted(d.name for d in (work / "raw_data").iterdir() if d.is_dir())
            fake_checkpoints(checkpoints_from, work / "results", animals)
        env = dict(os.environ, PYTHONPATH=str(work / "src"))
        c0 = children_cpu()
        t0 = time.perf_counter()
        r = subprocess.run([snakemake, "-n", "--cores", "1", "all"], cwd=work, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        cpu = children_cpu() - c0
        if r.returncode:
            print(r.stdout[-2000:], r.stderr[-2000:])
            raise SystemExit(f"dry run failed for N={n}")
        m = re.search(r"^total\s+(\d+)", r.stdout + r.stderr, flags=re.M)
        jobs = int(m.group(1)) if m else -1
        print(f"{n:5d} {cpu:14.1f} {wall:8.1f} {jobs:7d} {1e3 * cpu / n:14.0f} {jobs / n:12.2f}")
    shutil.rmtree(tmp, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mode", choices=("full", "scaling"))
    ap.add_argument("--tree", default=str(HERE), help="checkout whose code is measured (default: this one)")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--n", type=int, nargs="+", default=[10, 30, 100])
    ap.add_argument("--keep", action="store_true", help="keep the temporary copy")
    ap.add_argument("--checkpoints-from", default=None,
                    help="scaling: a finished run's results/ whose animal-A checkpoint outputs every animal gets")
    a = ap.parse_args()
    if a.mode == "full":
        full(Path(a.tree).resolve(), a.cores, a.keep)
    else:
        scaling(Path(a.tree).resolve(), a.n, Path(a.checkpoints_from).resolve() if a.checkpoints_from else None)


if __name__ == "__main__":
    main()
