"""Chapter-5 stage end to end on small synthetic animals written in the raw-data format.

The "recordings" are made with the simulator itself from known activation dynamics and Table 4.1
muscles, so the search must recover them, the muscle-specific configuration must fit (almost)
perfectly and the averaged configurations must not.
"""
import numpy as np
import pandas as pd
import pytest
import yaml

from insectmodel.fitting import write_points
from insectmodel.fitting.synthetic import points_from_parameters
from insectmodel.muscle import HillParameters
from insectmodel.rawdata import RawDataError, Trace, write_metadata, write_pattern, write_trace, write_trials
from insectmodel.simulation import pipeline
from insectmodel.simulation.batch import run_batch
from insectmodel.simulation.experiments import load_trials
from insectmodel.simulation.model import ModelParams

TRUTH = {"A": (0.025, 7.0, 0.045, 4.0), "E": (0.035, 9.0, 0.06, 5.0), "H": (0.03, 6.0, 0.05, 3.5)}
FS = 1000.0


def config(tmp):
    cfg = yaml.safe_load(open("config/config.yaml"))
    s = cfg["simulation"]
    s["window_post_s"] = 0.3
    return cfg


def _sheet_row(tid, order, protocol, kind, onset, **kw):
    r = {"trial_id": tid, "order": order, "file": f"traces/{tid}.csv", "protocol": protocol, "stim_kind": kind,
         "stim_onset_s": onset, "stim_pulse_width_ms": 0.5}
    r.update(kw)
    return r


def make_animal(root, animal, cfg, fixed=(40, 100)):
    """An animal folder with fixed-frequency trains, two physiological patterns in both conditions."""
    folder = root / animal
    rng = np.random.default_rng(ord(animal))

    def burst(t0, n):
        return t0 + np.round(np.cumsum(rng.uniform(0.004, 0.012, n)), 4)

    patterns = {"physiological_1": burst(0.0, 30), "physiological_2": np.r_[burst(0.0, 25), burst(0.35, 15)]}
    rows = []
    for k, f in enumerate(fixed):
        rows.append(_sheet_row(f"F{k}", len(rows) + 1, "isometric_train", "train", 0.1, stim_frequency_hz=f,
                               stim_duration_s=0.3, length_offset_mm=0.0))
    for name in patterns:
        rows.append(_sheet_row(f"M{name[-1]}", len(rows) + 1, "physiological_isometric", "pattern", 0.1,
                               stim_pattern=name))
    for name in patterns:
        rows.append(_sheet_row(f"T{name[-1]}", len(rows) + 1, "physiological_isotonic", "pattern", 0.1,
                               stim_pattern=name, counter_force_mN=40.0, release_time_s=0.0))
    for name, sp in patterns.items():
        write_pattern(sp, folder / "patterns" / f"{name}.csv")
    sheet = pd.DataFrame(rows)
    write_trials(sheet, folder / "trials.csv")
    write_metadata({"animal_id": animal, "species": "Carausius morosus", "leg": "right middle", "date": "2010-01-01",
                    "experimenter": "test", "rest_length_mm": 1.41,
                    "source": {"kind": "synthetic", "generator": "test", "version": "1", "seed": 1}},
                   folder / "metadata.yaml")
    # provisional traces (zeros) so that the trials can be read, then the simulated recordings
    dur = 1.2
    t = np.arange(0, dur, 1 / FS)
    for r in rows:
        write_trace(Trace(t, np.zeros_like(t), np.linspace(1, 2, t.size), np.zeros_like(t)), folder / r["file"])
    s = pipeline.settings(cfg)
    trials = load_trials(folder, s, 1.41)
    hill = HillParameters.from_table_4_1(animal)
    ti, si, tt, st = TRUTH[animal]
    tau = np.array([tt if tr.isotonic else ti for tr in trials])
    sc = np.array([st if tr.isotonic else si for tr in trials])
    res = run_batch(trials, np.arange(len(trials)), ModelParams.from_hill(hill).repeat(len(trials)), tau, sc,
                    pipeline.damping_of(s), 2.5e-4, score=False, keep_result=True)
    for tr, r in zip(trials, rows):
        k = trials.index(tr)
        tr_t = t
        stim = np.zeros_like(t)
        for p in tr.stim_s + tr.window_start_s:
            stim[(t >= p) & (t < p + 5e-4 + 1e-9)] = 5.0
        sim_t = res.result.t_s + tr.window_start_s
        if tr.isotonic:
            length = np.interp(tr_t, sim_t, res.result.length_mm[k])
            force = np.interp(tr_t, sim_t, res.result.force_mN[k])
        else:
            length = np.zeros_like(t)
            force = np.interp(tr_t, sim_t, res.result.force_mN[k])
        write_trace(Trace(t, length + rng.normal(0, 2e-4, t.size), force + rng.normal(0, 0.05, t.size), stim),
                    folder / f"traces/{tr.trial_id}.csv")
    return folder, hill


