"""Scratch recordings for the corrected-estimator check (issue 13): never written into raw_data.

For each animal: the noise-free, fatigue-free twin (``<scratch>/clean/<animal>``: the same virtual muscle with
``session_fatigue = 0`` and no sensor noise, the reference the corrected estimators are measured against), the
noise-free recording with the session fatigue (``<scratch>/ideal/<animal>``, the workflow's "ideal" animal), and for
the extra test animals (``X1..X3``: Table 4.1 rows with new seeds and a strong session fatigue) also the noisy,
fatigued recording (``<scratch>/noisy/<animal>``) and its ground truth (``<scratch>/truth/<animal>.yaml``, read only
by the check). The physiological trials are not simulated (the fits do not use them; the fatigue of each trial is
computed from the whole session plan, so it is the same as in a recording with them).

    python benchmarks/corrected_recordings.py --scratch /tmp/corr_scratch [--animals A B X1]
"""
from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import yaml

from insectmodel.virtual_lab.generate import generate_animal, make_animal, write_ground_truth
from insectmodel.virtual_lab.settings import load_settings

FIT_PROTOCOLS = ("passive_stretch", "isometric_twitch", "isometric_train", "force_length", "quick_release")
# extra test animals: (Table 4.1 row, seed, session fatigue)
EXTRA = {"X1": ("B", 901, 0.20), "X2": ("E", 902, 0.18), "X3": ("H", 903, 0.20)}


def project_seeds(config: str = "config/config.yaml") -> dict[str, int]:
    return {k: int(v) for k, v in yaml.safe_load(Path(config).read_text())["virtual_lab"]["seeds"].items()}


def animal_of(name: str, settings, seeds):
    if name in EXTRA:
        row, seed, fat = EXTRA[name]
        base = make_animal(row, seed, settings)
        va = make_animal(name, seed, settings, hill=base.hill, overrides={"session_fatigue": fat})
        return va, seed
    seed = seeds[name]
    return make_animal(name, seed, settings), seed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scratch", required=True)
    ap.add_argument("--animals", nargs="*", default=None)
    ap.add_argument("--settings", default="config/virtual_lab.yaml")
    a = ap.parse_args(argv)
    settings = load_settings(a.settings)
    seeds = project_seeds()
    names = a.animals or [*sorted(seeds), *EXTRA]
    root = Path(a.scratch)
    for name in names:
        va, seed = animal_of(name, settings, seeds)
        clean = root / "clean" / name
        if not (clean / "trials.csv").is_file():
            t0 = time.process_time()
            generate_animal(dataclasses.replace(va, session_fatigue=0.0), seed, clean, noise=False,
                            settings=settings, protocols=FIT_PROTOCOLS)
            print(f"{name}: clean twin {time.process_time() - t0:.0f} CPU-s", flush=True)
        ideal = root / "ideal" / name
        if not (ideal / "trials.csv").is_file():
            t0 = time.process_time()
            generate_animal(va, seed, ideal, noise=False, settings=settings, protocols=FIT_PROTOCOLS)
            print(f"{name}: ideal (noise-free, fatigued) {time.process_time() - t0:.0f} CPU-s", flush=True)
        if name in EXTRA:
            noisy = root / "noisy" / name
            if not (noisy / "trials.csv").is_file():
                t0 = time.process_time()
                generate_animal(va, seed, noisy, noise=True, settings=settings, protocols=FIT_PROTOCOLS)
                print(f"{name}: noisy recording {time.process_time() - t0:.0f} CPU-s", flush=True)
            write_ground_truth(va, seed, settings, root / "truth" / f"{name}.yaml")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
