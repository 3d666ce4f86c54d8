"""Reduction bases for the floating-frame (FFRF) carbody: Hurty-Craig-Bampton and free-free modes.

The elastic displacement of the FE nodes is u = Psi q with a few columns Psi (modes) and modal
coordinates q; the body's rigid motion is carried by the floating frame (Exudyn's
``ObjectFFRFreducedOrder``; Zwölfer & Gerstmayr, Acta Mech. 231, 2020). Two classical bases:

* **Free-free modal truncation** (Craig & Kurdila, Fundamentals of Structural Dynamics, 2nd ed.,
  ch. 14): Psi = the lowest elastic free-free eigenvectors of K phi = omega^2 M phi. The reduced
  body reproduces these frequencies exactly and nothing above them. Truncated alone it misses
  the quasi-static share of the modes above the cutoff at the connection points, which matters
  for the bracket-to-floor transfer of the carbody even behind soft mounts (1-2.5 % in the
  Sperling indices, benchmarks/bench_carbody_basis.py); ``static_correction_axes`` appends
  inertia-relief residual-flexibility shapes at the interfaces (:mod:`flexcar.fem.static_correction`).
* **Hurty-Craig-Bampton** (Hurty, AIAA J. 3, 1965; Craig & Bampton, AIAA J. 6, 1968), with rigid
  (RBE2) interfaces as in Exudyn's ``FEMinterface.ComputeHurtyCraigBamptonModes``: 6 static
  constraint modes per interface (unit motion of the rigid patch, all other interfaces fixed:
  Psi_i = -K_ii^-1 K_ib T) plus fixed-interface normal modes of (K_ii, M_ii). The first
  interface's 6 modes are left out: together with the frame motion they are the rigid-body
  motion (Exudyn does the same, ``excludeRigidBodyMotion=True``). Exact for static loads at the
  interfaces, but the static modes bring frequencies of hundreds of Hz into the reduced body.

Choice for the carbody (measured by ``benchmarks/bench_fem_reduction.py`` on the default mesh,
90 942 DOF, 2 shared cores): free-free modes up to 50 Hz give 74 modal coordinates, reproduce
all 49 full-model modes below 40 Hz to < 1e-8 and the highest reduced frequency is 50.3 Hz
(63 s); Craig-Bampton with the 10 interfaces (54 static modes) and 60 fixed-interface modes has
114 coordinates, is still 4.2 % off below 40 Hz (the thin-walled body has about 50 modes there,
local panel modes included) and reaches 2059 Hz (78 s). The default is therefore free-free
(``carbody_reduction.toml``); Craig-Bampton stays available (``flexcar reduce --method hcb``)
for stiff connections whose local compliance matters.

This module follows Exudyn's RBE2 algorithm step by step but factorises K_ii once, with the
symmetric SuperLU of :mod:`flexcar.fem.linear_solvers`, for both the eigen-solve and the static
solves (Exudyn's routine factorises it twice with a non-symmetric LU: 10x slower here).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from flexcar.errors import FlexcarInputError
from flexcar.fem.interfaces import InterfacePatch, rigid_patch_map
from flexcar.fem.linear_solvers import factorize_symmetric, shift_invert_eigsh
from flexcar.fem.modes import (WINDOW_MEMORY_BYTES, free_free_modes, rigid_body_fields,  # one eigen-solver, one set of rigid-body fields
                               rigid_body_modes)

__all__ = [
    "ReductionBasis",
    "rigid_body_modes",
    "free_free_modes_up_to",
    "count_eigenvalues_below",
    "free_free_basis",
    "hurty_craig_bampton_basis",
    "reduced_matrices",
    "reduced_free_free_frequencies_hz",
    "reduced_free_free_modes",
    "frequency_errors",
]

Progress = Callable[[str], None]


def _noop(_message: str) -> None:
    return None


@dataclass
class ReductionBasis:
    """A reduction basis Psi (n_dof x n_modes) and how it was made.

    ``reference_frequencies_hz`` are the eigenfrequencies the basis was built from: free-free
    elastic frequencies (method "free-free") or fixed-interface frequencies ("hcb").
    """

    method: str
    mode_basis: np.ndarray
    n_static_modes: int
    n_dynamic_modes: int
    reference_frequencies_hz: np.ndarray
    timings_s: dict = field(default_factory=dict)
    #: static-correction shapes appended after the modes (free-free only, flexcar.fem.static_correction)
    n_static_correction: int = 0
    #: their Ritz frequencies and the interface loads they span ('<patch>:<axis>')
    static_correction_frequencies_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    static_correction_labels: list = field(default_factory=list)

    @property
    def n_modes(self) -> int:
        return int(self.mode_basis.shape[1])

    @property
    def free_free_modes(self) -> np.ndarray:
        """The columns that are eigenvectors (all but the static-correction shapes)."""
        return self.mode_basis[:, : self.n_modes - self.n_static_correction]


def count_eigenvalues_below(stiffness: sp.spmatrix, mass: sp.spmatrix, frequency_hz: float, solver: str = "auto") -> int | None:
    """Number of eigenvalues omega^2 < (2 pi f)^2 of K phi = omega^2 M phi, by Sylvester's law of
    inertia (:func:`flexcar.fem.modes.count_modes_below`, the one Sturm count of flexcar.fem);
    None where no exact count is available (the LDL^T needed perturbed or off-diagonal pivots)."""
    from flexcar.fem.modes import count_modes_below

    try:
        return count_modes_below(stiffness, mass, frequency_hz, solver=solver)
    except FlexcarInputError:
        return None


def free_free_modes_up_to(
    stiffness: sp.spmatrix,
    mass: sp.spmatrix,
    cutoff_hz: float,
    first_guess: int | None = None,
    max_modes: int = 600,
    shift_hz: float = 1.0,
    n_rigid_body_modes: int = 6,
    progress: Progress = _noop,
    return_factor: bool = False,
    solver: str = "auto",
    memory_bytes: float = WINDOW_MEMORY_BYTES,
):
    """All elastic free-free modes below ``cutoff_hz`` plus the first one above it.

    With ``return_factor`` a third item is the factor of K + (2 pi shift_hz)^2 M (for the
    static-correction solves, :mod:`flexcar.fem.static_correction`).

    The one free-free band solver of flexcar.fem, :func:`flexcar.fem.modes.free_free_modes_sliced`:
    the count below the cutoff from the inertia of K - sigma_cut M, then one shift-invert Lanczos
    run for the band, or windows along the spectrum when the band's Lanczos arrays exceed
    ``memory_bytes`` (large shell models). ARPACK's tolerance 1e-8 (frequencies to ~1e-9).
    ``first_guess`` is accepted for compatibility and not used (the count is exact);
    ``solver``: "auto" (PARDISO from 20 000 DOF when installed), "superlu" or "pardiso".
    """
    from flexcar.fem.modes import free_free_modes_sliced

    del first_guess
    progress(f"Sturm count and free-free eigen-solve of the modes below {cutoff_hz:g} Hz")
    freqs, vectors, info = free_free_modes_sliced(
        stiffness, mass, cutoff_hz, n_rigid=n_rigid_body_modes, shift_hz=shift_hz, tol=1e-8, solver=solver,
        memory_bytes=memory_bytes, include_first_above=True, keep_factor=return_factor, max_modes=max_modes, progress=progress,
    )
    if return_factor:
        return freqs, vectors, info["factor"]
    return freqs, vectors


def free_free_basis(
    stiffness: sp.spmatrix,
    mass: sp.spmatrix,
    n_elastic_modes: int | None = None,
    cutoff_hz: float | None = None,
    progress: Progress = _noop,
    node_coordinates: np.ndarray | None = None,
    static_correction_patches: Sequence[InterfacePatch] | None = None,
    static_correction_axes: str = "",
    window_memory_bytes: float = WINDOW_MEMORY_BYTES,
) -> ReductionBasis:
    """Free-free modal truncation: the lowest ``n_elastic_modes`` elastic modes, or all modes
    below ``cutoff_hz`` (and the first above it) when no count is given. ``window_memory_bytes``:
    the band solver's budget for one Lanczos window (:func:`free_free_modes_up_to`).

    With ``static_correction_axes`` (e.g. "xyz") the inertia-relief residual-flexibility shapes
    of unit loads at the interface patches ``static_correction_patches`` are appended after the
    modes (:mod:`flexcar.fem.static_correction`; ``node_coordinates`` needed), computed with the
    eigen-solve's own factorisation.
    """
    from flexcar.fem.linear_solvers import factorize_shifted
    from flexcar.fem.static_correction import parse_axes, static_correction_shapes

    axes = parse_axes(static_correction_axes, "reduction.static_correction_axes")
    t0 = time.perf_counter()
    shift_hz = 1.0  # the shift of flexcar.fem.modes.free_free_modes (K + (2 pi 1 Hz)^2 M is SPD)
    if n_elastic_modes is not None:
        progress(f"free-free eigen-solve ({n_elastic_modes} elastic modes, {stiffness.shape[0]} DOF)")
        factor = factorize_shifted(stiffness, mass, -((2.0 * np.pi * shift_hz) ** 2))
        freqs, vectors = free_free_modes(stiffness, mass, int(n_elastic_modes), tol=1e-10, shift_hz=shift_hz, factor=factor)
    elif cutoff_hz is not None:
        freqs, vectors, factor = free_free_modes_up_to(stiffness, mass, cutoff_hz, shift_hz=shift_hz, progress=progress,
                                                       return_factor=True, memory_bytes=window_memory_bytes)
    else:
        raise FlexcarInputError("modes", None, "a number of modes or a cutoff frequency")
    timings = {"eigen_solve": time.perf_counter() - t0}
    basis = ReductionBasis(
        method="free-free",
        mode_basis=np.ascontiguousarray(vectors) if not axes else None,  # with shapes: built once below
        n_static_modes=0,
        n_dynamic_modes=int(freqs.size),
        reference_frequencies_hz=freqs,
        timings_s=timings,
    )
    if axes:
        if node_coordinates is None or not static_correction_patches:
            raise FlexcarInputError("static correction", axes, "node coordinates and interface patches")
        correction = static_correction_shapes(stiffness, mass, node_coordinates, static_correction_patches, vectors,
                                              factor, (2.0 * np.pi * shift_hz) ** 2, axes=axes, progress=progress)
        if hasattr(factor, "release"):  # PARDISO's factor (GBs for a large shell model) is not needed any more
            factor.release()
        del factor
        # modes and shapes written once into one array (no copy of the modes beside it)
        n_kept = vectors.shape[1]
        combined = np.empty((vectors.shape[0], n_kept + correction.shapes.shape[1]))
        combined[:, :n_kept] = vectors
        combined[:, n_kept:] = correction.shapes
        basis.mode_basis = combined
        basis.n_static_correction = int(correction.shapes.shape[1])
        basis.static_correction_frequencies_hz = correction.frequencies_hz
        basis.static_correction_labels = correction.load_labels
        timings.update({f"static_correction_{k}": v for k, v in correction.timings_s.items()})
    return basis


def hurty_craig_bampton_basis(
    stiffness: sp.spmatrix,
    mass: sp.spmatrix,
    node_coordinates: np.ndarray,
    patches: Sequence[InterfacePatch],
    n_fixed_interface_modes: int,
    exclude_first_interface: bool = True,
    progress: Progress = _noop,
) -> ReductionBasis:
    """Craig-Bampton basis with rigid (RBE2) interface patches, Exudyn's RBE2 variant.

    Columns: 6 static modes per interface patch (the first patch's left out when
    ``exclude_first_interface``), then ``n_fixed_interface_modes`` fixed-interface modes.
    Only patches with role "interface" enter; sensor patches are ignored here.
    """
    patches = [p for p in patches if p.role == "interface"]
    if not patches:
        raise FlexcarInputError("interfaces", [], "at least one interface patch for Craig-Bampton")
    timings: dict[str, float] = {}
    n = stiffness.shape[0]
    k = sp.csr_matrix(stiffness)
    m = sp.csr_matrix(mass)
    dof_b = np.concatenate([(3 * p.node_indices[:, None] + np.arange(3)).ravel() for p in patches])
    if np.unique(dof_b).size != dof_b.size:
        raise FlexcarInputError("interfaces", [p.name for p in patches], "disjoint node patches")
    is_boundary = np.zeros(n, dtype=bool)
    is_boundary[dof_b] = True
    dof_i = np.flatnonzero(~is_boundary)

    t0 = time.perf_counter()
    k_ii = k[dof_i][:, dof_i].tocsc()
    m_ii = m[dof_i][:, dof_i].tocsc()
    k_ib = k[dof_i][:, dof_b]
    progress(f"factorise K_ii ({dof_i.size} interior DOF, symmetric SuperLU)")
    factor = factorize_symmetric(k_ii)
    timings["factorise"] = time.perf_counter() - t0

    # static constraint modes: boundary moves rigidly with each interface in turn (RBE2)
    t0 = time.perf_counter()
    t_all = sla.block_diag(*[rigid_patch_map(node_coordinates, p) for p in patches])
    if exclude_first_interface:
        t_all = t_all[:, 6:]
    n_static = t_all.shape[1]
    progress(f"static modes ({n_static} interface DOF)")
    static_interior = -factor.solve(np.asarray(k_ib @ t_all))
    timings["static_modes"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    if n_fixed_interface_modes > 0:
        progress(f"fixed-interface eigen-solve ({n_fixed_interface_modes} modes)")
        eig_values, eig_vectors = shift_invert_eigsh(k_ii, m_ii, n_fixed_interface_modes, shift=0.0, factor=factor, tol=1e-10)
    else:
        eig_values, eig_vectors = np.zeros(0), np.zeros((dof_i.size, 0))
    timings["eigen_solve"] = time.perf_counter() - t0

    basis = np.zeros((n, n_static + n_fixed_interface_modes))
    basis[dof_b, :n_static] = t_all
    basis[dof_i, :n_static] = static_interior
    basis[dof_i, n_static:] = eig_vectors
    return ReductionBasis(
        method="hcb",
        mode_basis=basis,
        n_static_modes=n_static,
        n_dynamic_modes=n_fixed_interface_modes,
        reference_frequencies_hz=np.sqrt(np.abs(eig_values)) / (2.0 * np.pi),
        timings_s=timings,
    )


def reduced_matrices(basis: np.ndarray, stiffness: sp.spmatrix, mass: sp.spmatrix,
                     leading: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Galerkin projection K_r = Psi^T K Psi, M_r = Psi^T M Psi (symmetrised against round-off),
    Psi = [leading, basis] (``leading``, e.g. the rigid-body fields, taken as the first columns
    without forming Psi). Formed 16 columns at a time, so that neither Psi nor K Psi and M Psi
    (each GBs for a large shell model) are held whole beside ``basis``."""
    parts = ([np.asarray(leading, dtype=float)] if leading is not None else []) + [basis]
    blocks = [(part, j) for part in parts for j in range(0, part.shape[1], 16)]
    n_columns = sum(part.shape[1] for part in parts)
    k_r, m_r = np.empty((n_columns, n_columns)), np.empty((n_columns, n_columns))
    column = 0
    for part, j in blocks:
        block = part[:, j:j + 16]
        width = block.shape[1]
        for matrix, out in ((stiffness, k_r), (mass, m_r)):
            product = np.asarray(matrix @ block)
            out[:, column:column + width] = np.vstack([p.T @ product for p in parts])
        column += width
    return 0.5 * (k_r + k_r.T), 0.5 * (m_r + m_r.T)


