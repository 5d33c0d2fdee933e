"""Shared fixtures: the shared recordings (REGARD_DATA_DIR, default ../shared/data), the regard
command built beside the module (REGARD_CLI), and running it."""
from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("REGARD_SOURCE_DIR", Path(__file__).resolve().parents[2]))
DATA = Path(os.environ.get("REGARD_DATA_DIR", SOURCE.parent / "shared" / "data"))


def data_file(relative: str) -> Path:
    """A file of the shared data; the test is skipped (not failed) where the data is absent."""
    path = DATA / relative
    if not path.exists():
        pytest.skip(f"shared data not here: {path}")
    return path


@pytest.fixture(scope="session")
def cli():
    """Runs the regard command; returns its stdout (and fails the test with its stderr on error)."""
    exe = os.environ.get("REGARD_CLI")
    if not exe:
        pytest.skip("REGARD_CLI is not set (ctest sets it)")

    def run(*args, check=True) -> subprocess.CompletedProcess:
        env = dict(os.environ, REGARD_PROGRESS="off")
        done = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, env=env)
        if check and done.returncode != 0:
            pytest.fail(f"regard {' '.join(map(str, args))} failed ({done.returncode}):\n{done.stderr}")
        return done

    run.json = lambda *args: json.loads(run(*args).stdout)
    return run


@pytest.fixture(scope="session")
def demo_recording(tmp_path_factory, cli) -> Path:
    """The demo's simulated Tobii Glasses 3 recording (30 s at 100 Hz, planted fixations)."""
    path = tmp_path_factory.mktemp("demo") / "gazedata.gz"
    cli("simulate", path, "--format", "tobii-g3", "--duration", 30, "--rate", 100, "--noise", 0.05, "--seed", 1)
    return path
