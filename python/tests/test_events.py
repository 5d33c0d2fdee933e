"""Events through Python equal `regard events` on the same file and settings; agreement equals
`regard agreement --json`; events.tsv read and written back unchanged; bad settings raise errors
that name what is wrong."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import regard
from conftest import SOURCE, data_file

MAPPING = SOURCE / "bench/data/andersson2017.format.yaml"


def read_tsv(path):
    return pd.read_csv(path, sep="\t", na_values=["n/a"], keep_default_na=False, float_precision="round_trip")


def assert_same_events(ours: pd.DataFrame, path):
    theirs = read_tsv(path)
    assert list(ours.columns) == list(theirs.columns)
    assert len(ours) == len(theirs) > 0
    for name in ours.columns:
        a, b = ours[name], theirs[name]
        if a.dtype == object:
            assert a.fillna("").tolist() == b.astype(object).fillna("").tolist(), name
        else:
            np.testing.assert_array_equal(a.to_numpy(), b.to_numpy(dtype=a.dtype), err_msg=name)


@pytest.mark.parametrize("relative,preset,extra", [
    ("eyelink/mono500.asc.gz", "tobii-ivt", {}),
    ("eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz", "tobii-glasses", {}),
    ("eyedentify3d/HTC_Vive_Pro/TESTNA01_2D_Fist3.csv", "vr-idt", {}),
    ("andersson2017/img/TL20_img_konijntjes_labelled_MN.tsv", "remodnav", {"mapping": MAPPING}),
    ("pupil-core-tutorials/tutorial10_export/gaze_positions.csv", "pupil-3d", {}),
])
def test_detect_equals_regard_events(relative, preset, extra, cli, tmp_path):
    path = data_file(relative)
    out = tmp_path / "events.tsv"
    args = [path, "--preset", preset, "--out", out]
    if "mapping" in extra:
        args += ["--mapping", extra["mapping"]]
    cli("events", *args)
    events = regard.detect(regard.read(path, **extra), preset=preset)
    assert_same_events(events, out)
    assert events.attrs["preset"] == preset


def test_options_override_the_preset_as_set_does(demo_recording, cli, tmp_path):
    out = tmp_path / "events.tsv"
    cli("events", demo_recording, "--preset", "tobii-ivt", "--set", "threshold_deg_s=50", "--set",
        "blinks.margin_ms=20", "--set", "merge=false", "--out", out)
    rec = regard.read(demo_recording)
    events = regard.detect(rec, preset="tobii-ivt", threshold_deg_s=50, merge=False,
                           options={"blinks.margin_ms": 20})
    assert_same_events(events, out)
    assert events.attrs["options"]["threshold_deg_s"] == "50"
    assert events.attrs["options"]["merge"] == "false"
    default = regard.detect(rec, preset="tobii-ivt")
    assert (events["trial_type"] == "fixation").sum() != (default["trial_type"] == "fixation").sum() or \
        not events.equals(default)


def test_classify_labels_every_sample_as_the_events_say(demo_recording):
    rec = regard.read(demo_recording)
    events = regard.detect(rec, preset="tobii-ivt")
    classes = regard.classify(rec, preset="tobii-ivt")
    assert len(classes) == len(rec)
    assert list(classes.cat.categories) == list(regard.CLASS_NAMES)
    for e in events.itertuples():
        assert set(classes.iloc[e.first_sample:e.last_sample + 1]) == {e.trial_type}


def test_agreement_equals_regard_agreement(cli):
    path = data_file("andersson2017/img/TL20_img_konijntjes_labelled_MN.tsv")
    expected = cli.json("agreement", path, "--mapping", MAPPING, "--labels", "label", "--preset", "remodnav",
                        "--json")
    table = regard.agreement(regard.read(path, mapping=MAPPING), preset="remodnav", labels="label")
    assert set(table.index) == set(expected["classes"])
    for cls, row in expected["classes"].items():
        for key, value in row.items():
            ours = table.loc[cls, key]
            if value is None:
                assert np.isnan(ours), (cls, key)
            else:
                assert ours == value, (cls, key)


def test_agreement_against_another_events_frame_and_the_vendor(demo_recording):
    rec = regard.read(demo_recording)
    same = regard.agreement(rec, preset="tobii-ivt", events=regard.detect(rec, preset="tobii-ivt"))
    assert (same["kappa"] == 1.0).all() and (same["f1"] == 1.0).all()
    eyelink = regard.read(data_file("eyelink/mono500.asc.gz"))
    vendor = regard.agreement(eyelink, preset="tobii-ivt", vendor=True)
    assert vendor.loc["fixation", "reference_events"] == eyelink.quality()["vendor_events"]["fixations"]
    with pytest.raises(regard.InvalidArgumentError, match="give one reference"):
        regard.agreement(rec, preset="tobii-ivt")


def test_read_and_write_events_round_trip_byte_for_byte(demo_recording, cli, tmp_path):
    out = tmp_path / "events.tsv"
    cli("events", demo_recording, "--preset", "tobii-ivt", "--out", out)
    events = regard.read_events(out)
    again = tmp_path / "again.tsv"
    regard.write_events(events, again)
    assert again.read_bytes() == out.read_bytes()
    regard.write_events(regard.detect(regard.read(demo_recording), preset="tobii-ivt"), again)
    assert again.read_bytes() == out.read_bytes()


def test_bad_settings_and_files_raise_with_regards_message(demo_recording, tmp_path):
    rec = regard.read(demo_recording)
    with pytest.raises(regard.InvalidArgumentError, match="threshold_dge_s"):
        regard.detect(rec, preset="tobii-ivt", threshold_dge_s=50)
    with pytest.raises(regard.Error, match="no-such-preset"):
        regard.detect(rec, preset="no-such-preset")
    with pytest.raises(ValueError, match="eyes"):
        regard.detect(rec, eyes="both")
    bad = tmp_path / "bad.tsv"
    lines = (SOURCE / "python/tests/conftest.py").read_text()  # not an events file at all
    bad.write_text(lines)
    with pytest.raises(regard.Error, match="bad.tsv"):
        regard.read_events(bad)
    frame = regard.detect(rec, preset="tobii-ivt")
    broken = frame.copy()
    broken.loc[2, "trial_type"] = "gaze"
    with pytest.raises(regard.InvalidArgumentError, match=r"row 2: column 'trial_type'.*'gaze'"):
        regard.write_events(broken, tmp_path / "x.tsv")
    with pytest.raises(regard.InvalidArgumentError, match="no column 'start_ns'"):
        regard.write_events(frame.drop(columns=["start_ns"]), tmp_path / "x.tsv")
