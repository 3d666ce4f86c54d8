"""Spectrum slicing (flexcar.fem.modes.free_free_modes_sliced) against the single-band solve.

Independent numbers: the single shift-invert Lanczos run over the whole band (one window, the
path checked against a dense LAPACK solve in test_fem_eigensolvers.py) on the coarse shell carbody
(0.6 m elements, 8 040 DOF, 56 elastic modes below 36 Hz), and the Sturm counts (LDL^T inertia) at
every shift. The windowed result must give the same frequencies to 1e-10 relative (both runs
converge to ARPACK's tol 1e-10, which leaves ~1e-13 here) and the same shapes (M-weighted cosine
|phi_1^T M phi_2| = 1 - 1e-6 per mode: a mode's vector is determined to about residual / gap; the
closest pair of this mesh, 35.108 / 35.120 Hz, relative gap 3.3e-4, stays well inside that).
The symmetric carbody has that near-degenerate pair: one case puts a window's shift (a Sturm edge)
between its two members, one puts a seam between two windows through it (the pair's vectors then
come from different Lanczos runs and are M-orthogonal only to about residual / gap: the seam's
Rayleigh-Ritz step must restore M-orthonormality).
"""

import numpy as np
import pytest

from flexcar.errors import FlexcarInputError
from flexcar.fem.linear_solvers import pardiso_available
from flexcar.fem.modes import _window_k, free_free_modes_sliced, mend_seam, window_size_for_memory
from flexcar.fem.shell_carbody import build_shell_carbody
from flexcar.fem.shell_model import assemble_shell_system

CUTOFF = 36.0  # Hz, above the near-degenerate pair at 35.108 Hz of the 0.6 m mesh
SOLVERS = ["superlu", pytest.param("pardiso", marks=pytest.mark.skipif(not pardiso_available(), reason="pypardiso not installed"))]


@pytest.fixture(scope="module")
def carbody():
    mesh, config = build_shell_carbody(0.6)
    system = assemble_shell_system(mesh, config)
    f, phi, info = free_free_modes_sliced(system.K, system.M, CUTOFF, solver="superlu", memory_bytes=1e12)
    assert len(info["windows"]) == 1  # the reference: one band
    return system, f, phi


def pair(f):
    """Index i of the closest pair (f_i, f_i+1)."""
    gaps = np.diff(f) / f[:-1]
    i = int(np.argmin(gaps))
    assert gaps[i] < 1e-3 and 35.0 < f[i] < CUTOFF  # the near-degenerate pair of the symmetric body
    return i


def check_same_modes(system, f_ref, phi_ref, f, phi):
    assert f.size == f_ref.size
    np.testing.assert_allclose(f, f_ref, rtol=1e-10)
    mac = np.abs(np.einsum("ij,ij->j", phi_ref, system.M @ phi))
    np.testing.assert_allclose(mac, 1.0, atol=1e-6)
    np.testing.assert_allclose(phi.T @ (system.M @ phi), np.eye(f.size), atol=1e-9)


@pytest.mark.parametrize("top_window", [True, False])
@pytest.mark.parametrize("solver", SOLVERS)
def test_windows_give_the_single_band_modes(carbody, solver, top_window):
    system, f_ref, phi_ref = carbody
    f, phi, info = free_free_modes_sliced(system.K, system.M, CUTOFF, solver=solver, window_modes=16, top_window=top_window)
    assert len(info["windows"]) >= 4 and info["below_cutoff"] == f_ref.size and info["top_window"] is top_window
    # one LDL^T per window, the count's own besides them only without the window at the cutoff
    assert info["factorisations"] == len(info["windows"]) + (0 if top_window else 1) + info.get("shifts_moved", 0)
    # every shift's Sturm count equals the modes found below it (rigid ones included), the cutoff's too
    assert all(c["sturm_count"] == c["found_below"] for c in info["sturm_checks"])
    assert info["sturm_checks"][-1]["shift_hz"] == pytest.approx(CUTOFF) and info["sturm_checks"][-1]["sturm_count"] == 6 + f_ref.size
    check_same_modes(system, f_ref, phi_ref, f, phi)


def test_sturm_edge_between_the_members_of_a_near_degenerate_pair(carbody):
    system, f_ref, phi_ref = carbody
    i = pair(f_ref)
    middle = 0.5 * (f_ref[i] + f_ref[i + 1])
    f, phi, info = free_free_modes_sliced(system.K, system.M, CUTOFF, solver="superlu", window_modes=16, shifts_hz=[20.0, middle])
    at_middle = [c for c in info["sturm_checks"] if c["shift_hz"] == pytest.approx(middle, rel=1e-9)]
    assert at_middle and at_middle[0]["sturm_count"] == at_middle[0]["found_below"] == 6 + i + 1
    check_same_modes(system, f_ref, phi_ref, f, phi)


def test_seam_through_a_near_degenerate_pair_is_made_m_orthogonal(carbody):
    """The pair's two vectors from two runs: the second one tilted towards the first by 1e-3 rad
    (what a Lanczos run whose residual is 1e-3 of the pair's gap returns). mend_seam must detect
    the M-product, restore M-orthonormality and return the pair's eigenvalues and subspace."""
    system, f_ref, phi_ref = carbody
    i = pair(f_ref)
    a, b = phi_ref[:, [i]], phi_ref[:, [i + 1]]
    tilted = np.cos(1e-3) * b + np.sin(1e-3) * a
    stiffness = lambda x: system.K @ x  # noqa: E731
    values, vectors, cross = mend_seam(stiffness, system.M, a, tilted, tolerance=1e-8)
    assert cross == pytest.approx(np.sin(1e-3), rel=1e-6)
    np.testing.assert_allclose(vectors.T @ (system.M @ vectors), np.eye(2), atol=1e-12)
    np.testing.assert_allclose(np.sqrt(values) / (2 * np.pi), f_ref[i : i + 2], rtol=1e-10)
    # the same 2-D subspace: the projector onto it reproduces the reference vectors
    basis = vectors @ (vectors.T @ (system.M @ phi_ref[:, i : i + 2]))
    np.testing.assert_allclose(basis, phi_ref[:, i : i + 2], atol=1e-8 * np.abs(phi_ref[:, i : i + 2]).max())
    # and an orthogonal seam is left alone
    assert mend_seam(stiffness, system.M, a, b)[0] is None


