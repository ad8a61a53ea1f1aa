"""insectmodel.logs.script_logging, the block every job script ends with: its log, and a shutdown that skips the final
garbage collection (issue 16) without losing anything a script wrote."""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import REPO

SCRIPT = r"""
import atexit, gc, sys
from pathlib import Path
out = Path(sys.argv[1])
# runs after script_logging's own exit handler (atexit is last in, first out): what the shutdown finds
atexit.register(lambda: (out / "frozen.txt").write_text(str(gc.get_freeze_count())))
from insectmodel.logs import script_logging

with script_logging(out / "job.log") as log:
    HANDLE = open(out / "unclosed.txt", "w")  # left open, as careless code would: flushed when the module is cleared
    HANDLE.write("x" * 100_000 + "end")
    log.info("work done")
    if len(sys.argv) > 2:
        raise RuntimeError("the job fails")
"""


def _run(tmp_path, *extra):
    env = dict(os.environ, PYTHONPATH=str(REPO / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path), *extra], capture_output=True, text=True,
                          env=env)


def test_a_finished_job_exits_with_its_objects_frozen_and_its_files_complete(tmp_path):
    proc = _run(tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert int((tmp_path / "frozen.txt").read_text()) > 1000  # the objects of its imports, left to the OS
    assert (tmp_path / "unclosed.txt").read_text() == "x" * 100_000 + "end"
    log = (tmp_path / "job.log").read_text()
    assert "work done" in log and "resources: script body" in log


def test_a_failed_job_logs_its_traceback_and_shuts_down_as_usual(tmp_path):
    proc = _run(tmp_path, "fail")
    assert proc.returncode != 0
    assert int((tmp_path / "frozen.txt").read_text()) == 0
    log = (tmp_path / "job.log").read_text()
    assert "script failed" in log and "RuntimeError: the job fails" in log
    assert (tmp_path / "unclosed.txt").read_text().endswith("end")