def reduced_free_free_modes(
    basis: np.ndarray, stiffness: sp.spmatrix, mass: sp.spmatrix, node_coordinates: np.ndarray, n_modes: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Elastic free-free modes of the reduced floating body (Rayleigh-Ritz): (hz, shapes (n_dof, k)).

    The FFRF body moves in span[rigid-body modes, Psi] (frame + elastic coordinates), so its
    linear free-free frequencies are the Ritz values of K, M on that span; the 6 zero ones
    (rigid-body motion) are dropped. By the Rayleigh-Ritz minimax property every Ritz value is
    an upper bound of the corresponding full-model frequency (Craig & Kurdila, sec. 14.3).
    Shapes are expanded to the FE DOF (u = [R, Psi] x).
    """
    ritz = np.hstack([rigid_body_fields(node_coordinates, stiffness.shape[0]), basis])
    k_r, m_r = reduced_matrices(ritz, stiffness, mass)
    # scale columns to unit mass-norm so that eigh sees a well-conditioned M_r
    scale = 1.0 / np.sqrt(np.diag(m_r))
    k_r, m_r = k_r * np.outer(scale, scale), m_r * np.outer(scale, scale)
    values, vectors = sla.eigh(k_r, m_r)
    order = np.argsort(values)[6:]
    if n_modes is not None:
        order = order[:n_modes]
    hz = np.sqrt(np.abs(values[order])) / (2.0 * np.pi)
    return hz, ritz @ (scale[:, None] * vectors[:, order])


def reduced_free_free_frequencies_hz(
    basis: np.ndarray, stiffness: sp.spmatrix, mass: sp.spmatrix, node_coordinates: np.ndarray
) -> np.ndarray:
    """Elastic free-free frequencies of the reduced floating body (see :func:`reduced_free_free_modes`)."""
    k_r, m_r = reduced_matrices(basis, stiffness, mass, leading=rigid_body_fields(node_coordinates, stiffness.shape[0]))
    scale = 1.0 / np.sqrt(np.diag(m_r))
    values = sla.eigh(k_r * np.outer(scale, scale), m_r * np.outer(scale, scale), eigvals_only=True)
    return np.sqrt(np.abs(np.sort(values)[6:])) / (2.0 * np.pi)


def frequency_errors(reduced_hz: np.ndarray, full_hz: np.ndarray, up_to_hz: float) -> np.ndarray:
    """Relative errors (f_reduced - f_full)/f_full for the full-model modes below ``up_to_hz``.

    Modes are matched in ascending order; valid because the reduced values are Ritz upper
    bounds interlacing the full spectrum, so a mode lost from the basis shows as a large error.
    """
    below = np.asarray(full_hz)[np.asarray(full_hz) < up_to_hz]
    if reduced_hz.size < below.size:
        padded = np.full(below.size, np.inf)
        padded[: reduced_hz.size] = reduced_hz
        reduced_hz = padded
    return (reduced_hz[: below.size] - below) / below
