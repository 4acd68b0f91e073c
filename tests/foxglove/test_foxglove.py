"""Foxglove messages decode with Foxglove's own protobuf classes and show the right things;
``sim localize|contour --record`` write MCAP files of them (read back with the mcap reader,
CRCs checked)."""

from __future__ import annotations

import json
import math
import stat

import numpy as np
import pytest

from feeler.cli import main
from feeler.errors import ParameterError
from feeler.foxglove import TOPICS, RecorderSink, publish_belief, softmax
from feeler.foxglove import messages as fm
from feeler.world import make_arena


def mcap_messages(path):
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        return [(s, c, m) for s, c, m in make_reader(fh, validate_crcs=True).iter_messages()]


@pytest.fixture(scope="module")
def arena():
    return make_arena(rng=np.random.default_rng(0))


def test_the_arena_scene_tiles_the_floor_in_its_textures_colours(arena, decode):
    t = arena.world.terrain
    msg = decode("foxglove.SceneUpdate", fm.terrain_scene(
        t, walls=arena.world.walls, obstacles=arena.world.obstacles).encode())
    by_id = {e.id: e for e in msg.entities}
    area = 0.0
    for name in t.legend:
        e = by_id[f"terrain/{name}"]
        assert e.frame_id == "world" and e.metadata[0].value == name
        rgb = np.array(t.colours[t.legend.index(name)]) / 255
        for c in e.cubes:
            assert np.allclose([c.color.r, c.color.g, c.color.b], rgb, atol=1e-6)
            centre = np.array([[c.pose.position.x, c.pose.position.y]])
            assert t.legend[int(t.terrain_at(centre)[0])] == name  # the terrain under it
            area += c.size.x * c.size.y
    assert area == pytest.approx(arena.size_m**2)  # the floor, covered once
    assert len(by_id["walls"].lines[0].points) == 2 * len(arena.world.walls)
    assert len(by_id["obstacles"].lines) == len(arena.world.obstacles)


def test_poses_particles_grid_and_logs_decode_to_what_was_given(decode):
    tf = decode("foxglove.FrameTransforms",
                fm.frame_transforms(1_500_000_000, {"robot": (1.0, 2.0, 0.5)}).encode())
    (t,) = tf.transforms
    assert (t.parent_frame_id, t.child_frame_id) == ("world", "robot")
    assert (t.translation.x, t.translation.y) == (1.0, 2.0)
    assert 2 * math.atan2(t.rotation.z, t.rotation.w) == pytest.approx(0.5)
    assert (t.timestamp.seconds, t.timestamp.nanos) == (1, 500_000_000)
    p = np.array([[0.1, 0.2, 0.3], [1.0, 1.5, -1.0]])
    pc = decode("foxglove.PointCloud", fm.belief_cloud(0, p, np.array([0.25, 0.75])).encode())
    back = np.frombuffer(pc.data, dtype="<f4").reshape(-1, 5)
    assert [f.name for f in pc.fields] == ["x", "y", "z", "theta", "weight"]
    np.testing.assert_allclose(back[:, [0, 1, 3]], p, rtol=1e-6)
    np.testing.assert_allclose(back[:, 4], [0.25, 0.75])
    prob = np.arange(6, dtype=float).reshape(2, 3)
    g = decode("foxglove.Grid", fm.belief_grid(0, prob, 0.05, (0.5, 0.25)).encode())
    assert g.column_count == 3 and g.cell_size.x == 0.05 and g.pose.position.x == 0.5
    np.testing.assert_array_equal(np.frombuffer(g.data, "<f4").reshape(2, 3), prob)
    log = decode("foxglove.Log", fm.log(7, "kidnapped", level="warning").encode())
    assert log.message == "kidnapped" and log.level == 3  # WARNING
    assert softmax([0.0, math.log(3.0)]).tolist() == pytest.approx([0.25, 0.75])


