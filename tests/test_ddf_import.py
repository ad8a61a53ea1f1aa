"""insectmodel import-ddf end to end: the virtual lab's animal A as Aurora DMC files (absolute, inverted
lever), imported, validated and analysed; its points and parameters equal those of the CSV route.

The DMC files are written by ``insectmodel.virtual_lab.dmc`` from raw_data/A's CSV traces (the same
samples) with a protocol array for every trial of the thesis's session (all seven protocols). What
the import takes from the files (trial kinds, stimulus settings, length offsets, counter-forces,
release times, patterns) is compared with the CSV route's trial sheet; what it cannot take from
them (metadata, counter_force_rel) is given the way a user gives it, through the template.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from insectmodel import rawdata
from insectmodel.cli import main as cli_main
from insectmodel.ddf import read_ddf
from insectmodel.ddf_import import FILL_IN, import_ddf_dir, infer_trial
from insectmodel.extraction.animal import extract_animal
from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.fitting import FitSettings, fit_animal
from insectmodel.validation import validate_animal
from insectmodel.virtual_lab.dmc import plans_of_folder, write_session_ddf

ROOT = Path(__file__).resolve().parents[1]
CSV_ANIMAL = ROOT / "raw_data" / "A"
LEVER = {"rest_position_mm": 2.5, "invert_position": True, "gear_ratio": 1.0}
CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


@pytest.fixture(scope="module")
def dmc_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("dmc") / "session_A"
    files = write_session_ddf(plans_of_folder(CSV_ANIMAL), CSV_ANIMAL, d, LEVER)
    assert [p.name for p in files] == [f"T{i:02d}.ddf" for i in range(1, 32)]
    return d


@pytest.fixture(scope="module")
def imported(dmc_dir, tmp_path_factory) -> Path:
    """The DMC directory imported with what the files lack filled in on the command line."""
    root = tmp_path_factory.mktemp("raw")
    csv_meta = rawdata.read_metadata(CSV_ANIMAL / "metadata.yaml")
    sheet = rawdata.read_trials(CSV_ANIMAL / "trials.csv")
    values = sheet.loc[sheet.protocol == "quick_release", ["trial_id", "counter_force_rel"]]
    values_csv = root / "counter_forces.csv"
    values.to_csv(values_csv, index=False)
    meta = [f"{k}={yaml.safe_dump(csv_meta[k], default_flow_style=True).strip().removesuffix('...').strip()}"
            for k in ("species", "leg", "date", "experimenter", "rest_length_mm", "source")]
    argv = ["import-ddf", str(dmc_dir), "--out", str(root / "A"), "--rest-position-mm", "2.5", "--invert-position",
            "--trial-values", str(values_csv)]
    for m in meta:
        argv += ["--meta", m]
    assert cli_main(argv) == 0  # complete and valid
    return root / "A"


def test_every_dmc_file_is_the_csv_trace_in_the_lever_frame(dmc_dir):
    for name in ("T01", "T07", "T18", "T27"):
        csv = rawdata.read_trace(CSV_ANIMAL / "traces" / f"{name}.csv.gz")
        d = read_ddf(dmc_dir / f"{name}.ddf", rest_position_mm=0)  # as recorded: absolute, inverted
        np.testing.assert_allclose(d.trace.length_mm, 2.5 - csv.length_mm, atol=1e-12)
        d = read_ddf(dmc_dir / f"{name}.ddf", **LEVER)
        np.testing.assert_array_equal(d.trace.time_s, csv.time_s)
        np.testing.assert_allclose(d.trace.length_mm, csv.length_mm, rtol=0, atol=1e-12)
        np.testing.assert_allclose(d.trace.force_mN, csv.force_mN, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(d.trace.stim_V, csv.stim_V)
        assert len(d.notes) == 1 and "terminal all-zero sample" in d.notes[0]
        # the protocol array ends where the recording ends
        assert d.protocol[-1].action == "Stop"
        assert d.protocol[-1].start_s * d.sample_rate_hz == pytest.approx(d.trace.n)


def test_import_without_the_missing_fields_is_a_template_that_does_not_validate(dmc_dir, tmp_path):
    res = import_ddf_dir(dmc_dir, tmp_path / "A", rest_position_mm=2.5, invert_position=True)
    sheet = rawdata.read_trials(CSV_ANIMAL / "trials.csv")
    n_qr = int((sheet.protocol == "quick_release").sum())
    assert sorted(t.split(" - ")[0] for t in res.todo) == sorted(
        [f"{t}: counter_force_rel" for t in sheet.trial_id[sheet.protocol == "quick_release"]]
        + [f"metadata {k}" for k in ("species", "leg", "date", "experimenter", "rest_length_mm")])
    assert n_qr == 11
    text = (tmp_path / "A" / "metadata.yaml").read_text()
    assert text.count(FILL_IN) == 5
    v = validate_animal(tmp_path / "A")
    assert not v.valid
    # every unfilled metadata field is its own finding, and the rest of the folder is still checked
    template = [r for r in v.rows if r["check"] == "metadata" and "template field not filled in" in r["message"]]
    assert sorted(r["where"] for r in template) == sorted(
        f"key {k!r}" for k in ("species", "leg", "date", "experimenter", "rest_length_mm"))
    assert sum("template field not filled in" in r["message"] and "counter_force_rel" in r["where"]
               for r in v.rows) == n_qr
    # the metadata filled in, the trial sheet's template fields are still refused, naming line and column
    meta = yaml.safe_load(text)
    meta.update(species="Carausius morosus", leg="right middle", date="2010-05-04", experimenter="x",
                rest_length_mm=None)
    rawdata.write_metadata(meta, tmp_path / "A" / "metadata.yaml")
    with pytest.raises(rawdata.RawDataError, match=r"line 19, column 'counter_force_rel': template field not "
                                                   r"filled in \(FILL IN: commanded counter-force"):
        rawdata.read_trials(tmp_path / "A" / "trials.csv")
    assert not validate_animal(tmp_path / "A").valid
    # without the rest position the default rule cannot apply (force-length and isotonic files start moved)
    res = import_ddf_dir(dmc_dir, tmp_path / "B", invert_position=True)
    lever = [t for t in res.todo if t.startswith("lever.rest_position_mm")]
    assert len(lever) == 1 and "does not apply to 11 file(s)" in lever[0]
    assert "T07.ddf, protocol array line" in lever[0]
    with pytest.raises(rawdata.RawDataError, match="exists and is not empty"):
        import_ddf_dir(dmc_dir, tmp_path / "B")


def test_the_sheet_is_taken_from_the_protocol_arrays(imported):
    got = rawdata.read_trials(imported / "trials.csv").set_index("trial_id")
    want = rawdata.read_trials(CSV_ANIMAL / "trials.csv").set_index("trial_id")
    assert list(got.index) == list(want.index) and list(got.order) == list(want.order)
    assert set(got.protocol) == set(rawdata.PROTOCOLS)  # every protocol of the thesis
    for col in ("protocol", "stim_kind", "stim_frequency_hz", "stim_pulse_width_ms", "stim_duration_s",
                "length_offset_mm", "counter_force_mN", "release_time_s", "counter_force_rel"):
        pd.testing.assert_series_equal(got[col], want[col], check_names=False, obj=col)
    # stimulus times: patterns start at their first spike in the import, at 0.3 s in the CSV route
    a_got, a_want = rawdata.read_animal(imported), rawdata.read_animal(CSV_ANIMAL)
    for tid in got.index:
        np.testing.assert_allclose(a_got.stimulus_times(tid), a_want.stimulus_times(tid), atol=1e-9, err_msg=tid)
    meta = rawdata.read_metadata(imported / "metadata.yaml")
    assert meta["lever"] == {"rest_position_mm": 2.5, "invert_position": True, "gear_ratio": 1.0}
    assert sorted(p.name for p in (imported / "patterns").iterdir()) == [
        "pattern_T15.csv", "pattern_T16.csv", "pattern_T17.csv"]  # isotonic trials reuse them


def test_imported_folder_validates_and_gives_the_csv_routes_parameters(imported):
    v_dmc, v_csv = validate_animal(imported), validate_animal(CSV_ANIMAL)
    assert v_dmc.valid and v_csv.valid
    assert v_dmc.sufficient == v_csv.sufficient and all(v_dmc.sufficient.values())
    assert v_dmc.rejected_trials == v_csv.rejected_trials
    settings = ExtractionSettings.from_config(CONFIG["extraction"])
    ex_dmc = extract_animal(imported, settings, keep_traces=False)
    ex_csv = extract_animal(CSV_ANIMAL, settings, keep_traces=False)
    assert len(ex_csv.points) > 20
    pd.testing.assert_frame_equal(ex_dmc.points, ex_csv.points, rtol=1e-9, atol=1e-12)
    fs = FitSettings.from_config({**CONFIG["fits"], "bootstrap_replicates": 5})
    p_dmc = fit_animal(ex_dmc.points, "A", fs).parameters
    p_csv = fit_animal(ex_csv.points, "A", fs).parameters
    assert p_csv["value"].notna().sum() >= 9  # k1..vmax_inf, c_pos (v0, c_neg are not identified for A)
    pd.testing.assert_frame_equal(p_dmc, p_csv, rtol=1e-9, atol=1e-12)


def test_inference_refuses_what_it_cannot_decide(tmp_path):
    from insectmodel.ddf import write_ddf

    t = np.arange(400) / 2000.0
    tr = rawdata.Trace(t, np.zeros_like(t), np.ones_like(t), np.zeros_like(t), "x")
    cases = {
        "workloop": ([(0.0, "Stimulus-Train", "Stimulator", (0.012, 300, 0.2, 4, 28)),
                      (0.01, "Sine Wave", "Length Out", (28, 3.15, 6))], "Sine Wave (work loop, line 18)"),
        "port": ([(0.0, "Stimulus-Tetanus", "Stimulator", (0.01, 100, 0.5, 0.05)),
                  (0.0, "Step", "Position Out", (0.1,))], "unknown port(s) 'Position Out'"),
        "nothing": ([], "no stimulus and no ramps"),
        "late_step": ([(0.0, "Stimulus-Tetanus", "Stimulator", (0.01, 100, 0.5, 0.05)),
                       (0.1, "Step", "Length Out", (0.1,))], "a length step after the stimulus (line 18)"),
    }
    for name, (rows, why) in cases.items():
        p = tmp_path / f"{name}.ddf"
        write_ddf(tr, p, protocol=rows + [(0.0, "Stop", "", ())])
        cols, pattern, todo = infer_trial(read_ddf(p, rest_position_mm=0), name)
        assert cols["protocol"].startswith(FILL_IN) and why in cols["protocol"], name
        assert len(todo) == 1 and todo[0].startswith(f"{name}: protocol - ") and why in todo[0]
    # the test comments may name the kind; it must agree with the protocol array
    p = tmp_path / "named.ddf"
    write_ddf(tr, p, protocol=[(0.0, "Stimulus-Tetanus", "Stimulator", (0.01, 100, 0.5, 0.05)), (0.2, "Stop", "", ())],
              comments="protocol: force_length")
    cols, _, todo = infer_trial(read_ddf(p, rest_position_mm=0), "named")
    assert cols["protocol"].startswith(FILL_IN) and "comments and protocol array disagree" in cols["protocol"]
    write_ddf(tr, p, protocol=[(0.0, "Step", "Length Out", (0.0,)), (0.1, "Stop", "", ())],
              comments="protocol: passive_stretch")
    cols, _, todo = infer_trial(read_ddf(p, rest_position_mm=0), "named")
    assert cols["protocol"] == "passive_stretch" and todo == []


def test_generate_animal_writes_the_same_recordings_as_dmc_files(tmp_path):
    from insectmodel.virtual_lab.generate import generate_animal, make_animal
    from insectmodel.virtual_lab.settings import load_settings

    settings = load_settings()
    va = make_animal("H", 108, settings)
    lever = {"rest_position_mm": -1.25, "invert_position": False, "gear_ratio": 2.0}
    generate_animal(va, 108, tmp_path / "H", settings=settings, protocols=["isometric_twitch"],
                    ddf_dir=tmp_path / "dmc", lever=lever)
    assert sorted(p.name for p in (tmp_path / "dmc").iterdir()) == ["T02.ddf"]
    csv = rawdata.read_trace(tmp_path / "H" / "traces" / "T02.csv.gz")
    d = read_ddf(tmp_path / "dmc" / "T02.ddf", **lever)
    np.testing.assert_allclose(d.trace.length_mm, csv.length_mm, rtol=0, atol=1e-12)
    np.testing.assert_allclose(d.trace.force_mN, csv.force_mN, rtol=0, atol=1e-12)
    assert d.stimulation_settings()["stim_onset_s"] == rawdata.read_trials(tmp_path / "H" / "trials.csv").stim_onset_s[0]
    # the CLI writes an existing folder's recordings (here: the twitch-only folder just made)
    assert cli_main(["virtual-lab", "--export-ddf", str(tmp_path / "H"), "--ddf-dir", str(tmp_path / "cli"),
                     "--ddf-rest-position-mm", "-1.25", "--ddf-gear-ratio", "2"]) == 0
    assert (tmp_path / "cli" / "T02.ddf").read_bytes() == (tmp_path / "dmc" / "T02.ddf").read_bytes()
