"""regard from Python: eye-tracking recordings as pandas DataFrames, viewing events, points of
regard in a 3D scene, Attention Textures as numpy arrays, and whole studies.

    import regard
    rec = regard.read("gaze_positions.csv")          # any reader of `regard formats`
    samples = rec.to_pandas()                         # one column per field, no copy of the samples
    events = regard.detect(rec, preset="tobii-ivt")   # events.tsv's columns
    scene = regard.Scene("room.glb", targets=["Poster*"])
    located = regard.locate(events, scene, head_fixed=True)
    baked = regard.bake(scene, located)
    baked.textures["Poster1"]                         # seconds of attention per texel
    baked.write("attention/")                         # EXR, PNG and scene_attention.glb

Errors are regard.Error (subclasses per kind) with regard's own message: the file, the line or
key, and what was expected. Long calls release the GIL and take an optional ``progress``: a
callable ``progress(stage, done, total)`` or a tqdm bar.
"""
from __future__ import annotations

import json as _json
import os as _os
from pathlib import Path as _Path
from typing import Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np
import pandas as pd

from . import _frames
from . import _regard
from ._regard import (CLASS_NAMES, STATUS_NAMES, Error, InternalError, InvalidArgumentError, IoError,
                      NotFoundError, ParseError, Scene, UnsupportedError, detect_format, formats, read_exr)

__version__ = _regard.__version__

# The image exports' module (OpenImageIO) and the video module (FFmpeg) beside this package when
# installed; the build tree's modules know their own paths.
_here = _Path(__file__).resolve().parent
for _module, _env in (("libregard_image_io.so", "REGARD_IMAGE_IO"), ("libregard_video_io.so", "REGARD_VIDEO_IO")):
    if (_here / _module).exists():
        _os.environ.setdefault(_env, str(_here / _module))

__all__ = [
    "Bake", "CLASS_NAMES", "Error", "InternalError", "InvalidArgumentError", "IoError", "NotFoundError",
    "ParseError", "Recording", "STATUS_NAMES", "Scene", "StudyResult", "UnsupportedError", "agreement",
    "bake", "classify", "detect", "detect_format", "formats", "locate", "presets", "read", "read_events",
    "pymovements_frame", "read_exr", "run_study", "to_pymovements", "write_events",
]

PathLike = Union[str, _os.PathLike]
Progress = Union[None, Callable[[str, float, float], object], object]


def _progress(progress: Progress):
    """A callable (stage, done, total) for the compiled module: the user's callable as it is, or a
    tqdm bar (anything with update() and a total) driven by it."""
    if progress is None or not hasattr(progress, "update"):
        return progress
    bar = progress

    def update(stage: str, done: float, total: float) -> None:
        if total and getattr(bar, "total", None) != total:
            bar.total = total
        if hasattr(bar, "set_description_str") and getattr(bar, "desc", None) != stage:
            bar.set_description_str(stage, refresh=False)
        step = done - getattr(bar, "n", 0)
        if step > 0:
            bar.update(step)

    return update


