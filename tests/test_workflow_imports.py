"""What parsing the workflow imports (issue 16).

Snakemake parses the Snakefile, and with it every rule file's helpers, on each run, dry run and cluster job (every
SLURM job runs Snakemake once more for its own rule). The modules the helpers import are paid each time: until
this test, scipy.stats (population_study_helpers.smk, via population.synthetic), matplotlib.pyplot
(report_helpers.smk, via report.schematics) and MuJoCo (stepping.smk, via stepping.body) were 1.8 of the 4.1
CPU-s of a dry run of the finished .test run. The helpers need none of them: they read names and settings.
"""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import REPO

HEAVY = ("scipy.stats", "matplotlib.pyplot", "mujoco", "numba", "cvxpy")


def test_parsing_the_workflow_imports_no_plotting_simulation_or_statistics_library():
    proc = subprocess.run([sys.executable, "-X", "importtime", "-m", "snakemake", "--list-rules"], cwd=REPO,
                          capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "stepping_run" in proc.stdout  # the whole workflow was parsed
    imported = {line.split("|")[-1].strip() for line in proc.stderr.splitlines() if line.startswith("import time:")}
    assert "insectmodel.rawdata" in imported  # -X importtime reported the helpers' imports
    heavy = sorted(m for m in imported if m in HEAVY)
    assert heavy == [], f"parsing the workflow imports {heavy}"


def test_the_stepping_table_and_figure_jobs_load_no_simulator():
    """stepping_state_table, stepping_summary and stepping_figure import stepping.pipeline only to read tables
    (and to draw): MuJoCo and the compiled stepping loop are imported by the functions that simulate."""
    code = ("import sys; from insectmodel.stepping import pipeline; "
            "print(sorted(m for m in ('mujoco', 'numba', 'insectmodel.stepping.simulate') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "[]", proc.stdout
