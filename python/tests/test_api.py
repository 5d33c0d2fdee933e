"""The binding's own behaviour: errors as Python exceptions carrying regard's message, long calls
that release the GIL, progress callbacks (and a tqdm-like bar), and the stub that IDEs read."""
from __future__ import annotations

import ast
import inspect
import re
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import regard
from regard import _regard


def test_a_bad_row_raises_a_parse_error_naming_file_line_and_column(tmp_path, demo_recording):
    rec = regard.read(demo_recording)
    table = tmp_path / "gaze.tsv"
    rows = ["time\tx\ty"] + [f"{i * 2}\t{i}\t{i}" for i in range(20)]
    rows[7] = "12\tabc\t3"
    table.write_text("\n".join(rows) + "\n")
    mapping = tmp_path / "m.yaml"
    mapping.write_text("delimiter: tab\ntime: {column: time, unit: ms}\nplane: screen_pixels\n"
                       "eyes:\n  combined: {x: x, y: y}\n")
    with pytest.raises(regard.ParseError) as caught:
        regard.read(table, mapping=mapping)
    message = str(caught.value)
    assert "gaze.tsv:8" in message and "'x'" in message and "abc" in message
    assert isinstance(caught.value, ValueError) and isinstance(caught.value, regard.Error)
    skipped = regard.read(table, mapping=mapping, on_malformed="skip")
    assert len(skipped) == 19 and any("skip" in w or "malformed" in w for w in skipped.info["warnings"])
    assert len(rec) == 3000


def test_missing_files_and_bad_options(tmp_path):
    with pytest.raises(regard.NotFoundError, match="nothing.csv"):
        regard.read(tmp_path / "nothing.csv")
    with pytest.raises(regard.InvalidArgumentError, match="on_malformed"):
        regard.read(tmp_path / "nothing.csv", on_malformed="ignore")
    with pytest.raises(regard.InvalidArgumentError, match="distance_m"):
        regard.read(tmp_path / "x", screen={"width_m": 0.5})


@pytest.fixture(scope="module")
def long_recording(cli, tmp_path_factory) -> Path:
    """An hour at 200 Hz (720,000 samples): reading it takes long enough to see other threads run."""
    path = tmp_path_factory.mktemp("long") / "long.gz"
    cli("simulate", path, "--format", "tobii-g3", "--duration", 3600, "--rate", 200, "--seed", 2)
    return path


def test_long_calls_release_the_gil(long_recording):
    path = long_recording
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    worker = threading.Thread(target=count)
    worker.start()
    try:
        start = time.perf_counter()
        rec = regard.read(path)
        regard.detect(rec, preset="tobii-glasses")
        end = time.perf_counter()
    finally:
        stop.set()
        worker.join()
    assert end - start > 0.2
    inside = [t for t in ticks if start + 0.02 < t < end - 0.02]
    # The other thread ran during the calls (about a tick a millisecond on an idle machine); with
    # the GIL held inside them it could not run at all until they returned.
    assert len(inside) >= 10, (len(inside), end - start)


def test_progress_callback_and_a_tqdm_like_bar(long_recording):
    path = long_recording
    calls = []
    regard.read(path, progress=lambda stage, done, total: calls.append((stage, done, total)))
    assert calls and all(str(path) in c[0] for c in calls)
    assert all(b[1] >= a[1] for a, b in zip(calls, calls[1:]))

    class Bar:  # what regard uses of tqdm's interface
        def __init__(self):
            self.n, self.total, self.desc = 0, None, ""

        def update(self, step):
            self.n += step

        def set_description_str(self, desc, refresh=True):
            self.desc = desc

    bar = Bar()
    regard.read(path, progress=bar)
    assert bar.n > 0 and bar.total and str(path) in bar.desc


def test_an_exception_in_the_callback_comes_back_after_the_call(long_recording):
    path = long_recording

    def fail(stage, done, total):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        regard.read(path, progress=fail)


def stub_functions(path: Path) -> dict[str, list[str]]:
    """The stub's top-level functions and classes: name -> parameter names (classes: their methods)."""
    tree = ast.parse(path.read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            out[node.name] = [a.arg for a in node.args.args + node.args.kwonlyargs]
        elif isinstance(node, ast.ClassDef):
            out[node.name] = [n.name for n in node.body if isinstance(n, ast.FunctionDef)]
        elif isinstance(node, (ast.AnnAssign,)):
            out[node.target.id] = []
    return out


def native_signature(fn) -> list[str]:
    """Parameter names from pybind11's docstring signature: name(a: T, b: U = ...) -> R."""
    first = (fn.__doc__ or "").splitlines()[0]
    inside = first[first.index("(") + 1:first.rindex(") ->")]
    return [p.split(":")[0].strip() for p in re.split(r",\s*(?![^\[]*\])", inside) if p.strip()]


def test_the_stub_matches_the_compiled_module():
    stub = stub_functions(Path(_regard.__file__).with_name("_regard.pyi"))
    public = {n for n in dir(_regard) if not n.startswith("__")}
    stub = {n: v for n, v in stub.items() if not n.startswith("__")}
    assert public == set(stub), (public ^ set(stub))
    for name in public:
        obj = getattr(_regard, name)
        if inspect.isbuiltin(obj):
            assert native_signature(obj) == stub[name], name
        elif inspect.isclass(obj) and not issubclass(obj, BaseException):
            # The methods pybind11 defined (a class without a constructor keeps object's __init__).
            methods = {m for m, v in vars(obj).items() if type(v).__name__ == "instancemethod"}
            assert methods <= set(stub[name]), (name, methods - set(stub[name]))


def test_every_public_name_is_documented():
    for name in regard.__all__:
        obj = getattr(regard, name)
        if callable(obj) and not isinstance(obj, tuple):
            assert (obj.__doc__ or "").strip(), name
