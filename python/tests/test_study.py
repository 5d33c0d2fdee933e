"""regard.run_study() runs `regard run`: the same tables as the command on the same study, its
participants' outcomes as a DataFrame, and a participant whose recording is broken marked failed
exactly as the command marks it."""
from __future__ import annotations

import shutil

import pandas as pd
import pytest

import regard


@pytest.fixture(scope="module")
def study(cli, tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    cli("synth-scene", root / "shelf.glb", "--bays", 1, "--products", 8, "--seed", 3)
    cli("simulate-study", "--scene", root / "shelf.glb", "--out", root / "study", "--per-group", 2, "--duration", 8,
        "--seed", 3)
    return root / "study" / "study.yaml"


def test_run_study_gives_the_commands_tables(study, cli, tmp_path):
    cli("run", study, "--out", tmp_path / "cli")
    calls = []
    result = regard.run_study(study, out=tmp_path / "py", progress=lambda *a: calls.append(a))
    assert result.failed == 0 and not result.summary_cached
    assert sorted(result.tables) == ["objects", "participants", "similarity", "subgroup_objects", "trials"]
    for name in result.tables:
        ours = (tmp_path / "py" / "tables" / f"{name}.csv").read_bytes()
        assert ours == (tmp_path / "cli" / "tables" / f"{name}.csv").read_bytes(), name
    table = result.tables["participants"]
    assert list(result.participants["participant"]) == list(table["participant"])
    assert (result.participants["status"] == "ok").all()
    merged = result.participants.merge(table, on="participant", suffixes=("", "_table"))
    for column in ("samples", "fixations", "located", "on_object"):
        assert (merged[column] == merged[f"{column}_table"]).all(), column
    assert calls and {c[0].split()[0] for c in calls} >= {"events", "bake"}
    assert calls[-1][1] == calls[-1][2]
    assert result.run["comparisons"][0]["comparison"] == "experts-vs-novices"
    again = regard.run_study(study, out=tmp_path / "py")
    assert again.summary_cached and again.participants["bake_cached"].all()


def test_a_broken_recording_fails_its_participant_only(study, cli, tmp_path):
    copy = tmp_path / "study"
    shutil.copytree(study.parent, copy)
    shutil.copy(study.parent.parent / "shelf.glb", tmp_path / "shelf.glb")
    broken = copy / "novice-02" / "gazedata.gz"
    broken.write_bytes(broken.read_bytes()[:200])
    result = regard.run_study(copy / "study.yaml", out=tmp_path / "py")
    assert result.failed == 1
    row = result.participants.set_index("participant").loc["novice-02"]
    assert row["status"] == "failed" and "gazedata.gz" in row["error"]
    ok = result.participants[result.participants["participant"] != "novice-02"]
    assert (ok["status"] == "ok").all()
    cli("run", copy / "study.yaml", "--out", tmp_path / "cli", check=False)
    ours = pd.read_csv(tmp_path / "py" / "tables" / "participants.csv")
    theirs = pd.read_csv(tmp_path / "cli" / "tables" / "participants.csv")
    pd.testing.assert_frame_equal(ours, theirs)
    with pytest.raises(regard.Error, match="strict|novice-02"):
        regard.run_study(copy / "study.yaml", out=tmp_path / "strict", strict=True)


def test_a_study_file_with_a_typo_names_the_key(tmp_path, study):
    bad = tmp_path / "study.yaml"
    bad.write_text(study.read_text().replace("pipeline:", "pipline:"))
    with pytest.raises(regard.Error, match="pipline"):
        regard.run_study(bad, out=tmp_path / "out")


def test_stage_runs_then_the_summary_alone_give_the_whole_runs_tables(study, tmp_path):
    whole = regard.run_study(study, out=tmp_path / "whole")
    ids = list(whole.participants["participant"])
    for stage in ("events", "gaze", "bake", "report"):
        for pid in ids:
            part = regard.run_study(study, out=tmp_path / "staged", participants=[pid], stage=stage)
            assert list(part.participants["participant"]) == [pid] and part.tables == {}
    staged = regard.run_study(study, out=tmp_path / "staged", summary_only=True)
    assert staged.participants["bake_cached"].all() and staged.participants["report_cached"].all()
    for name, table in whole.tables.items():
        pd.testing.assert_frame_equal(staged.tables[name], table)
    with pytest.raises(regard.InvalidArgumentError, match="--stage"):
        regard.run_study(study, out=tmp_path / "x", participants=[ids[0]], stage="bak")
