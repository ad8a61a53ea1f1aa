"""Report: the schematic figures and raw-trace plots."""

import numpy as np
import pandas as pd
import pytest

from insectmodel.report import schematics, traces


def test_every_schematic_is_drawn_as_a_png(tmp_path):
    paths = schematics.draw_all(tmp_path)
    assert sorted(p.name for p in paths) == sorted(f"{k}.png" for k in schematics.SCHEMATICS)
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 15_000, p.name
        from PIL import Image
        assert round(Image.open(p).info["dpi"][0]) >= 300, p.name  # print resolution (issue 13)


def test_schematic_files_are_byte_identical_on_redraw(tmp_path):
    a = schematics.fig_3_3(tmp_path / "a.png").read_bytes()
    b = schematics.fig_3_3(tmp_path / "b.png").read_bytes()
    assert a == b


def test_unknown_schematic_is_a_clear_error(tmp_path):
    with pytest.raises(KeyError, match="fig_9_9"):
        schematics.draw_all(tmp_path, ["fig_9_9"])


def test_activation_filter_decays_with_the_time_constant_of_eq_5_4():
    filt, scaling = 0.95, 4.0
    x = np.zeros(400)
    x[0] = 1.0
    act = schematics.activation_filter(x, filt, scaling)
    assert act[0] == pytest.approx((1 - filt) * scaling)  # eq 5.1 with a = 1 - filter
    d = -1.0 / np.log(filt)  # eq 5.4: samples to decay by 1/e
    n = int(round(d * 10))
    assert act[n] / act[0] == pytest.approx(np.exp(-n / d), rel=1e-9)


def test_fig_5_1_matches_the_text_of_section_5_2_1_4():
    cfg = schematics.CONFIGURATIONS
    for name in cfg:
        assert cfg[name]["MM"] == cfg[name]["DP"] == "constant"
    assert cfg["Fmax specific"] == {**cfg["all averaged"], "Fmax": "muscle specific"}
    assert cfg["Fmax averaged"] == {**cfg["muscle specific"], "Fmax": "averaged"}


def test_raw_trace_plots_one_per_protocol_and_unreadable_trials_listed(small_animal, tmp_path):
    figs = traces.plot_animal_traces(small_animal, tmp_path / "out")
    assert len(figs) == 7
    (small_animal / "traces" / "T02.csv.gz").write_bytes(b"not gzip")
    figs = traces.plot_animal_traces(small_animal, tmp_path / "out2")
    bad = pd.read_csv(tmp_path / "out2" / "unreadable.tsv", sep="\t")
    assert list(bad["trial_id"]) == ["T02"] and "T02.csv.gz" in bad["problem"].iloc[0]
    assert len(figs) == 6  # the twitch protocol had only that trial
