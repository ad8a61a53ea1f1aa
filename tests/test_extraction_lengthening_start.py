"""Lengthening releases: the slow phase never starts before the 1/4-force 80 Hz release's discontinuity
(issue 13, generator 1.4; section 3.2.4's timing reference). J's 1.2x release on the shipped recording is the
case that needed it: its detection fired 4.6 ms after the release, inside the oscillation that the weak muscle's
small step leaves below the length noise, and its velocity came out 19 % above the noise-free one, which put the
two-point eq 3.33 fit of J on the c_neg = 0 bound."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import yaml

from insectmodel.extraction.animal import extract_animal
from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.fitting.animal import Design, fit_chain

REPO = Path(__file__).resolve().parents[1]


def _settings():
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text(encoding="utf-8"))
    return ExtractionSettings.from_config(cfg.get("extraction", {}))


def test_no_lengthening_slow_phase_starts_before_the_reference_release_and_j_fits_off_its_bounds():
    ex = extract_animal(REPO / "raw_data" / "J", _settings(), keep_traces=False)
    qr = ex.points[ex.points["curve"] == "quick_release"]
    ref = qr[np.isclose(qr["counter_force_rel"], 0.25) & np.isclose(qr["frequency_hz"], 80.0)]
    ref_ms = float(re.search(r"from ([0-9.]+) ms", ref["note"].iloc[0]).group(1))
    lengthening = qr[qr["counter_force_rel"] > 1.0]
    assert len(lengthening) == 2 and (lengthening["used"] == 1).all()
    for note in lengthening["note"]:
        starts = [float(x) for x in re.findall(r"(?:from|started at) ([0-9.]+) ms", note)]
        assert starts and starts[-1] >= ref_ms - 0.05, note
    assert "before the 1/4-force 80 Hz release's discontinuity" in \
        lengthening.loc[np.isclose(lengthening["counter_force_rel"], 1.2), "note"].iloc[0]
    chain = fit_chain(Design.from_points(ex.points))
    assert chain.results["force_velocity_lengthening"].ok
    assert -20.0 < chain.params["c_neg"] < -0.05 and 0 < chain.params["v0"] < 5.0
