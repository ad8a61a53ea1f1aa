"""Pieces of the per-animal job structure (issue 16, docs/development.md "Job structure"): the validation
manifest that stands for an animal's raw files, the failed-fit test that decides whether a chapter-5 job
reads the other animals' parameters, and the model files that carry the pooled models bit for bit."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from insectmodel.muscle import HillParameters
from insectmodel.rawdata import raw_file_manifest
from insectmodel.simulation.configurations import ActivationDynamics, MuscleModel
from insectmodel.simulation.pipeline import load_models_with_fallback, needs_fallback, read_models, write_models


def _params(path, animal, missing=()):
    h = HillParameters.from_table_4_1(animal).to_dict()
    for k in missing:
        h[k] = float("nan")
    pd.DataFrame({"parameter": list(h), "value": list(h.values())}).to_csv(path, sep="\t", index=False)
    return str(path)


def test_manifest_lists_every_file_with_its_hash_and_changes_with_content(tmp_path):
    folder = tmp_path / "A"
    (folder / "traces").mkdir(parents=True)
    (folder / "metadata.yaml").write_text("animal_id: A\n")
    (folder / "traces" / "T01.csv").write_text("t,force\n0,1\n")
    (tmp_path / "outside.csv").write_text("x\n")
    (folder / "traces" / "link.csv").symlink_to(tmp_path / "outside.csv")
    first = raw_file_manifest(folder)
    rows = [line.split("\t") for line in first.splitlines()[1:]]
    assert [r[0] for r in rows] == ["metadata.yaml", "traces/T01.csv"]  # sorted, relative, no symlink
    assert rows[1][1] == str(len("t,force\n0,1\n")) and len(rows[1][2]) == 64
    assert raw_file_manifest(folder) == first  # same content, same manifest
    (folder / "traces" / "T01.csv").write_text("t,force\n0,2\n")  # same size, other content
    changed = raw_file_manifest(folder)
    assert changed != first and changed.splitlines()[1] == first.splitlines()[1]
    (folder / "traces" / "T02.csv").write_text("t\n")
    assert "traces/T02.csv" in raw_file_manifest(folder)


def test_needs_fallback_exactly_when_the_own_model_would_borrow(tmp_path):
    complete = _params(tmp_path / "B.tsv", "B")
    failed = _params(tmp_path / "A.tsv", "A", missing=("v0",))
    c_pos_only = _params(tmp_path / "C.tsv", "C", missing=("c_pos",))  # a fixed constant, never borrowed
    assert needs_fallback(failed) and not needs_fallback(complete) and not needs_fallback(c_pos_only)
    everyone = {"A": failed, "B": complete, "C": c_pos_only}
    pooled, subst = load_models_with_fallback(everyone)
    assert set(subst["animal"]) == {"A"}
    for a, p in everyone.items():
        if not needs_fallback(p):  # the own file alone gives the same model as the pooled call
            assert load_models_with_fallback({a: p})[0][a] == pooled[a]
    with pytest.raises(ValueError, match="no value for any animal"):
        load_models_with_fallback({"A": failed})


def test_model_files_read_back_bit_for_bit(tmp_path):
    rng = np.random.default_rng(7)
    h = HillParameters.from_table_4_1("E").to_dict()
    models = {"E": MuscleModel(HillParameters(**{k: v * (1 + rng.uniform(-1e-3, 1e-3)) for k, v in h.items()}),
                               ActivationDynamics(*(rng.uniform(0.01, 2.0, 4))))}
    write_models(models, tmp_path / "m.json")
    back = read_models(tmp_path / "m.json")
    assert back == models
