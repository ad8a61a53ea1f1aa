"""Raw-trace overview plots of one animal for its report page: one figure per protocol kind.

Each figure shows force (mN), length (mm, relative to rest length) and the stimulation channel of every
trial of that protocol in session order.  A trial that cannot be read is listed in ``unreadable.tsv``
instead of stopping the page: the validation stage says why the animal or trial was rejected.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from insectmodel import rawdata  # noqa: E402
from insectmodel.plotting import save_figure  # noqa: E402

MAX_POINTS = 4000  # per trace in a plot (stride decimation keeps the figure light)


def _decimate(x: np.ndarray, n_max: int = MAX_POINTS) -> np.ndarray:
    step = max(1, int(np.ceil(len(x) / n_max)))
    return x[::step]


def _label(row: pd.Series) -> str:
    parts = [str(row["trial_id"])]
    if not pd.isna(row.get("stim_frequency_hz")):
        parts.append(f"{row['stim_frequency_hz']:g} Hz")
    if not pd.isna(row.get("length_offset_mm")) and row["protocol"] == "force_length":
        parts.append(f"{row['length_offset_mm']:+g} mm")
    if not pd.isna(row.get("counter_force_rel")):
        parts.append(f"×{row['counter_force_rel']:g}")
    if str(row.get("stim_pattern", "")).strip():
        parts.append(str(row["stim_pattern"]))
    return ", ".join(parts)


def plot_animal_traces(folder: Path | str, out_dir: Path | str) -> list[Path]:
    """Write ``<protocol>.png`` per protocol present, plus ``unreadable.tsv``; return the figure paths."""
    folder, out_dir = Path(folder), Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    problems: list[dict[str, str]] = []
    figures: list[Path] = []
    try:
        animal = rawdata.read_animal(folder)
    except rawdata.RawDataError as exc:
        problems.append({"trial_id": "", "file": exc.path, "problem": str(exc)})
        animal = None
    if animal is not None:
        for protocol in rawdata.PROTOCOLS:
            rows = animal.trials_of(protocol)
            if rows.empty:
                continue
            fig, axes = plt.subplots(3, 1, figsize=(8, 5.5), sharex=True,
                                     gridspec_kw={"height_ratios": [1.4, 1.0, 0.45]})
            n_plotted = 0
            for _, row in rows.iterrows():
                try:
                    tr = animal.trace(row["trial_id"])
                except (rawdata.RawDataError, ValueError, OSError) as exc:
                    problems.append({"trial_id": str(row["trial_id"]), "file": str(row["file"]),
                                     "problem": str(exc)})
                    continue
                t = _decimate(tr.time_s)
                line, = axes[0].plot(t, _decimate(tr.force_mN), lw=0.7, label=_label(row))
                axes[1].plot(t, _decimate(tr.length_mm), lw=0.7, color=line.get_color())
                axes[2].plot(t, _decimate(tr.stim_V), lw=0.5, color=line.get_color())
                n_plotted += 1
            if n_plotted == 0:
                plt.close(fig)
                continue
            axes[0].set_ylabel("force (mN)")
            axes[1].set_ylabel("length (mm)")
            axes[2].set_ylabel("stim (V)")
            axes[2].set_xlabel("time (s)")
            ncol = 2 if n_plotted > 6 else 1
            axes[0].legend(fontsize=6, ncol=ncol, frameon=False, loc="upper right")
            fig.suptitle(f"Animal {animal.animal_id}: {protocol.replace('_', ' ')} ({n_plotted} trial(s))",
                         fontsize=10)
            fig.tight_layout()
            path = out_dir / f"{protocol}.png"
            save_figure(fig, path, dpi=90)  # PNG + SVG twin
            figures.append(path)
    pd.DataFrame(problems, columns=["trial_id", "file", "problem"]).to_csv(
        out_dir / "unreadable.tsv", sep="\t", index=False, lineterminator="\n")
    return figures