def test_the_learned_texture_map_decodes_as_a_grid_of_tiles(decode):
    probs = np.array([[[0.7, 0.2, 0.1], [0.1, 0.1, 0.8]]])  # one row of two tiles
    g = decode("foxglove.Grid", fm.texture_map_grid(0, probs, 0.5, ("a", "b", "c")).encode())
    assert [f.name for f in g.fields] == ["best", "a", "b", "c"]
    assert g.column_count == 2 and g.cell_size.x == 0.5 and g.cell_stride == 16
    data = np.frombuffer(g.data, "<f4").reshape(1, 2, 4)
    np.testing.assert_array_equal(data[0, :, 0], [0, 2])
    np.testing.assert_allclose(data[0, :, 1:], probs[0], rtol=1e-6)


def test_whiskers_touch_at_their_contact_distance(decode):
    from feeler.sim.tactile import CRUNCHBOT_LAYOUT as L

    d = np.full(L.n_object, np.nan)
    d[1] = 0.1
    msg = decode("foxglove.SceneUpdate", fm.whiskers_scene(
        0, L, distance_m=d, floor_labels=["vinyl", "rough_carpet"]).encode())
    (e,) = msg.entities
    whiskers = e.lines[2:]  # after the body outline and the nose
    assert len(whiskers) == L.n_object
    a, b = whiskers[1].points
    assert math.hypot(b.x - a.x, b.y - a.y) == pytest.approx(0.1)
    assert whiskers[1].color.r > 0.8 and whiskers[0].color.g > 0.7  # touching is red
    assert [t.text for t in e.texts] == ["vinyl", "rough_carpet"]


def test_sinks_refuse_unknown_topics_and_wrong_types(tmp_path):
    from feeler.runtime.record import McapRecorder

    rec = McapRecorder(tmp_path / "x.mcap")
    sink = RecorderSink(rec)
    with pytest.raises(ParameterError, match="unknown Foxglove topic '/nope'"):
        sink.log("/nope", fm.log(0, "x"), 0)
    with pytest.raises(ParameterError, match="topic /tf carries FrameTransforms messages, "
                                             "got Log"):
        sink.log("/tf", fm.log(0, "x"), 0)
    rec.discard()
    assert not list(tmp_path.iterdir())


def test_a_filter_without_a_cloud_publishes_no_belief():
    class Ekf:
        pass

    assert publish_belief(RecorderSink(None), 0, Ekf()) is False


SMALL_LOC = ["sim", "localize", "--runs", "1", "--seconds", "6", "--cell-m", "0.05",
             "--n-headings", "16", "--no-progress"]


@pytest.mark.parametrize(("flt", "cloud"), [("particle", "/belief/particles"),
                                            ("grid", "/belief/grid"),
                                            ("foveal", "/belief/particles")])
def test_sim_localize_record_is_a_foxglove_file(tmp_path, flt, cloud, decode):
    out, rec = tmp_path / "loc.json", tmp_path / "run.mcap"
    assert main([*SMALL_LOC, "--filter", flt, "--json", str(out), "--record", str(rec)]) == 0
    assert stat.S_IMODE(rec.stat().st_mode) == 0o644 & ~_umask()
    doc = json.loads(out.read_text())
    assert doc["recording"]["steps"] == 60
    assert doc["recording"]["median_error_m"] == doc["median_error_m"]  # the same first run
    msgs = mcap_messages(rec)
    topics = {c.topic: s.name for s, c, _ in msgs}
    for topic in ("/scene", "/tf", "/pose/truth", "/pose/belief", "/whiskers", cloud, "/log",
                  "/texture/probabilities"):
        assert topic in topics, topic
    for s, c, m in msgs:
        if c.message_encoding == "protobuf":
            assert s.name == f"foxglove.{TOPICS[c.topic]}" and s.encoding == "protobuf"
            decode(s.name, m.data)  # parses with Foxglove's own classes
        else:
            assert c.message_encoding == "json" and s.name.startswith("feeler.")
    truth = [decode(s.name, m.data) for s, c, m in msgs if c.topic == "/pose/truth"]
    assert len(truth) == 60 and truth[-1].timestamp.seconds == 6
    arena = make_arena(rng=np.random.default_rng(0))
    assert all(0 <= p.pose.position.x <= arena.size_m for p in truth)
    probs = [json.loads(m.data) for _, c, m in msgs if c.topic == "/texture/probabilities"]
    assert probs and all(sum(p["probabilities"]) == pytest.approx(1.0) for p in probs)
    if flt == "foveal":  # the fovea's heaviest cell is where the filter put its mode
        beliefs = {m.log_time: decode(s.name, m.data).pose.position
                   for s, c, m in msgs if c.topic == "/pose/belief"}
        clouds = [(m.log_time, decode(s.name, m.data)) for s, c, m in msgs if c.topic == cloud]
        assert clouds
        for t, pc in clouds:
            pts = np.frombuffer(pc.data, "<f4").reshape(-1, 5)
            top = pts[np.argmax(pts[:, 4])]
            assert math.hypot(top[0] - beliefs[t].x, top[1] - beliefs[t].y) < 0.03  # a cell


