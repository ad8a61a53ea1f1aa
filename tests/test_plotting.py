"""save_figure draws each file once (issue 16): the PNG is what matplotlib's own savefig writes, byte for byte,
with and without ``bbox_inches="tight"`` and after ``fig.tight_layout()``; a tight SVG twin is cropped to the
PNG's box."""

from __future__ import annotations

import re

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from insectmodel.plotting import PNG_METADATA, save_figure, tight_bbox  # noqa: E402


def _figure(kind: str):
    rng = np.random.default_rng(3)
    if kind == "panels":  # tick labels, a legend, a suptitle reaching past the axes, a text outside them
        fig, axes = plt.subplots(2, 2, figsize=(7, 5))
        for i, ax in enumerate(axes.flat):
            ax.plot(np.linspace(0, 1, 300), rng.normal(size=300).cumsum(), label=f"animal {i}")
            ax.set_xlabel("time (s)")
            ax.set_ylabel("force (mN)")
            ax.legend(fontsize=7)
        axes[0, 1].set_yscale("log")
        axes[0, 1].plot([0.1, 1], [1, 1e3])
        fig.suptitle("a long suptitle that sticks out over the panels on both sides of the figure", fontsize=14)
        fig.text(1.02, 0.5, "outside", rotation=90)
        fig.tight_layout()
    elif kind == "inset_colorbar":  # an axes locator (inset) and a colorbar
        fig, ax = plt.subplots(figsize=(5, 4))
        im = ax.imshow(rng.random((20, 30)), aspect="auto")
        fig.colorbar(im, ax=ax, label="fraction")
        inset = ax.inset_axes([0.6, 0.6, 0.35, 0.35])
        inset.plot([0, 1], [1, 0])
        ax.annotate("note", xy=(5, 5), xytext=(-12, 25), arrowprops={"arrowstyle": "->"})
    elif kind == "constrained":  # a real layout engine: savefig's own layout pass is kept
        fig, axes = plt.subplots(1, 2, figsize=(6, 3), layout="constrained")
        for ax in axes:
            ax.plot([0, 1], [0, 1])
            ax.set_ylabel("length (mm)")
    else:
        raise ValueError(kind)
    return fig


@pytest.mark.parametrize("kind", ["panels", "inset_colorbar", "constrained"])
def test_png_without_a_box_is_matplotlibs_own(tmp_path, kind):
    reference = _figure(kind)
    reference.savefig(tmp_path / "reference.png", dpi=150, metadata=PNG_METADATA)
    plt.close(reference)
    fig = _figure(kind)
    engine = type(fig.get_layout_engine())
    save_figure(fig, tmp_path / "ours.png", dpi=150, close=False)
    assert (tmp_path / "ours.png").read_bytes() == (tmp_path / "reference.png").read_bytes()
    assert (tmp_path / "ours.svg").stat().st_size > 1000
    assert type(fig.get_layout_engine()) is engine  # the figure's own engine is back after saving
    plt.close(fig)


@pytest.mark.parametrize("kind", ["panels", "inset_colorbar"])
@pytest.mark.parametrize("dpi,pad", [(300, 0.04), (90, None)])
def test_tight_png_is_matplotlibs_own_and_the_svg_has_its_box(tmp_path, kind, dpi, pad):
    layout = {"bbox_inches": "tight"} | ({} if pad is None else {"pad_inches": pad})
    reference = _figure(kind)
    reference.savefig(tmp_path / "reference.png", dpi=dpi, metadata=PNG_METADATA, **layout)
    box = tight_bbox(reference, dpi, pad)  # after the reference save: the figure is laid out the same again
    plt.close(reference)

    fig = _figure(kind)
    save_figure(fig, tmp_path / "ours.png", dpi=dpi, **layout)
    assert (tmp_path / "ours.png").read_bytes() == (tmp_path / "reference.png").read_bytes()

    svg = (tmp_path / "ours.svg").read_text()
    width, height = (float(re.search(rf'{a}="([0-9.]+)pt"', svg).group(1)) for a in ("width", "height"))
    assert width == pytest.approx(box.width * 72, abs=0.01) and height == pytest.approx(box.height * 72, abs=0.01)
    full = _figure(kind)  # the box is a real crop or extension, not the canvas by accident
    canvas = (0.0, 0.0, full.get_figwidth(), full.get_figheight())
    assert max(abs(a - b) for a, b in zip(box.bounds, canvas)) > 0.02, (box.bounds, canvas)
    plt.close(full)


def test_tight_bbox_refuses_a_figure_with_a_layout_engine():
    fig = plt.figure(layout="constrained")
    with pytest.raises(ValueError, match="layout engine"):
        tight_bbox(fig, 100)
    plt.close(fig)


@pytest.mark.parametrize("layout,draws", [({}, 2), ({"bbox_inches": "tight", "pad_inches": 0.04}, 3)])
def test_each_file_is_drawn_once_and_a_tight_box_measured_once(tmp_path, monkeypatch, layout, draws):
    """matplotlib's savefig would lay the figure out before each file (4 passes): 2 drawings, plus 1 layout pass
    for a tight box."""
    fig = _figure("panels")  # fig.tight_layout() left its placeholder engine
    calls = []
    original = type(fig).draw
    monkeypatch.setattr(type(fig), "draw", lambda self, renderer: (calls.append(type(renderer).__name__),
                                                                   original(self, renderer))[1])
    save_figure(fig, tmp_path / "f.png", dpi=100, **layout)
    assert len(calls) == draws, calls
    assert calls.count("MixedModeRenderer") == 1  # the SVG backend's renderer
