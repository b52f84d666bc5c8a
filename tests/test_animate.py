"""Animations of walks (reporting/animation.py, `semifoot animate`), checked by reading the written files back.

References are independent of the code under test: the frame count follows
from the trajectory's duration and the frame rate (one frame every 1/fps s of
walk, the first at t = 0), the size is what was asked for, and the walker's
pixels must move between frames while the figure's margins stay blank.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import semifoot_gen as sg
from semifoot_gen.cli import main as cli
from semifoot_gen.errors import InputError
from semifoot_gen.models.registry import models

MODELS = models()
IDS = [m.name for m in MODELS]
SIZE = (480, 240)
FPS = 6.0


def anchor(model):
    """A walker of the model and its controller where the model's guesses find a gait (as tests/test_models.py)."""
    ctrl = sg.UVPDW(phi=0.015) if "uvpdw" in model.controllers else sg.Passive()
    return model.anchors(model.params_class(), ctrl)[0]


@pytest.fixture(scope="module", params=MODELS, ids=IDS)
def walk(request):
    model = request.param
    params, ctrl = anchor(model)
    gait = sg.find_gait(params, ctrl)
    assert gait.converged, f"{model.name}: {gait.reason}"
    return model, params, ctrl, sg.simulate(params, ctrl, gait.state, steps=1)


def expected_frames(traj, fps):
    return int(math.floor((traj.t[-1] - traj.t[0]) * fps + 1e-9)) + 1


def gif_frames(path):
    from PIL import Image

    out = []
    with Image.open(path) as im:
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB"), dtype=float))
    return np.array(out)


def mp4_frames(path):
    import imageio.v2 as imageio

    with imageio.get_reader(str(path), format="ffmpeg") as r:
        return np.array([np.asarray(f, dtype=float) for f in r])


def check_motion(frames, traj):
    """The walker panel (left 55 %) changes from frame to frame; the strip below it (no panel) does not."""
    n, h, w, _ = frames.shape
    walker = frames[:, int(0.06 * h) : int(0.9 * h), int(0.05 * w) : int(0.58 * w)]
    moved = np.abs(np.diff(walker, axis=0)).max(axis=-1) > 60
    assert moved.reshape(n - 1, -1).sum(axis=1).min() > 20, "the walker stood still between two frames"
    dark = walker.min(axis=-1) < 120  # the links, feet and ground are dark on white
    assert dark.reshape(n, -1).sum(axis=1).min() > 200, "a frame without the walker"
    below = frames[:, int(0.94 * h) :, : int(0.55 * w)]
    assert np.abs(below - below[0]).max() < 40, "the frames differ outside the panels"


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_every_model_writes_a_file_that_reads_back(walk, suffix, tmp_path):
    model, params, ctrl, traj = walk
    path = sg.animate(traj, tmp_path / f"walk{suffix}", fps=FPS, size=SIZE)
    assert path.exists() and path.stat().st_size > 1000
    frames = gif_frames(path) if suffix == ".gif" else mp4_frames(path)
    assert frames.shape[0] == expected_frames(traj, FPS)
    assert frames.shape[1:3] == (SIZE[1], SIZE[0])
    check_motion(frames, traj)


def test_slow_motion_has_more_frames(walk, tmp_path):
    model, params, ctrl, traj = walk
    a = sg.animate(traj, None, fps=FPS, speed=0.5, size=SIZE)
    assert a.frames == expected_frames(traj, 2 * FPS)
    assert a._repr_html_().startswith('<img src="data:image/gif;base64,')
    assert a.save(tmp_path / "x.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_trajectory_animate_is_inline_in_a_notebook():
    params, ctrl = sg.CompassParams(R=0.3), sg.UVPDW(phi=0.02)
    traj = sg.simulate(params, ctrl, sg.find_gait(params, ctrl).state, steps=1)
    a = traj.animate(fps=5, size=SIZE)
    assert a.frames == expected_frames(traj, 5) and len(a.data) > 1000


def test_a_fall_is_drawn_up_to_the_fall(tmp_path):
    params = sg.CompassParams(R=0.3)
    traj = sg.simulate(params, sg.UVPDW(phi=0.02), [0.3, -0.3, -2.5, 0.0], steps=3, check=False)
    assert traj.status == "fell", traj.message
    frames = gif_frames(sg.animate(traj, tmp_path / "fall.gif", fps=FPS, size=SIZE))
    assert frames.shape[0] == expected_frames(traj, FPS)


def test_bad_inputs_are_clear_errors(tmp_path):
    params = sg.CompassParams(R=0.3)
    gait = sg.find_gait(params, sg.UVPDW(phi=0.02))
    traj = sg.simulate(params, sg.UVPDW(phi=0.02), gait.state, steps=1)
    with pytest.raises(InputError, match="unknown animation format '.avi'"):
        sg.animate(traj, tmp_path / "walk.avi")
    for fps in (0, -1.0, float("nan")):
        with pytest.raises(InputError, match="fps"):
            sg.animate(traj, tmp_path / "walk.gif", fps=fps)
    empty = dataclasses.replace(traj, t=traj.t[:0], theta=traj.theta[:0], dtheta=traj.dtheta[:0])
    with pytest.raises(InputError, match="empty"):
        sg.animate(empty, tmp_path / "walk.gif")
    with pytest.raises(InputError, match="even width"):
        sg.animate(traj, tmp_path / "walk.mp4", size=(481, 240))
    with pytest.raises(InputError, match="needs a Trajectory"):
        sg.animate(gait, tmp_path / "walk.gif")
    assert not list(tmp_path.iterdir()), "a failed call left a file behind"


def _cli_sets(model, params):
    default = model.params_class()
    return [a for f in dataclasses.fields(params) if getattr(params, f.name) != getattr(default, f.name)
            for a in ("-p", f"{f.name}={getattr(params, f.name)!r}")]


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_cli_writes_a_gif_and_an_mp4_for_every_model(model, tmp_path, capsys):
    params, ctrl = anchor(model)
    args = ["animate", "--model", model.name, *_cli_sets(model, params), "--steps", "1", "--fps", "5"]
    if ctrl.name == "uvpdw":
        args += ["--phi", str(ctrl.phi)]
    for suffix in (".gif", ".mp4"):
        out = tmp_path / f"walk{suffix}"
        assert cli.main([*args, "-o", str(out)]) == 0, capsys.readouterr()
        frames = gif_frames(out) if suffix == ".gif" else mp4_frames(out)
        assert frames.shape[0] >= 2 and frames.shape[1:3] == (400, 960)
    assert "wrote" in capsys.readouterr().out


def test_cli_bad_inputs_exit_2(tmp_path, capsys):
    assert cli.main(["animate", "--fps", "0", "-o", str(tmp_path / "walk.avi")]) == 2
    err = capsys.readouterr().err
    assert ".gif or .mp4" in err and "--fps" in err
