"""`cmake --install` gives a package that imports and writes its images from where it was
installed, without the build tree."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from conftest import SOURCE

CHECK = r"""
import os, sys
import regard
assert regard.__file__.startswith(sys.argv[1]), regard.__file__
assert os.environ["REGARD_IMAGE_IO"].startswith(sys.argv[1]), os.environ["REGARD_IMAGE_IO"]
scene = regard.Scene(sys.argv[2], targets=["Poster.A"])
print(scene.targets[0], len(regard.formats()))
"""


def test_cmake_install_gives_an_importable_package(tmp_path):
    build, cmake = os.environ.get("REGARD_BUILD_DIR"), os.environ.get("REGARD_CMAKE")
    if not build or not cmake:
        pytest.skip("REGARD_BUILD_DIR and REGARD_CMAKE are set by ctest")
    prefix = tmp_path / "prefix"
    subprocess.run([cmake, "--install", build, "--prefix", prefix], check=True, capture_output=True)
    site = prefix / f"lib/python{sys.version_info.major}.{sys.version_info.minor}/dist-packages"
    names = sorted(p.name for p in (site / "regard").iterdir())
    for name in ("libregard_image_io.so", "libregard_video_io.so", "_regard.pyi", "py.typed"):
        assert name in names
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "REGARD_IMAGE_IO", "REGARD_VIDEO_IO")}
    env["PYTHONPATH"] = str(site)
    done = subprocess.run([sys.executable, "-c", CHECK, str(site), str(SOURCE / "examples/room.gltf")], env=env,
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[0] == "Poster.A"