def test_the_fovea_cloud_puts_each_cell_at_the_prior_mode_plus_its_offset():
    from feeler.foxglove.publish import fovea_cloud

    us, vs = np.array([-0.1, 0.0, 0.1]), np.array([-0.05, 0.0, 0.05])
    lp = np.full((3, 3, 3), -np.inf)
    lp[2, 0, 1] = 0.0  # all mass at u = 0.1, v = -0.05
    pts, w = fovea_cloud((1.0, 2.0, math.pi / 2), us, vs, lp)
    i = int(np.argmax(w))
    assert w[i] == 1.0 and w.sum() == 1.0
    # heading π/2: u points along +y, v along -x
    np.testing.assert_allclose(pts[i], [1.05, 2.1, math.pi / 2], atol=1e-12)


def test_sim_contour_record_shows_the_track_the_robot_and_its_sensors(tmp_path, decode):
    rec = tmp_path / "contour.mcap"
    assert main(["sim", "contour", "--loops", "1", "--max-sim-s", "8", "--seed", "2",
                 "--record", str(rec), "--seconds-per-class", "40", "--runs-per-class", "4",
                 "--surfaces", "grass,paving", "--no-progress"]) in (0, 1)
    msgs = mcap_messages(rec)
    counts: dict[str, int] = {}
    for _, c, _m in msgs:
        counts[c.topic] = counts.get(c.topic, 0) + 1
    assert counts["/scene"] == 1 and counts["/pose/truth"] == pytest.approx(80, abs=2)
    scene = decode("foxglove.SceneUpdate", next(m.data for _, c, m in msgs
                                                if c.topic == "/scene"))
    assert {e.id for e in scene.entities} >= {"terrain/grass", "terrain/paving"}
    sensors = decode("foxglove.SceneUpdate", [m.data for _, c, m in msgs
                                              if c.topic == "/whiskers"][-1])
    assert sorted(t.text for t in sensors.entities[0].texts) == ["left", "right"]
    probs = [json.loads(m.data) for _, c, m in msgs if c.topic == "/texture/probabilities"]
    assert {p["sensor"] for p in probs} == {"left", "right"}
    assert counts["/log"] >= 1


def _umask():
    from feeler._files import _umask as u

    return u()


def test_the_shipped_layout_is_current_and_names_feelers_topics():
    from pathlib import Path

    from feeler.foxglove.layout import layout_json

    path = Path(__file__).resolve().parents[2] / "docs" / "foxglove" / "feeler.json"
    assert path.read_text() == layout_json(), "regenerate: python -m feeler.foxglove.layout"
    doc = json.loads(path.read_text())
    panels = doc["configById"]
    (three_d,) = [c for k, c in panels.items() if k.startswith("3D!")]
    assert set(three_d["topics"]) <= set(TOPICS) and "/scene" in three_d["topics"]
    (log,) = [c for k, c in panels.items() if k.startswith("RosOut!")]
    assert log["topicToRender"] == "/log"
    (plot,) = [c for k, c in panels.items() if k.startswith("Plot!")]
    assert all(p["value"].startswith("/texture/probabilities.") for p in plot["paths"])
    ids = json.dumps(doc["layout"])
    assert all(k in ids for k in panels)  # every configured panel is in the layout tree


