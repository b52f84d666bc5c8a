"""`--plot PATH` of the commands that write numbers: the PNG is written and shows a figure, not a blank page."""

from __future__ import annotations

import numpy as np
import pytest

from semifoot_gen.cli import main as cli


def assert_nontrivial_png(path, min_colours=20, min_ink=0.03):
    """A real PNG of a plot: readable, larger than a thumbnail, many colours, a few per cent of non-white pixels."""
    from PIL import Image

    with Image.open(path) as im:
        assert im.format == "PNG"
        a = np.asarray(im.convert("RGB"))
    assert a.shape[0] > 200 and a.shape[1] > 400
    assert np.unique(a.reshape(-1, 3), axis=0).shape[0] >= min_colours, "too few colours: an empty figure"
    assert (a.min(axis=-1) < 200).mean() > min_ink, "almost all white: nothing was drawn"


def test_gait_plot(tmp_path, capsys):
    png = tmp_path / "gait.png"
    assert cli.main(["gait", "-p", "R=0.3", "--phi", "0.02", "--plot", str(png)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert_nontrivial_png(png)


@pytest.mark.parametrize("axis", [None, "e=-0.1:0.1:9"])
def test_sweep_plot(tmp_path, axis):
    png = tmp_path / "sweep.png"
    argv = ["sweep", "-q", "-o", str(tmp_path / "s.npz"), "--plot", str(png)]
    argv += ["--R", "0:0.9:19", "--alpha", "0:0.6:13"] if axis is None else ["--model", "convex", "--axis", axis]
    assert cli.main(argv) == 0
    assert_nontrivial_png(png)


def test_gait_map_plot(tmp_path):
    png = tmp_path / "map.png"
    assert cli.main(["gait-map", "-q", "--R", "0:0.6:3", "--phi", "0.01,0.03", "-o", str(tmp_path / "m.npz"),
                "--plot", str(png)]) == 0
    assert_nontrivial_png(png)


def test_bad_plot_path_fails_before_any_work(tmp_path, capsys):
    for argv in (["gait"], ["sweep", "-o", str(tmp_path / "s.npz")], ["gait-map", "-o", str(tmp_path / "m.npz")]):
        assert cli.main([*argv, "--plot", str(tmp_path / "x.txt")]) == 2
        assert "--plot" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
