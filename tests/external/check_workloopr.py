"""On-demand check of insectmodel.ddf and insectmodel.timing against workloopR's real DMC v5.3 files.

workloopR (ropensci/workloopR) ships three Aurora DMC v5.3 recordings in ``inst/extdata``
(twitch.ddf, tetanus.ddf, workloop.ddf). They are GPL-3 data, so they are not in this (MIT)
repository and this script is not part of the test suite; run it where a copy is at hand:

    git clone https://github.com/ropensci/workloopR /tmp/workloopR
    .venv/bin/python tests/external/check_workloopr.py /tmp/workloopR/inst/extdata

It checks, against the published values in ``workloopr_reference.yaml`` (workloopR's own tests and
vignette): the column sums of Position/Force/Stim (calibration and parsing), the Stop step at the
terminal zero sample (protocol timing, Sine Wave counted), and ``workloopr_timing`` (the
workloopR-compatible kinetics mode) at the published set points. Exit status 1 on any mismatch.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yaml

from insectmodel.ddf import read_ddf
from insectmodel.timing import workloopr_timing

REF = yaml.safe_load((Path(__file__).with_name("workloopr_reference.yaml")).read_text())


def main(extdata: Path) -> int:
    bad = 0

    def check(label: str, got: float, want: float, tol: float) -> None:
        nonlocal bad
        ok = abs(got - want) <= tol * max(1.0, abs(want))
        bad += not ok
        print(f"{'ok ' if ok else 'BAD'} {label}: {got:.10g} (workloopR {want:g})")

    for name, sums in REF["column_sums"].items():
        d = read_ddf(extdata / name, rest_position_mm=0)  # workloopR: position as recorded
        # published sums have 7-9 significant digits
        check(f"{name} Position sum", float(d.trace.length_mm.sum()), sums["Position"], 1e-6)
        check(f"{name} Force sum", float(d.trace.force_mN.sum()), sums["Force"], 1e-6)
        check(f"{name} Stim sum", float(d.data_volts["Stim"].sum()), sums["Stim"], 0)
        # the Stop falls in the last sample interval: the next sample is the terminal zero row
        check(f"{name} first sample at/after Stop", float(np.ceil(d.protocol[-1].start_s * d.sample_rate_hz - 1e-9)),
              REF["stop_sample"][name], 0)
        check(f"{name} recorded samples", float(d.trace.n), REF["stop_sample"][name], 0)
        print(f"    {d.notes[0] if d.notes else 'no terminal row noted'}; default rest rule: "
              f"{read_ddf(extdata / name).lever['rest_rule']}")
    for case in REF["isometric_timing"]:
        d = read_ddf(extdata / case["file"], rest_position_mm=0)
        tr = d.trace
        dt = 1.0 / d.sample_rate_hz  # workloopR's time of sample i is (i + 1) / rate
        r = workloopr_timing(tr, rise_levels=[p / 100 for p in case["rising"]],
                             relax_levels=[p / 100 for p in case["relaxing"]])
        force_at = dict(zip(np.round(tr.time_s, 9), tr.force_mN))
        got = {"time_stim": r.stim_time_s + dt, "force_stim": r.stim_force_mN, "time_peak": r.peak_time_s + dt,
               "force_peak": r.peak_force_mN}
        for p in case["rising"]:
            t = r.rise_s[p / 100]
            got[f"time_rising_{p}"], got[f"force_rising_{p}"] = t + dt, force_at[round(t, 9)]
        for p in case["relaxing"]:
            t = r.relax_s[p / 100]
            got[f"time_relaxing_{p}"], got[f"force_relaxing_{p}"] = t + dt, force_at[round(t, 9)]
        for k, want in case["expect"].items():
            check(f"{case['file']} rising {case['rising']} relaxing {case['relaxing']} {k}", got[k], want, 1e-4)
    # import-ddf on the two isometric files (the work loop has no protocol of the thesis): with the default
    # rest rule the absolute lever position (-6.0 mm in twitch.ddf) no longer fails validation
    import shutil
    import tempfile

    from insectmodel.ddf_import import import_ddf_dir
    from insectmodel.validation import validate_animal

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "dmc"
        src.mkdir()
        for name in ("twitch.ddf", "tetanus.ddf"):
            shutil.copyfile(extdata / name, src / name)
        meta = {"species": "unknown (workloopR example)", "leg": "unknown", "date": "2019-10-22",
                "experimenter": "workloopR authors", "rest_length_mm": None}
        res = import_ddf_dir(src, Path(tmp) / "W", metadata=meta)
        print("import-ddf:", res.trials[["trial_id", "protocol", "stim_kind", "stim_onset_s", "stim_frequency_hz",
                                         "stim_duration_s"]].to_string(index=False))
        v = validate_animal(Path(tmp) / "W")
        # two trials are too few for any of the thesis's analyses (the 'sufficiency' finding); what matters
        # here is that neither trial is rejected
        errors = [r for r in v.rows if r["severity"] == "error" and r["check"] != "sufficiency"]
        ok = not res.todo and not errors and not v.rejected_trials
        bad += not ok
        print(f"{'ok ' if ok else 'BAD'} imported twitch+tetanus: rejected trials {v.rejected_trials}, "
              f"template fields left {res.todo}, errors {errors}")
    print(f"{bad} mismatch(es)")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(Path(sys.argv[1])))
