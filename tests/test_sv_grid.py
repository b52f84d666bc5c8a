"""sv_sweep's compiled grid (models/compass/sv_grid.py) against the per-point route and an independent numpy route."""

import platform
import re

import numba as nb
import numpy as np
import pytest
from hypothesis import given, strategies as st

from conftest import compass_params
from semifoot_gen import impact_singular_values, sv_sweep
from semifoot_gen.models.compass.kernels import K as K
from semifoot_gen.models.compass import sv_grid as SG


def grid(p, seed):
    """R with 0 and l, alpha with 0, the rest random (unsorted: the sweep must not care)."""
    rng = np.random.default_rng(seed)
    R = np.concatenate([[0.0, p.l], rng.uniform(0.0, p.l, 5)])
    alpha = np.concatenate([[0.0], rng.uniform(0.0, 1.4, 2 * SG.TILE + 7)])  # three tiles per row
    return R, alpha


def numpy_route(p, alpha):
    """sigma1, sigma2 from the CSE-form kernel impact_blocks, numpy's pinv and eigvalsh (no sv_grid code)."""
    blk = np.empty((3, 2, 2))
    out = np.empty((alpha.size, 2))
    for j, a in enumerate(alpha):
        K.impact_blocks(np.cos(a), p.vector(), blk)
        Mpre, A, B = blk
        N = Mpre - B.T @ np.linalg.pinv(A, rcond=1e-10, hermitian=True) @ B
        out[j] = np.linalg.eigvalsh(0.5 * (N + N.T))[::-1]
    return out[:, 0], out[:, 1], np.abs(Mpre).max()


@given(compass_params(), st.booleans(), st.integers(0, 2**32 - 1))
def test_grid_equals_the_per_point_route(p, massless, seed):
    """Every row of the grid against impact_singular_values at that R (massless legs: A singular, A^+ used)."""
    if massless:
        p = p.replace(m=0.0, I=0.0)
    R, alpha = grid(p, seed)
    s1, s2 = sv_sweep(p, R, alpha)
    for i, r in enumerate(R):
        r1, r2 = impact_singular_values(p.replace(R=r), alpha)
        tol = 1e-12 * max(np.abs(r1).max(), 1e-300)
        np.testing.assert_allclose(s1[i], r1, rtol=1e-12, atol=tol, err_msg=f"sigma1 at R[{i}]={r}")
        np.testing.assert_allclose(s2[i], r2, rtol=1e-12, atol=tol, err_msg=f"sigma2 at R[{i}]={r}")


@given(compass_params(), st.booleans(), st.integers(0, 2**32 - 1))
def test_grid_equals_an_independent_numpy_route(p, massless, seed):
    if massless:
        p = p.replace(m=0.0, I=0.0)
    R, alpha = grid(p, seed)
    R, alpha = R[[0, 1, 2]], alpha[:40]
    s1, s2 = sv_sweep(p, R, alpha)
    for i, r in enumerate(R):
        r1, r2, scale = numpy_route(p.replace(R=r), alpha)
        np.testing.assert_allclose(s1[i], r1, rtol=1e-11, atol=1e-12 * scale, err_msg=f"sigma1 at R[{i}]={r}")
        np.testing.assert_allclose(s2[i], r2, rtol=1e-11, atol=1e-12 * scale, err_msg=f"sigma2 at R[{i}]={r}")


@given(compass_params(), st.floats(0.0, 1.0))
def test_block_coefficients_give_the_blocks(p, c):
    """impact_block_coeffs summed with powers of cos(alpha) is impact_blocks (two generated forms of one derivation)."""
    kc = SG.block_coefficients(np.array([p.R]), p.vector())[0]
    blk = np.empty((3, 2, 2))
    K.impact_blocks(c, p.vector(), blk)
    from_coeffs = (kc @ c ** np.arange(K.N_BLOCK_COEFFS)).reshape(3, 2, 2)
    np.testing.assert_allclose(from_coeffs, blk, rtol=1e-13, atol=1e-13 * np.abs(blk).max())


def test_grid_shapes_and_empty_axes(table1):
    s1, s2 = sv_sweep(table1, [0.2], np.linspace(0, 0.5, 3 * SG.TILE + 1))  # one row, several tiles
    assert s1.shape == s2.shape == (1, 3 * SG.TILE + 1)
    for R, alpha in (([], [0.1]), ([0.1], []), ([], [])):
        s1, s2 = sv_sweep(table1, np.array(R), np.array(alpha))
        assert s1.shape == s2.shape == (len(R), len(alpha))


def test_non_finite_results_are_reported(table1, monkeypatch):
    """A non-finite singular value (impossible for valid parameters) names its grid index."""
    v = table1.vector()
    v[K.P_M_H] = np.nan  # bypasses the parameter checks on purpose
    monkeypatch.setattr(type(table1), "vector", lambda self: v)
    with pytest.raises(FloatingPointError, match=r"R\[0\]=0.1, alpha\[0\]=0.2"):
        sv_sweep(table1, [0.1], [0.2])


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="checks x86-64 assembly")
def test_inner_loop_is_vectorised():
    """The tile loop compiles to packed divisions and square roots (SSE2 divpd at least; vdivpd on AVX)."""
    fresh = nb.njit(error_model="numpy")(SG.sv_tile.py_func)  # cached code cannot be inspected
    kc, c = np.ones((SG.N_ENTRIES, K.N_BLOCK_COEFFS)), np.ones(8)
    fresh(kc, c, np.empty(8), np.empty(8))
    asm = fresh.inspect_asm(fresh.signatures[0])
    assert re.search(r"\bv?divpd\b", asm) and re.search(r"\bv?sqrtpd\b", asm), "sv_tile's loop is not vectorised"
    assert not re.search(r"\bv(gather|scatter)", asm), "sv_tile's loop gathers or scatters"
