"""Robustness sweep bookkeeping and the stepping CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from insectmodel import cli, reference
from insectmodel.stepping import pipeline, robustness

REPO = Path(__file__).resolve().parents[1]


def test_tolerance_is_last_level_before_first_unstable_one():
    rows = []
    for level, ok in [(0.0, True), (0.01, True), (0.02, True), (0.05, False), (0.1, True)]:
        for seed, s_ok in [(1, ok), (2, ok if level != 0.02 else False)]:
            rows.append(dict(condition="middle_sideways", noise="angle", level=level, seed=seed, stable=s_ok,
                             conformity=1.0))
    tol = robustness.tolerance(pd.DataFrame(rows))
    row = tol.iloc[0]
    assert row["tolerated_level"] == 0.01 and row["breakdown_level"] == 0.02  # every seed must be stable
    assert row["thesis_tolerated_level"] == reference.item("noise_tolerance_chapter_2")["joint_angle_rel"]


def test_small_sweep_runs_and_marks_noise_free_run_stable(tmp_path):
    import yaml

    section = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["stepping"]
    section = dict(section, robustness=dict(section["robustness"], conditions=["middle_sideways"], duration_s=3.0,
                                            levels={"angle": [0.0, 0.3]}, seeds=[1]))
    out, tol, png = tmp_path / "r.tsv", tmp_path / "t.tsv", tmp_path / "r.png"
    pipeline.robustness_sweep(section, out, tol, png)
    t = pd.read_csv(out, sep="\t")
    assert list(t.level) == [0.0, 0.3]
    assert bool(t.stable.iloc[0]) and not bool(t.stable.iloc[1])  # 30 % angle noise breaks stepping
    assert png.stat().st_size > 1000
    with pytest.raises(ValueError, match="unknown noise type"):
        robustness.sweep(pipeline.run_config(section, "middle_sideways", duration_s=1.0), ["middle_sideways"],
                         {"torque": [0.1]}, [1], 0.8, 0.1, 0.5)


def test_cli_stepping_run_writes_table_and_prints_summary(tmp_path, capsys):
    out = tmp_path / "run.tsv"
    rc = cli.main(["stepping-run", "--condition", "middle_sideways", "--duration", "2", "--out", str(out),
                   "--transitions", str(tmp_path / "tr.tsv"), "--config", str(REPO / "config" / "config.yaml")])
    assert rc == 0
    s = json.loads(capsys.readouterr().out)
    assert s["condition"] == "middle_sideways" and s["cycles"] >= 2
    t = pd.read_csv(out, sep="\t")
    assert t["time_s"].iloc[-1] == pytest.approx(2.0, abs=0.01)
    with pytest.raises(SystemExit, match="not found"):
        cli.main(["stepping-run", "--condition", "middle_sideways", "--out", str(out), "--config", "nope.yaml"])


def test_coordination_allows_stance_reentries_but_not_foreign_states_or_lost_phases():
    from insectmodel.stepping import analysis

    n = ("PLE", "PDE", "RDF", "RDE", "RLE")
    assert analysis.coordinated(n, n)
    assert analysis.coordinated(("PLE", "PDE", "RDF", "PDE", "RDF", "RDE", "RDF", "RDE", "RLE"), n)
    assert not analysis.coordinated(("PLE", "PDE", "RDF", "RDE", "RLF"), n)  # dashed path
    assert not analysis.coordinated(("PLE", "PDE", "RDF", "RLE"), n)  # RDE phase lost
    assert not analysis.coordinated(("EL", "FL"), ("EL", "ED", "FD"))  # premature swing
    assert not analysis.coordinated(("PLE", "RDF", "PDE", "RDE", "RLE"), n)  # order
