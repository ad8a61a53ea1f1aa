"""Report: the thesis-item registry and the comparison of regenerated tables with published values."""

from pathlib import Path

import pandas as pd
import pytest

from conftest import REPO
from insectmodel import reference
from insectmodel.report import compare, registry
from insectmodel.report.schematics import SCHEMATICS


def test_registry_lists_every_thesis_table_and_figure_once():
    registry.validate_registry()  # raises on a missing/duplicate item
    keys = [it.key for it in registry.REGISTRY]
    assert sum(k.startswith("table_2_") for k in keys) == 12
    assert sum(k.startswith("fig_3_") for k in keys) == 16
    assert sum(k.startswith("fig_4_") for k in keys) == 11
    assert sum(k.startswith("fig_5_") for k in keys) == 10
    for it in registry.REGISTRY:  # naming convention of the workflow outputs
        if it.kind == "figure":
            assert it.outputs[0] == f"figures/{it.key}.png"
        if it.kind == "table":
            assert it.outputs[0] == f"tables/{it.key}.tsv"


def test_schematics_are_registered_and_have_snakemake_captions():
    schematic_keys = {it.key for it in registry.REGISTRY if it.schematic}
    assert schematic_keys == {"fig_2_1", "fig_3_3", "fig_3_5", "fig_5_1", "fig_5_2"}
    assert schematic_keys | {"fig_3_2_schematic", "fig_3_13_schematic"} == set(SCHEMATICS)
    for key in SCHEMATICS:
        assert registry.item_of_output(f"figures/{key}.png").key == key.replace("_schematic", "")
    for key in SCHEMATICS:
        caption = REPO / "workflow" / "report" / f"{key}.rst"
        assert caption.is_file() and len(caption.read_text().split()) > 15, key


def test_producible_uses_the_workflow_producers_and_missing_reasons_name_the_path():
    produced_paths = {"results/tables/table_4_1.tsv", "results/figures/fig_3_4.png"}
    keys = registry.producible(lambda p: p in produced_paths, "results")
    assert keys == {"table_4_1", "fig_3_4"}
    it = registry.BY_KEY["fig_3_9"]
    assert "results/figures/fig_3_9.png" in registry.missing_reason(it, has_producer=False)
    assert "file was not found" in registry.missing_reason(it, has_producer=True)
    lit = registry.BY_KEY["table_2_2"]  # an item with a stated reason keeps it while nothing produces it
    assert "literature" in registry.missing_reason(lit, has_producer=False)


def test_every_compared_reference_item_that_exists_has_a_tabular_form():
    ref = reference.load_reference()
    for it in registry.REGISTRY:
        if it.compare == "table" and it.reference in ref:
            df = compare.reference_frame(it.reference)
            assert df is not None and df.size > 0, it.reference
            assert "source" in ref[it.reference], f"{it.reference} lacks its page/section"


def with_fold_variation(t41: pd.DataFrame) -> pd.DataFrame:
    """Table 4.1 plus its fold-variation row (max/min of |value| per parameter), animal as a column."""
    fold = (t41.abs().max() / t41.abs().min()).round(1)
    out = pd.concat([t41, fold.to_frame("fold_variation").T])
    out.index.name = "animal"
    return out.reset_index()


def _table_4_1_tsv(tmp_path: Path, edit=None) -> Path:
    df = with_fold_variation(reference.table_4_1())
    if edit:
        df = edit(df)
    path = tmp_path / "table_4_1.tsv"
    df.to_csv(path, sep="\t", index=False, float_format="%.6g", lineterminator="\n")
    return path