class Recording:
    """One recording as regard reads it (regard.read). Its samples are columns of the C++ recording:
    ``columns()`` and ``to_pandas()`` are views of them, not copies, alive as long as any view is.

    Conventions (docs/formats.md): time in int64 nanoseconds on the recording's clock
    (``info["clock"]``); per eye (left, right, combined) a status and the fields its tracker gives:
    origin (m) and unit direction in the head frame (+X right, +Y up, -Z forward), 2D gaze on
    ``info["plane"]``, pupil in ``info["pupil_unit"]``, eyelid openness 0..1. Missing values are NaN;
    an eye's status says why (STATUS_NAMES)."""

    def __init__(self, native: "_regard._Recording"):
        self._native = native

    def __len__(self) -> int:
        return len(self._native)

    def __repr__(self) -> str:
        i = self.info
        return f"<regard.Recording {i['source_file']}: {len(self)} samples, {i['format']}>"

    @property
    def info(self) -> dict:
        """What the file says and what the reader did: format, device, source_file, clock,
        declared_rate_hz, pupil_unit, plane, screen, head_frame, imu_frame, conversions, warnings."""
        return self._native.info

    @property
    def nbytes(self) -> int:
        """Bytes the sample columns hold."""
        return self._native.bytes

    def columns(self) -> dict[str, np.ndarray]:
        """The sample columns as read-only numpy views, by name (time_ns, left_status, left_origin_x,
        ..., combined_direction_z, vendor_por_x, confidence, label_<name>). Statuses and labels are
        integer codes: into STATUS_NAMES, and into the label's own dictionary."""
        return {name: values for name, values, _, _ in self._native.columns()}

    def to_pandas(self, time: str = "ns") -> pd.DataFrame:
        """The samples as a DataFrame, one column per field, views of the recording's columns (no
        copy). time="ns": an int64 column time_ns; time="datetime": a datetime64[ns] column time
        (nanoseconds on the recording's clock, which is not always the calendar's). Statuses and
        labels are Categoricals."""
        if time not in ("ns", "datetime"):
            raise InvalidArgumentError(f"time: expected 'ns' or 'datetime', got {time!r}")
        frame = _frames.samples_frame(self._native.columns(), time=time)
        frame.attrs.update({"source_file": self.info["source_file"], "format": self.info["format"]})
        return frame

    def quality(self) -> dict:
        """The data-quality figures of `regard inspect --json`: samples, duration, timestamps (rate,
        gaps, anomalies), per eye loss and precision (RMS-S2S and SD, degrees), head poses, markers."""
        return _json.loads(self._native.quality())

    def markers(self) -> pd.DataFrame:
        """Messages, trial boundaries and other logged happenings: time_ns, kind, text."""
        return pd.DataFrame(self._native.markers())

    def head_poses(self) -> pd.DataFrame:
        """world_from_head over time where the file has it: time_ns, translation tx..tz (m) and
        rotation qw..qz."""
        return pd.DataFrame(self._native.head_poses())

    def vendor_events(self) -> pd.DataFrame:
        """The events the vendor's software detected, as reported: kind, eye, start_ns, end_ns and
        the figures the vendor gives (NaN where not)."""
        return pd.DataFrame(self._native.vendor_events())


def read(path: PathLike, format: Optional[str] = None, mapping: Optional[PathLike] = None, *,
         on_malformed: str = "error", min_confidence: float = 0.6, closed_openness: float = 0.1,
         screen: Optional[Mapping[str, float]] = None, companions: bool = True, non_monotonic: str = "warn",
         duplicates: str = "warn", clock_jumps: str = "warn", progress: Progress = None) -> Recording:
    """Reads a recording (plain or .gz), or a vendor's export folder.

    format: a reader of regard.formats() (None: detected from the file's content); mapping: the YAML
    column mapping of the "delimited" reader (docs/formats.md); on_malformed: "error" or "skip" (and
    report in info["warnings"]); min_confidence: Pupil's confidence threshold; closed_openness: eyelid
    openness below which an eye is closed; screen: {width_m, height_m, width_px, height_px,
    distance_m} for pixels to degrees; companions: read the vendor's files beside it (blinks, IMU);
    non_monotonic and duplicates: "warn", "error" or "repair"; clock_jumps: "warn" or "error"."""
    native = _regard._read(_os.fspath(path), format or "", _os.fspath(mapping) if mapping else "", on_malformed,
                           min_confidence, closed_openness, dict(screen) if screen is not None else None, companions,
                           non_monotonic, duplicates, clock_jumps, _progress(progress))
    return Recording(native)


def presets() -> pd.DataFrame:
    """The detector presets: name, method and the source of their settings (docs/fixations.md)."""
    return pd.DataFrame(_regard._PRESETS, columns=["name", "source", "method"])[["name", "method", "source"]]


def _assignments(options: Optional[Mapping[str, object]], kwargs: Mapping[str, object]) -> list[str]:
    merged = dict(options or {})
    merged.update(kwargs)
    out = []
    for key, value in merged.items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        out.append(f"{key}={value}")
    return out


def _detect(recording: Recording, method, preset, frame, eyes, vendor_blinks, options, kwargs):
    if not isinstance(recording, Recording):
        raise TypeError(f"recording: expected a regard.Recording (regard.read), got {type(recording).__name__}")
    return _regard._detect(recording._native, method or "", preset or "", _assignments(options, kwargs),
                           frame or "", eyes, vendor_blinks)


