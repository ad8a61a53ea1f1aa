"""Reading and writing the raw-recording format."""

import gzip

import numpy as np
import pandas as pd
import pytest

from insectmodel import rawdata
from insectmodel.rawdata import RawDataError


def test_small_animal_round_trip(small_animal):
    animal = rawdata.read_animal(small_animal)
    assert animal.animal_id == "X1"
    assert animal.rest_length_mm == pytest.approx(1.41)
    assert set(animal.trials["protocol"]) == set(rawdata.PROTOCOLS)
    tr = animal.trace("T04")
    assert tr.sample_rate_hz == pytest.approx(2000.0)
    # the stimulation channel's rising edges match the trial sheet's train (60 Hz, 0.5 s from 0.1 s)
    np.testing.assert_allclose(tr.stim_pulse_times(), animal.stimulus_times("T04"), atol=1e-3)
    assert len(animal.stimulus_times("T04")) == 30
    np.testing.assert_allclose(animal.stimulus_times("T08"), 0.1 + np.array([0, 0.02, 0.05, 0.1]))


def test_write_trace_is_byte_reproducible(tmp_path):
    t = np.arange(100) / 1000
    tr = rawdata.Trace(t, np.sin(t), np.cos(t), np.zeros_like(t))
    rawdata.write_trace(tr, tmp_path / "a.csv.gz")
    rawdata.write_trace(tr, tmp_path / "b.csv.gz")
    assert (tmp_path / "a.csv.gz").read_bytes() == (tmp_path / "b.csv.gz").read_bytes()
    back = rawdata.read_trace(tmp_path / "a.csv.gz")
    np.testing.assert_allclose(back.force_mN, np.cos(t), atol=1e-4)


def test_discover_animals_ignores_files_and_hidden(tmp_path):
    (tmp_path / "B").mkdir()
    (tmp_path / "A").mkdir()
    (tmp_path / ".cache").mkdir()
    (tmp_path / "README.md").write_text("x")
    assert rawdata.discover_animals(tmp_path) == ["A", "B"]
    assert rawdata.discover_animals(tmp_path / "missing") == []


def _edit_trials(folder, fn):
    df = pd.read_csv(folder / "trials.csv", dtype=str, keep_default_na=False)
    df = fn(df)
    df.to_csv(folder / "trials.csv", index=False)


@pytest.mark.parametrize("edit, where, problem", [
    (lambda d: d.drop(columns=["protocol"]), "header (line 1)", "missing column(s): protocol"),
    (lambda d: d.assign(protocol=["passive_stretch", "isometric_twitchy"] + list(d.protocol[2:])),
     "line 3, column 'protocol'", "unknown protocol 'isometric_twitchy'"),
    (lambda d: d.assign(stim_frequency_hz=["100", "abc"] + list(d.stim_frequency_hz[2:])),
     "line 3, column 'stim_frequency_hz'", "not a number: 'abc'"),
    (lambda d: d.assign(trial_id=["T01", "T01"] + list(d.trial_id[2:])), "line 2, column 'trial_id'",
     "duplicate trial id 'T01': named by the rows 'T01' (line 2), 'T01' (line 3)"),
    (lambda d: d.assign(release_time_s=[""] * len(d)), "line 8, column 'release_time_s'", "required for protocol"),
])
def test_trial_sheet_errors_name_file_line_and_problem(small_animal, edit, where, problem):
    _edit_trials(small_animal, edit)
    with pytest.raises(RawDataError) as err:
        rawdata.read_trials(small_animal / "trials.csv")
    assert err.value.path.endswith("trials.csv")
    assert err.value.where == where
    assert problem in err.value.problem


def test_metadata_errors(small_animal):
    meta = small_animal / "metadata.yaml"
    meta.write_text("animal_id: X1\nspecies: C. morosus\n")
    with pytest.raises(RawDataError, match="missing required key"):
        rawdata.read_metadata(meta)
    meta.write_text("animal_id: [X1\n")
    with pytest.raises(RawDataError, match=r"line \d+"):
        rawdata.read_metadata(meta)


def test_animal_id_must_match_folder(small_animal):
    text = (small_animal / "metadata.yaml").read_text().replace("animal_id: X1", "animal_id: Y9")
    (small_animal / "metadata.yaml").write_text(text)
    with pytest.raises(RawDataError, match="does not match the folder name"):
        rawdata.read_animal(small_animal)


def test_trace_errors(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("time_s,length_mm,force_mN\n0,0,1\n")
    with pytest.raises(RawDataError, match="missing column"):
        rawdata.read_trace(p)
    p.write_text("time_s,length_mm,force_mN,stim_V\n0,0,1,0\n0.001,0,x1,0\n")
    with pytest.raises(RawDataError) as err:
        rawdata.read_trace(p)
    assert err.value.where == "line 3, column 'force_mN'"
    p.write_text("")
    with pytest.raises(RawDataError, match="empty"):
        rawdata.read_trace(p)
    gz = tmp_path / "t.csv.gz"
    rows = "".join(f"{i / 1000:.3f},0,{v:.5f},0\n" for i, v in enumerate(np.random.default_rng(0).random(5000)))
    blob = gzip.compress(("time_s,length_mm,force_mN,stim_V\n" + rows).encode())
    gz.write_bytes(blob[: len(blob) // 2])
    with pytest.raises(RawDataError, match="truncated"):
        rawdata.read_trace(gz)
    with pytest.raises(RawDataError, match="unsupported trace file type"):
        rawdata.read_trace(tmp_path / "t.xlsx")


def test_write_trace_prints_what_savetxt_prints_and_compresslevel_keeps_the_content(tmp_path):
    """Issue 16: write_trace formats rows itself; the text must stay np.savetxt's (the reference), byte for
    byte, including signs of zero, rounding halves and nan; a lower gzip level changes only the compression."""
    import io

    rng = np.random.default_rng(16)
    n = 2000
    length = rng.normal(3.0, 1.0, n)
    length[:4] = [-0.0, 0.000005, -0.000005, np.nan]  # edge cases of %.5f
    tr = rawdata.Trace(np.arange(n) * 1e-4, length, rng.normal(40.0, 30.0, n), rng.choice([0.0, 5.0], n))
    rawdata.write_trace(tr, tmp_path / "t.csv")
    cols = [np.asarray(getattr(tr, c), float) for c in rawdata.TRACE_COLUMNS]
    buf = io.StringIO()
    buf.write(",".join(rawdata.TRACE_COLUMNS) + "\n")
    np.savetxt(buf, np.column_stack(cols), fmt="%.6f,%.5f,%.4f,%.2f", delimiter=",")
    assert (tmp_path / "t.csv").read_bytes() == buf.getvalue().encode()
    rawdata.write_trace(tr, tmp_path / "t9.csv.gz")
    rawdata.write_trace(tr, tmp_path / "t1.csv.gz", compresslevel=1)
    assert (tmp_path / "t9.csv.gz").read_bytes() != (tmp_path / "t1.csv.gz").read_bytes()
    assert gzip.decompress((tmp_path / "t1.csv.gz").read_bytes()) == buf.getvalue().encode()
    assert gzip.decompress((tmp_path / "t9.csv.gz").read_bytes()) == buf.getvalue().encode()
