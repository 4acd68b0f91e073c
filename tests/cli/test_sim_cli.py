"""``feeler sim contour``, called through ``main(argv)``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feeler.cli import main
from feeler.world import TerrainMap, make_track, save_map

SMALL = ["--seconds-per-class", "40", "--runs-per-class", "4", "--surfaces", "grass,paving",
         "--no-progress"]


def test_contour_on_the_generated_track_writes_json_and_figure(tmp_path, capsys):
    out = tmp_path / "contour.json"
    rc = main(["sim", "contour", "--loops", "1", "--seed", "2", "--json", str(out),
               "--out", str(tmp_path / "fig"), *SMALL])
    assert rc == 0
    d = json.loads(out.read_text())
    for key in ("left_on_track", "right_on_track", "loops", "lost", "sim_seconds",
                "wall_seconds"):
        assert key in d
    assert d["loops"] == 1 and d["lost"] is False
    assert 0.7 < d["left_on_track"] <= 1.0 and 0.7 < d["right_on_track"] <= 1.0
    assert d["sim_seconds"] > d["track_length_m"] / 1.0  # a lap at no more than 1 m/s
    assert (tmp_path / "fig" / "trajectory.png").stat().st_size > 10_000
    # the figure and its vector twin, and no temporary file left beside them
    assert sorted(p.name for p in (tmp_path / "fig").iterdir()) == ["trajectory.png",
                                                                     "trajectory.svg"]
    assert "1/1 loops, not lost" in capsys.readouterr().out


def test_contour_on_a_map_file_counts_laps_by_winding(tmp_path):
    track = make_track(rng=np.random.default_rng(2), resolution_m=0.1)
    yaml_path = save_map(tmp_path / "track.yaml", track.map)
    out = tmp_path / "contour.json"
    start = ",".join(f"{v:.6f}" for v in track.start_pose)
    rc = main(["sim", "contour", "--map", str(yaml_path), "--start", start, "--loops", "1",
               "--seed", "2", "--json", str(out), *SMALL])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["loops"] == 1 and not d["lost"] and d["map"] == str(yaml_path)
    assert d["track_length_m"] == pytest.approx(track.length_m, rel=0.25)  # estimated


def test_a_map_without_a_paving_loop_is_refused(tmp_path, capsys):
    ground = TerrainMap(np.zeros((40, 40), dtype=int), resolution_m=0.5, legend=("grass",))
    path = save_map(tmp_path / "lawn.yaml", ground)
    assert main(["sim", "contour", "--map", str(path), *SMALL]) == 2
    assert "must be 'paving' on grass" in capsys.readouterr().err
    assert main(["sim", "contour", "--start", "1,2,0", *SMALL]) == 2
    assert "--start needs --map" in capsys.readouterr().err
