"""Time writing and reading a long Aurora DMC .ddf file (10 kHz, 60 s, 600k samples).

Run: .venv/bin/python benchmarks/bench_ddf.py
"""

import tempfile
import time
from pathlib import Path

import numpy as np

from insectmodel.ddf import read_ddf, write_ddf
from insectmodel.rawdata import Trace


def main(rate_hz: float = 1e4, seconds: float = 60.0) -> None:
    n = int(rate_hz * seconds)
    t = np.arange(n) / rate_hz
    tr = Trace(t, 0.01 * np.sin(t), 50 + 10 * np.sin(3 * t), np.where(np.arange(n) % 1000 == 0, 5.0, 0.0))
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "long.ddf"
        t0, c0 = time.perf_counter(), time.process_time()
        write_ddf(tr, p)
        t1, c1 = time.perf_counter(), time.process_time()
        back = read_ddf(p, rest_position_mm=0)
        t2, c2 = time.perf_counter(), time.process_time()
    err = float(np.abs(back.trace.force_mN - tr.force_mN).max())
    print(f"{n} samples: write {t1 - t0:.2f} s ({c1 - c0:.2f} s CPU), read {t2 - t1:.2f} s ({c2 - c1:.2f} s CPU), "
          f"max force round-trip error {err:.2e} mN")


if __name__ == "__main__":
    main()