def detect(recording: Recording, preset: Optional[str] = None, method: Optional[str] = None, *,
           frame: Optional[str] = None, eyes: str = "mean", vendor_blinks: bool = True,
           options: Optional[Mapping[str, object]] = None, **kwargs) -> pd.DataFrame:
    """Viewing events (fixations, saccades, PSOs, pursuits, blinks) as a DataFrame with events.tsv's
    columns, equal to what `regard events` writes for the same settings.

    preset: a name of regard.presets(); method: ivt, idt, ivdt, adaptive or dwell (default: the
    preset's, else ivt); frame: "head" or "world" (default: world where the recording has head
    poses); eyes: mean, left, right or combined. Options override the preset's, by the names of
    `regard events --set` (``threshold_deg_s=50``; nested ones through ``options={"blinks.margin_ms":
    20}``). The frame's attrs hold the method, every option's value, warnings and recording_start_ns."""
    columns, _, info = _detect(recording, method, preset, frame, eyes, vendor_blinks, options, kwargs)
    return _frames.events_frame(columns, info)


def classify(recording: Recording, preset: Optional[str] = None, method: Optional[str] = None, *,
             frame: Optional[str] = None, eyes: str = "mean", vendor_blinks: bool = True,
             options: Optional[Mapping[str, object]] = None, **kwargs) -> pd.Series:
    """Each sample's class (CLASS_NAMES: unclassified, fixation, saccade, pursuit, blink, pso) as a
    categorical Series, by the detector regard.detect() runs with the same arguments."""
    _, labels, _ = _detect(recording, method, preset, frame, eyes, vendor_blinks, options, kwargs)
    return pd.Series(_frames.categorical(labels, CLASS_NAMES), name="class")


def agreement(recording: Recording, preset: Optional[str] = None, method: Optional[str] = None, *,
              labels: Optional[str] = None, vendor: bool = False, events: Optional[pd.DataFrame] = None,
              frame: Optional[str] = None, eyes: str = "mean", vendor_blinks: bool = True,
              options: Optional[Mapping[str, object]] = None, **kwargs) -> pd.DataFrame:
    """A detector against one reference — a label column of the recording (``labels="label"``; the
    Andersson et al. 2017 coding), the vendor's own fixations (``vendor=True``) or another events
    DataFrame of the same recording (``events=...``) — class by class: sample-wise Cohen's kappa and
    Hooge et al. (2018)'s event F1, as `regard agreement --json` reports them."""
    reference = _frames.events_columns(events) if events is not None else None
    rows = _regard._agreement(recording._native, method or "", preset or "", _assignments(options, kwargs),
                              frame or "", eyes, vendor_blinks, labels or "", vendor, reference)
    return pd.DataFrame(rows).set_index("class") if rows else pd.DataFrame(
        columns=["kappa", "reference_samples", "reference_samples_agreeing", "reference_events", "detected_events",
                 "matched", "precision", "recall", "f1", "onset_rms_samples", "offset_rms_samples"])


def read_events(path: PathLike) -> pd.DataFrame:
    """An events.tsv (regard events, regard gaze, a study's participants) as regard.detect() gives
    events. Errors name the file, the line and the column."""
    columns, start = _regard._read_events(_os.fspath(path))
    return _frames.events_frame(columns, {"recording_start_ns": start, "source_file": _os.fspath(path)})


def write_events(events: pd.DataFrame, path: PathLike, recording_start_ns: Optional[int] = None) -> None:
    """Writes events as events.tsv (atomically: a half-written file never appears). onset counts from
    recording_start_ns (default: the frame's own, see regard.detect())."""
    start = _frames.recording_start(events) if recording_start_ns is None else int(recording_start_ns)
    _regard._write_events(_frames.events_columns(events), start, _os.fspath(path))


