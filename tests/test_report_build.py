"""Report pages from a fixture result tree: registry items, comparison highlights, animal pages."""

from html.parser import HTMLParser

import pytest

from insectmodel.rawdata import PROTOCOLS
from insectmodel.report import build, registry
from report_fixtures import build_reports, make_tree


class Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.items, self.missing, self.imgs, self.beyond, self.ids = {}, [], [], 0, set()
        self.text = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "data-item" in a:
            self.items[a["data-item"]] = a["data-status"]
        if "data-missing" in a:
            self.missing.append(a["data-missing"])
        if tag == "img":
            self.imgs.append(a["src"])
        if tag == "td" and "beyond" in (a.get("class") or "").split():
            self.beyond += 1
        if "id" in a:
            self.ids.add(a["id"])

    def handle_data(self, data):
        self.text.append(data)


def parse(path):
    c = Collect()
    c.feed(path.read_text(encoding="utf-8"))
    c.text = " ".join(c.text)
    return c


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    paths = make_tree(tmp_path_factory.mktemp("report"))
    build_reports(paths)
    return paths


def test_index_lists_every_registry_item_present_or_missing_with_reason(built):
    page = parse(built["reports"] / "index.html")
    assert set(page.items) == {it.key for it in registry.REGISTRY}
    present = {k for k, v in page.items.items() if v == "present"}
    # produced by the fixture: Table 4.1, Fig 4.1 (+variant); nothing else
    assert present == {"table_4_1", "fig_4_1"}
    assert sorted(page.missing) == sorted(set(page.items) - present)
    assert "no rule of the workflow writes results/figures/fig_3_9.png" in page.text
    assert "literature" in page.text  # Table 2.2's stated reason


def test_index_highlights_the_one_table_4_1_cell_beyond_tolerance(built):
    page = parse(built["reports"] / "index.html")
    assert page.beyond == 1
    assert "110 value(s) compared" in page.text
    assert "test bound" in page.text  # the stated tolerance


def test_headline_gives_the_independent_agreement_count(built):
    text = " ".join(parse(built["reports"] / "index.html").text.split())
    # the fixture compares only Table 4.1, an input recovery: no independent agreement at all
    assert "Independent agreement: 0 of 0 compared value(s)" in text
    assert "input-recovery: 109 of 110 value(s) within tolerance in 1 table(s)" in text
    assert "Agreement is input recovery" in text


def test_figures_and_variants_are_copied_next_to_the_index(built):
    page = parse(built["reports"] / "index.html")
    assert "assets/fig_4_1.png" in page.imgs and "assets/fig_4_1_b.png" in page.imgs
    assert "assets/recovery_overview.png" in page.imgs  # unclaimed output under "Further outputs"
    for src in page.imgs:
        assert (built["reports"] / src).is_file(), src


def test_provenance_and_software_versions(built):
    page = parse(built["reports"] / "index.html")
    assert "synthetic" in page.text and "tests" in page.text  # source kind, generator
    for name in ("numpy", "snakemake", "matplotlib", "mujoco"):
        assert name in page.text


def test_animal_page_shows_validation_rejected_trials_traces_and_fits(built):
    page = parse(built["reports"] / "animals" / "A.html")
    assert "T03" in page.text and "time not increasing" in page.text
    raw = [s for s in page.imgs if "/raw/" in s]
    assert len(raw) == 7  # one figure per protocol kind of the fixture animal, in protocol order
    assert [s.rsplit("/", 1)[1] for s in raw] == [f"{p}.png" for p in PROTOCOLS]
    assert any("passive_fit.png" in s for s in page.imgs)
    assert "parameters.tsv" in page.text and "ci_low" in page.text
    for src in page.imgs:
        assert (built["reports"] / "animals" / src).is_file(), src
    b = parse(built["reports"] / "animals" / "B.html")
    assert "failed" in b.text and "Nothing found in results/fits/B" in b.text


def test_same_inputs_give_a_byte_identical_index(built, tmp_path):
    first = (built["reports"] / "index.html").read_bytes()
    out = build.build_index(built["results"], built["raw"], tmp_path / "index.html", animals=["A", "B"],
                            produced={"table_4_1", "fig_4_1"},
                            report_config={"tolerances": {"default": {"rel": 0.05},
                                                          "table_4_1": {"rel": 0.15, "why": "test bound"}}})
    assert out.read_bytes() == first


def test_bad_table_is_reported_on_the_page_not_a_crash(tmp_path):
    paths = make_tree(tmp_path, animals=("A",))
    (paths["results"] / "tables" / "table_5_1.tsv").write_bytes(b"\xff\xfe broken")
    sim = paths["results"] / "simulation" / "A"
    sim.mkdir(parents=True)
    (sim / "traces.tsv").write_text("time_s\tforce_mN\n" + "0.0001\t12.5\n" * 40_000)
    build_reports(paths, animals=("A",), produced={"table_4_1", "fig_4_1", "table_5_1"})
    page = parse(paths["reports"] / "index.html")
    assert "table_5_1.tsv: cannot be read" in page.text
    animal = parse(paths["reports"] / "animals" / "A.html")
    assert "not shown: results/simulation/A/traces.tsv" in animal.text


def test_animal_without_metadata_gets_a_page_naming_the_problem(tmp_path):
    paths = make_tree(tmp_path, animals=("A", "Z"))
    (paths["raw"] / "Z" / "metadata.yaml").unlink()
    build_reports(paths, animals=("A", "Z"))
    z = parse(paths["reports"] / "animals" / "Z.html")
    assert "metadata.yaml: metadata file is missing" in z.text
    index = parse(paths["reports"] / "index.html")
    assert "metadata file is missing" in index.text
