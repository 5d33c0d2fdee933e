"""Every reader through Python against the C++ figures on the same files: the quality figures of
`regard inspect --json` equal to the last bit, every sample column equal to `regard samples`'
table value for value (float32 as float32), and the DataFrame's columns views of the recording's
own (no copy)."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import regard
from conftest import SOURCE, data_file

# (shared-data path, reader options): one or more files of every reader.
FILES = [
    ("pupil-core-tutorials/tutorial10_export/gaze_positions.csv", {}),
    ("eyedentify3d/Pupil_Invisible/trampoline_01", {}),
    ("tobii-glasses2-glassesviewer-demo/demo_data/projects/raoscyb/recordings/gzz7stc/segments/1/", {}),
    ("eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz", {}),
    ("eyedentify3d/HTC_Vive_Pro/TESTNA01_2D_Fist3.csv", {}),
    ("eyedentify3d/Pico_Neo_3_Pro/boxing_VR.csv", {}),
    ("eyelink/mono500.asc.gz", {}),
    ("eyelink/bino1000.asc.gz", {}),
    ("andersson2017/img/TL20_img_konijntjes_labelled_MN.tsv",
     {"mapping": SOURCE / "bench/data/andersson2017.format.yaml"}),
]


def cli_args(path, options):
    args = [path]
    if "mapping" in options:
        args += ["--mapping", options["mapping"]]
    return args


@pytest.fixture(params=FILES, ids=[f[0].split("/")[0] + ":" + f[0].rstrip("/").split("/")[-1] for f in FILES],
                scope="module")
def recording(request):
    relative, options = request.param
    path = data_file(relative)
    return path, options, regard.read(path, **options)


def test_quality_equals_regard_inspect_to_the_last_bit(recording, cli):
    path, options, rec = recording
    expected = cli.json("inspect", *cli_args(path, options), "--json")
    assert rec.quality() == expected
    assert len(rec) == expected["samples"] > 0


def test_every_column_equals_regard_samples(recording, cli, tmp_path):
    path, options, rec = recording
    table = tmp_path / "samples.tsv"
    cli("samples", *cli_args(path, options), "--out", table)
    header = table.read_text().split("\n", 1)[0].split("\t")
    ref = pd.read_csv(table, sep="\t", na_values=["n/a"], keep_default_na=False, float_precision="round_trip",
                      low_memory=False, dtype={c: str for c in header if c.startswith("label_")})
    frame = rec.to_pandas()
    assert list(frame.columns) == list(ref.columns)
    assert len(frame) == len(ref) == len(rec)
    for name in frame.columns:
        ours, theirs = frame[name], ref[name]
        if isinstance(ours.dtype, pd.CategoricalDtype):
            assert ours.astype(object).fillna("").tolist() == theirs.astype(object).fillna("").tolist(), name
        elif name == "time_ns":
            assert ours.dtype == np.int64
            np.testing.assert_array_equal(ours.to_numpy(), theirs.to_numpy())
        else:
            assert ours.dtype == np.float32, name
            # The table's text reads back to the same float32: equal bit for bit, NaN where n/a.
            np.testing.assert_array_equal(ours.to_numpy(), theirs.to_numpy(dtype=np.float64).astype(np.float32),
                                          err_msg=name)
    # First and last values, named, as a reader of the report would check them.
    assert frame["time_ns"].iloc[0] == ref["time_ns"].iloc[0]
    assert frame["time_ns"].iloc[-1] == ref["time_ns"].iloc[-1]


def test_dataframe_columns_are_views_of_the_recording(recording):
    _, _, rec = recording
    columns = rec.columns()
    frame = rec.to_pandas()
    for name, values in columns.items():
        series = frame[name]
        assert not values.flags.writeable
        if name.startswith("label_"):
            # The one copy: a label channel's 4-byte codes become pandas' own 1-byte codes
            # (a quarter of the column) under its Categorical.
            assert series.cat.codes.dtype.itemsize <= values.dtype.itemsize
            np.testing.assert_array_equal(series.cat.codes.to_numpy(), values)
            continue
        held = series.cat.codes.to_numpy() if isinstance(series.dtype, pd.CategoricalDtype) else series.to_numpy()
        assert np.shares_memory(held, values), f"{name} was copied"



def test_views_keep_the_recording_alive(demo_recording):
    rec = regard.read(demo_recording)
    frame = rec.to_pandas()
    expected = frame["left_direction_z"].to_numpy().copy()
    del rec
    import gc
    gc.collect()
    np.testing.assert_array_equal(frame["left_direction_z"].to_numpy(), expected)


def test_datetime_time_is_a_view_too(demo_recording):
    rec = regard.read(demo_recording)
    frame = rec.to_pandas(time="datetime")
    assert frame["time"].dtype == "datetime64[ns]"
    assert np.shares_memory(frame["time"].to_numpy(), rec.columns()["time_ns"])
    assert frame["time"].iloc[1] - frame["time"].iloc[0] == pd.Timedelta(milliseconds=10)


def test_info_markers_and_vendor_events():
    rec = regard.read(data_file("eyelink/mono500.asc.gz"))
    assert rec.info["format"] == "eyelink-asc"
    assert rec.info["plane"] == "screen pixels"
    markers = rec.markers()
    assert list(markers.columns) == ["time_ns", "kind", "text"]
    assert len(markers) == rec.quality()["markers"]
    vendor = rec.vendor_events()
    assert set(vendor["kind"]) <= {"fixation", "saccade", "blink"}
    counts = rec.quality()["vendor_events"]
    assert (vendor["kind"] == "fixation").sum() == counts["fixations"] > 0


def test_head_poses_of_a_vr_recording():
    rec = regard.read(data_file("eyedentify3d/HTC_Vive_Pro/TESTNA01_2D_Fist3.csv"))
    poses = rec.head_poses()
    assert len(poses) == rec.quality()["head_poses"] > 0
    norm = np.sqrt(poses["qw"] ** 2 + poses["qx"] ** 2 + poses["qy"] ** 2 + poses["qz"] ** 2)
    np.testing.assert_allclose(norm, 1.0, atol=1e-6)
