"""Handing a recording to pymovements (https://pymovements.readthedocs.io), where it is installed.

pymovements' GazeDataFrame keeps a time column (milliseconds by default), pixel coordinates
(``pixel``: screen pixels, origin top-left, +y down) and positions in degrees of visual angle
(``position``: from the screen's centre, +x right and +y down, as its pix2deg gives them), each
nested from component columns in the order left x, left y, right x, right y, then the cyclopean eye.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd


def pymovements_frame(recording) -> tuple[pd.DataFrame, dict]:
    """The recording in pymovements' column layout, as a pandas DataFrame, and the keyword arguments
    that name its columns for pymovements (time_column, time_unit, pixel_columns, position_columns).

    time: ms on the recording's clock; <eye>_x_pix/<eye>_y_pix: 2D gaze in screen pixels (screen
    trackers only); <eye>_x_dva/<eye>_y_dva: the gaze direction's azimuth (+ right) and its
    elevation negated (+ down), degrees. Samples an eye has no valid gaze in are NaN."""
    cols = recording.columns()
    info = recording.info
    frame = {"time": cols["time_ns"].astype(np.float64) / 1e6}
    pixel, position = [], []
    valid_code = 0  # STATUS_NAMES[0] == "valid"
    for eye in ("left", "right", "combined"):
        status = cols.get(f"{eye}_status")
        if status is None:
            continue
        invalid = status != valid_code
        if info["plane"] == "screen pixels" and f"{eye}_plane_x" in cols:
            for axis in ("x", "y"):
                v = cols[f"{eye}_plane_{axis}"].astype(np.float64)
                v[invalid] = np.nan
                frame[f"{eye}_{axis}_pix"] = v
                pixel.append(f"{eye}_{axis}_pix")
        if f"{eye}_direction_x" in cols:
            x = cols[f"{eye}_direction_x"].astype(np.float64)
            y = cols[f"{eye}_direction_y"].astype(np.float64)
            z = cols[f"{eye}_direction_z"].astype(np.float64)
            azimuth = np.degrees(np.arctan2(x, -z))
            elevation = np.degrees(np.arctan2(y, np.hypot(x, -z)))
            azimuth[invalid] = np.nan
            elevation[invalid] = np.nan
            frame[f"{eye}_x_dva"] = azimuth
            frame[f"{eye}_y_dva"] = -elevation
            position += [f"{eye}_x_dva", f"{eye}_y_dva"]
    # pymovements nests 2 (monocular), 4 (binocular) or 6 (with the cyclopean eye) components.
    for names in (pixel, position):
        if len(names) not in (0, 2, 4, 6):
            del names[2:]
    kwargs = {"time_column": "time", "time_unit": "ms"}
    if pixel:
        kwargs["pixel_columns"] = pixel
    if position:
        kwargs["position_columns"] = position
    return pd.DataFrame(frame), kwargs


def _experiment(pm, recording):
    screen = recording.info.get("screen")
    rate = recording.info.get("declared_rate_hz")
    if not screen:
        return None
    return pm.Experiment(screen_width_px=screen["width_px"], screen_height_px=screen["height_px"],
                         screen_width_cm=screen["width_m"] * 100, screen_height_cm=screen["height_m"] * 100,
                         distance_cm=screen["distance_m"] * 100, origin="upper left",
                         sampling_rate=rate if rate and not math.isnan(rate) else None)


def to_pymovements(recording, experiment=None):
    """The recording as a pymovements GazeDataFrame (pymovements_frame's layout; an Experiment from
    the recording's screen where it has one and none is given). Raises ImportError where
    pymovements is not installed."""
    try:
        import pymovements as pm
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("regard.to_pymovements needs pymovements (pip install pymovements)") from e
    frame, kwargs = pymovements_frame(recording)
    if experiment is None:
        experiment = _experiment(pm, recording)
    if hasattr(pm.gaze, "from_pandas"):
        return pm.gaze.from_pandas(frame, experiment=experiment, **kwargs)
    import polars as pl
    kwargs.pop("time_unit", None)
    return pm.GazeDataFrame(pl.from_pandas(frame), experiment=experiment, **kwargs)
