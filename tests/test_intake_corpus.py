"""Damaged and hostile input (issue 11): every case of the corpus (tests/intake_corpus.py) gives
findings naming file, place and reason, rejects what it should (the trial or the animal), and
never a traceback, a hang or a silent acceptance."""

from __future__ import annotations

import json
import os
import time
from dataclasses import replace
from pathlib import Path

import pytest

from conftest import write_small_animal
from intake_corpus import build_cases, make_case_folder
from insectmodel import rawdata, validation
from insectmodel.cli import main
from insectmodel.validation import Plausibility, ValidationSettings, validate_animal, validate_animal_guarded

CASES = build_cases()


@pytest.fixture(scope="session")
def good_animal(tmp_path_factory) -> Path:
    return write_small_animal(tmp_path_factory.mktemp("good") / "X1")


def _settings(case) -> ValidationSettings:
    s = ValidationSettings()
    return replace(s, limits=replace(s.limits, **case.limits), plausibility=replace(Plausibility(), **case.plausibility))


def _matches(row, case) -> bool:
    return ((case.check is None or row["check"] == case.check)
            and row["severity"] == case.severity
            and (case.file is None or row["file"].endswith(case.file))
            and (case.where is None or case.where in row["where"])
            and (case.message is None or case.message in row["message"])
            and (case.scope == "animal" or case.trial is None or row["trial_id"] == case.trial))


def test_corpus_has_at_least_60_cases_with_unique_names():
    names = [c.name for c in CASES]
    assert len(names) >= 60 and len(set(names)) == len(names)


def test_good_animal_is_valid_without_findings(good_animal):
    r = validate_animal(good_animal)
    assert r.valid and not r.rejected_trials
    assert r.table().query("severity != 'info'").empty


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_damage_class(case, good_animal, tmp_path):
    folder = make_case_folder(case, good_animal, tmp_path)
    t0 = time.process_time()
    r = validate_animal(folder, _settings(case))
    cpu = time.process_time() - t0
    table = r.table()
    findings = table[table["severity"] != "info"]
    # no traceback: an unexpected exception would be an 'internal' finding
    assert "internal" not in set(findings["check"]), findings.to_string()
    # every finding names a file and says what is wrong
    assert (findings["file"] != "").all() and (findings["message"] != "").all()
    if case.scope == "accept":
        assert r.valid and not r.rejected_trials, findings.to_string()
        assert findings[findings["severity"] == "error"].empty, findings.to_string()
    elif case.scope == "trial":
        assert r.valid, findings.to_string()
        assert sorted(r.rejected_trials) == sorted(case.rejected or (case.trial,)), findings.to_string()
        errors = findings[findings["severity"] == "error"]
        assert set(errors["trial_id"]) <= set(r.rejected_trials), "an error outside the rejected trials"
        assert (errors["trial_id"] != "").all(), errors.to_string()
    else:
        assert not r.valid, findings.to_string()
    if case.check is not None or case.message is not None or case.scope != "accept":
        hits = [row for _, row in findings.iterrows() if _matches(row, case)]
        assert hits, f"no finding like {case}:\n{findings.to_string()}"
    assert cpu < 20, f"validation took {cpu:.1f} s CPU"


def test_every_class_is_in_the_docs_table():
    doc = (Path(__file__).resolve().parents[1] / "docs" / "raw-data-format.md").read_text()
    missing = [c.name for c in CASES if f"`{c.name}`" not in doc]
    assert not missing, f"docs/raw-data-format.md lacks rows for {missing}"


def test_cli_lists_all_findings_with_trial_id(good_animal, tmp_path, capsys):
    case = next(c for c in CASES if c.name == "unknown_protocol")
    folder = make_case_folder(case, good_animal, tmp_path)
    import intake_corpus as ic
    ic.sheet(folder, "T07", release_time_s="")
    assert main(["validate", str(folder)]) == 0  # two bad trials, the rest still serves analyses
    out = capsys.readouterr().out
    assert "2 rejected: T03, T07" in out
    assert "trial T03: " in out and "unknown protocol" in out
    assert "trial T07: " in out and "required for protocol" in out


