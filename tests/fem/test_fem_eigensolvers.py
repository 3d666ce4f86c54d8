"""Large-model eigen-solver path (flexcar.fem.linear_solvers, flexcar.fem.modes) and the shell
carbody generator (flexcar.fem.shell_carbody).

Independent numbers:
* the Sturm count and the modes below a cutoff against a dense generalized eigen-solve
  (scipy.linalg.eigh, LAPACK) of a small free plate: the count must be exact and the frequencies
  agree to 1e-8 relative (ARPACK at tol 1e-10 leaves ~1e-11; the margin covers round-off of the
  dense solve of a matrix with condition ~1e8);
* the SuperLU and PARDISO paths against each other on the same shell carbody (skipped without
  pypardiso): same count, frequencies to 1e-8;
* the generated carbody's shell area per part against the closed-form areas of its mid-surfaces
  (rectangles, a circular arch, circular segments, minus the openings): the flat facets of the
  arch are chords, shorter than the arc by (h / r)^2 / 24 of the length (h element size, r arch
  radius), 7e-4 at h = 0.4 m, hence the tolerance 2e-3.
"""

import numpy as np
import pytest
import scipy.linalg as sla

from flexcar.errors import FlexcarInputError
from flexcar.fem.linear_solvers import AUTO_PARDISO_MIN_DOFS, factorize, pardiso_available
from flexcar.fem.modes import count_modes_below, free_free_modes, free_free_modes_below
from flexcar.fem.shell_carbody import build_shell_carbody, shell_carbody_config
from flexcar.fem.shell_model import ShellCells, ShellMesh, assemble_shell_system

needs_pardiso = pytest.mark.skipif(not pardiso_available(), reason="pypardiso (optional extra flexcar[fast]) not installed")


