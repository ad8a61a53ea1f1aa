"""Each validation failure mode gives a finding that names file, place and problem."""

import json

import numpy as np
import pandas as pd
import pytest

from insectmodel import rawdata
from insectmodel.cli import main
from insectmodel.validation import summarize, validate_animal, write_outputs


def findings(result, severity="error"):
    t = result.table()
    return t[t["severity"] == severity]


def test_well_formed_animal_is_valid_and_sufficient(small_animal):
    r = validate_animal(small_animal)
    assert r.valid
    assert findings(r).empty
    assert r.sufficient["passive_force"] and r.sufficient["force_activation"]
    assert r.sufficient["physiological_isotonic"]
    # one force-length trial and one quick release are too few for those fits
    assert not r.sufficient["force_length"]
    assert not r.sufficient["series_elasticity"]
    assert not r.sufficient["lengthening"]


def _rewrite(folder, tid, mutate):
    path = folder / f"traces/{tid}.csv.gz"
    tr = rawdata.read_trace(path)
    mutate(tr)
    rawdata.write_trace(tr, path)
    return path


@pytest.mark.parametrize("mutate, check, where", [
    (lambda tr: tr.force_mN.__setitem__(50, np.nan), "finite", "line 52, column 'force_mN'"),
    (lambda tr: tr.length_mm.__setitem__(7, np.inf), "finite", "line 9, column 'length_mm'"),
    (lambda tr: tr.time_s.__setitem__(100, tr.time_s[98]), "monotonic_time", "line 102, column 'time_s'"),
    (lambda tr: tr.time_s.__setitem__(slice(300, None), tr.time_s[300:] + 0.01), "sample_rate",
     "line 302, column 'time_s'"),
    # force in uN: reported at the largest sample (the twitch-free train trace is flat: the first)
    (lambda tr: tr.force_mN.__setitem__(slice(None), tr.force_mN * 1e4), "units", "line 2, column 'force_mN'"),
])
def test_trace_problems_reject_only_that_trial(small_animal, mutate, check, where):
    path = _rewrite(small_animal, "T04", mutate)
    r = validate_animal(small_animal)
    err = findings(r)
    assert list(err["check"]) == [check]
    assert err.iloc[0]["file"] == str(path)
    assert err.iloc[0]["where"] == where
    assert err.iloc[0]["trial_id"] == "T04"
    assert r.rejected_trials == ["T04"]
    assert r.valid  # the animal's other trials still count


def test_missing_trace_file_and_orphan_file(small_animal):
    (small_animal / "traces/T02.csv.gz").rename(small_animal / "traces/extra.csv.gz")
    r = validate_animal(small_animal)
    err = findings(r)
    assert list(err["check"]) == ["trial_file"]
    assert "T02" in err.iloc[0]["message"]
    warn = findings(r, "warning")
    assert list(warn["check"]) == ["orphan_file"]
    assert warn.iloc[0]["file"].endswith("traces/extra.csv.gz")
    assert r.rejected_trials == ["T02"]


def test_empty_and_truncated_trace(small_animal):
    (small_animal / "traces/T03.csv.gz").write_bytes(b"")
    blob = (small_animal / "traces/T05.csv.gz").read_bytes()
    (small_animal / "traces/T05.csv.gz").write_bytes(blob[: len(blob) // 2])
    r = validate_animal(small_animal)
    err = findings(r)
    assert sorted(err["trial_id"]) == ["T03", "T05"]
    msgs = dict(zip(err["trial_id"], err["message"]))
    assert "empty" in msgs["T03"]
    assert "truncated" in msgs["T05"]
    # with two of three trains gone, force-activation still has twitch + one train = 2 < 3
    assert not r.sufficient["force_activation"]


def test_settings_outside_trace_and_missing_pattern(small_animal):
    df = pd.read_csv(small_animal / "trials.csv", dtype=str, keep_default_na=False)
    df.loc[df.trial_id == "T07", "release_time_s"] = "5.0"
    df.loc[df.trial_id == "T08", "stim_pattern"] = "pattern9"
    df.to_csv(small_animal / "trials.csv", index=False)
    r = validate_animal(small_animal)
    err = findings(r).set_index("trial_id")
    assert "release_time_s = 5 s lies outside the trace" in err.loc["T07", "message"]
    assert err.loc["T08", "check"] == "pattern"
    assert err.loc["T08", "file"].endswith("patterns/pattern9.csv")


def test_unreadable_folder_is_invalid_with_reason(small_animal):
    (small_animal / "trials.csv").unlink()
    r = validate_animal(small_animal)
    assert not r.valid
    err = findings(r)
    assert err.iloc[0]["file"].endswith("trials.csv")
    assert err.iloc[0]["message"] == "trial sheet is missing"


def test_outputs_and_summary(small_animal, tmp_path):
    r = validate_animal(small_animal)
    write_outputs(r, tmp_path / "X1.tsv", tmp_path / "X1.json")
    status = json.loads((tmp_path / "X1.json").read_text())
    assert status["valid"] is True and status["n_trials"] == 9
    table = pd.read_csv(tmp_path / "X1.tsv", sep="\t")
    assert set(table["check"]) >= {"sufficient:passive_force"}
    s = summarize([tmp_path / "X1.json"])
    assert s.loc[0, "animal"] == "X1"
    assert "force_length" in s.loc[0, "insufficient_for"]


def test_cli_exit_status(small_animal, capsys):
    assert main(["validate", str(small_animal)]) == 0
    assert "X1: VALID" in capsys.readouterr().out
    (small_animal / "metadata.yaml").unlink()
    assert main(["validate", str(small_animal)]) == 1
    out = capsys.readouterr().out
    assert "metadata.yaml" in out and "metadata file is missing" in out