def locate(events: pd.DataFrame, scene: Optional[Scene] = None, method: str = "raycast", *, eye: str = "cyclopean",
           cone_deg: float = 0.0, max_depth_m: float = 10.0, precision_deg: float = 0.5, head_fixed: bool = False,
           animation_start_s: float = 0.0, loop: bool = False,
           object_poses: Optional[PathLike] = None) -> pd.DataFrame:
    """The 3D point of regard of each fixation and pursuit (and dwell sample), as `regard gaze`
    places them: a new events DataFrame with the por_*, object, uv_*, local_*, depth_* and por_status
    columns filled; attrs["locate"] counts located, on_object, no_hit, back_face and the rest.

    method: raycast (the ray's first hit), vergence (where the eyes' rays meet; no scene needed) or
    hybrid; eye: the ray that lands (cyclopean, left, right); cone_deg: a miss within this angle goes
    to the nearest target; head_fixed: the head frame is the world frame. With the scene's targets
    given as patterns, other nodes only occlude."""
    start = _frames.recording_start(events)
    columns, summary = _regard._locate(_frames.events_columns(events), scene, method, eye, cone_deg, max_depth_m,
                                       precision_deg, head_fixed, animation_start_s, loop,
                                       _os.fspath(object_poses) if object_poses else "", start)
    attrs = dict(events.attrs) if isinstance(events, pd.DataFrame) else {}
    attrs.update({"recording_start_ns": start, "locate": summary})
    return _frames.events_frame(columns, attrs)


class Bake:
    """Attention Textures of a scene's targets (regard.bake): ``textures[name]`` is a float32
    (resolution, resolution) array of seconds of attention per texel, row 0 at v = 0 (the EXR's
    layout); with several viewers, ``viewers[id]`` holds each one's."""

    def __init__(self, native: "_regard._Baked"):
        self._native = native
        self.textures: dict[str, np.ndarray] = native.textures()
        self.viewers: dict[str, dict[str, np.ndarray]] = {}
        if len(native.viewer_names) > 1:
            self.viewers = {n: native.viewer_textures(i) for i, n in enumerate(native.viewer_names)}

    def __repr__(self) -> str:
        return f"<regard.Bake {len(self.textures)} targets, {self.stats['painted']} events painted>"

    @property
    def stats(self) -> dict:
        """events (with a point of regard), painted, texel_updates, visibility_rays, shadow_maps."""
        return self._native.stats

    @property
    def backend(self) -> str:
        return self._native.backend

    @property
    def warnings(self) -> list[str]:
        return self._native.warnings

    def _write(self, dir: PathLike, viewer: Optional[str], colormap: str, scale: str, percentile: float,
               absolute_s: float, dilate_texels: int, emissive: bool) -> list[int]:
        index = -1 if viewer is None else self._native.viewer_names.index(viewer)
        return self._native.write(_os.fspath(dir), index, colormap, scale, percentile, absolute_s, dilate_texels,
                                  emissive)

    def write(self, dir: PathLike, *, colormap: str = "viridis", scale: str = "max", percentile: float = 99.0,
              absolute_s: float = 0.0, dilate_texels: int = 4, glb: bool = True, per_viewer: bool = False) -> None:
        """What `regard bake --out DIR` writes: per target <name>.exr (raw float32) and <name>.png
        (coloured on one scale: max, percentile or absolute seconds), and scene_attention.glb (each
        heat map an emissive layer over its target's material); per_viewer: also viewers/<id>/."""
        written = self._write(dir, None, colormap, scale, percentile, absolute_s, dilate_texels, glb)
        if glb:
            self._native.write_glb(_os.fspath(dir), written, _os.fspath(_Path(dir) / "scene_attention.glb"))
        if per_viewer:
            for name in self._native.viewer_names:
                self._write(_Path(dir) / "viewers" / name, name, colormap, scale, percentile, absolute_s,
                            dilate_texels, False)

    def write_exr(self, dir: PathLike) -> None:
        """The raw textures (and their coloured PNGs beside them, as regard bake writes both)."""
        self.write(dir, glb=False)

    write_png = write_exr

    def write_glb(self, path: PathLike, **colors) -> None:
        """The heat-mapped scene alone, at `path` (.glb or .gltf); its layers are written beside it."""
        folder = _Path(path).parent
        written = self._write(folder, None, colors.get("colormap", "viridis"), colors.get("scale", "max"),
                              colors.get("percentile", 99.0), colors.get("absolute_s", 0.0),
                              colors.get("dilate_texels", 4), True)
        self._native.write_glb(_os.fspath(folder), written, _os.fspath(path))


