"""Logging set-up for workflow scripts: everything a script prints or logs goes to its rule's log."""

from __future__ import annotations

import contextlib
import logging
import resource
import sys
import time
from pathlib import Path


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
            usage = resource.getrusage(resource.RUSAGE_SELF)
            logging.getLogger("insectmodel").info(
                "resources: script body %.2f s wall, %.2f CPU-s; whole process %.2f CPU-s "
                "(start-up and imports %.2f CPU-s)", time.perf_counter() - wall0, time.process_time() - cpu0,
                usage.ru_utime + usage.ru_stime, cpu0)
        finally:
            root.removeHandler(handler)
            fh.flush()
            sys.stdout.flush()
