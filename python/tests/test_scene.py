"""Points of regard and Attention Textures through Python equal `regard gaze` and `regard bake` on
the same inputs: the located events column for column, the textures texel for texel; the files
regard.Bake writes are those regard bake writes."""
from __future__ import annotations

import numpy as np
import pytest

import regard
from conftest import SOURCE
from test_events import assert_same_events

ROOM = SOURCE / "examples/room.gltf"
TARGETS = ["Poster.*", "Shelf"]


@pytest.fixture(scope="module")
def room_events(demo_recording, cli, tmp_path_factory):
    """The demo's fixations (tobii-ivt), and `regard gaze` + `regard bake` on them in the room."""
    out = tmp_path_factory.mktemp("room")
    events, por, attention = out / "events.tsv", out / "por.tsv", out / "attention"
    cli("events", demo_recording, "--preset", "tobii-ivt", "--out", events)
    target_args = [a for t in TARGETS for a in ("--targets", t)]
    cli("gaze", events, "--scene", ROOM, *target_args, "--head-fixed", "--method", "hybrid", "--out", por)
    cli("bake", "--scene", ROOM, "--events", por, *target_args, "--resolution", 128, "--out", attention)
    return {"events": events, "por": por, "attention": attention}


def test_scene_lists_its_targets():
    scene = regard.Scene(ROOM, targets=TARGETS)
    assert scene.targets == ["Poster.A", "Poster.B", "Poster.C", "Shelf"]
    assert set(scene.targets) <= set(scene.nodes)
    assert "4 targets" in repr(scene)


def test_locate_equals_regard_gaze(room_events, demo_recording):
    scene = regard.Scene(ROOM, targets=TARGETS)
    events = regard.detect(regard.read(demo_recording), preset="tobii-ivt")
    located = regard.locate(events, scene, "hybrid", head_fixed=True)
    assert_same_events(located, room_events["por"])
    summary = located.attrs["locate"]
    fixations = (located["trial_type"] == "fixation").sum()
    assert summary["total"] == fixations
    assert summary["located"] == located["por_x"].notna().sum()
    assert summary["on_object"] == located["object"].notna().sum()


def test_vergence_needs_no_scene(demo_recording):
    events = regard.detect(regard.read(demo_recording), preset="tobii-ivt")
    located = regard.locate(events, None, "vergence", head_fixed=True)
    assert located["por_status"].notna().sum() == located.attrs["locate"]["total"]
    with pytest.raises(regard.InvalidArgumentError, match="needs a scene"):
        regard.locate(events, None, "raycast")


def test_bake_equals_regard_bake_texel_for_texel(room_events, tmp_path):
    scene = regard.Scene(ROOM, targets=TARGETS)
    baked = regard.bake(scene, regard.read_events(room_events["por"]), resolution=128)
    assert sorted(baked.textures) == sorted(scene.targets)
    painted = 0
    for name, texture in baked.textures.items():
        expected, metadata = regard.read_exr(room_events["attention"] / f"{name}.exr")
        assert texture.shape == (128, 128) and texture.dtype == np.float32
        np.testing.assert_array_equal(texture, expected, err_msg=name)
        assert metadata["target"] == name
        painted += texture.max() > 0
    assert painted >= 2
    baked.write(tmp_path)
    written = sorted(p.name for p in tmp_path.iterdir())
    expected_files = sorted(p.name for p in room_events["attention"].iterdir())
    assert written == expected_files
    for name in baked.textures:
        again, _ = regard.read_exr(tmp_path / f"{name}.exr")
        np.testing.assert_array_equal(again, baked.textures[name])
        assert (tmp_path / f"{name}.png").read_bytes() == (room_events["attention"] / f"{name}.png").read_bytes()


def test_bake_sums_viewers_and_keeps_each(room_events, tmp_path):
    scene = regard.Scene(ROOM, targets=TARGETS)
    events = regard.read_events(room_events["por"])
    half = len(events) // 2
    baked = regard.bake(scene, {"a": events.iloc[:half], "b": events.iloc[half:]}, resolution=128, jobs=1)
    assert sorted(baked.viewers) == ["a", "b"]
    for name, total in baked.textures.items():
        np.testing.assert_allclose(baked.viewers["a"][name] + baked.viewers["b"][name], total, rtol=1e-6,
                                   atol=1e-9)
    baked.write(tmp_path, per_viewer=True, glb=False)
    assert (tmp_path / "viewers" / "a" / "Poster.A.exr").exists()
    assert not (tmp_path / "scene_attention.glb").exists()


def test_progress_reaches_the_total(room_events):
    scene = regard.Scene(ROOM, targets=TARGETS)
    calls = []
    regard.bake(scene, regard.read_events(room_events["por"]), resolution=64,
                progress=lambda stage, done, total: calls.append((stage, done, total)))
    assert calls and calls[-1][1] == calls[-1][2] > 0
    assert all(b[1] >= a[1] for a, b in zip(calls, calls[1:]))


def test_bake_refuses_events_without_points_of_regard(room_events):
    scene = regard.Scene(ROOM, targets=TARGETS)
    with pytest.raises(regard.InvalidArgumentError, match="no event has a point of regard"):
        regard.bake(scene, regard.read_events(room_events["events"]))


def test_a_broken_scene_raises_naming_the_file(tmp_path):
    bad = tmp_path / "broken.gltf"
    bad.write_text('{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 1000000000000, "uri": "x.bin"}]}')
    with pytest.raises(regard.Error, match="broken.gltf"):
        regard.Scene(bad)
    with pytest.raises(regard.Error, match="nothing.glb"):
        regard.Scene(tmp_path / "nothing.glb")


def test_threads_sharing_a_scene_get_what_one_thread_gets(room_events):
    from concurrent.futures import ThreadPoolExecutor
    scene = regard.Scene(ROOM, targets=TARGETS)
    events = regard.read_events(room_events["events"])
    alone = regard.locate(events, scene, "hybrid", head_fixed=True)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: regard.locate(events, scene, "hybrid", head_fixed=True), range(8)))
    for r in results:
        assert r.equals(alone)
