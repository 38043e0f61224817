"""``layline plot``, ``layline replay`` and ``layline animate`` end to end on a real results file, and
one line on stderr with exit code 2 for a results file that is missing, truncated or from another
program, and for bad options (issue 6, "Done when"; DESIGN §9).

The results file is the session's small race saved once with layline.results.save, as ``layline race``
writes it (``small_race_file`` of tests/conftest.py).
"""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess

import netCDF4
import numpy as np
import pytest
import xarray as xr
from PIL import Image

from helpers.ci import require_executable
from layline.cli import main
from layline.viz.animate import frame_times

PNG = b"\x89PNG\r\n\x1a\n"
FFMPEG = "apt-get install -y ffmpeg"


@pytest.fixture(scope="session")
def results_file(small_race_file):
    return small_race_file


@pytest.fixture(scope="session")
def bad_files(tmp_path_factory, results_file):
    d = tmp_path_factory.mktemp("bad-results")
    text = d / "notes.nc"
    text.write_text("these are my race notes, not a NetCDF file\n")
    truncated = d / "truncated.nc"
    data = results_file.read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    foreign = d / "foreign.nc"
    xr.Dataset({"temperature": ("x", np.arange(3.0))}, attrs={"format": "climate-model"}).to_netcdf(foreign)
    incomplete = d / "incomplete.nc"
    xr.Dataset({"x": ("time", np.arange(3.0))}, attrs={"format": "layline-results"}).to_netcdf(incomplete)
    return {
        "missing": (d / "no-such-results.nc", "no such file"),
        "text": (text, "not a readable NetCDF file"),
        "truncated": (truncated, "not a readable NetCDF file"),
        "foreign": (foreign, "expected 'layline-results'"),
        "incomplete": (incomplete, "missing"),
    }


def run_ok(capsys, *args):
    rc = main(list(map(str, args)))
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert err == ""
    return out


def run_fails(capsys, *args):
    rc = main(list(map(str, args)))
    out, err = capsys.readouterr()
    assert rc == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert "Traceback" not in err
    return lines[0]


def test_results_file_is_a_netcdf_results_file(results_file):
    with netCDF4.Dataset(results_file) as nc:
        assert nc.getncattr("format") == "layline-results"


@pytest.mark.parametrize("kind", ["track", "history", "fleet"])
def test_plot_every_kind(capsys, results_file, tmp_path, kind):
    out = tmp_path / f"{kind}.png"
    text = run_ok(capsys, "plot", results_file, "--kind", kind, "-o", out)
    assert f"{kind} plot written to" in text
    assert out.read_bytes()[:8] == PNG
    with Image.open(out) as im:
        assert im.size[0] > 600


def test_plot_options_boat_run_and_time(capsys, results_file, tmp_path):
    run_ok(
        capsys,
        "plot",
        results_file,
        "--kind",
        "history",
        "--boat",
        "B",
        "--run",
        "0",
        "-o",
        tmp_path / "h.png",
    )
    run_ok(
        capsys,
        "plot",
        results_file,
        "--kind",
        "track",
        "--boat",
        "A,B",
        "--time",
        "200",
        "-o",
        tmp_path / "t.svg",
    )
    assert "track:A" in (tmp_path / "t.svg").read_text() and "track:B" in (tmp_path / "t.svg").read_text()
    assert "boat = 'Nobody'" in run_fails(
        capsys, "plot", results_file, "--kind", "history", "--boat", "Nobody", "-o", tmp_path / "x.png"
    )
    assert "--kind = 'polar'" in run_fails(
        capsys, "plot", results_file, "--kind", "polar", "-o", tmp_path / "x.png"
    )
    assert "run = 3" in run_fails(
        capsys, "plot", results_file, "--kind", "fleet", "--run", "3", "-o", tmp_path / "x.png"
    )
    assert "--output" in run_fails(
        capsys, "plot", results_file, "--kind", "fleet", "-o", tmp_path / "x.doc"
    )