def test_table_comparison_flags_exactly_the_cells_beyond_tolerance(tmp_path):
    tol = compare.Tolerance(rel=0.15, abs=0.0)

    def edit(df):
        df.loc[df["animal"] == "C", "k3"] *= 1.5  # beyond 15 %
        df.loc[df["animal"] == "D", "Fmax"] *= 1.10  # within 15 %
        return df

    cmp = compare.compare_item("table_4_1", "table", _table_4_1_tsv(tmp_path, edit), "table_4_1", tol)
    assert cmp.n_compared == 110  # ten animals and the fold-variation row
    beyond = [(r, c) for r, row in zip(cmp.rows, cmp.cells) for c, cell in zip(cmp.columns, row) if cell.beyond]
    assert beyond == [("C", "k3")]
    cell = cmp.cells[cmp.rows.index("C")][cmp.columns.index("k3")]
    assert cell.rel == pytest.approx(0.5)
    assert not cmp.ok


def test_table_comparison_aligns_labels_and_reports_absent_rows(tmp_path):
    def edit(df):
        df = df[df["animal"] != "J"]
        return df.rename(columns={"c_neg": "c neg", "curv_hyp": "CURV-HYP", "Fmax": "Fmax_mN"})

    # 3 %: Fmax's fold variation from the printed values is 197/54 = 3.65, printed 3.7
    cmp = compare.compare_item("table_4_1", "table", _table_4_1_tsv(tmp_path, edit), "table_4_1",
                               compare.Tolerance(0.03, 0.0))
    assert cmp.unmatched_rows == ["J"] and cmp.unmatched_columns == []
    assert cmp.n_beyond == 10  # the ten absent values of J, nothing else (J's removal leaves the fold row)
    assert all(c.status == "absent" for c in cmp.cells[cmp.rows.index("J")])


def test_text_and_annotated_number_cells():
    tol = compare.Tolerance(0.0, 0.5)
    ref = compare.frame_from_reference({"columns": ["state", "threshold"],
                                        "rows": {"FT pos ext": ["ED", "< 70°"], "AR": ["FD", "105°"]}})
    regen = pd.DataFrame({"signal": ["FT pos ext", "AR"], "state": ["ED", "FL"], "threshold": ["70.2", "107"]})
    cmp = compare.compare_table("t", regen, ref, tol)
    status = [[c.status for c in row] for row in cmp.cells]
    assert status == [["text-ok", "ok"], ["text-differs", "beyond"]]


def test_nested_reference_items_flatten_to_labelled_rows():
    t21 = compare.reference_frame("table_2_1")
    assert list(t21.columns) == ["length", "mass"] and "middle femur" in t21.index and "trunk" in t21.index
    regen = pd.DataFrame({"leg": ["middle", "head_thorax_abdomen"], "segment": ["femur", "trunk"],
                          "length_mm": [t21.loc["middle femur", "length"], t21.loc["trunk", "length"] * 1.1],
                          "mass_mg": [t21.loc["middle femur", "mass"], t21.loc["trunk", "mass"]], "n_sides": [2, 1]})
    cmp = compare.compare_table("table_2_1", regen, t21, compare.Tolerance(0.005, 0.0))
    by_row = dict(zip(cmp.rows, cmp.cells))
    assert [c.status for c in by_row["middle femur"]] == ["ok", "ok"]
    assert [c.status for c in by_row["trunk"]] == ["beyond", "ok"]
    assert len(cmp.unmatched_rows) == 8 and cmp.extra_rows == []
    t24 = compare.reference_frame("table_2_4")
    ref = reference.item("table_2_4")["middle_sideways"]
    assert t24.loc["middle_sideways gc_ar EL", "next_state"] == ref["rows"]["gc_ar"][ref["states"].index("EL")]


def test_grouped_and_scalar_reference_items():
    grouped = compare.frame_from_reference({"source": "x", "passive": {"mean": 0.94, "sd": 0.04},
                                            "force_length": {"mean": 0.96, "sd": 0.03}})
    regen = pd.DataFrame({"curve": ["passive", "force length"], "mean": ["0.93", "0.99"], "sd": ["0.05", "0.03"]})
    cmp = compare.compare_table("r2", regen, grouped, compare.Tolerance(0.0, 0.02))
    assert [[c.beyond for c in row] for row in cmp.cells] == [[False, False], [True, False]]
    scalars = compare.frame_from_reference({"source": "x", "angle_noise_pct": 5, "activation_noise_pct": 50})
    one_row = pd.DataFrame({"angle_noise_pct": ["6"], "activation_noise_pct": ["20"]})
    cmp = compare.compare_table("noise", one_row, scalars, compare.Tolerance(0.5, 0.0))
    assert [row[0].status for row in cmp.cells] == ["ok", "beyond"]


