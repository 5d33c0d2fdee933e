"""DataFrames from the columns the compiled module hands over.

Sample columns arrive as read-only numpy views of the C++ recording; pandas keeps them as views
(``copy=False``; the frame's blocks are not consolidated), so a DataFrame of a multi-gigabyte
recording costs no second copy of its samples.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import _regard


def categorical(codes: np.ndarray, categories) -> pd.Categorical:
    """A Categorical over integer codes without copying them (codes as signed integers of their size)."""
    signed = {1: np.int8, 2: np.int16, 4: np.int32, 8: np.int64}[codes.dtype.itemsize]
    dtype = pd.CategoricalDtype(list(categories), ordered=False)
    return pd.Categorical.from_codes(codes.view(signed), dtype=dtype)


def samples_frame(columns, time: str = "ns") -> pd.DataFrame:
    """The sample columns (name, view, kind, categories) as a DataFrame; time "ns" (int64 column
    time_ns) or "datetime" (datetime64[ns] column time)."""
    data = {}
    for name, values, kind, categories in columns:
        if kind == "time":
            if time == "datetime":
                data["time"] = values.view("datetime64[ns]")
            else:
                data[name] = values
        elif kind == "status":
            data[name] = categorical(values, _regard.STATUS_NAMES)
        elif kind == "label":
            data[name] = categorical(values, categories)
        else:
            data[name] = values
    return pd.DataFrame(data, copy=False)


# events.tsv's text columns; the rest are numbers (int64 for the sample indices and nanoseconds).
TEXT_COLUMNS = ("trial_type", "frame", "object", "por_status", "trial", "condition")


def events_frame(columns: dict, attrs: dict | None = None) -> pd.DataFrame:
    """events.tsv's columns (in its order) as a DataFrame; missing text is None."""
    frame = pd.DataFrame({k: (np.array(v, dtype=object) if k in TEXT_COLUMNS else v) for k, v in columns.items()},
                         copy=False)
    if attrs:
        frame.attrs.update(attrs)
    return frame


def events_columns(events) -> dict:
    """The columns of an events DataFrame (or a dict of columns) for the compiled module."""
    if isinstance(events, pd.DataFrame):
        return {str(k): events[k].to_numpy() for k in events.columns}
    if isinstance(events, dict):
        return {str(k): (v.to_numpy() if isinstance(v, pd.Series) else v) for k, v in events.items()}
    raise TypeError(f"events: expected a DataFrame of events.tsv's columns, got {type(events).__name__}")


def recording_start(events, default: int = 0) -> int:
    """The time (ns) of the recording's first sample, that onset counts from: the frame's
    attrs["recording_start_ns"] where regard made it, else the first event's start less its onset."""
    if isinstance(events, pd.DataFrame):
        start = events.attrs.get("recording_start_ns")
        if start is not None:
            return int(start)
        if len(events) and "onset" in events and "start_ns" in events:
            return int(events["start_ns"].iloc[0]) - int(round(float(events["onset"].iloc[0]) * 1e9))
    return default
