"""Aurora DMC .ddf reader/writer (insectmodel.ddf) on hand-written fixtures in tests/fixtures/ddf/."""

import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from insectmodel import ddf
from insectmodel.ddf import read_ddf, write_ddf
from insectmodel.rawdata import RawDataError, Trace, read_animal, read_trace, write_metadata, write_trials

FIX = Path(__file__).parent / "fixtures" / "ddf"
TWITCH_FORCE_MN = [2.0] * 12 + [4.0, 8.0, 14.0, 20.0, 22.0, 21.0, 18.0, 14.0, 11.0, 8.0, 6.0, 4.5, 3.5, 3.0,
                                2.6, 2.4, 2.2, 2.1] + [2.0] * 10


def _read_quiet(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_ddf(path, **kw)


def test_twitch_fixture_header_calibration_protocol():
    d = read_ddf(FIX / "twitch.ddf")
    assert d.version == "5.3"
    assert d.sample_rate_hz == 1000.0
    assert math.isnan(d.reference["length_mm"])
    assert list(d.calibration.index) == list(ddf.CHANNELS)
    assert d.calibration.loc["AI1", "scale"] == 50.0
    assert d.calibration.loc["AI1", "offset_V"] == 0.01
    assert d.calibration.loc["AI0", "units"] == "mm"
    assert d.comments == "animal X, right middle leg, twitch at rest length"
    assert [s.action for s in d.protocol] == ["Stimulus-Twitch", "Stop"]
    twitch, stop = d.protocol
    assert twitch.params == {"offset_s": 0.01, "pulse_width_ms": 0.5}
    assert twitch.line == 17 and stop.start_s == pytest.approx(0.04)
    assert d.stimulation_settings() == {"stim_kind": "single_pulse", "stim_onset_s": 0.01,
                                        "stim_frequency_hz": pytest.approx(math.nan, nan_ok=True),
                                        "stim_pulse_width_ms": 0.5,
                                        "stim_duration_s": pytest.approx(math.nan, nan_ok=True)}


def test_twitch_fixture_values_use_volts_minus_offset_times_scale():
    tr = read_ddf(FIX / "twitch.ddf").trace
    assert isinstance(tr, Trace)
    # AI1 volts = F/50 + 0.01: (V - offset) * scale gives back the hand-written forces exactly;
    # the opposite sign convention would give F + 1 mN
    np.testing.assert_allclose(tr.force_mN, TWITCH_FORCE_MN, atol=1e-9)
    np.testing.assert_allclose(tr.time_s, np.arange(40) / 1000.0)
    np.testing.assert_array_equal(tr.length_mm, np.zeros(40))
    np.testing.assert_allclose(tr.stim_pulse_times(), [0.01])
    assert tr.sample_rate_hz == pytest.approx(1000.0)
    assert tr.settings["stimulation"]["stim_kind"] == "single_pulse"


def test_read_trace_dispatches_ddf():
    a = read_trace(FIX / "twitch.ddf")
    b = read_ddf(FIX / "twitch.ddf").trace
    np.testing.assert_array_equal(a.force_mN, b.force_mN)
    assert a.source.endswith("twitch.ddf")


def test_tetanus_fixture_force_in_newton_is_converted_with_warning():
    with pytest.warns(UserWarning, match=r"AI1 force converted from N to mN"):
        d = read_ddf(FIX / "tetanus_force_in_N.ddf")
    assert d.conversions and "N x 1000" in d.conversions[0]
    assert d.trace.force_mN.max() == pytest.approx(41.0)
    assert d.trace.force_mN[0] == pytest.approx(1.0)
    np.testing.assert_allclose(d.trace.stim_pulse_times(), [0.01, 0.02, 0.03, 0.04, 0.05])
    st = d.stimulation_settings()
    assert st["stim_kind"] == "train"
    assert (st["stim_onset_s"], st["stim_frequency_hz"], st["stim_pulse_width_ms"], st["stim_duration_s"]) == \
        (0.01, 100.0, 0.5, 0.05)
    # the protocol agrees with the recorded stimulus channel
    n = round(st["stim_duration_s"] * st["stim_frequency_hz"])
    np.testing.assert_allclose(st["stim_onset_s"] + np.arange(n) / st["stim_frequency_hz"],
                               d.trace.stim_pulse_times())


@pytest.mark.parametrize("name, where, problem", [
    ("bad_first_line", "line 1", "not a DMC v5.x data file"),
    ("non_numeric", "line 27, column 'AI1'", "not a number: '0.05O000'"),
    ("truncated", "line 28", "data block is truncated"),
    ("unknown_action", "line 17", "unknown protocol action 'Length-Sweep'"),
    ("length_in_Lo_no_reference", "line 8, channel AI0", "'Reference Length' is not a positive number"),
    ("force_in_inch_pounds", "line 8, channel AI1", "unsupported units 'lbf'"),
])
def test_failure_fixtures_raise_specific_errors(name, where, problem):
    path = FIX / f"{name}.ddf"
    with pytest.raises(RawDataError) as ei:
        read_ddf(path)
    err = ei.value
    assert err.path == str(path)
    assert err.where == where
    assert problem in err.problem
    assert str(path) in str(err)


def test_micrometre_and_gram_units_are_converted_with_warnings():
    with pytest.warns(UserWarning) as rec:
        # rest_position_mm=0: the absolute AI0 position (the default rule would take the constant away)
        d = read_ddf(FIX / "length_in_um_force_in_g.ddf", rest_position_mm=0)  # latin-1 encoded µm
    msgs = [str(w.message) for w in rec]
    assert any("AI0 length converted from µm to mm" in m for m in msgs)
    assert any("AI1 force converted from g to mN" in m for m in msgs)
    # 0.2 V * 1000 um/V = 200 um = 0.2 mm; 0.05 V * 1 g/V = 0.05 g = 0.4903325 mN
    np.testing.assert_allclose(d.trace.length_mm, 0.2)
    np.testing.assert_allclose(d.trace.force_mN, 0.05 * 9.80665)


def test_length_relative_to_reference_length():
    with pytest.warns(UserWarning, match="Lo to mm"):
        d = read_ddf(FIX / "length_in_Lo.ddf", rest_position_mm=0)
    assert d.reference["length_mm"] == 2.5
    np.testing.assert_allclose(d.trace.length_mm, 0.2 * 0.1 * 2.5)


def _edit(tmp_path, name, fn, fixture="twitch.ddf"):
    lines = (FIX / fixture).read_text(encoding="utf-8").split("\n")
    out = tmp_path / name
    out.write_text("\n".join(fn(lines)), encoding="utf-8")
    return out


def test_csv_renamed_to_ddf_is_a_wrong_first_line(tmp_path):
    p = tmp_path / "x.ddf"
    p.write_text("time_s,length_mm,force_mN,stim_V\n0,0,0,0\n")
    with pytest.raises(RawDataError, match=r"line 1: not a DMC v5.x data file: first line is 'time_s"):
        read_ddf(p)


def test_missing_data_marker_and_header_only(tmp_path):
    p = _edit(tmp_path, "nomarker.ddf", lambda L: [l for l in L if not l.startswith("Test Data in Volts")])
    with pytest.raises(RawDataError, match="missing the 'Test Data in Volts:' line"):
        read_ddf(p)
    p = _edit(tmp_path, "headeronly.ddf", lambda L: L[:L.index(next(l for l in L if l.startswith("Sample\t"))) + 1])
    with pytest.raises(RawDataError, match="line 23: data block is truncated: header but no samples"):
        read_ddf(p)
    p = _edit(tmp_path, "noheader.ddf", lambda L: L[:22])
    with pytest.raises(RawDataError, match="data block is truncated: no column header"):
        read_ddf(p)


def test_missing_rows_and_blank_line_inside_data(tmp_path):
    p = _edit(tmp_path, "gap.ddf", lambda L: L[:30] + L[31:])
    with pytest.raises(RawDataError, match=r"line 31: sample numbers are not consecutive \(6 then 8\)"):
        read_ddf(p)
    p = _edit(tmp_path, "blank.ddf", lambda L: L[:30] + [""] + L[30:])
    with pytest.raises(RawDataError, match="line 31: blank line inside the data block"):
        read_ddf(p)


def test_bad_protocol_parameters_and_calibration(tmp_path):
    p = _edit(tmp_path, "params.ddf", lambda L: [l.replace(".01,.5", ".01,.5,3") for l in L])
    with pytest.raises(RawDataError, match=r"line 17: Stimulus-Twitch needs 2 parameters"):
        read_ddf(p)
    p = _edit(tmp_path, "paramnan.ddf", lambda L: [l.replace(".01,.5", ".01,x") for l in L])
    with pytest.raises(RawDataError, match=r"line 17: Stimulus-Twitch: parameter is not a number: 'x'"):
        read_ddf(p)
    p = _edit(tmp_path, "scale.ddf", lambda L: [l.replace("Scale (units/V)\t1.000000\t50.000000",
                                                          "Scale (units/V)\t1.000000\tfifty") for l in L])
    with pytest.raises(RawDataError, match=r"line 9, channel AI1: Scale \(units/V\): not a number: 'fifty'"):
        read_ddf(p)
    p = _edit(tmp_path, "rate.ddf", lambda L: ["Sample Frequency (Hz): fast" if l.startswith("Sample Freq") else l
                                               for l in L])
    with pytest.raises(RawDataError, match=r"line 2: Sample Frequency \(Hz\): expected a number"):
        read_ddf(p)


def _synthetic_trace(rate=2000.0, n=400):
    t = np.arange(n) / rate
    force = 3.0 + 40.0 * np.clip(t - 0.02, 0, None) * np.exp(-np.clip(t - 0.02, 0, None) / 0.02) / 0.02
    length = 0.01 * np.sin(2 * np.pi * 5 * t)
    stim = np.where(np.isin(np.arange(n), [40, 80, 120]), 5.0, 0.0)
    return Trace(t, length, force, stim, "synthetic")


def test_write_read_round_trip_and_reproducible_bytes(tmp_path):
    tr = _synthetic_trace()
    settings = {"stim_kind": "train", "stim_onset_s": 0.02, "stim_frequency_hz": 50.0,
                "stim_pulse_width_ms": 0.5, "stim_duration_s": 0.06}
    p1, p2 = tmp_path / "a.ddf", tmp_path / "b.ddf"
    write_ddf(tr, p1, stimulation=settings, comments="round trip")
    write_ddf(tr, p2, stimulation=settings, comments="round trip")
    assert p1.read_bytes() == p2.read_bytes()
    d = read_ddf(p1, rest_position_mm=0)
    assert d.sample_rate_hz == pytest.approx(2000.0)
    np.testing.assert_allclose(d.trace.time_s, tr.time_s, atol=1e-12)
    np.testing.assert_allclose(d.trace.length_mm, tr.length_mm, atol=1e-6)  # 1 mm/V, 6 decimals
    np.testing.assert_allclose(d.trace.force_mN, tr.force_mN, atol=50 * 1e-6)  # 50 mN/V
    np.testing.assert_allclose(d.trace.stim_pulse_times(), tr.stim_pulse_times())
    assert d.stimulation_settings() == settings
    assert d.comments == "round trip"
    assert d.data_volts["Stim"].sum() == 3


def test_write_in_grams_reads_back_in_millinewton(tmp_path):
    tr = _synthetic_trace()
    p = tmp_path / "g.ddf"
    write_ddf(tr, p, units={"AI1": "g"}, scales={"AI1": 1.0})
    with pytest.warns(UserWarning, match="from g to mN"):
        d = read_ddf(p)
    np.testing.assert_allclose(d.trace.force_mN, tr.force_mN, atol=9.81e-6)
    assert d.stimulation_settings()["stim_kind"] == "none"


def test_stimulus_train_mapping_and_ambiguous_protocols(tmp_path):
    tr = _synthetic_trace()
    p = tmp_path / "train.ddf"
    write_ddf(tr, p, protocol=[(0.005, "Stimulus-Train", "Stimulator", (0.015, 50, 0.5, 3)),
                               (0.0, "Stimulus-Train", "Stimulator", (0, 0, 0, 0, 0)),  # disabled
                               (0.2, "Stop", "", ())])
    d = read_ddf(p)
    assert [s.start_s for s in d.protocol] == pytest.approx([0.005, 0.005, 0.205])
    assert d.stimulation_settings() == {"stim_kind": "train", "stim_onset_s": pytest.approx(0.02),
                                        "stim_frequency_hz": 50.0, "stim_pulse_width_ms": 0.5,
                                        "stim_duration_s": pytest.approx(0.06)}
    p = tmp_path / "two.ddf"
    write_ddf(tr, p, protocol=[(0.0, "Stimulus-Twitch", "Stimulator", (0.02, 0.5)),
                               (0.1, "Stimulus-Twitch", "Stimulator", (0.0, 0.5)), (0.1, "Stop", "", ())])
    d = read_ddf(p)  # the file itself is fine ...
    assert "more than one active stimulus step" in d.trace.settings["stimulation_error"]
    with pytest.raises(RawDataError, match="protocol array lines 17, 18: more than one active stimulus"):
        d.stimulation_settings()  # ... but it has no one-row trial-sheet equivalent
    p = tmp_path / "wl.ddf"
    write_ddf(tr, p, protocol=[(0.0, "Stimulus-Train", "Stimulator", (0.012, 300, 0.2, 4, 28)),
                               (0.01, "Sine Wave", "Length Out", (28, 3.15, 6)), (0.1, "Stop", "", ())])
    with pytest.raises(RawDataError, match="work loop"):
        read_ddf(p).stimulation_settings()


def test_animal_folder_with_ddf_traces(tmp_path):
    folder = tmp_path / "Z"
    (folder / "traces").mkdir(parents=True)
    write_metadata({"animal_id": "Z", "species": "Carausius morosus", "leg": "right middle", "date": "2010-01-01",
                    "experimenter": "test", "rest_length_mm": None, "source": {"kind": "recorded"}},
                   folder / "metadata.yaml")
    (folder / "traces" / "T01.ddf").write_bytes((FIX / "twitch.ddf").read_bytes())
    settings = read_ddf(FIX / "twitch.ddf").stimulation_settings()
    write_trials(pd.DataFrame([{"trial_id": "T01", "order": 1, "file": "traces/T01.ddf",
                                "protocol": "isometric_twitch", **settings}]), folder / "trials.csv")
    animal = read_animal(folder)
    tr = animal.trace("T01")
    np.testing.assert_allclose(tr.force_mN, TWITCH_FORCE_MN, atol=1e-9)
    np.testing.assert_allclose(animal.stimulus_times("T01"), tr.stim_pulse_times())


def test_stim_flag_column_and_nonzero_tads(tmp_path):
    tr = read_ddf(FIX / "twitch.ddf", stim_channel="Stim").trace
    np.testing.assert_allclose(tr.stim_pulse_times(), [0.01])
    assert tr.stim_V.max() == 5.0
    p = _edit(tmp_path, "tads.ddf", lambda L: [l.replace("TADs\t0.000000", "TADs\t0.250000") for l in L])
    with pytest.warns(UserWarning, match="'TADs' has non-zero entries; they are kept"):
        d = read_ddf(p)
    assert d.calibration.loc["AI0", "tad"] == 0.25
    np.testing.assert_array_equal(d.trace.length_mm, np.zeros(40))  # not applied
    with pytest.raises(RawDataError, match="no stimulation column 'AI9'"):
        read_ddf(FIX / "twitch.ddf", stim_channel="AI9")


# ---- real-rig options (issue 12) ---------------------------------------------------------------


def _absolute_twitch(tmp_path, rest=-6.0, invert=False, gear_ratio=1.0, zero_row=True, protocol=None):
    """A twitch written in a real lever's frame (absolute AI0, optional sign and gear ratio)."""
    tr = read_ddf(FIX / "twitch.ddf").trace
    length = np.where(tr.time_s >= 0.012, -0.05, 0.0)  # the muscle shortens 50 um after the stimulus
    tr = Trace(tr.time_s, length, tr.force_mN, tr.stim_V, "abs")
    p = tmp_path / "abs.ddf"
    write_ddf(tr, p, stimulation={"stim_kind": "single_pulse", "stim_onset_s": 0.01, "stim_pulse_width_ms": 0.5},
              protocol=protocol,
              lever={"rest_position_mm": rest, "invert_position": invert, "gear_ratio": gear_ratio},
              terminal_zero_row=zero_row)
    return p, tr


def test_terminal_zero_row_is_dropped_with_a_note(tmp_path):
    p, tr = _absolute_twitch(tmp_path)
    text = p.read_text().splitlines()
    assert text[-1].startswith("40\t0.000000") and text[-1].endswith("\t0")
    d = read_ddf(p)
    assert d.trace.n == 40 and len(d.data_volts) == 40  # the 41st row is gone
    assert len(d.notes) == 1 and f"line {len(text)}: dropped the terminal all-zero sample 40" in d.notes[0]
    assert "Stop is at 0.04 s = sample 40" in d.notes[0]
    assert d.trace.settings["notes"] == d.notes
    # a trace whose last two rows are zero is a recording of zeros, not the DMC's end row: kept
    zero = "\t".join(["0.000000"] * 10) + "\t0"
    q = _edit(tmp_path, "zeros.ddf", lambda L: [l for l in L if l.strip()][:-1] + ["39\t" + zero, "40\t" + zero])
    d = read_ddf(q, rest_position_mm=0)
    assert d.trace.n == 41 and d.notes == []


def test_rest_position_default_rule_invert_and_gear_ratio(tmp_path):
    p, tr = _absolute_twitch(tmp_path, rest=-6.0)
    d = read_ddf(p)  # default: mean AI0 before the first action (the twitch at 0.01 s: samples 0..9)
    assert d.lever["rest_position_mm"] == pytest.approx(-6.0)
    assert "10 samples before the first action (Stimulus-Twitch, line 17, at 0.01 s)" in d.lever["rest_rule"]
    np.testing.assert_allclose(d.trace.length_mm, tr.length_mm, atol=1e-9)
    raw = read_ddf(p, rest_position_mm=0)  # the absolute position, as the file has it
    np.testing.assert_allclose(raw.trace.length_mm, tr.length_mm - 6.0, atol=1e-9)
    given = read_ddf(p, rest_position_mm=-5.9)
    np.testing.assert_allclose(given.trace.length_mm, tr.length_mm - 0.1, atol=1e-9)
    assert given.lever["rest_rule"] == "given"
    # a lever whose position grows when the muscle shortens, behind a 2:1 gear
    p2, _ = _absolute_twitch(tmp_path, rest=3.0, invert=True, gear_ratio=2.0)
    lines = p2.read_text().splitlines()
    ai0_after = float(lines[23 + 20].split("\t")[1])
    assert ai0_after == pytest.approx(3.0 + 0.05 * 2.0)  # lever frame: +0.1 mm for a 0.05 mm shortening
    d2 = read_ddf(p2, invert_position=True, gear_ratio=2.0)
    np.testing.assert_allclose(d2.trace.length_mm, tr.length_mm, atol=1e-9)
    np.testing.assert_allclose(d2.trace.force_mN, tr.force_mN, atol=2 * 50 * 1e-6)
    # without the options the same file reads as a lengthening of 0.1 mm and half the force
    plain = read_ddf(p2)
    np.testing.assert_allclose(plain.trace.length_mm, -2.0 * tr.length_mm, atol=1e-9)
    np.testing.assert_allclose(plain.trace.force_mN, tr.force_mN / 2.0, atol=50 * 1e-6)
    for bad, match in [({"gear_ratio": 0.0}, "gear_ratio must be a positive number"),
                       ({"rest_position_mm": "middle"}, "rest_position_mm must be a number"),
                       ({"rest_position_mm": math.nan}, "must be a finite number"),
                       ({"invert_position": "yes"}, "invert_position must be true or false")]:
        with pytest.raises(RawDataError, match=match):
            read_ddf(p2, **bad)


def test_rest_position_cannot_be_taken_when_the_lever_moves_at_time_zero(tmp_path):
    p, _ = _absolute_twitch(tmp_path, protocol=[(0.0, "Step", "Length Out", (-0.05,)),
                                                (0.0, "Stimulus-Twitch", "Stimulator", (0.01, 0.5)),
                                                (0.04, "Stop", "", ())])
    with pytest.raises(RawDataError, match=r"protocol array line 17: cannot take the rest position from the start "
                                           r"of the recording: the first action \(Step on Length Out\) is at 0 s"):
        read_ddf(p)
    d = read_ddf(p, rest_position_mm=-6.0)
    assert d.lever_commands()[0].params == {"amplitude": -0.05}


def test_protocol_timing_counts_sine_wave_and_ramp_durations(tmp_path):
    tr = _synthetic_trace(rate=2000.0, n=800)
    p = tmp_path / "wl.ddf"
    # the layout of workloopR's work-loop file: the sine wave (6 cycles at 28 Hz = 0.2143 s) delays the next steps
    write_ddf(tr, p, protocol=[(0.0, "Stimulus-Train", "Stimulator", (0.012, 300, 0.2, 4, 28)),
                               (0.01, "Sine Wave", "Length Out", (28, 3.15, 6)),
                               (0.0, "Stimulus-Train", "Stimulator", (0, 0, 0, 0, 0)),
                               (0.02, "Ramp", "Length Out", (-0.1, 0.05)),
                               (0.01, "Step", "Force Out", (12.0,)),
                               (0.02, "Stop", "", ())])
    d = read_ddf(p, rest_position_mm=0)
    sine = 6 / 28
    starts = [s.start_s for s in d.protocol]
    assert starts == pytest.approx([0.0, 0.01, 0.01 + sine, 0.03 + sine, 0.03 + sine + 0.05 + 0.01,
                                    0.03 + sine + 0.06 + 0.02])
    assert [s.duration_s for s in d.protocol] == pytest.approx([0, sine, 0, 0.05, 0, 0])
    assert d.protocol[3].params == {"amplitude": -0.1, "duration_s": 0.05}
    assert [s.action for s in d.lever_commands()] == ["Sine Wave", "Ramp", "Step"]
    np.testing.assert_allclose(d.stimulus_pulse_times(), 0.012 + np.arange(4) / 300)


@pytest.mark.parametrize("edit, where, problem", [
    (lambda L: [l.replace("Sample Frequency (Hz): 1000", "Sample Frequency (Hz): 1e-300") for l in L],
     "line 2", "sample frequency 1e-300 Hz is not plausible"),
    (lambda L: [l.replace("Sample Frequency (Hz): 1000", "Sample Frequency (Hz): inf") for l in L],
     "line 2", "sample frequency inf Hz is not plausible"),
    (lambda L: [l.replace("0.040000\tStop", "-0.040000\tStop") for l in L],
     "line 18", "protocol wait time must be a finite number >= 0 s, got '-0.040000'"),
    (lambda L: [l.replace("0.040000\tStop", "nan\tStop") for l in L],
     "line 18", "protocol wait time must be a finite number >= 0 s, got 'nan'"),
    (lambda L: L[:29] + [L[29].replace("\t0.050000\t", "\tNaN\t", 1)] + L[30:],
     "line 30, channel 'AI1'", "sample 6 is not a finite number (nan)"),
    (lambda L: L[:30] + [L[30].split("\t", 1)[0] + "\tinf\t" + L[30].split("\t", 2)[2]] + L[31:],
     "line 31, channel 'AI0'", "sample 7 is not a finite number (inf)"),
    (lambda L: [l.replace(".01,.5", "inf,.5") for l in L],
     "line 17", "Stimulus-Twitch: parameter is not finite: offset_s=inf"),
])
def test_non_finite_and_implausible_values_are_errors_at_read_time(tmp_path, edit, where, problem):
    p = _edit(tmp_path, "bad.ddf", edit)
    with pytest.raises(RawDataError) as ei:
        read_ddf(p)
    assert ei.value.where == where
    assert problem in ei.value.problem


def test_lever_metadata_is_checked_and_applied_to_ddf_traces(tmp_path):
    folder = tmp_path / "Z"
    (folder / "traces").mkdir(parents=True)
    p, tr = _absolute_twitch(tmp_path, rest=4.0, invert=True)
    (folder / "traces" / "T01.ddf").write_bytes(p.read_bytes())
    meta = {"animal_id": "Z", "species": "Carausius morosus", "leg": "right middle", "date": "2010-01-01",
            "experimenter": "test", "rest_length_mm": None, "source": {"kind": "recorded"},
            "lever": {"rest_position_mm": 4.0, "invert_position": True}}
    write_metadata(meta, folder / "metadata.yaml")
    settings = read_ddf(p).stimulation_settings()
    write_trials(pd.DataFrame([{"trial_id": "T01", "order": 1, "file": "traces/T01.ddf",
                                "protocol": "isometric_twitch", **settings}]), folder / "trials.csv")
    np.testing.assert_allclose(read_animal(folder).trace("T01").length_mm, tr.length_mm, atol=1e-9)
    for lever, match in [("upright", "key 'lever': must be a mapping"),
                         ({"rest": 1.0}, "key 'lever': unknown key\\(s\\) rest"),
                         ({"gear_ratio": -2}, "key 'lever': gear_ratio must be a positive number"),
                         ({"rest_position_mm": "FILL IN: the AI0 position"},
                          "key 'lever.rest_position_mm': template field not filled in")]:
        write_metadata({**meta, "lever": lever}, folder / "metadata.yaml")
        with pytest.raises(RawDataError, match=match):
            read_animal(folder)
