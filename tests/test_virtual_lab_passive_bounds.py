"""What the thesis's passive numbers allow (issue 13): the simulation-free study of
insectmodel.virtual_lab.passive_calibration (read-out errors at the four read-outs, systematic departures from
eq 3.1, the Table 4.1 pivot). Small draws: seconds."""

from __future__ import annotations

import numpy as np
import pytest

from insectmodel.reference import item, table_4_1
from insectmodel.virtual_lab import passive_calibration as pc


def _thesis_fold():
    t41 = item("table_4_1")
    return t41["fold_variation"][list(t41["columns"]).index("k1")]


def test_readout_lengths_are_the_protocols_four():
    L = pc.readout_lengths_mm()
    assert L.shape == (4,) and np.all(np.diff(L) > 0)
    assert L[-1] - L[0] == pytest.approx(0.35)


def test_no_error_gives_table_4_1_back_and_errors_lower_r2():
    df = pc.readout_error_study({"rel": [0.0, 0.25]}, draws=8, seed=1, half_spread=True)
    half = df[(df.sd == 0.0) & (df.population == "half_spread")].iloc[0]
    assert half.k1_fold == pytest.approx(np.sqrt(_thesis_fold()), rel=0.01)  # half of ln(fold)
    zero = df[(df.sd == 0.0) & (df.population == "table_4_1")].iloc[0]
    assert zero.r2_mean == pytest.approx(1.0, abs=1e-9)
    assert zero.k1_fold == pytest.approx(_thesis_fold(), rel=0.01)  # Table 4.1's own 12.9-fold
    ident = df[(df.sd == 0.0) & (df.population == "identical")].iloc[0]
    assert ident.k1_fold == pytest.approx(1.0, abs=1e-6)
    noisy = df[df.sd == 0.25]
    assert (noisy.r2_mean < 0.99).all()
    # an error that lowers the force-space R^2 to ~0.95 spreads k1 far beyond 2 x the thesis's fold, even for
    # ten identical muscles (the finding of docs/virtual-lab.md "Passive R^2: what the printed numbers allow")
    assert (noisy.k1_fold > 4 * _thesis_fold()).all()


def test_systematic_departures_keep_the_force_space_r2_high():
    df = pc.systematic_study().set_index("candidate")
    assert df.loc["pure eq 3.1", "r2_mean"] == pytest.approx(1.0)
    assert df.loc["pure eq 3.1", "k1_fold"] == pytest.approx(_thesis_fold(), rel=0.01)
    assert len(df) >= 10 and (df.r2_mean > 0.97).all()


def test_table_4_1_pivot_is_near_the_mean_readout_length():
    p = pc.table_4_1_pivot()
    t = table_4_1()
    slope = np.polyfit(t["k2"], np.log(t["k1"]), 1)[0]
    assert p["pivot_table_4_1_mm"] == pytest.approx(-slope)
    assert p["pivot_log_linear_fit_mm"] == pytest.approx(pc.readout_lengths_mm().mean())
    assert p["pivot_log_linear_fit_mm"] < p["pivot_force_fit_mm"]
