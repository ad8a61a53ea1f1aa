"""Review plots of one animal's raw traces, in the style of the thesis's Figs 3.1, 3.2, 3.8, 3.10, 3.13.

These read only the animal folder (like any analysis would) and draw the raw channels; the marks
(read-out times, release, slope windows) come from the trial sheet.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from insectmodel import rawdata  # noqa: E402
from insectmodel.plotting import PRINT_DPI, save_figure  # noqa: E402



# print resolution (issue 13: Figs 3.1, 3.2, 3.8, 3.10 and 3.13 were 825 x 572 px at 110 dpi)
FIGURE_DPI = PRINT_DPI


def _save(fig, path: Path) -> None:
    save_figure(fig, path, dpi=FIGURE_DPI)  # PNG + SVG twin


def _two_panel(title: str):
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7.5, 5.2), gridspec_kw={"height_ratios": [1, 2]})
    fig.suptitle(title, fontsize=10)
    a1.set_ylabel("length (mm)")
    a2.set_ylabel("force (mN)")
    a2.set_xlabel("time (s)")
    return fig, a1, a2


def fig_passive(animal: rawdata.Animal, path: Path) -> None:
    """Fig 3.1 style: length ramps and passive force with dynamic peaks, read-outs marked."""
    row = animal.trials_of("passive_stretch").iloc[0]
    tr = animal.trace(row["trial_id"])
    fig, a1, a2 = _two_panel(f"animal {animal.animal_id}, {row['trial_id']}: passive stretch (cf. Fig 3.1)")
    a1.plot(tr.time_s, tr.length_mm, lw=0.8, color="k")
    a2.plot(tr.time_s, tr.force_mN, lw=0.5, color="k")
    notes = str(row["notes"])
    if "read-outs at" in notes:
        reads = [float(x.strip().rstrip(" s")) for x in notes.split("read-outs at")[1].split(",")]
        for r in reads:
            i = int(np.searchsorted(tr.time_s, r))
            if i < tr.n:
                a2.plot(tr.time_s[i], tr.force_mN[i], "*", color="tab:red", ms=9)
    a2.set_ylim(min(0.0, float(np.percentile(tr.force_mN, 0.5))) - 0.2, float(tr.force_mN.max()) * 1.1)
    _save(fig, path)


def fig_quick_release(animal: rawdata.Animal, path: Path, frequency: float = 80.0, rel: float = 0.25,
                      slope_window_s: float = 0.025, title_fig: str = "Fig 3.2") -> None:
    """Figs 3.2 / 3.13 style: quick release with an inset around the release."""
    qr = animal.trials_of("quick_release")
    sel = qr[(qr["stim_frequency_hz"] == frequency) & (np.isclose(qr["counter_force_rel"], rel))]
    row = (sel if not sel.empty else qr).iloc[0]
    tr = animal.trace(row["trial_id"])
    t_rel = float(row["release_time_s"])
    fig, a1, a2 = _two_panel(f"animal {animal.animal_id}, {row['trial_id']}: quick release, "
                             f"{row['stim_frequency_hz']:g} Hz, counter-force {row['counter_force_rel']:g} x F_iso "
                             f"(cf. {title_fig})")
    a1.plot(tr.time_s, tr.length_mm, lw=0.8, color="k")
    a2.plot(tr.time_s, tr.force_mN, lw=0.6, color="k")
    for a in (a1, a2):
        a.axvline(t_rel, color="tab:red", lw=0.6, ls="--")
    ins = a1.inset_axes([0.05, 0.12, 0.42, 0.8])
    w = (tr.time_s >= t_rel - 0.005) & (tr.time_s <= t_rel + 0.06)
    ins.plot((tr.time_s[w] - t_rel) * 1e3, tr.length_mm[w], lw=0.8, color="k")
    ins.axvspan(5.0, 5.0 + slope_window_s * 1e3, color="tab:blue", alpha=0.15)
    ins.set_xlabel("ms after release", fontsize=7)
    ins.tick_params(labelsize=6)
    _save(fig, path)


def fig_isometric(animal: rawdata.Animal, path: Path, protocol: str = "isometric_train",
                  frequencies=(40.0, 80.0), offsets=(0.0,), title_fig: str = "Fig 3.8") -> None:
    """Figs 3.8 / 3.10 style: isometric trains (several frequencies or lengths) overlaid; peaks starred."""
    rows = animal.trials_of(protocol)
    rows = rows[rows["stim_frequency_hz"].isin(frequencies)]
    if protocol == "force_length":
        rows = rows[np.isin(np.round(rows["length_offset_mm"].to_numpy(float), 6), np.round(offsets, 6))]
    fig, a1, a2 = _two_panel(f"animal {animal.animal_id}: {protocol.replace('_', ' ')} "
                             f"({', '.join(f'{f:g} Hz' for f in frequencies)}) (cf. {title_fig})")
    for _, row in rows.iterrows():
        tr = animal.trace(row["trial_id"])
        lab = f"{row['trial_id']} {row['stim_frequency_hz']:g} Hz, {row['length_offset_mm']:+g} mm"
        a1.plot(tr.time_s, tr.length_mm, lw=0.8)
        a2.plot(tr.time_s, tr.force_mN, lw=0.6, label=lab)
        i = int(np.argmax(tr.force_mN))
        a2.plot(tr.time_s[i], tr.force_mN[i], "*", color="tab:red", ms=8)
        if protocol == "force_length":
            on = float(row["stim_onset_s"])
            pre = tr.force_mN[(tr.time_s >= on - 0.05) & (tr.time_s < on)].mean()
            a2.axhline(pre, lw=0.5, ls="--", color="0.5")
    lo, hi = a1.get_ylim()
    mid = 0.5 * (lo + hi)
    a1.set_ylim(min(lo, mid - 0.05), max(hi, mid + 0.05))  # a held length looks held, not like noise
    a2.legend(fontsize=7, loc="upper right")
    _save(fig, path)


def fig_protocol(animal: rawdata.Animal, protocol: str, path: Path) -> None:
    """All trials of one protocol: length and force of each trial overlaid (review plot)."""
    rows = animal.trials_of(protocol)
    fig, a1, a2 = _two_panel(f"animal {animal.animal_id}: {protocol} ({len(rows)} trials)")
    for _, row in rows.iterrows():
        tr = animal.trace(row["trial_id"])
        step = max(1, tr.n // 20000)
        parts = [row["trial_id"]]
        for c in ("stim_frequency_hz", "length_offset_mm", "counter_force_rel"):
            v = row[c]
            if isinstance(v, float) and not np.isnan(v):
                parts.append(f"{c.split('_')[1] if c != 'counter_force_rel' else 'rel'}={v:g}")
        if isinstance(row["stim_pattern"], str) and row["stim_pattern"]:
            parts.append(row["stim_pattern"])
        a1.plot(tr.time_s[::step], tr.length_mm[::step], lw=0.7)
        a2.plot(tr.time_s[::step], tr.force_mN[::step], lw=0.6, label=" ".join(parts))
    if len(rows) <= 12:
        a2.legend(fontsize=6, loc="upper right")
    _save(fig, path)


def review_animal(folder: Path, figures_dir: Path, review_dir: Path) -> list[Path]:
    """Write fig_3_1/3_2/3_8/3_10/3_13.png and one review plot per protocol; returns the paths."""
    animal = rawdata.read_animal(folder)
    figures_dir, review_dir = Path(figures_dir), Path(review_dir)
    out = {
        "fig_3_1": figures_dir / "fig_3_1.png",
        "fig_3_2": figures_dir / "fig_3_2.png",
        "fig_3_8": figures_dir / "fig_3_8.png",
        "fig_3_10": figures_dir / "fig_3_10.png",
        "fig_3_13": figures_dir / "fig_3_13.png",
    }
    fig_passive(animal, out["fig_3_1"])
    fig_quick_release(animal, out["fig_3_2"], 80.0, 0.25, title_fig="Fig 3.2")
    fig_isometric(animal, out["fig_3_8"], "isometric_train", (40.0, 80.0), title_fig="Fig 3.8")
    fig_isometric(animal, out["fig_3_10"], "force_length", (80.0,), offsets=(-0.1, 0.15), title_fig="Fig 3.10")
    fig_quick_release(animal, out["fig_3_13"], 60.0, 0.5, title_fig="Fig 3.13")
    paths = list(out.values())
    for protocol in rawdata.PROTOCOLS:
        p = review_dir / f"{protocol}.png"
        if animal.trials_of(protocol).empty:
            fig, ax = plt.subplots(figsize=(4, 1.5))
            ax.text(0.5, 0.5, f"animal {animal.animal_id}: no {protocol} trials", ha="center", va="center")
            ax.axis("off")
            _save(fig, p)
        else:
            fig_protocol(animal, protocol, p)
        paths.append(p)
    return paths
