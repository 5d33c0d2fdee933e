"""The hand-over to pymovements: its column layout and units from regard's own columns (always),
and a GazeDataFrame where pymovements is installed (skipped, not failed, where it is not)."""
from __future__ import annotations

import numpy as np
import pytest

import regard
from conftest import data_file


def test_the_layout_has_pymovements_columns_and_units():
    rec = regard.read(data_file("eyelink/bino1000.asc.gz"))
    frame, kwargs = regard.pymovements_frame(rec)
    cols = rec.columns()
    assert kwargs["time_column"] == "time" and kwargs["time_unit"] == "ms"
    np.testing.assert_array_equal(frame["time"].to_numpy(), cols["time_ns"] / 1e6)
    assert kwargs["pixel_columns"] == ["left_x_pix", "left_y_pix", "right_x_pix", "right_y_pix"]
    valid = cols["left_status"] == 0
    np.testing.assert_array_equal(frame["left_x_pix"].to_numpy()[valid], cols["left_plane_x"][valid])
    assert frame["left_x_pix"][~valid].isna().all()
    if "position_columns" in kwargs:
        # Degrees from straight ahead: a direction's azimuth, and its elevation with +y down.
        d = np.stack([cols["left_direction_x"], cols["left_direction_y"], cols["left_direction_z"]], axis=1)
        d = d[valid].astype(np.float64)
        az = np.degrees(np.arctan2(d[:, 0], -d[:, 2]))
        np.testing.assert_allclose(frame["left_x_dva"].to_numpy()[valid], az, atol=1e-9)
        el = np.degrees(np.arctan2(d[:, 1], np.hypot(d[:, 0], -d[:, 2])))
        np.testing.assert_allclose(frame["left_y_dva"].to_numpy()[valid], -el, atol=1e-9)


def test_a_head_mounted_recording_gives_positions_only():
    rec = regard.read(data_file("eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz"))
    frame, kwargs = regard.pymovements_frame(rec)
    assert "pixel_columns" not in kwargs
    assert kwargs["position_columns"] == ["left_x_dva", "left_y_dva", "right_x_dva", "right_y_dva",
                                          "combined_x_dva", "combined_y_dva"]
    assert frame["left_x_dva"].abs().max() < 90


def test_to_pymovements_where_installed():
    pm = pytest.importorskip("pymovements")
    rec = regard.read(data_file("eyelink/bino1000.asc.gz"))
    gaze = regard.to_pymovements(rec)
    assert isinstance(gaze, pm.GazeDataFrame)
    assert len(gaze.frame) == len(rec)
