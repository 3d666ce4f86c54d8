"""Building a reduced carbody: mesh -> FE assembly -> reduction basis -> FFRF invariants -> file.

:func:`build_reduced_carbody` reduces an assembled FE model (free-free modes with optional
static correction, or Craig-Bampton) and computes Exudyn's FFRF invariants;
:func:`reduce_carbody` is ``flexcar reduce``: the whole pipeline with its checks against the full
model's free-free frequencies, the file and the mode-shape pictures.
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from flexcar.errors import FlexcarInputError
from flexcar.fem.interfaces import SENSOR_NAMES, InterfacePatch, interface_definitions, select_patches
from flexcar.fem.modes import WINDOW_MEMORY_BYTES
from flexcar.fem.meshio_io import write_mode_shapes
from flexcar.fem.reduced_carbody import ReducedCarbody
from flexcar.fem.reduced_provenance import SHIPPED_REDUCED_FILE, _values_of_sources, input_hash
from flexcar.fem.reduction import (
    ReductionBasis,
    free_free_basis,
    free_free_modes_up_to,
    frequency_errors,
    hurty_craig_bampton_basis,
    reduced_free_free_frequencies_hz,
    reduced_free_free_modes,
)

__all__ = ["build_reduced_carbody", "reduce_carbody", "skew_matrix_vectorised", "exudyn_vectorised_skew_matrix"]


def build_reduced_carbody(
    stiffness,
    mass,
    node_coordinates: np.ndarray,
    points: Mapping[str, object],
    half_sizes: Mapping[str, object],
    method: str = "free-free",
    n_modes: int | None = 20,
    cutoff_hz: float | None = None,
    surface_triangles: np.ndarray | None = None,
    sensor_names: Sequence[str] = SENSOR_NAMES,
    full_frequencies_hz: np.ndarray | None = None,
    metadata: Mapping | None = None,
    progress=None,
    static_correction_axes: str = "",
    rotary_spread_nodes: np.ndarray | None = None,
    window_memory_bytes: float = WINDOW_MEMORY_BYTES,
) -> ReducedCarbody:
    """Reduce an assembled FE model and compute Exudyn's FFRF invariants.

    ``static_correction_axes`` (free-free only, e.g. "xyz"): append the inertia-relief
    residual-flexibility shapes of unit loads at every interface patch in those axes after the
    modes (:mod:`flexcar.fem.static_correction`); the metadata count them
    (``n_static_correction_shapes``) and name their loads.

    ``method``: "free-free" (``n_modes`` elastic free-free modes, or all below ``cutoff_hz`` when
    ``n_modes`` is None) or "hcb" (Craig-Bampton: RBE2 static modes of the interface patches +
    ``n_modes`` fixed-interface modes). Sensor points
    (``sensor_names``) get patches for markers/output but no static modes.

    A shell/beam/point-mass model (6 DOF per node, told by the size of ``stiffness``;
    :mod:`flexcar.fem.shell_model`) is reduced on its full 6-DOF K and M (free-free only) and
    enters Exudyn with the translational rows of the basis, the 6-DOF reduced matrices and the
    rotary inertia spread over the neighbouring nodes (:mod:`flexcar.fem.shell_ffrf`; of the
    nodes ``rotary_spread_nodes``, default all).
    """
    from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

    progress = progress or (lambda _m: None)
    if method not in ("free-free", "hcb"):
        raise FlexcarInputError("method", method, "'free-free' or 'hcb'")
    if n_modes is None and (method == "hcb" or cutoff_hz is None):
        raise FlexcarInputError("modes", n_modes, "a number of modes (or, for free-free, a cutoff frequency)")
    if n_modes is not None and (int(n_modes) != n_modes or n_modes < (1 if method == "free-free" else 0)):
        raise FlexcarInputError("modes", n_modes, "an integer >= 1 (free-free) or >= 0 (hcb)")
    timings = {}
    t0 = time.perf_counter()
    coords = np.asarray(node_coordinates, dtype=float)
    dofs_per_node = int(stiffness.shape[0]) // coords.shape[0]
    if dofs_per_node * coords.shape[0] != stiffness.shape[0] or dofs_per_node not in (3, 6):
        raise FlexcarInputError("stiffness", stiffness.shape, f"3 or 6 DOF per node for {coords.shape[0]} nodes")
    if dofs_per_node == 6 and method != "free-free":
        raise FlexcarInputError("method", method, "'free-free' for a shell/beam model (6 DOF per node)")
    roles = {n: ("sensor" if n in sensor_names else "interface") for n in points}
    patches = select_patches(coords, points, half_sizes, roles)
    timings["patches"] = time.perf_counter() - t0

    if method == "free-free":
        basis: ReductionBasis = free_free_basis(
            stiffness, mass, None if n_modes is None else int(n_modes), cutoff_hz=cutoff_hz, progress=progress,
            node_coordinates=coords, static_correction_patches=[p for p in patches if p.role == "interface"],
            static_correction_axes=static_correction_axes, window_memory_bytes=window_memory_bytes,
        )
    else:
        if static_correction_axes:
            raise FlexcarInputError("static_correction_axes", static_correction_axes,
                                    "'' for Craig-Bampton (its static constraint modes are the interface correction)")
        basis = hurty_craig_bampton_basis(stiffness, mass, coords, patches, int(n_modes), progress=progress)
    timings.update({f"basis_{k}": v for k, v in basis.timings_s.items()})

    t0 = time.perf_counter()
    progress("reduced free-free frequencies (Rayleigh-Ritz)")
    if basis.n_static_correction:
        # modes and shapes are M- and K-orthogonal: the Ritz values are the columns' own
        # frequencies, kept in column order (modes ascending, then the shapes ascending)
        reduced_hz = np.concatenate([
            reduced_free_free_frequencies_hz(basis.free_free_modes, stiffness, mass, coords),
            basis.static_correction_frequencies_hz,
        ])
    else:
        reduced_hz = reduced_free_free_frequencies_hz(basis.mode_basis, stiffness, mass, coords)
    timings["ritz"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    progress("FFRF invariants (Exudyn ObjectFFRFreducedOrderInterface)")
    fem = FEMinterface()
    fem.nodes = {"Position": coords}
    shell_report = None
    if dofs_per_node == 6:
        from flexcar.fem.shell_ffrf import translational_mass_equivalent

        # Exudyn's body has 3 coordinates per node: the translational rows and the 3-DOF mass
        # with the rotary inertia on the neighbours; K and M reduced on 6 DOF below
        fem.massMatrix, shell_report = translational_mass_equivalent(stiffness, mass, coords, spread_nodes=rotary_spread_nodes)
        fem.stiffnessMatrix = sp.csr_matrix((3 * coords.shape[0], 3 * coords.shape[0]))
        translations = (6 * np.arange(coords.shape[0])[:, None] + np.arange(3)).ravel()
        exudyn_basis = np.ascontiguousarray(basis.mode_basis[translations])
    else:
        fem.massMatrix = mass.tocsr()
        fem.stiffnessMatrix = stiffness.tocsr()
        exudyn_basis = basis.mode_basis
    fem.modeBasis = {"matrix": exudyn_basis, "type": "HCBmodes" if method == "hcb" else "NormalModes"}
    fem.eigenValues = (2.0 * np.pi * basis.reference_frequencies_hz) ** 2
    if surface_triangles is not None:
        fem.surface = [{"Name": "surface", "Trigs": np.asarray(surface_triangles, dtype=np.int64)}]
    with exudyn_vectorised_skew_matrix():
        cms = ObjectFFRFreducedOrderInterface(fem)
    if dofs_per_node == 6:
        from flexcar.fem.shell_ffrf import apply_6dof_projection

        apply_6dof_projection(cms, basis.mode_basis, stiffness, mass, coords)
    timings["invariants"] = time.perf_counter() - t0
    mesh_nodes = _condense_output_nodes(cms, patches)

    meta = {
        "method": method,
        "n_modes": int(basis.n_modes),
        "n_static_modes": int(basis.n_static_modes),
        "n_dynamic_modes": int(basis.n_dynamic_modes),
        "n_dof_full": int(stiffness.shape[0]),
        "reduced_frequencies_hz": reduced_hz.tolist(),
        "basis_reference_frequencies_hz": basis.reference_frequencies_hz.tolist(),
        "n_static_correction_shapes": int(basis.n_static_correction),
        "static_correction_loads": list(basis.static_correction_labels),
        "full_frequencies_hz": [] if full_frequencies_hz is None else np.asarray(full_frequencies_hz).tolist(),
        "timings_s": timings,
        "created_unix": time.time(),
    }
    meta["n_nodes_kept"] = int(mesh_nodes.size)
    meta["dofs_per_node"] = dofs_per_node
    if shell_report is not None:
        meta["rotary_inertia"] = shell_report.as_dict()
    meta.update(dict(metadata or {}))
    body = ReducedCarbody(cms, patches, meta, mesh_nodes)
    body.reduction_basis = basis
    return body


def _condense_output_nodes(cms, patches: Sequence[InterfacePatch]) -> np.ndarray:
    """Keep only the nodes the vehicle model uses: patch/sensor nodes and the drawn surface.

    Exudyn's C++ ObjectFFRFreducedOrder computes its equations from the reduced matrices and the
    inertia invariants (computed above from the full mass matrix); the mode-basis rows and
    reference positions are read only for markers, sensors and drawing. Dropping the other rows
    makes the file and ``add_to_mbs`` several times smaller and faster; the linear dynamics are
    unchanged (checked by the Exudyn eigenvalue and static tests on a condensed body).
    Returns the kept FE node indices (sorted); ``cms`` is modified in place.
    """
    triangles = np.asarray(cms.trigList, dtype=np.int64).reshape(-1, 3)
    keep = np.unique(np.concatenate([triangles.ravel()] + [p.node_indices for p in patches]))
    dofs = (3 * keep[:, None] + np.arange(3)).ravel()
    cms.modeBasis = np.ascontiguousarray(cms.modeBasis[dofs])
    cms.xRef = np.ascontiguousarray(np.asarray(cms.xRef)[dofs])
    cms.nNodes = int(keep.size)
    cms.trigList = np.searchsorted(keep, triangles).tolist()
    return keep


def skew_matrix_vectorised(v) -> np.ndarray:
    """Same result as ``exudyn.rigidBodyUtilities.ComputeSkewMatrix``, without Python loops.

    For a (3n,) vector: the (3n, 3) stack of node-wise skew matrices skew(v_i) (skew(a) b = a x b);
    for a (3n, m) matrix: (3n, 3m), column block j holding the skew matrices of column j.
    """
    v = np.asarray(v, dtype=float)
    columns = v.reshape(-1, 3, 1) if v.ndim == 1 else v.reshape(-1, 3, v.shape[1])
    n, _, m = columns.shape
    x, y, z = columns[:, 0, :], columns[:, 1, :], columns[:, 2, :]
    sm = np.zeros((n, 3, m, 3))
    sm[:, 0, :, 1], sm[:, 0, :, 2] = -z, y
    sm[:, 1, :, 0], sm[:, 1, :, 2] = z, -x
    sm[:, 2, :, 0], sm[:, 2, :, 1] = -y, x
    return sm.reshape(3 * n, 3 * m)


@contextlib.contextmanager
def exudyn_vectorised_skew_matrix():
    """Let Exudyn's ObjectFFRFreducedOrderInterface use :func:`skew_matrix_vectorised`.

    Exudyn forms the skew matrices of the mode basis (3n x 3m) with a Python double loop over
    nodes and modes: about 20 s of the regeneration for 90 k DOF and 80 modes. The module-level
    name in ``exudyn.FEM`` is swapped for the duration of the call only; the invariants are the
    same numbers (test_fem_reduced_body checks the two functions agree).
    """
    import exudyn.FEM as exudyn_fem

    original = exudyn_fem.ComputeSkewMatrix
    exudyn_fem.ComputeSkewMatrix = skew_matrix_vectorised
    try:
        yield
    finally:
        exudyn_fem.ComputeSkewMatrix = original


def reduce_carbody(
    parameters="carbody",
    reduction="carbody_reduction",
    mesh_file: str | Path | None = None,
    method: str | None = None,
    n_modes: int | None = None,
    output: str | Path | None = None,
    mode_shapes: bool = True,
    progress=None,
    window_memory_bytes: float = WINDOW_MEMORY_BYTES,
) -> tuple[ReducedCarbody, dict]:
    """``flexcar reduce``: mesh -> FE assembly -> reduction -> checks -> reduced carbody files.

    ``parameters``: the carbody parameter set (generated mesh), or with ``mesh_file`` the mesh's
    config TOML (material, interfaces); ``reduction``: the reduction settings set (method,
    frequency band, cutoff, HCB mode count). ``method``/``n_modes`` override the settings
    (free-free: number of elastic modes instead of the cutoff; hcb: fixed-interface modes).
    Writes ``<output>.npz`` (default ``./carbody_reduced.npz``, the current folder; never the
    package's shipped file) and, with ``mode_shapes``,
    ``<output>_modes_full.vtu`` / ``_modes_reduced.vtu`` (one point field per mode, ParaView).
    ``window_memory_bytes``: the free-free band solver's budget for one Lanczos window (more:
    fewer windows and factorisations on a large model; it changes the results only by the
    eigen-solver's tolerance, so it is not part of the input hash).
    Returns the body and a report (frequencies, errors, timings, peak memory).
    """
    import resource

    from flexcar.fem.assembly import assemble_system
    from flexcar.params import load_parameter_set

    progress = progress or (lambda _m: None)
    t_start = time.perf_counter()
    timings = {}
    settings = load_parameter_set(reduction)
    method = method or settings["reduction.method"]
    band = float(settings["reduction.frequency_band"])
    correction_axes = ""
    if method == "free-free" and "reduction.static_correction_axes" in set(settings):  # older settings files lack it
        from flexcar.fem.static_correction import parse_axes

        # checked before the mesh and the eigen-solve, so a typo costs nothing
        correction_axes = parse_axes(str(settings["reduction.static_correction_axes"]), "reduction.static_correction_axes")
    if mesh_file is None:
        from flexcar.fem.mesh import build_carbody_mesh

        ps = load_parameter_set(parameters)
        progress("mesh: generating the carbody")
        mesh = build_carbody_mesh(ps)
        flat = {k: ps[k] for k in ps}
    else:
        from flexcar.fem.shell_model import read_fe_mesh

        if parameters is None or parameters == "carbody":
            raise FlexcarInputError("--config", parameters, "a TOML file with material data and interface points for --mesh")
        progress(f"mesh: reading {mesh_file}")
        # shell/beam/point-mass cells (6 DOF per node, flexcar.fem.shell_model) or solid cells
        mesh, flat = read_fe_mesh(mesh_file, parameters)
    timings["mesh"] = time.perf_counter() - t_start
    shell = getattr(mesh, "dofs_per_node", 3) == 6
    if shell and method != "free-free":
        raise FlexcarInputError("method", method, "'free-free' for a shell/beam mesh (6 DOF per node)")

    t0 = time.perf_counter()
    if shell:
        from flexcar.fem.shell_model import assemble_shell_system

        progress(f"assembly: {mesh.n_nodes} nodes, {6 * mesh.n_nodes} DOF (shells, beams, point masses)")
        fe = assemble_shell_system(mesh, flat)
    else:
        progress(f"assembly: {mesh.n_nodes} nodes, {mesh.n_dofs} DOF")
        fe = assemble_system(mesh, flat)
    timings["assembly"] = time.perf_counter() - t0
    points, halves = interface_definitions(flat)

    if method == "free-free":
        count, cutoff = (n_modes, None) if n_modes is not None else (None, float(settings["reduction.cutoff_frequency"]))
    else:
        count, cutoff = (n_modes if n_modes is not None else int(settings["reduction.hcb_fixed_interface_modes"])), None
    options = {"method": method, "n_modes": count, "cutoff_hz": cutoff, "static_correction_axes": correction_axes}
    sources = [_source_id(parameters), _source_id(reduction)]
    meta = {
        "parameter_sources": sources,
        "mesh_file": None if mesh_file is None else str(Path(mesh_file).resolve()),
        "options": options,
        "input_hash": input_hash(_values_of_sources(sources), options, mesh_file),
        "model": "carbody" if mesh_file is None else "user_mesh",
        "frequency_band_hz": band,
    }
    body = build_reduced_carbody(
        fe.K, fe.M, fe.node_coordinates, points, halves, method=method, n_modes=count, cutoff_hz=cutoff,
        surface_triangles=_shell_triangles(mesh) if shell else _surface_triangles(mesh), metadata=meta, progress=progress,
        static_correction_axes=correction_axes, rotary_spread_nodes=_concentrated_rotary_nodes(mesh) if shell else None,
        window_memory_bytes=window_memory_bytes,
    )
    timings.update(body.metadata["timings_s"])

    # reference: the full model's free-free modes over the band (the free-free basis is them)
    t0 = time.perf_counter()
    if method == "free-free" and body.metadata["basis_reference_frequencies_hz"][-1] >= band:
        full_hz = np.asarray(body.metadata["basis_reference_frequencies_hz"])
        full_shapes = body.reduction_basis.free_free_modes
    else:
        progress(f"full-model free-free modes up to {band:g} Hz (reference)")
        full_hz, full_shapes = free_free_modes_up_to(fe.K, fe.M, band, progress=progress)
    timings["reference_modes"] = time.perf_counter() - t0
    errors = frequency_errors(body.mode_frequencies_hz, full_hz, band)
    body.metadata["full_frequencies_hz"] = full_hz.tolist()
    body.metadata["max_error_below_band"] = float(np.max(np.abs(errors))) if errors.size else 0.0

    t0 = time.perf_counter()
    path = Path(output) if output is not None else Path.cwd() / SHIPPED_REDUCED_FILE
    path = path.with_suffix(".npz")
    progress(f"writing {path}")
    body.metadata["timings_s"] = timings
    body.save(path)
    files = [str(path)]
    if mode_shapes:
        n_show = int(np.sum(full_hz < band)) or min(10, full_hz.size)
        full_path = path.with_name(path.stem + "_modes_full.vtu")
        red_hz, red_shapes = reduced_free_free_modes(body.reduction_basis.mode_basis, fe.K, fe.M, fe.node_coordinates, n_show)
        red_path = path.with_name(path.stem + "_modes_reduced.vtu")
        if shell:
            from flexcar.fem.shell_model import write_shell_mode_shapes

            write_shell_mode_shapes(full_path, mesh, full_shapes[:, :n_show], full_hz[:n_show])
            write_shell_mode_shapes(red_path, mesh, red_shapes, red_hz)
        else:
            # uncompressed binary: zlib on 2 x 75 MB of mode shapes took several seconds of the regeneration
            write_mode_shapes(full_path, mesh, full_shapes[:, :n_show], full_hz[:n_show], compression=None)
            write_mode_shapes(red_path, mesh, red_shapes, red_hz, compression=None)
        files += [str(full_path), str(red_path)]
    timings["write"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_start
    report = {
        "file": str(path),
        "files": files,
        "method": method,
        "n_dof_full": int(fe.K.shape[0]),
        "n_modes": body.n_modes,
        "n_static_modes": body.metadata["n_static_modes"],
        "n_static_correction_shapes": body.n_static_correction,
        "static_correction_frequencies_hz": body.mode_frequencies_hz[body.n_free_free_modes:].tolist(),
        "frequency_band_hz": band,
        "modes_below_band": int(errors.size),
        "max_error_below_band": body.metadata["max_error_below_band"],
        "highest_reduced_frequency_hz": float(body.mode_frequencies_hz[: body.n_free_free_modes].max()),
        "full_frequencies_hz": full_hz[: errors.size].tolist(),
        "reduced_frequencies_hz": body.mode_frequencies_hz[: errors.size].tolist(),
        "relative_errors": errors.tolist(),
        "timings_s": timings,
        "peak_memory_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "input_hash": meta["input_hash"],
    }
    return body, report


def _source_id(source) -> str:
    """A parameter-set name as is, a TOML path made absolute (the file is re-read on load)."""
    path = Path(str(source))
    return str(path.resolve()) if path.is_file() else str(source)


def _concentrated_rotary_nodes(mesh) -> np.ndarray:
    """Nodes of the beams and point masses of a shell model: their rotary inertia is spread over
    the neighbouring nodes in Exudyn's 3-DOF mass, the shells' own is not
    (:mod:`flexcar.fem.shell_ffrf`, "Which nodes are spread")."""
    cells = [b.cells.ravel() for b in mesh.blocks if b.cell_type in ("line", "vertex")]
    return np.unique(np.concatenate(cells)) if cells else np.zeros(0, dtype=np.int64)


def _shell_triangles(mesh) -> np.ndarray | None:
    """The shell cells of a :class:`~flexcar.fem.shell_model.ShellMesh` as triangles (for drawing;
    quads split along the 0-2 diagonal); beams and point masses are not drawn."""
    parts = []
    for block in mesh.blocks:
        if block.cell_type == "quad":
            parts += [block.cells[:, [0, 1, 2]], block.cells[:, [0, 2, 3]]]
        elif block.cell_type == "triangle":
            parts.append(block.cells)
    return np.vstack(parts).astype(np.int64) if parts else None


def _surface_triangles(mesh) -> np.ndarray | None:
    """Boundary faces of a hexahedral/tetrahedral mesh as corner triangles (for drawing)."""
    cells = np.asarray(mesh.cells)
    if mesh.cell_type.startswith("hexahedron"):
        faces = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
    elif mesh.cell_type.startswith("tetra"):
        faces = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    else:
        return None
    all_faces = cells[:, faces].reshape(-1, faces.shape[1])
    keys = np.sort(all_faces, axis=1)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    boundary = all_faces[counts[inverse.ravel()] == 1]
    if boundary.shape[1] == 4:
        return np.vstack([boundary[:, [0, 1, 2]], boundary[:, [0, 2, 3]]]).astype(np.int64)
    return boundary.astype(np.int64)
