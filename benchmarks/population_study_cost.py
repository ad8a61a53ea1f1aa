"""CPU time per synthetic animal of each stage of the population study (issue 17), measured in one process.

    python benchmarks/population_study_cost.py [--animal A] [--seed 7] [--bootstrap 0] [--workdir DIR]

Generates one virtual-lab animal (Table 4.1 row of --animal, seed --seed) and runs it through validation,
extraction, fits, chapter-5 activation dynamics and the configuration models, printing the process CPU time
(user + system, time.process_time) and wall time of each stage. Numba kernels are compiled on first use (the
cache lives on disk per checkout): run it twice and read the second run. Timing only; not a test.
"""
from __future__ import annotations

import argparse
import json
import logging
import tempfile
import time
from pathlib import Path

import yaml


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--animal", default="A")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--bootstrap", type=int, default=0)
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--workdir", default=None)
    args = ap.parse_args()
    cfg = yaml.safe_load(Path(args.config).read_text())
    cfg["fits"]["bootstrap_replicates"] = args.bootstrap
    work = Path(args.workdir or tempfile.mkdtemp(prefix="popcost_"))
    cfg["results_dir"] = str(work / "results")
    times = {}

    def stage(name, fn):
        c0, w0 = time.process_time(), time.perf_counter()
        out = fn()
        times[name] = (time.process_time() - c0, time.perf_counter() - w0)
        print(f"{name:28s} {times[name][0]:7.2f} CPU-s {times[name][1]:7.2f} s wall", flush=True)
        return out

    from insectmodel.extraction.animal import extract_animal, write_extraction
    from insectmodel.extraction.settings import ExtractionSettings
    from insectmodel.fitting import FitSettings, fit_animal, write_fit
    from insectmodel.simulation.pipeline import run_activation, run_models
    from insectmodel.validation import ValidationSettings, validate_animal_guarded, write_outputs
    from insectmodel.virtual_lab.generate import generate_animal, make_animal
    from insectmodel.virtual_lab.settings import load_settings

    animal = "X1"
    raw = work / "raw" / animal
    settings = load_settings(cfg["virtual_lab"]["settings"])
    va = make_animal(args.animal, args.seed, settings)
    va = make_animal(animal, args.seed, settings, hill=va.hill)
    stage("virtual_lab", lambda: generate_animal(va, args.seed, raw, settings=settings, physiological=True))
    vdir = work / "results" / "validation"
    vdir.mkdir(parents=True, exist_ok=True)
    res = stage("validation", lambda: validate_animal_guarded(raw, ValidationSettings.from_config(cfg["validation"])))
    write_outputs(res, vdir / f"{animal}.tsv", vdir / f"{animal}.status.json")
    ex = stage("extraction", lambda: extract_animal(raw, ExtractionSettings.from_config(cfg["extraction"]),
                                                     status_path=vdir / f"{animal}.status.json"))
    write_extraction(ex, work / "ex")
    fit = stage("fits", lambda: fit_animal(ex.points, animal, FitSettings.from_config(cfg["fits"])))
    write_fit(fit, work / "fit")
    log = logging.getLogger("cost")
    stage("chapter5_activation", lambda: run_activation(raw, work / "fit" / "parameters.tsv", cfg,
                                                        work / "sim" / "trials.tsv", work / "sim" / "paradigms.tsv",
                                                        log))
    out = {k: str(work / "sim" / f"{k}.{ext}") for k, ext in
           (("nrmsd", "tsv"), ("traces", "tsv"), ("se_points", "tsv"), ("traces_png", "png"), ("fig_5_8", "png"),
            ("fig_5_9", "png"), ("fig_5_10", "png"))}
    stage("chapter5_models", lambda: run_models(animal, raw, {animal: str(work / "fit" / "parameters.tsv")},
                                                {animal: str(work / "sim" / "paradigms.tsv")},
                                                work / "ex" / "points.tsv", cfg, out, log))
    total = sum(c for c, _ in times.values())
    print(f"{'total':28s} {total:7.2f} CPU-s")
    print(json.dumps({k: round(v[0], 2) for k, v in times.items()}))


if __name__ == "__main__":
    main()