def test_significant_pairs_comparison(tmp_path):
    ref = reference.item("spearman_chapter_4")
    rows = [("k1", "k2", 1e-5), ("curv_hyp", "B", 2e-4), ("A", "B", 0.3), ("k3", "Fmax", 1e-4)]
    path = tmp_path / "spearman.tsv"
    pd.DataFrame(rows, columns=["param_a", "param_b", "p"]).to_csv(path, sep="\t", index=False)
    cmp = compare.compare_item("spearman_chapter_4", "pairs", path, "spearman_chapter_4", compare.Tolerance(0, 0))
    assert len(cmp.pairs["matched"]) == len(ref["significant_pairs"]) == 2
    assert cmp.pairs["missing"] == [] and cmp.pairs["extra"] == ["k3–Fmax"]
    assert not cmp.ok


def test_tolerance_from_config_falls_back_to_default():
    cfg = {"tolerances": {"default": {"rel": 0.05}, "table_5_1": {"abs": 3.0, "why": "pp"}}}
    assert compare.tolerance_for("table_5_1", cfg) == compare.Tolerance(0.0, 3.0, "pp")
    assert compare.tolerance_for("table_4_1", cfg).rel == 0.05
    assert "3" in compare.tolerance_for("table_5_1", cfg).text()


def test_unreadable_table_gives_a_clear_error(tmp_path):
    bad = tmp_path / "bad.tsv"
    bad.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ValueError, match="bad.tsv"):
        compare.read_table(bad)


def test_keyed_comparison_of_the_noise_tolerance_table(tmp_path):
    it = registry.BY_KEY["noise_tolerance"]
    ref = reference.item(it.reference)
    rows = [("middle_sideways", "angle", ref["joint_angle_rel"]), ("middle_sideways", "activation", 0.1),
            ("hind_forward", "angle", ref["joint_angle_rel"] * 1.2), ("hind_forward", "friction", 0.3)]
    path = tmp_path / "tol.tsv"
    pd.DataFrame(rows, columns=["condition", "noise", "tolerated_level"]).to_csv(path, sep="\t", index=False)
    cmp = compare.compare_item(it.key, it.compare, path, it.reference, compare.Tolerance(0.5, 0.0), it.keyed)
    assert cmp.rows == ["middle_sideways angle", "middle_sideways activation", "hind_forward angle"]
    assert [row[0].status for row in cmp.cells] == ["ok", "beyond", "ok"]
    assert cmp.extra_rows == ["hind_forward friction"]
    with pytest.raises(ValueError, match="tolerated_level"):
        pd.DataFrame(rows, columns=["condition", "noise", "level"]).to_csv(path, sep="\t", index=False)
        compare.compare_item(it.key, it.compare, path, it.reference, compare.Tolerance(0.5, 0.0), it.keyed)


def test_every_compared_item_says_what_its_agreement_is_worth():
    compared = [it for it in registry.REGISTRY if it.reference]
    assert all(it.evidence in registry.EVIDENCE for it in registry.REGISTRY)
    kinds = {it.key: it.evidence for it in compared}
    assert kinds["table_2_1"] == "read-back"  # the model's body, printed from it
    assert kinds["r2_summary_chapter_3"] == "calibration" and kinds["r2_fig_3_12"] == "calibration"
    assert kinds["table_4_1"] == "input-recovery" and kinds["spearman_chapter_4"] == "input-recovery"
    assert kinds["table_5_1"] == "independent"
    assert set(registry.EVIDENCE_OF) <= {it.key for it in registry.REGISTRY}  # no stale keys