def test_the_covariance_ellipse_has_the_gaussians_axes_and_angle():
    rot = np.array([[math.cos(0.5), -math.sin(0.5)], [math.sin(0.5), math.cos(0.5)]])
    cov = rot @ np.diag([0.09, 0.01]) @ rot.T
    a, b, angle = fm.covariance_ellipse(cov, level=0.95)
    k = -2 * math.log(0.05)  # chi-squared, 2 degrees of freedom
    assert a == pytest.approx(math.sqrt(k * 0.09)) and b == pytest.approx(math.sqrt(k * 0.01))
    assert math.cos(2 * (angle - 0.5)) == pytest.approx(1.0)  # the major axis (either way)


def test_gaussians_decode_as_ellipses_arrows_and_weights(decode):
    cov = np.diag([0.04, 0.01, 0.0025])
    scene = decode("foxglove.SceneUpdate", fm.gaussians_scene(
        7, [(0.25, [1.0, 2.0, 0.3], cov), (0.75, [0.5, 0.5, -1.0], cov)]).encode())
    assert [e.id for e in scene.entities] == ["gaussian-0", "gaussian-1"]  # heaviest first
    heavy = scene.entities[0]
    (sphere,) = heavy.spheres
    k = -2 * math.log(0.05)
    assert sphere.pose.position.x == pytest.approx(0.5) and sphere.pose.position.y == 0.5
    assert sphere.size.x == pytest.approx(2 * math.sqrt(k * 0.04), rel=1e-6)
    assert sphere.size.y == pytest.approx(2 * math.sqrt(k * 0.01), rel=1e-6)
    (arrow,) = heavy.arrows
    q = arrow.pose.orientation
    assert 2 * math.atan2(q.z, q.w) == pytest.approx(-1.0)
    assert heavy.texts[0].text == "w 0.75, σθ 2.9°"
    assert heavy.spheres[0].color.a > scene.entities[1].spheres[0].color.a
    assert len(scene.deletions) == 1  # the previous step's hypotheses are replaced


@pytest.mark.parametrize("flt", ["ekf", "multi", "odometry"])
def test_sim_localize_record_shows_the_gaussian_belief(tmp_path, flt, decode):
    """The EKF, multi-hypothesis and odometry filters: their beliefs, not only their pose."""
    out, rec = tmp_path / "loc.json", tmp_path / "run.mcap"
    assert main([*SMALL_LOC, "--filter", flt, "--json", str(out), "--record", str(rec)]) == 0
    msgs = mcap_messages(rec)
    beliefs = {m.log_time: decode(s.name, m.data).pose
               for s, c, m in msgs if c.topic == "/pose/belief"}
    scenes = [(m.log_time, s.name, decode(s.name, m.data)) for s, c, m in msgs
              if c.topic == "/belief/gaussians"]
    assert len(scenes) >= 5
    n_hyps = set()
    for t, schema, scene in scenes:
        assert schema == "foxglove.SceneUpdate"
        weights = [float(e.texts[0].text.split(",")[0].removeprefix("w ")) for e in scene.entities]
        assert sum(weights) == pytest.approx(1.0, abs=0.01 * len(weights))
        assert weights == sorted(weights, reverse=True)
        n_hyps.add(len(scene.entities))
        for e in scene.entities:
            assert e.spheres[0].size.x >= e.spheres[0].size.y > 0  # a real ellipse
        if flt != "multi":  # one Gaussian: centred on the estimate the filter published
            (e,) = scene.entities
            assert e.spheres[0].pose.position.x == pytest.approx(beliefs[t].position.x)
            assert e.spheres[0].pose.position.y == pytest.approx(beliefs[t].position.y)
    if flt == "odometry":  # dead reckoning only grows its uncertainty
        sizes = [s.entities[0].spheres[0].size.x for _, _, s in scenes]
        assert sizes[-1] > sizes[0]
