"""Writing figures: every figure of the project goes to disk through :func:`save_figure`.

A figure is written twice, as a PNG (what the HTML and Snakemake reports show) and as an SVG beside it
(``<name>.svg``, vector, for a paper). Both files are reproducible: the same figure gives byte-identical
files on every run (PNG without the ``Software`` tag; SVG with a fixed ``svg.hashsalt`` for the ids
matplotlib generates, without the ``Date`` and ``Creator`` entries, and with the glyphs drawn as paths
so that the drawing does not depend on the fonts of the viewer's machine).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

PNG_METADATA = {"Software": None}
PRINT_DPI = 300  # print resolution of every thesis figure (issue 13)
SVG_METADATA = {"Date": None, "Creator": None}
SVG_RC = {"svg.hashsalt": "insectmodel", "svg.fonttype": "path"}


def svg_path(png: Path | str) -> Path:
    """The vector twin of a PNG figure path: same folder and stem, suffix ``.svg``."""
    return Path(png).with_suffix(".svg")


def _laid_out(fig) -> bool:
    """Whether savefig has no layout to do: no layout engine, or the placeholder that ``fig.tight_layout()``
    and ``set_layout_engine("none")`` leave behind (its ``execute`` does nothing)."""
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    engine = fig.get_layout_engine()
    return engine is None or isinstance(engine, PlaceHolderLayoutEngine)


def tight_bbox(fig, dpi: float, pad_inches: float | None = None):
    """The box (inches) that ``fig.savefig(..., dpi=dpi, bbox_inches="tight", pad_inches=pad_inches)`` crops a
    PNG to, from the same layout pass matplotlib makes for it (Agg renderer at ``dpi``, drawing disabled)."""
    from matplotlib import cbook  # private helpers, the ones print_figure uses (matplotlib pinned: requirements.lock)

    if not _laid_out(fig):
        raise ValueError("tight_bbox: a figure with a layout engine is laid out by savefig itself")
    canvas = fig.canvas
    with cbook._setattr_cm(fig, dpi=dpi), cbook._setattr_cm(canvas, _device_pixel_ratio=1, _is_saving=True):
        renderer = canvas.get_renderer()
        with renderer._draw_disabled():
            fig.draw(renderer)
        box = fig.get_tightbbox(renderer)
    pad = matplotlib.rcParams["savefig.pad_inches"] if pad_inches in (None, "layout") else pad_inches
    return box.padded(pad)


def save_figure(fig, path: Path | str, dpi: float, close: bool = True, **layout) -> Path:
    """Write ``fig`` as ``path`` (PNG, ``dpi``) and as its SVG twin (:func:`svg_path`); return ``path``.

    ``layout``: matplotlib's ``bbox_inches`` / ``pad_inches``, applied to both files alike.

    Each file is drawn once. Before drawing a file, matplotlib's savefig lays the whole figure out with drawing
    disabled (a pass that costs about as much as the drawing) whenever the figure has a layout engine, including
    the placeholder that ``fig.tight_layout()`` leaves, or ``bbox_inches="tight"`` is asked for: four passes for
    a PNG and its SVG (issue 16). A figure with nothing left to lay out is saved without that pass, and a tight
    box is measured once (:func:`tight_bbox`) for both files. The PNG is the same, byte for byte
    (``tests/test_plotting.py``); the SVG is cropped to the PNG's box instead of one measured with the SVG
    renderer's text extents (they differ by a fraction of a point)."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"save_figure: {path}: the raster file must end in .png (the SVG is written beside it)")
    path.parent.mkdir(parents=True, exist_ok=True)
    engine = fig.get_layout_engine()
    if _laid_out(fig):
        if layout.get("bbox_inches") == "tight":
            layout = dict(layout, bbox_inches=tight_bbox(fig, dpi, layout.get("pad_inches")))
        with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
            fig.set_layout_engine(None)  # (with either rc setting, None would pick an engine)
    try:
        fig.savefig(path, dpi=dpi, metadata=PNG_METADATA, **layout)
        with matplotlib.rc_context(SVG_RC):
            fig.savefig(svg_path(path), format="svg", metadata=SVG_METADATA, **layout)
    finally:
        if fig.get_layout_engine() is None and engine is not None:
            fig.set_layout_engine(engine)
    if close:
        plt.close(fig)
    return path