def bake(scene: Scene, events: Union[pd.DataFrame, Sequence[pd.DataFrame], Mapping[str, pd.DataFrame]], *,
         resolution: int = 512, near_m: float = 0.5, max_resolution: int = 2048, kernel: str = "gaussian",
         theta_deg: float = 1.0, cutoff_sigmas: float = 3.0, visibility: str = "exact", backend: str = "cpu",
         jobs: int = 0, animation_start_s: float = 0.0, loop: bool = False, object_poses: Optional[PathLike] = None,
         progress: Progress = None) -> Bake:
    """Bakes located events (regard.locate) into one Attention Texture per target of `scene`, as
    `regard bake` does: the same settings give the same texels. events: one DataFrame, or several
    (a list, or a dict by viewer id), summed.

    resolution: texels per side (0: per target from its area and near_m); kernel: gaussian (3D, the
    paper's) or cone; theta_deg: the spread's angular radius (1 sigma); cutoff_sigmas: nothing beyond;
    visibility: exact (a ray per eye and texel), shadowmap or none; backend: cpu or gl; jobs:
    threads (0: one per core; a given count gives the same result to the last bit)."""
    if isinstance(events, pd.DataFrame):
        named = {"events": events}
    elif isinstance(events, Mapping):
        named = dict(events)
    else:
        named = {f"viewer-{i + 1}": e for i, e in enumerate(events)}
    native = _regard._bake(scene, [_frames.events_columns(e) for e in named.values()], list(named), resolution,
                           near_m, max_resolution, kernel, theta_deg, cutoff_sigmas, visibility, backend, jobs,
                           animation_start_s, loop, _os.fspath(object_poses) if object_poses else "",
                           _progress(progress))
    return Bake(native)


class StudyResult:
    """What regard.run_study() leaves: ``out`` (the results folder), ``participants`` (one row each:
    status ok or failed, error, counts, caching), ``tables`` (results/tables/*.csv as DataFrames, by
    name: participants, objects, trials, subgroup_objects, similarity, ...), and ``run`` (run.json)."""

    def __init__(self, summary: dict, with_summary: bool = True):
        self.out = _Path(summary["out"])
        self.study_hash: str = summary["study_hash"]
        self.failed: int = summary["failed"]
        self.summary_cached: bool = summary["summary_cached"]
        self.report: str = summary["report"]
        self.participants = pd.DataFrame(summary["participants"])
        # A stage run makes no summary: none of a previous run's is read as if it were its own.
        self.tables: dict[str, pd.DataFrame] = {}
        for path in sorted((self.out / "tables").glob("*.csv")) if with_summary else []:
            self.tables[path.stem] = pd.read_csv(path, float_precision="round_trip")
        run = self.out / "run.json"
        self.run: dict = _json.loads(run.read_text()) if with_summary and run.exists() else {}

    def __repr__(self) -> str:
        return f"<regard.StudyResult {self.out}: {len(self.participants)} participants, {self.failed} failed>"


def run_study(path: PathLike, out: Optional[PathLike] = None, *, jobs: int = 0, strict: bool = False,
              participants: Optional[Sequence[str]] = None, stage: Optional[str] = None, summary_only: bool = False,
              bake_jobs: int = 0, progress: Progress = None) -> StudyResult:
    """`regard run` on a study file: every participant's events, points of regard and textures (cached
    by content), then subgroups, comparisons, tables and reports. out: the output folder (default:
    the study's); jobs: participants side by side (0: one per core); strict: stop at the first
    participant that fails. A failed participant is marked in participants (status, error), as
    `regard run` marks it.

    The pieces a scheduler runs (docs/cluster.md): participants and stage ("events", "gaze", "bake"
    or "report") run only those participants' stages, up to the one named, locking only their folders,
    with no summary; summary_only runs no stage and makes the summary from what they left;
    bake_jobs fixes each bake's threads (the same count gives the same textures to the last bit)."""
    summary = _regard._run_study(_os.fspath(path), _os.fspath(out) if out else "", jobs, strict,
                                 list(participants or []), stage or "", summary_only, bake_jobs, _progress(progress))
    return StudyResult(summary, with_summary=not (participants or stage))


from ._pymovements import pymovements_frame, to_pymovements  # noqa: E402
