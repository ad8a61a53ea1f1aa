"""Why some virtual muscles' twitches sum less non-linearly (issue 13; the strict xfail of G in
tests/test_virtual_lab_phenomena.py::test_twitches_do_not_sum_linearly).

For each animal: the single twitch (peak, area, share of the area within 100 ms) and the train plateau over the linear
superposition of single twitches (frequency x twitch area, ``measure.twitch_summation``'s definition), from noise-free
recordings of the twitch and the four 1-s trains made with the numpy reference engine, twice: as the virtual lab makes
them, and with the lengthening branch of the force-velocity relation (eq 3.33) replaced by 1 (no eccentric force
enhancement while the series-elastic spring's recoil lengthens the contractile element during relaxation). The second
run is a diagnosis only; nothing in the virtual lab changes.

    python benchmarks/twitch_summation_cause.py [--animals G D A]   (~15-40 CPU-s per animal)
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import pandas as pd
import yaml

from insectmodel.virtual_lab import generate, muscle
from insectmodel.virtual_lab.settings import load_settings


def _mean(t, f, a, b):
    return float(f[(t >= a) & (t < b)].mean())


def summation(animal_id: str, seed: int, settings) -> dict:
    va = generate.make_animal(animal_id, seed, settings)
    _, sims = generate.simulate_session(va, seed, False, settings, None, ["isometric_twitch", "isometric_train"],
                                        None, "numpy")
    tw = next(s for s in sims.values() if s.plan.protocol == "isometric_twitch")
    on, t, f = tw.plan.stim_onset_s, tw.t, tw.force_mN
    base = _mean(t, f, on - 0.1, on - 0.005)
    m = t >= on
    area = float(np.trapezoid(f[m] - base, t[m]))
    m100 = m & (t < on + 0.1)
    out = {"twitch_peak_mN": float(np.max(f[m]) - base), "twitch_area_mN_s": area,
           "area_share_100ms": float(np.trapezoid(f[m100] - base, t[m100])) / area}
    for s in sims.values():
        if s.plan.protocol != "isometric_train":
            continue
        on2, d, fr = s.plan.stim_onset_s, s.plan.stim_duration_s, s.plan.stim_frequency_hz
        plateau = _mean(s.t, s.force_mN, on2 + d - 0.2, on2 + d) - _mean(s.t, s.force_mN, on2 - 0.1, on2 - 0.005)
        out[f"ratio_{fr:g}Hz"] = plateau / (fr * area)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--animals", nargs="*", default=["G", "D", "A"])
    a = ap.parse_args(argv)
    cfg = yaml.safe_load(open("config/config.yaml", encoding="utf-8"))
    seeds = cfg["virtual_lab"]["seeds"]
    settings = load_settings(cfg["virtual_lab"]["settings"])
    orig = muscle.VirtualMuscle.velocity_factor_vmax

    def no_enhancement(self, v_short, vmax):
        return np.where(np.asarray(v_short) >= 0.0, orig(self, v_short, vmax), 1.0)

    rows = []
    for name in a.animals:
        for variant in ("virtual lab", "no eccentric enhancement"):
            t0 = time.process_time()
            muscle.VirtualMuscle.velocity_factor_vmax = orig if variant == "virtual lab" else no_enhancement
            try:
                r = summation(name, int(seeds[name]), settings)
            finally:
                muscle.VirtualMuscle.velocity_factor_vmax = orig
            rows.append({"animal": name, "variant": variant, **r, "cpu_s": time.process_time() - t0})
    with pd.option_context("display.width", 220):
        print(pd.DataFrame(rows).round(3).to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