def test_replay_writes_the_page_and_the_x3d_scene(capsys, results_file, small_race, tmp_path):
    page, scene = tmp_path / "race.html", tmp_path / "race.x3d"
    text = run_ok(capsys, "replay", results_file, "-o", page, "--rate-hz", "1", "--x3d", scene)
    assert "replay written to" in text and "X3D scene written to" in text
    html = page.read_text(encoding="utf-8")
    data = json.loads(
        re.search(r'<script id="race-data" type="application/json">(.*?)</script>', html, re.S)[1]
    )
    ds = small_race.ds
    assert [b["name"] for b in data["boats"]] == [str(n) for n in ds["boat"].values]
    # 1 Hz: every 1 s record is kept while a boat sails
    assert len(data["boats"][0]["t"]) == int(np.isfinite(ds["x"].values[0, 0]).sum())
    assert scene.read_text(encoding="utf-8").lstrip().startswith("<?xml")
    assert "--rate-hz = -1.0: expected a number in (0, 50] Hz" in run_fails(
        capsys, "replay", results_file, "-o", tmp_path / "r.html", "--rate-hz", "-1"
    )


def test_animate_writes_a_gif_with_one_frame_per_step(capsys, results_file, small_race, tmp_path):
    out = tmp_path / "race.gif"
    run_ok(capsys, "animate", results_file, "-o", out, "--fps", "1", "--speed", "120", "--dpi", "30")
    ds = small_race.ds
    t = ds["time"].values
    sailing = np.isfinite(ds["x"].values[0]).any(axis=0)
    end = float(t[np.flatnonzero(sailing)[-1]])  # the last time a boat is still sailing
    # a frame every 120 s of race from the first record, and one at the end
    expected = math.floor((end - t[0]) / 120.0) + 1 + (1 if (end - t[0]) % 120.0 > 1e-6 else 0)
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == expected
        assert im.info.get("duration") == pytest.approx(1000.0, abs=10)  # 1 frame per second


def test_animate_mp4_without_ffmpeg_names_what_is_missing(capsys, results_file, tmp_path, monkeypatch):
    # ffmpeg hidden: a PATH without it (whether or not this machine has one)
    empty = tmp_path / "empty-bin"
    empty.mkdir()
    monkeypatch.setenv("PATH", str(empty))
    assert shutil.which("ffmpeg") is None
    line = run_fails(capsys, "animate", results_file, "-o", tmp_path / "race.mp4")
    assert "ffmpeg" in line and "race.mp4" in line
    assert not (tmp_path / "race.mp4").exists()
    assert ".gif or .mp4" in run_fails(capsys, "animate", results_file, "-o", tmp_path / "race.avi")


def test_animate_mp4_with_ffmpeg(capsys, results_file, small_race, tmp_path):
    # Debian's ffmpeg (.ci/run installs it): an H.264 MP4 with one frame per frame time, read back by ffprobe
    require_executable("ffmpeg", FFMPEG)
    ffprobe = require_executable("ffprobe", FFMPEG)
    out = tmp_path / "race.mp4"
    run_ok(capsys, "animate", results_file, "-o", out, "--fps", "2", "--speed", "200", "--dpi", "30")
    probe = subprocess.run(
        [ffprobe, "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
         "stream=codec_name,pix_fmt,nb_read_frames,avg_frame_rate", "-of", "json", str(out)],
        capture_output=True, text=True, check=True,
    )
    (stream,) = json.loads(probe.stdout)["streams"]
    t = small_race.ds["time"].values
    sailing = np.isfinite(small_race.ds["x"].values[0]).any(axis=0)
    expected = len(frame_times(float(t[0]), float(t[np.flatnonzero(sailing)[-1]]), fps=2.0, speed=200.0))
    assert (stream["codec_name"], stream["pix_fmt"], stream["avg_frame_rate"]) == ("h264", "yuv420p", "2/1")
    assert int(stream["nb_read_frames"]) == expected


@pytest.mark.parametrize("problem", ["missing", "text", "truncated", "foreign", "incomplete"])
@pytest.mark.parametrize(
    "command",
    [
        ["plot", "--kind", "track", "-o", "{tmp}/x.png"],
        ["replay", "-o", "{tmp}/x.html"],
        ["animate", "-o", "{tmp}/x.gif"],
    ],
)
def test_bad_results_file_is_one_line_and_exit_2(capsys, bad_files, tmp_path, problem, command):
    path, why = bad_files[problem]
    args = [command[0], str(path), *[a.format(tmp=tmp_path) for a in command[1:]]]
    line = run_fails(capsys, *args)
    assert why in line
    assert str(path) in line or path.name in line
    assert list(tmp_path.iterdir()) == []  # nothing written