def free_plate_system():
    """Free 0.6 m x 0.4 m aluminium plate, 4 mm, 12 x 8 MITC4 quads (702 DOF)."""
    xs, ys = np.linspace(0, 0.6, 13), np.linspace(0, 0.4, 9)
    x, y = np.meshgrid(xs, ys, indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    idx = np.arange(x.size).reshape(x.shape)
    quads = np.column_stack([idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()])
    mesh = ShellMesh(pts, [ShellCells("quad", quads, np.full(len(quads), "plate"))])
    params = {"material.youngs_modulus": 70e9, "material.poisson_ratio": 0.3, "material.density": 2700.0, "shell.thickness": 0.004}
    return assemble_shell_system(mesh, params)


@pytest.fixture(scope="module")
def plate():
    system = free_plate_system()
    values = sla.eigh(system.K.toarray(), system.M.toarray(), eigvals_only=True)
    dense_hz = np.sign(values) * np.sqrt(np.abs(values)) / (2 * np.pi)
    return system, dense_hz


@pytest.mark.parametrize("solver", ["superlu", pytest.param("pardiso", marks=needs_pardiso)])
def test_sturm_count_and_modes_below_cutoff_match_dense_solve(plate, solver):
    system, dense_hz = plate
    elastic = dense_hz[6:]
    assert np.all(np.abs(dense_hz[:6]) < 1e-2 * elastic[0])  # six rigid modes in the dense reference
    cutoff = 0.5 * (elastic[14] + elastic[15])  # between the 15th and 16th elastic modes
    assert count_modes_below(system.K, system.M, cutoff, solver=solver) == 6 + 15
    f, phi, info = free_free_modes_below(system.K, system.M, cutoff, solver=solver)
    assert (info["below_cutoff"], info["solver"]) == (15, solver)
    np.testing.assert_allclose(f, elastic[:15], rtol=1e-8)
    np.testing.assert_allclose(phi.T @ (system.M @ phi), np.eye(15), atol=1e-8)


@pytest.fixture(scope="module")
def coarse_carbody():
    mesh, config = build_shell_carbody(0.4)
    return mesh, config, assemble_shell_system(mesh, config)


@needs_pardiso
def test_pardiso_and_superlu_agree_on_shell_carbody(coarse_carbody):
    _, _, system = coarse_carbody
    results = {s: free_free_modes_below(system.K, system.M, 30.0, solver=s) for s in ("superlu", "pardiso")}
    (f_lu, phi_lu, info_lu), (f_pd, phi_pd, info_pd) = results["superlu"], results["pardiso"]
    assert info_lu["below_cutoff"] == info_pd["below_cutoff"] > 10
    np.testing.assert_allclose(f_pd, f_lu, rtol=1e-8)
    # the shapes of well-separated modes agree up to sign (M-weighted cosine 1)
    gaps = np.diff(f_lu) / f_lu[:-1]
    isolated = np.flatnonzero(np.minimum(np.r_[np.inf, gaps], np.r_[gaps, np.inf]) > 1e-3)
    cosine = np.abs(np.einsum("ij,ij->j", phi_lu[:, isolated], system.M @ phi_pd[:, isolated]))
    np.testing.assert_allclose(cosine, 1.0, atol=1e-6)


def test_auto_solver_choice_and_bad_name(plate):
    system, _ = plate
    assert system.K.shape[0] < AUTO_PARDISO_MIN_DOFS
    assert factorize(system.K + system.M, solver="auto").solver == "superlu"  # small system: SuperLU
    with pytest.raises(FlexcarInputError, match="solver"):
        factorize(system.K + system.M, solver="cholmod")


def test_shell_carbody_areas_per_part_match_closed_form(coarse_carbody):
    from flexcar.fem.mesh import carbody_geometry
    from flexcar.params import load_parameter_set

    mesh, config, system = coarse_carbody
    params = load_parameter_set("carbody")
    g = carbody_geometry(params)
    x_len = g["geometry.length"] - g["walls.end.depth"]  # tube between the end-wall mid-planes
    y_s = 0.5 * (g["geometry.width"] - g["walls.side.depth"])
    z_floor = g["underframe.depth"] + 0.5 * g["walls.floor.depth"]
    half_w, rise = 0.5 * g["geometry.width"], g["geometry.roof_rise"]
    big_r = (half_w**2 + rise**2) / (2 * rise)
    r = big_r - 0.5 * g["walls.roof.depth"]  # roof mid-surface radius, centre at height - R
    z_wall_top = g["geometry.height"] - big_r + np.sqrt(r**2 - y_s**2)
    theta = 2 * np.arcsin(y_s / r)
    openings = (g["openings.window_count"] * g["openings.window_width"] * (g["openings.window_head_height"] - g["openings.window_sill_height"])
                + 2 * g["openings.door_width"] * g["openings.door_height"])
    expected = {
        "floor": 2 * y_s * x_len,
        "side": 2 * (x_len * (z_wall_top - z_floor) - openings),
        "roof": r * theta * x_len,
        "end": 2 * (2 * y_s * (z_wall_top - z_floor) + 0.5 * r**2 * (theta - np.sin(theta))
                    - g["openings.gangway_width"] * g["openings.gangway_height"]),
    }
    for part, area in expected.items():
        # structural mass of the part = rho (2 skins + webs) x area (the equivalent section keeps the mass per area)
        per_area = params["material.density"] * (2 * params[f"walls.{part}.skin_thickness"] + params[f"walls.{part}.core_web_thickness"])
        assert system.part_mass[part] / per_area == pytest.approx(area, rel=2e-3), part
    assert system.total_mass == pytest.approx(params["mass.total"], rel=1e-12)
    assert sorted(mesh.part_names) == ["end", "floor", "roof", "side"]


def test_equivalent_section_keeps_skin_stiffness_and_mass():
    """E_eq t = E 2 t_s (membrane of the two skins), E_eq t^3 / 12 = E I_b with the two skins'
    I_b = 2 (t_s^3 / 12 + t_s ((d - t_s) / 2)^2) (parallel axis), rho_eq t = rho (2 t_s + t_w):
    checked against the wall data of the parameter set and a direct integral of z^2 over the skins."""
    from flexcar.params import load_parameter_set

    params = load_parameter_set("carbody")
    config = shell_carbody_config(params)
    e, rho = params["material.youngs_modulus"], params["material.density"]
    for part in ("floor", "side", "roof", "end"):
        d, ts, tw = (params[f"walls.{part}.{k}"] for k in ("depth", "skin_thickness", "core_web_thickness"))
        t, e_eq, rho_eq = (config[f"shell.parts.{part}.{k}"] for k in ("thickness", "youngs_modulus", "density"))
        z = np.linspace(d / 2 - ts, d / 2, 20001)  # one skin, trapezoidal rule on z^2 (error ~1e-9 relative)
        skin_inertia = 2 * np.trapezoid(z**2, z)
        assert e_eq * t == pytest.approx(e * 2 * ts, rel=1e-12)
        assert e_eq * t**3 / 12 == pytest.approx(e * skin_inertia, rel=1e-7)
        assert rho_eq * t == pytest.approx(rho * (2 * ts + tw), rel=1e-12)


def test_shell_carbody_node_count_scales_with_inverse_square_of_element_size():
    n_coarse = build_shell_carbody(0.1)[0].n_nodes
    n_fine = build_shell_carbody(0.05)[0].n_nodes
    # surface mesh: n ~ area / h^2 plus the grid lines through the opening edges and the boundary
    # nodes (~ perimeter / h), which make the ratio fall short of 4 (2.9 between 0.4 and 0.2 m,
    # where the opening lines dominate; 3.83 between 0.1 and 0.05 m)
    assert 3.7 < n_fine / n_coarse < 4.0


def test_shell_carbody_rejects_bad_element_size():
    with pytest.raises(FlexcarInputError, match="element_size"):
        build_shell_carbody(0.0)


def test_free_free_modes_solver_option_keeps_rigid_mode_check(plate):
    system, dense_hz = plate
    f = free_free_modes(system.K, system.M, 5, solver="superlu")[0]
    np.testing.assert_allclose(f, dense_hz[6:11], rtol=1e-8)


def test_lanczos_without_stiffness_when_factor_is_given(plate):
    """ARPACK's shift-invert mode applies only the factor and M, so K may be freed (large models)."""
    from flexcar.fem.linear_solvers import factorize_shifted

    system, dense_hz = plate
    sigma = -((2 * np.pi * 1.0) ** 2)
    factor = factorize_shifted(system.K, system.M, sigma, solver="superlu")
    f = free_free_modes(None, system.M, 5, factor=factor)[0]
    np.testing.assert_allclose(f, dense_hz[6:11], rtol=1e-8)
    with pytest.raises(FlexcarInputError, match="stiffness"):
        free_free_modes(None, system.M, 5)


@pytest.mark.parametrize("solver", ["superlu", pytest.param("pardiso", marks=needs_pardiso)])
def test_deflated_shift_invert_skips_the_known_eigenvectors(plate, solver):
    """Deflation (what spectrum slicing uses instead of overlapping windows): with the dense
    eigenvectors of the 4 eigenvalues nearest a shift inside the band projected out, ARPACK must
    return the next 6 nearest ones of the dense solve (frequencies to 1e-8 relative, the dense
    reference's margin above), M-orthogonal to the deflated vectors (to 1e-10: the projection is
    applied after every solve, so only round-off of the M-products remains)."""
    import scipy.linalg as sla

    from flexcar.fem.linear_solvers import factorize_shifted, shift_invert_eigsh

    system, _ = plate
    K, M = system.K.toarray(), system.M.toarray()
    values, vectors = sla.eigh(K, M)  # M-orthonormal columns
    elastic = values[6:]
    shift = 0.5 * (elastic[10] + elastic[11])
    nearest = 6 + np.argsort(np.abs(elastic - shift))
    deflated, expected = nearest[:4], np.sort(values[nearest[4:10]])
    X = np.asfortranarray(vectors[:, deflated])
    factor = factorize_shifted(system.K, system.M, shift, solver=solver, positive_definite=False)
    found, phi = shift_invert_eigsh(None, system.M, 6, shift=shift, factor=factor, tol=1e-10, ncv=20, deflate=X)
    np.testing.assert_allclose(np.sqrt(found), np.sqrt(expected), rtol=1e-8)
    assert np.max(np.abs(X.T @ (system.M @ phi))) < 1e-10


@pytest.mark.parametrize("top_window", [True, False])
def test_spectrum_slicing_matches_dense_solve(plate, top_window):
    """free_free_modes_sliced in windows of 14 over the plate's 45 lowest elastic modes (and the
    first above the cutoff) against the dense solve, with and without the window at the cutoff
    that runs on the Sturm count's own factorisation: the same frequencies to 1e-8, M-orthonormal
    shapes, every shift's count equal to the modes found below it, and one LDL^T per window when
    the count's serves the top window (one more, the count's own, without it), besides the
    factorisations of shifts that had to move."""
    from flexcar.fem.modes import free_free_modes_sliced

    system, dense_hz = plate
    elastic = dense_hz[6:]
    cutoff = 0.5 * (elastic[44] + elastic[45])
    f, phi, info = free_free_modes_sliced(system.K, system.M, cutoff, solver="superlu", window_modes=14, top_window=top_window,
                                          include_first_above=True)
    np.testing.assert_allclose(f, elastic[:46], rtol=1e-8)
    np.testing.assert_allclose(phi.T @ (system.M @ phi), np.eye(46), atol=1e-8)
    windows = info["windows"]
    assert info["top_window"] is top_window and len(windows) >= 4
    assert all(c["sturm_count"] == c["found_below"] for c in info["sturm_checks"])
    assert info["sturm_checks"][-1]["shift_hz"] == pytest.approx(cutoff) and info["sturm_checks"][-1]["sturm_count"] == 6 + 45
    assert info["factorisations"] == len(windows) + (0 if top_window else 1) + info.get("shifts_moved", 0)
    if top_window:
        assert windows[0]["shift_hz"] == pytest.approx(cutoff) and windows[0]["factor"] == "the count's"


@pytest.mark.parametrize("spoiled_run", [0, 2])
def test_spectrum_slicing_detects_a_missed_mode(plate, monkeypatch, spoiled_run):
    """A Lanczos run that loses one of its eigenpairs (run 0: the window at the cutoff, run 2: the
    first window between the bottom one and it) must be caught by the Sturm counts (the count at
    that run's shift or at the cutoff), not returned as a band with a mode missing."""
    import flexcar.fem.linear_solvers as ls
    from flexcar.fem.modes import free_free_modes_sliced

    system, dense_hz = plate
    elastic = dense_hz[6:]
    cutoff = 0.5 * (elastic[44] + elastic[45])
    original = ls.shift_invert_eigsh
    calls = [0]

    def losing_one(*args, **kwargs):
        values, vectors = original(*args, **kwargs)
        calls[0] += 1
        if calls[0] - 1 != spoiled_run:
            return values, vectors
        shift = kwargs["shift"]
        drop = int(np.flatnonzero(values < shift)[-1])  # the run's highest eigenvalue below its shift
        return np.delete(values, drop), np.delete(vectors, drop, axis=1)

    monkeypatch.setattr(ls, "shift_invert_eigsh", losing_one)
    with pytest.raises(FlexcarInputError, match="Sturm count|missed or repeated"):
        free_free_modes_sliced(system.K, system.M, cutoff, solver="superlu", window_modes=14, top_window=True)
