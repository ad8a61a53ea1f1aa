"""Figure of the population study (issue 17): detection power of the chapter-4 Spearman test against the
number of animals N, the family-wise false-positive rate, and how often the four chapter-5 configurations keep
the thesis's NRMSD order."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from insectmodel.plotting import save_figure  # noqa: E402

FIGURE_DPI = 150
ORDER_LABELS = {"keeps_order": "exact thesis order", "keeps_first_two": "best two as in the thesis",
                "best_is_thesis_best": "muscle specific best"}


def _errorbars(ax, d: pd.DataFrame, label: str, **kw):
    x = d["N"].to_numpy(float)
    y = d["probability"].to_numpy(float)
    err = np.vstack([y - d["ci_low"].to_numpy(float), d["ci_high"].to_numpy(float) - y])
    ax.errorbar(x, y, yerr=err, marker="o", capsize=3, label=label, **kw)


def power_figure(power: pd.DataFrame, order_summary: pd.DataFrame, path: Path | str, note: str = "",
                 nominal_familywise: float = 0.05) -> Path:
    """Left: P(Spearman finds the pair) per true pair and P(any null pair found) against N (95 % exact
    binomial intervals over the replicates); right: P(the configurations keep the thesis's NRMSD order)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2))
    true = power[(power["quantity"] == "detect_pair") & (power["pair_class"] == "true")]
    for pair, d in true.groupby("pair", sort=True):
        rho = float(d["generating_rho"].iloc[0])
        _errorbars(ax1, d.sort_values("N"), f"{pair} (true rho {rho:+.2f})")
    false = power[power["quantity"] == "any_false_pair"]
    if len(false):
        _errorbars(ax1, false.sort_values("N"), "any null pair (false positive)", color="k", linestyle="--")
    ax1.axhline(nominal_familywise, color="grey", lw=0.8, ls=":")
    ax1.text(ax1.get_xlim()[0], nominal_familywise, f" nominal {nominal_familywise:g}", va="bottom", fontsize=7,
             color="grey")
    ax1.set_xlabel("animals N")
    ax1.set_ylabel("probability over replicates")
    ax1.set_ylim(-0.03, 1.03)
    ax1.set_title("Spearman at the thesis's alpha (section 4.2.2)", fontsize=9)
    ax1.legend(fontsize=7, loc="center right")
    for q, d in order_summary.groupby("quantity", sort=False):
        _errorbars(ax2, d.sort_values("N"), ORDER_LABELS.get(q, q))
    ax2.set_xlabel("animals N")
    ax2.set_ylim(-0.03, 1.03)
    ax2.set_title("chapter-5 configurations: thesis NRMSD order kept", fontsize=9)
    ax2.legend(fontsize=7, loc="lower right")
    n_rep = int(power["n_replicates"].max()) if len(power) else 0
    fig.suptitle(f"Population study: {n_rep} replicate(s) per N" + (f" - {note}" if note else ""), fontsize=9)
    for ax in (ax1, ax2):
        ns = sorted(power["N"].unique())
        ax.set_xticks(ns)
    fig.tight_layout()
    return save_figure(fig, path, dpi=FIGURE_DPI)