@pytest.mark.parametrize("top_window", [True, False])
def test_out_of_core_store_and_first_mode_above(carbody, tmp_path, top_window):
    """Windows of 30 over the 62 eigenvalues below the cutoff: the bottom window, the window at the
    cutoff on the count's factorisation and one between them, 3 LDL^T in all; without the window
    at the cutoff the count needs one of its own (4, as the solver before it had). Its modes are
    held in a second file until the end and then appended to the first."""
    system, f_ref, phi_ref = carbody
    f, phi, info = free_free_modes_sliced(system.K, system.M, CUTOFF, solver="superlu", window_modes=30, out_of_core=True,
                                          temp_dir=str(tmp_path), include_first_above=True, top_window=top_window)
    assert isinstance(phi, np.memmap) and phi.dtype == np.float64 and info["out_of_core"]
    assert list(tmp_path.iterdir()) == []  # the files are unlinked once mapped
    assert f.size == f_ref.size + 1 and f[-1] >= CUTOFF > f[-2]
    assert len(info["windows"]) == 3 and info.get("shifts_moved", 0) == 0
    assert info["factorisations"] == (3 if top_window else 4)
    if top_window:  # what top_window=None plans from the count: it saves one (and then weighs the times)
        plan = info["top_window_plan"]
        assert (plan["factorisations_without"], plan["factorisations_with"]) == (4, 3)
    check_same_modes(system, f_ref, phi_ref[:, :], f[:-1], np.asarray(phi[:, :-1]))


@pytest.mark.parametrize("top_window", [True, False])
@pytest.mark.parametrize("solver", SOLVERS)
def test_memory_budget_bounds_every_window(carbody, solver, top_window):
    """Windows sized from memory_bytes: every run's ARPACK basis, Ritz vectors, 3 work vectors and
    deflated known vectors, (ncv + k + deflated + 3) n 8 bytes, stay within the budget, the
    windows after the bottom one (and the one at the cutoff) deflate known vectors instead of
    overlapping, and the modes are the single band's (same tolerances as above). Without the
    window at the cutoff, each later window's shift sits where its run reaches down into the
    deflated vectors and no further: no known mode is found again (the solver before this one
    found 1 and 2 again in the same case)."""
    system, f_ref, phi_ref = carbody
    n = system.K.shape[0]
    budget = 70 * n * 8.0  # 70 vectors: k = 21 per deflated window (ncv 35, 10 deflated), 26 for the first
    f, phi, info = free_free_modes_sliced(system.K, system.M, CUTOFF, solver=solver, memory_bytes=budget, top_window=top_window)
    windows = info["windows"]
    first = 2 if top_window else 1
    assert len(windows) >= 3 and all(w["deflated"] == 0 for w in windows[:first]) and all(w["deflated"] > 0 for w in windows[first:])
    for w in windows:
        assert (w["ncv"] + w["k"] + w["deflated"] + 3) * n * 8.0 <= budget
    assert info["max_seam_cross_orthogonality"] < 1e-10  # new vectors M-orthogonal to the deflated ones
    assert info["solves"] == sum(w["solves"] for w in windows) > 0
    assert info.get("shifts_moved", 0) == 0
    assert info["factorisations"] == len(info["sturm_checks"]) + 1  # the bottom window's and one per positive shift
    if not top_window:
        assert all(w["found_again"] == 0 for w in windows)
    else:  # here it saves none (4 either way), so top_window=None leaves it out
        plan = info["top_window_plan"]
        assert plan["factorisations_without"] == plan["factorisations_with"] == info["factorisations"] == 4
    check_same_modes(system, f_ref, phi_ref, f, phi)


def test_window_size_from_memory_and_bad_shifts(carbody):
    # (3 k + 1) n 8 bytes: ARPACK's 2 k + 1 basis vectors and the k Ritz vectors
    assert window_size_for_memory(3_000_000, 3 * 2**30) == int((3 * 2**30 / 24e6 - 1) // 3)
    assert window_size_for_memory(10**9, 1e6) == 4
    # one helper picks every run's k: window_modes when given, else from the budget by kind of run
    n, budget = 3_000_000, 3 * 2**30
    assert [_window_k(12, n, budget, kind) for kind in ("single", "first", "deflated")] == [12, 12, 12]
    assert _window_k(None, n, budget, "single") == window_size_for_memory(n, budget)
    k_first, k_deflated = _window_k(None, n, budget, "first"), _window_k(None, n, budget, "deflated")
    assert k_first > k_deflated  # the deflated vectors' share of the budget goes to k without them
    for k, deflated in ((k_first, 0), (k_deflated, k_deflated // 3 + 3)):
        assert (2 * k + max(14, k // 2) + 3 + deflated) * n * 8.0 <= budget  # Ritz vectors, basis, work, deflated
    system = carbody[0]
    with pytest.raises(FlexcarInputError, match="shifts_hz"):
        free_free_modes_sliced(system.K, system.M, CUTOFF, solver="superlu", shifts_hz=[CUTOFF + 1])
