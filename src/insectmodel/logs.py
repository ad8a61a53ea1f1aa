"""Logging set-up for workflow scripts: everything a script prints or logs goes to its rule's log."""

from __future__ import annotations

import atexit
import contextlib
import gc
import logging
import resource
import sys
import time
from pathlib import Path


def _peak_rss_mib(usage) -> float:
    """This process's own peak resident set (VmHWM). ru_maxrss is not used where VmHWM exists: Linux carries
    it over from the parent across fork + exec, so a script started by Snakemake would report at least
    Snakemake's own size. ru_maxrss of the children is such an upper bound (their parent's size at fork)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return usage.ru_maxrss / 1024


@contextlib.contextmanager
def script_logging(log_path: str | Path | None):
    """Send stdout, stderr and the logging module to ``log_path`` for the duration of a script.

    Exceptions are logged with their traceback, then re-raised, so that Snakemake marks the job failed.
    """
    if not log_path:
        yield logging.getLogger("insectmodel")
        return
    log_path = Path(log_path)
    log_path.parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w") as fh, contextlib.redirect_stdout(fh), contextlib.redirect_stderr(fh):
        handler = logging.StreamHandler(fh)
        handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
        root = logging.getLogger()
        root.addHandler(handler)
        root.setLevel(logging.INFO)
        logging.captureWarnings(True)
        wall0, cpu0 = time.perf_counter(), time.process_time()
        try:
            yield logging.getLogger("insectmodel")
        except BaseException:
            logging.getLogger("insectmodel").exception("script failed")
            raise
        else:
            # where a job's time goes: its own work, and the interpreter start-up and imports before it
            # peak resident memory of this process and of its largest waited-for child (ffmpeg,
            # chromium): what the SLURM profile's mem_mb is measured from (docs/cluster.md)
            usage = resource.getrusage(resource.RUSAGE_SELF)
            children = resource.getrusage(resource.RUSAGE_CHILDREN)
            logging.getLogger("insectmodel").info(
                "resources: script body %.2f s wall, %.2f CPU-s; whole process %.2f CPU-s "
                "(start-up and imports %.2f CPU-s); peak RSS %.0f MiB, children %.0f MiB",
                time.perf_counter() - wall0, time.process_time() - cpu0,
                usage.ru_utime + usage.ru_stime, cpu0, _peak_rss_mib(usage), children.ru_maxrss / 1024)
            # Every job script ends with this block, and the interpreter's shutdown then garbage-collects every
            # object its imports made (numba, scipy, pandas, matplotlib): 0.2-0.5 CPU-s per job, more than many
            # jobs' own work (issue 16). Freezing them at exit leaves them to the operating system; modules are
            # still cleared, so files and handlers are closed and flushed as before (tests/test_logs.py).
            atexit.register(gc.freeze)
        finally:
            root.removeHandler(handler)
            fh.flush()
            sys.stdout.flush()
