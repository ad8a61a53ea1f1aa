"""The compiled kernels' disk cache is reused by a new process (issue 16).

numba's cache key pickles the closure of the cached function. A compiled function (a numba dispatcher)
pickles with an id drawn anew in every process, so a kernel whose closure held one was compiled again in
every job: the stepping loop cost 1.6-1.9 CPU-s of compilation in each stepping and muscle-driven stepping
job (36 cache entries of one kernel after 36 runs). The kernels refer to each other through module
globals instead (insectmodel.jit); these tests check the rule statically and by running two processes.
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys

from numba.core.dispatcher import Dispatcher

from conftest import REPO

KERNEL_MODULES = ("insectmodel.jit", "insectmodel.simulation.kernels", "insectmodel.virtual_lab.kernels",
                  "insectmodel.stepping.hill_kernels", "insectmodel.stepping.loop_kernel")


def _kernels():
    for name in KERNEL_MODULES:
        mod = importlib.import_module(name)
        for attr, obj in vars(mod).items():
            if isinstance(obj, Dispatcher) and type(obj._cache).__name__ != "NullCache":  # cache=True
                yield f"{name}.{attr}", obj


def test_no_cached_kernel_holds_a_compiled_function_in_its_closure():
    kernels = dict(_kernels())
    assert {"insectmodel.stepping.loop_kernel.loop", "insectmodel.stepping.hill_kernels.sdirk_step",
            "insectmodel.simulation.kernels.integrate", "insectmodel.virtual_lab.kernels.lane"} <= set(kernels)
    bad = {name: [type(c.cell_contents).__name__ for c in k.py_func.__closure__]
           for name, k in kernels.items() if k.py_func.__closure__
           and any(isinstance(c.cell_contents, Dispatcher) for c in k.py_func.__closure__)}
    assert not bad, f"cached kernels with a compiled function in their closure (recompiled in every process): {bad}"


PROBE = r"""
import json
from insectmodel.stepping import hill_kernels, loop_kernel, simulate
simulate.run(simulate.RunConfig("middle_sideways", duration_s=0.2))
stats = {}
for name, d in [("loop", loop_kernel.loop)] + [(n, getattr(hill_kernels, n)) for n in
        ("set_factors", "solve_stage", "sdirk_step", "muscle_step", "loop_step")]:
    stats[name] = {"hits": sum(d.stats.cache_hits.values()), "misses": sum(d.stats.cache_misses.values())}
print(json.dumps(stats))
"""


def _probe() -> dict:
    env = dict(os.environ, PYTHONPATH=str(REPO / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_second_process_loads_the_stepping_loop_from_the_cache():
    _probe()  # compiles (and writes the cache) where this checkout has not run the loop yet
    second = _probe()
    assert second["loop"] == {"hits": 1, "misses": 0}, second
    # the Hill kernels are inlined into the loop and not called from Python here: never compiled again
    assert all(v["misses"] == 0 for v in second.values()), second
