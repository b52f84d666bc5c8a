"""Progress bars: opt-in on the API, on in the CLI, shown only on a terminal, off with -q."""

from __future__ import annotations

import io

import numpy as np
import pytest

from semifoot_gen import CompassParams, InputError, UVPDW, continuation, sv_sweep
from semifoot_gen.cli import main as cli


class Terminal(io.StringIO):
    def isatty(self):
        return True


def redirect(monkeypatch, tty: bool) -> io.StringIO:
    """sys.stderr replaced (inside the test body: pytest's capture resets it after fixtures) by a terminal or a pipe."""
    err = Terminal() if tty else io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    return err


GRID = dict(R=np.linspace(0.0, 1.0, 1001), alpha=np.linspace(0.0, 0.6, 500))  # three blocks of R rows


def test_sv_sweep_progress_gives_the_same_numbers(monkeypatch):
    stderr_tty = redirect(monkeypatch, tty=True)
    s1, s2 = sv_sweep(CompassParams(), **GRID, progress=True)
    assert "sv sweep" in stderr_tty.getvalue()
    r1, r2 = sv_sweep(CompassParams(), **GRID)
    assert np.array_equal(s1, r1) and np.array_equal(s2, r2)


def test_sv_sweep_has_no_bar_by_default_nor_off_a_terminal(monkeypatch):
    stderr_tty = redirect(monkeypatch, tty=True)
    sv_sweep(CompassParams(), **GRID)
    assert stderr_tty.getvalue() == ""
    pipe = redirect(monkeypatch, tty=False)
    sv_sweep(CompassParams(), **GRID, progress=True)
    assert pipe.getvalue() == ""


def test_sv_sweep_progress_names_the_index_in_the_whole_grid(monkeypatch):
    redirect(monkeypatch, tty=True)
    R = GRID["R"].copy()
    R[900] = 2.0  # in the third block
    with pytest.raises(InputError, match=r"index \(900,\)"):
        sv_sweep(CompassParams(), R, GRID["alpha"], progress=True)
    with pytest.raises(InputError, match="1-D"):
        sv_sweep(CompassParams(), [[0.1, 0.2]], GRID["alpha"], progress=True)


def test_continuation_bar_only_on_a_terminal(monkeypatch):
    args = (CompassParams(R=0.3), UVPDW(phi=0.015), "R", [0.3, 0.35])
    stderr_tty = redirect(monkeypatch, tty=True)
    continuation(*args, progress=True)
    assert "continuation in R" in stderr_tty.getvalue()
    pipe = redirect(monkeypatch, tty=False)
    continuation(*args, progress=True)
    assert pipe.getvalue() == ""


@pytest.mark.parametrize("quiet", [False, True])
def test_cli_sweep_bar_unless_quiet(monkeypatch, tmp_path, quiet):
    stderr_tty = redirect(monkeypatch, tty=True)
    argv = ["sweep", "--R", "0:1:401", "--alpha", "0:0.6:1000", "-o", str(tmp_path / "sv.npz")] + (["-q"] if quiet else [])
    assert cli.main(argv) == 0
    assert ("sv sweep" in stderr_tty.getvalue()) is not quiet