def test_cli_rejects_folder_names_with_the_allowed_pattern(good_animal, tmp_path, capsys):
    case = next(c for c in CASES if c.name.startswith("folder_name_A_B"))
    folder = make_case_folder(case, good_animal, tmp_path)
    assert main(["validate", str(folder)]) == 1
    out = capsys.readouterr().out
    assert rawdata.ANIMAL_NAME_PATTERN in out and "'A B'" in out


def test_discovery_lists_bad_names_as_rejected_instead_of_animals(good_animal, tmp_path):
    raw = tmp_path / "raw"
    raw.mkdir()
    for name in ("K1", "A B", "Äx", "b$", "_hidden", ".git"):
        (raw / name).mkdir()
    os.symlink(raw / "K1", raw / "K2")
    assert rawdata.discover_animals(raw) == ["K1"]
    rejected = dict(rawdata.discover_rejected_folders(raw))
    assert sorted(rejected) == ["A B", "K2", "b$", "Äx"]
    assert "symbolic link" in rejected["K2"] and rawdata.ANIMAL_NAME_PATTERN in rejected["A B"]


def test_config_defaults_equal_the_code_defaults():
    import yaml
    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml").read_text())
    assert ValidationSettings.from_config(cfg["validation"]) == ValidationSettings()


def test_rejected_sheet_rows_are_left_out_of_read_animal(good_animal, tmp_path):
    case = next(c for c in CASES if c.name == "order_fractional")
    folder = make_case_folder(case, good_animal, tmp_path)
    animal = rawdata.read_animal(folder)  # the downstream stages' reader does not stop at one bad row
    assert "T03" not in set(animal.trials["trial_id"]) and len(animal.trials) == 8
    assert [p.trial_id for p in animal.sheet_problems] == ["T03"]
    with pytest.raises(rawdata.RawDataError, match="symbolic link"):
        os.symlink(folder / "traces/T04.csv.gz", folder / "traces/T04b.csv.gz")
        import intake_corpus as ic
        ic.sheet(folder, "T04", file="traces/T04b.csv.gz")
        rawdata.read_animal(folder).trace("T04")


def test_unexpected_reader_exception_becomes_a_finding(good_animal, tmp_path, monkeypatch):
    folder = make_case_folder(next(c for c in CASES if c.name == "ddf_good"), good_animal, tmp_path)

    def boom(path, limits=None, lever=None):
        if str(path).endswith("T05.csv.gz"):
            raise KeyError("surprise")
        return real(path, limits, lever=lever)

    real = rawdata.read_trace
    monkeypatch.setattr(rawdata, "read_trace", boom)
    r = validate_animal(folder)
    err = r.table().query("check == 'internal'")
    assert list(err["trial_id"]) == ["T05"] and "KeyError" in err.iloc[0]["message"]
    assert r.rejected_trials == ["T05"] and r.valid


def test_guarded_validation_survives_a_hang_and_a_crash(good_animal, monkeypatch):
    monkeypatch.setattr(validation, "_validate", lambda *a: time.sleep(60))
    t0 = time.monotonic()
    r = validate_animal_guarded(good_animal, timeout_s=1.0)
    assert time.monotonic() - t0 < 15
    assert not r.valid and "did not finish within 1 s" in r.reasons()[0]
    monkeypatch.setattr(validation, "_validate", lambda *a: os._exit(3))
    r = validate_animal_guarded(good_animal, timeout_s=20)
    assert not r.valid and "exit code 3" in r.reasons()[0]
    monkeypatch.undo()
    r = validate_animal_guarded(good_animal)
    assert r.valid and r.status() == validate_animal(good_animal).status()
    json.dumps(r.status())


def test_simulation_leaves_out_trials_rejected_by_validation(good_animal, tmp_path):
    import yaml

    from insectmodel.simulation import pipeline
    from insectmodel.simulation.experiments import load_trials

    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml").read_text())
    cfg["results_dir"] = str(tmp_path)
    s = pipeline.settings(cfg)
    every = [t.trial_id for t in load_trials(good_animal, s, 1.41)]
    assert "T08" in every and pipeline.rejected_trials_of(good_animal, s) == set()
    (tmp_path / "validation").mkdir()
    (tmp_path / "validation" / "X1.status.json").write_text(json.dumps({"rejected_trials": ["T08"]}))
    assert [t.trial_id for t in pipeline.trials_of(good_animal, s)] == [i for i in every if i != "T08"]