@pytest.fixture(scope="module")
def stage(tmp_path_factory):
    root = tmp_path_factory.mktemp("raw")
    res = tmp_path_factory.mktemp("results")
    cfg = config(root)
    paths = {}
    for a in TRUTH:
        folder, hill = make_animal(root, a, cfg)
        params = res / a / "parameters.tsv"
        params.parent.mkdir(parents=True)
        pd.DataFrame({"parameter": list(hill.to_dict()), "value": list(hill.to_dict().values())}).to_csv(
            params, sep="\t", index=False)
        points = res / a / "points.tsv"
        write_points(points_from_parameters(hill), points)
        out_t, out_p = res / a / "activation_trials.tsv", res / a / "activation_paradigms.tsv"
        pipeline.run_activation(folder, params, cfg, out_t, out_p)
        paths[a] = dict(folder=folder, params=params, points=points, trials=out_t, paradigms=out_p)
    outs = {}
    for a in TRUTH:
        o = {k: str(res / a / f) for k, f in (("nrmsd", "nrmsd.tsv"), ("traces", "traces.tsv"),
                                               ("se_points", "se.tsv"), ("traces_png", "traces.png"),
                                               ("fig_5_8", "fig_5_8.png"), ("fig_5_9", "fig_5_9.png"),
                                               ("fig_5_10", "fig_5_10.png"))}
        pipeline.run_models(a, paths[a]["folder"], {b: paths[b]["params"] for b in TRUTH},
                            {b: paths[b]["paradigms"] for b in TRUTH}, paths[a]["points"], cfg, o)
        outs[a] = o
    summary_out = {k: str(res / "summary" / f"{k}.{'png' if k.startswith('fig_5_') and k != 'fig_5_6_tsv' else 'tsv'}")
                   for k in ("table_5_1", "configurations", "fig_5_6_tsv", "per_muscle", "leave_one_out", "activation",
                             "activation_paradigms", "ttests", *[f"fig_5_{n}" for n in range(3, 11)])}
    summary = pipeline.run_summary([outs[a]["nrmsd"] for a in TRUTH], [str(paths[a]["trials"]) for a in TRUTH],
                                   {a: outs[a]["traces"] for a in TRUTH}, summary_out, sim_dir=res)
    return dict(paths=paths, outs=outs, summary=summary, summary_out=summary_out, cfg=cfg, root=root)


def test_activation_search_recovers_the_generating_parameters(stage):
    for a, (ti, si, tt, st) in TRUTH.items():
        d = pd.read_csv(stage["paths"][a]["paradigms"], sep="\t").set_index("paradigm")
        assert d.loc["IM_all", "tau_s"] == pytest.approx(ti, rel=0.15)
        assert d.loc["IM_all", "scaling"] == pytest.approx(si, rel=0.15)
        assert d.loc["IT_phys", "tau_s"] == pytest.approx(tt, rel=0.15)
        assert d.loc["IT_phys", "scaling"] == pytest.approx(st, rel=0.15)


def test_muscle_specific_configuration_is_best_and_tables_are_complete(stage):
    t51 = stage["summary"]["table_5_1"]
    assert list(t51["animal"]) == [*sorted(TRUTH), "Avg"]
    assert (t51.loc[t51["animal"] != "Avg", "overall_pct"] < 3.0).all()  # the generating model fits
    conf = stage["summary"]["configurations"].set_index("configuration")
    ms = conf.loc["muscle_specific", "overall_pct"]
    for other in ("all_averaged", "fmax_specific", "fmax_averaged"):
        assert conf.loc[other, "overall_pct"] > ms + 1.0
    # overall = mean over all trials (4 IM : 2 IT here)
    per = pd.read_csv(stage["summary_out"]["per_muscle"], sep="\t")
    row = per[(per["configuration"] == "muscle_specific") & (per["animal"] == "A")].iloc[0]
    # the three values are read back from a TSV written with 6 significant digits (docs/development.md), so
    # their relation holds to the file's precision (up to 5e-6 relative per value), not to pytest's default 1e-6
    assert row["overall_pct"] == pytest.approx((row["n_IM"] * row["IM_pct"] + row["n_IT"] * row["IT_pct"])
                                               / (row["n_IM"] + row["n_IT"]), rel=2e-5)
    assert conf.loc["muscle_specific", "thesis_overall_pct"] == 11.4
    loo = stage["summary"]["leave_one_out"]
    assert len(loo) == 3 * len(TRUTH)


def test_outputs_are_written_and_deterministic(stage, tmp_path):
    for a in TRUTH:
        for k, p in stage["outs"][a].items():
            assert open(p, "rb").read(8), f"{k} of {a} is empty"
    for k, p in stage["summary_out"].items():
        assert open(p, "rb").read(8), k
    # rerunning the activation search of one animal gives byte-identical tables
    a = "H"
    p = stage["paths"][a]
    out_t, out_p = tmp_path / "t.tsv", tmp_path / "p.tsv"
    pipeline.run_activation(p["folder"], p["params"], stage["cfg"], out_t, out_p)
    assert out_t.read_bytes() == p["trials"].read_bytes()
    assert out_p.read_bytes() == p["paradigms"].read_bytes()


def test_se_compensation_shifts_points_to_shorter_lengths(stage):
    se = pd.read_csv(stage["outs"]["H"]["se_points"], sep="\t")
    assert (se["compensated_length_mm"] < se["length_mm"]).all()
    # the shift grows with force (Fig 5.8, lines a and b)
    order = np.argsort(se["total_force_mN"].to_numpy())
    assert np.all(np.diff(se["se_extension_mm"].to_numpy()[order]) >= 0)


def test_trace_ending_before_the_last_pulse_is_a_clear_error(stage, tmp_path):
    folder = stage["paths"]["A"]["folder"]
    import shutil
    bad = tmp_path / "A"
    shutil.copytree(folder, bad)
    t = np.arange(0, 0.2, 1 / FS)
    write_trace(Trace(t, 0 * t, 0 * t + 1, 0 * t), bad / "traces" / "F0.csv")
    with pytest.raises(RawDataError, match="ends before the last stimulus"):
        load_trials(bad, pipeline.settings(stage["cfg"]), 1.41)
