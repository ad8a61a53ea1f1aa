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


def save_figure(fig, path: Path | str, dpi: float, close: bool = True, **layout) -> Path:
    """Write ``fig`` as ``path`` (PNG, ``dpi``) and as its SVG twin (:func:`svg_path`); return ``path``.

    ``layout``: matplotlib's ``bbox_inches`` / ``pad_inches``, applied to both files alike."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"save_figure: {path}: the raster file must end in .png (the SVG is written beside it)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, metadata=PNG_METADATA, **layout)
    with matplotlib.rc_context(SVG_RC):
        fig.savefig(svg_path(path), format="svg", metadata=SVG_METADATA, **layout)
    if close:
        plt.close(fig)
    return path
