"""Issue 13 (figures): the chapter 2-4 figures at print resolution, with units on their axes, no label outside the
canvas, and a failed fit marked instead of a silently missing curve.

Fast: the label checks draw the figures without writing them (the writer is replaced by a recorder); only three
cheap figures are written to check the resolution of the three writers (chapters 2, 3 review, 3-4 fits).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from insectmodel.fitting.synthetic import points_from_parameters
from insectmodel.muscle import HillParameters
from insectmodel.population import figures as FG
from insectmodel.reference import table_4_1

PRINT_DPI = 300
# units the project uses (mm, mN, s, degrees and what derives from them) and the thesis's dimensionless quantities
UNITS = {"mm", "mN", "s", "deg", "degrees", "mm/s", "1/mm", "uN", "N/mm^2", "sqrt(mN)", "a.u.", "%", "F/Fmax"}
UNIT_RE = re.compile(r"\(([^()]*(?:\([^()]*\))?[^()]*)\)\s*$|\[([^\[\]]+)\]\s*$")
DIMENSIONLESS = {"activation", "force / Fmax", "normalised force", "normalised force (F/Fmax)", "A_act", "A", "B",
                 "curv_hyp", "A_act (eq 3.27)", "activation (frequency / 200 Hz)"}


def label_problems(fig, tight: bool = False) -> list[str]:
    """Axis labels without a unit (or a known dimensionless name) and text reaching outside the canvas (not
    checked for a figure written with ``bbox_inches="tight"``: its canvas grows to take every text)."""
    out = []
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    for ax in fig.axes:
        for lab in (ax.get_xlabel(), ax.get_ylabel()):
            if not lab:
                continue
            last = lab.split("\n")[-1].strip()
            m = UNIT_RE.search(last)
            unit = next((g for g in m.groups() if g), "") if m else ""
            unit = unit.split(",")[0].strip()  # "mm/s, shortening > 0"
            if last not in DIMENSIONLESS and unit not in UNITS:
                out.append(f"axis label {lab!r} has no unit")
        for t in (ax.xaxis.label, ax.yaxis.label, ax.title):
            if t.get_text() and not tight:
                e = t.get_window_extent(r)
                if e.x0 < -1 or e.y0 < -1 or e.x1 > W + 1 or e.y1 > H + 1:
                    out.append(f"{t.get_text()!r} reaches outside the canvas")
    return out


@pytest.fixture
def recorded(monkeypatch):
    """Replace the chapter 3-4 writer: figures are kept for inspection (closed afterwards), nothing is written."""
    import matplotlib.pyplot as plt

    seen = []

    def fake(fig, path, dpi, close=True, **layout):
        seen.append((fig, dpi, layout))
        return path

    monkeypatch.setattr(FG, "save_figure", fake)
    yield seen
    for fig, _, _ in seen:
        plt.close(fig)


@pytest.fixture(scope="module")
def example():
    p = HillParameters.from_table_4_1("A")
    return p, points_from_parameters(p)


def test_chapter_3_and_4_figures_carry_units_and_mark_failed_fits(recorded, tmp_path, example):
    p, pts = example
    seen = recorded
    d = p.to_dict()
    levels = sorted(pts[pts["curve"] == "force_length"]["activation"].dropna().unique())
    inter = pd.DataFrame([{"quantity": "freq_act", "activation": a, "value": float(p.curves().length.frequency(a))}
                          for a in levels] + [{"quantity": "k3_linear", "activation": math.nan, "value": d["k3"]}])
    FG.chapter_3_figures("A", pts, d, inter, tmp_path)
    m = table_4_1().copy()
    m.loc["C", "vmax_inf"] = math.nan  # one muscle's force-velocity fit failed
    FG.chapter_4_figures(m, {"A": pts}, pd.DataFrame(columns=["parameter_a", "parameter_b", "rho", "p"]), "A",
                         tmp_path)
    assert len(seen) == 9 + 11
    problems = [f"figure {i}: {msg}" for i, (fig, _, lay) in enumerate(seen)
                for msg in label_problems(fig, lay.get("bbox_inches") == "tight")]
    assert not problems, problems
    assert all(dpi >= PRINT_DPI for _, dpi, _ in seen)
    # Fig 3.6 on the thesis's axes, with the R^2 of the line (caption: R^2 = 0.96)
    ax36 = seen[1][0].axes[0]
    assert (ax36.get_xlabel(), ax36.get_ylabel()) == ("L2 - L1 (mm)", "sqrt(F2) - sqrt(F1) (sqrt(mN))")
    assert any("R^2 = " in t.get_text() for t in ax36.get_legend().get_texts())
    # Fig 3.12 lettered a, b and d as the caption and text letter it, the activation in the upper right corner
    titles = [ax.get_title(loc="left") for ax in seen[5][0].axes]
    assert [t[:2] for t in titles] == ["a)", "b)", "d)"]
    assert {"0.2", "0.4", "1"} <= {t.get_text() for ax in seen[5][0].axes for t in ax.texts}
    # Figs 4.5 and 4.6: the muscle whose fit failed keeps its key entry, marked
    for k in (4, 5):  # fig_4_5, fig_4_6 in chapter_4_figures' order
        texts = [t.get_text() for t in seen[9 + k][0].legends[0].get_texts()]
        assert "C: fit failed, no curve" in texts and "A" in texts
    # Fig 4.4 panels a1-c2 with the activation noted in each panel
    assert sorted(ax.get_title(loc="left") for ax in seen[9 + 3][0].axes) == [
        "a1)", "a2)", "b1)", "b2)", "c1)", "c2)"]


def _dpi(path) -> float:
    return float(Image.open(path).info["dpi"][0])


def test_each_figure_writer_of_chapters_2_to_4_saves_at_print_resolution(tmp_path):
    from insectmodel import rawdata
    from insectmodel.stepping import figures as SF
    from insectmodel.virtual_lab import review

    # chapters 3-4 (fits)
    out = FG.fig_4_10(table_4_1(), tmp_path / "fig_4_10.png")
    assert _dpi(out) >= PRINT_DPI - 0.5 and Image.open(out).size[0] >= 5 * PRINT_DPI
    # chapter 2: a short synthetic run through the Figs 2.2-2.5 figure and its writer
    t = np.linspace(0, 1, 200)
    run = pd.DataFrame({"time_s": t, "ground_contact": (np.sin(6 * t) > 0).astype(int)})
    for col in [f"act_{mu}" for mu in SF.FIG_MUSCLES] + ["alpha_deg", "beta_deg", "gamma_deg", "tarsus_x_mm",
                                                         "tarsus_y_mm", "tarsus_z_mm"]:
        run[col] = np.cos(6 * t)
    fig = SF.kinematics_figure(run, "middle_forward", 0.0, 1.0)
    assert fig._suptitle.get_text().startswith("Fig 2.3")
    assert not label_problems(fig)
    SF.save_png(fig, tmp_path / "fig_2_3.png")
    assert _dpi(tmp_path / "fig_2_3.png") >= PRINT_DPI - 0.5
    assert Image.open(tmp_path / "fig_2_3.png").size[1] >= 10 * PRINT_DPI  # 11 in tall
    # chapter 3 recordings (Figs 3.1, 3.2, 3.8, 3.10, 3.13): the review writer, on the committed animal H
    animal = rawdata.read_animal("raw_data/H")
    review.fig_passive(animal, tmp_path / "fig_3_1.png")
    assert _dpi(tmp_path / "fig_3_1.png") >= PRINT_DPI - 0.5
    assert Image.open(tmp_path / "fig_3_1.png").size[0] >= 7 * PRINT_DPI


def test_fig_4_3_is_byte_identical_whatever_the_string_hash_seed(tmp_path):
    """The figure files are byte-reproducible: Fig 4.3 named its two extreme curves by iterating a set of animal
    names, whose order follows the process's string-hash seed, and the two labels swapped places in the SVG."""
    import os
    import subprocess
    import sys

    code = ("import sys; from insectmodel.population import figures as FG; from insectmodel.reference import table_4_1; "
            "FG.fig_4_3(table_4_1(), sys.argv[1])")
    svgs = set()
    for seed in ("0", "7", "1"):  # 0 and 7 put the two labels in opposite orders before the fix (CPython 3.11)
        out = tmp_path / seed / "fig_4_3.png"
        out.parent.mkdir()
        subprocess.run([sys.executable, "-c", code, str(out)], check=True, env={**os.environ, "PYTHONHASHSEED": seed})
        svgs.add(out.with_suffix(".svg").read_bytes())
    assert len(svgs) == 1
