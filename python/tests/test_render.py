"""quadframe.render against the PNGs the command line's --frames writes."""

import json

import numpy as np
import pytest

import quadframe
from conftest import cli, read_png

# A small, short run: 5 frames at 8 fps, 160x90, the CI's own kind of run.
RUN = dict(duration=0.5, fps=8)
FLAGS = ["--duration", "0.5", "--fps", "8", "--size", "160x90"]


def cli_frames(tmp_path, scenario, *extra):
    out = tmp_path / "cli"
    cli("--scenario", scenario, *FLAGS, *extra, "--frames", str(out))
    return sorted(out.glob("frame_*.png"))


def test_frames_in_memory_equal_the_command_lines_pngs(tmp_path):
    pngs = cli_frames(tmp_path, "hover")
    frames = quadframe.render("hover", size=(160, 90), **RUN)
    assert frames.dtype == np.uint8
    assert frames.shape == (len(pngs), 90, 160, 4)
    for frame, png in zip(frames, pngs):
        # Equal, not within a tolerance: the same content drawn by the same
        # renderer on the same adapter.
        assert np.array_equal(frame, read_png(png)), png.name


def test_frames_written_to_a_folder_are_the_command_lines_files(tmp_path):
    pngs = cli_frames(tmp_path, "spin", "--every", "2", "--view", "top")
    written = quadframe.render(
        "spin", size=(160, 90), every=2, view="top", frames=tmp_path / "py", **RUN
    )
    mine = sorted((tmp_path / "py").glob("frame_*.png"))
    assert written == len(pngs) == len(mine) == 3
    for a, b in zip(mine, pngs):
        assert a.read_bytes() == b.read_bytes(), a.name
    manifest = json.loads((tmp_path / "py" / "manifest.json").read_text())
    assert manifest["frame_count"] == 3 and manifest["every"] == 2


def test_render_reports_progress_in_frames():
    calls = []
    frames = quadframe.render(
        "spin", size=(64, 36), progress=lambda d, t: calls.append((d, t)), **RUN
    )
    assert calls[-1] == (len(frames), len(frames))


def test_frames_over_max_bytes_are_refused_before_any_work():
    with pytest.raises(quadframe.InputError, match="pass frames=DIR"):
        quadframe.render("spin", size=(160, 90), max_bytes=1000, **RUN)


def test_bad_picture_arguments_raise_input_errors():
    with pytest.raises(quadframe.ScenarioError, match="view"):
        quadframe.render("spin", size=(64, 36), view="sideways", **RUN)
    with pytest.raises(quadframe.ScenarioError, match="msaa: expected 1 or 4"):
        quadframe.render("spin", size=(64, 36), msaa=2, **RUN)
    with pytest.raises(quadframe.ScenarioError, match="start"):
        quadframe.render("spin", size=(64, 36), start=9.0, **RUN)
    with pytest.raises(quadframe.InputError, match="empty"):
        quadframe.render("spin", size=(0, 36), **RUN)
