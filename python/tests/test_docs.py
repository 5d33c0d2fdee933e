"""docs/python.md's worked example, run as a doctest on the shared data."""
from __future__ import annotations

import doctest

import pytest

from conftest import DATA, SOURCE


def test_the_worked_example_prints_what_the_page_says(tmp_path):
    if not (DATA / "eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz").exists():
        pytest.skip(f"shared data not here: {DATA}")
    failures, tried = doctest.testfile(
        str(SOURCE / "docs/python.md"), module_relative=False, verbose=False,
        globs={"DATA": DATA, "EXAMPLES": SOURCE / "examples", "OUT": tmp_path},
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert tried >= 15
    assert failures == 0
