"""Static-correction (residual-flexibility, inertia-relief attachment) shapes at the connection points.

Why: a free-free modal basis truncated at f_c represents the dynamic response well below f_c but
misses the quasi-static share of every mode above it. For the carbody that share matters at the
connection points: the transfer from a device bracket to the floor next to it is a cross-point
flexibility that converges slowly, and not monotonically, with the number of modes kept. The
classical remedy (MacNeal, "A hybrid method of component mode synthesis", Computers & Structures
1 (1971) 581-601; Craig & Kurdila, Fundamentals of Structural Dynamics, 2nd ed., 2006,
sec. 14.5-14.6 "residual flexibility" and "inertia relief") adds, for each unit interface load f,
the static response of the modes left out:

    x_f = G_r f,   G_r = G_e - Phi_k Lambda_k^-1 Phi_k^T,   G_e = sum over all elastic modes phi phi^T / omega^2

G_e is the elastic flexibility of the free body with inertia relief (the load balanced by the
d'Alembert forces of the rigid-body acceleration it causes; Craig & Kurdila eq. 14.62-14.65):
G_e = P^T K_s^-1 P for any statically determinate support K_s, with P = I - M R (R^T M R)^-1 R^T.
Added to the kept modes, the shapes make the reduced body exact for static loads at the interfaces
(for any combination of the unit loads) while the modes keep their frequencies.

How (no second factorisation): with the eigen-solve's factor of A = K + s M (s > 0, the shift of
:func:`flexcar.fem.modes.free_free_modes`) the fixed point x = A^-1 (b + s M x), with b the load
with its rigid-body and kept-mode shares removed (b = f - M V V^T f, V = [rigid modes, kept
modes] M-orthonormal), is x = K^+ b = G_r f. Each iteration multiplies the error in mode j by
s / (omega_j^2 + s); all modes left in b lie above the cutoff, so at s = (2 pi 1 Hz)^2 and a 50 Hz
cutoff the error falls by 4e-4 per solve: 3-4 solves per load reach 1e-10 (the iteration is
the projected, shifted variant of the residual-flexibility solve; between solves the iterate is
projected M-orthogonal to V again so that round-off cannot grow along the kept modes).

The shapes are then made M- and K-orthogonal to each other by Rayleigh-Ritz in their own span
(Craig & Kurdila sec. 14.3); being M-orthogonal to the rigid-body modes and to the kept modes
(hence also K-orthogonal to them: phi^T K x = omega^2 phi^T M x = 0), the whole basis keeps a
diagonal reduced mass and stiffness, and Exudyn's FFRF body takes the shapes as extra columns.
Their Ritz frequencies lie above the cutoff.

Loads: a unit force in x, y or z at each interface point, spread over the interface patch with
the patch weights (the load a ``MarkerSuperElementPosition`` with those weights applies), for the
patches with role "interface" (sensors get none).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from flexcar.errors import FlexcarInputError
from flexcar.fem.interfaces import InterfacePatch
from flexcar.fem.modes import rigid_body_fields

__all__ = [
    "AXES",
    "StaticCorrection",
    "parse_axes",
    "interface_load_labels",
    "interface_loads",
    "residual_attachment_shapes",
    "rayleigh_ritz_shapes",
    "ritz_pairs",
    "static_correction_shapes",
]

AXES = "xyz"
#: loads solved together in the residual-flexibility iteration (one interface's three axes, two
#: interfaces): its work arrays are n x LOAD_BLOCK, a few hundred MB at 3.6 M DOF
LOAD_BLOCK = 6


def parse_axes(axes: str, parameter: str = "static_correction_axes") -> str:
    """'xyz', 'yz', 'z', ... -> the axes in x, y, z order; '' means no correction."""
    text = str(axes).strip().lower()
    if any(c not in AXES for c in text) or len(set(text)) != len(text):
        raise FlexcarInputError(parameter, axes, "distinct letters from 'xyz' (e.g. 'xyz', 'yz'), or '' for no correction")
    return "".join(c for c in AXES if c in text)


def interface_load_labels(patches: Sequence[InterfacePatch], axes: str = AXES) -> list[str]:
    """'<patch>:<axis>' for every interface patch and axis, in the order of :func:`interface_loads`."""
    return [f"{p.name}:{a}" for p in patches if p.role == "interface" for a in parse_axes(axes)]


def interface_loads(n_dof: int, patches: Sequence[InterfacePatch], axes: str = AXES, dofs_per_node: int = 3) -> np.ndarray:
    """(n_dof, n_loads) unit forces at the interface points, spread over each patch by its weights.

    ``dofs_per_node``: 3 (solid nodes) or 6 (shell/beam nodes: the forces act on the first three,
    the translations; node i owns DOFs ``dofs_per_node * i ...``).

    Node i of a patch gets the force w_i e_a (sum of the weights 1: the resultant is a unit
    force e_a at the weighted centroid), the load a position marker with these weights applies.
    """
    axes = parse_axes(axes)
    columns = []
    for patch in patches:
        if patch.role != "interface":
            continue
        for a in axes:
            f = np.zeros(n_dof)
            f[dofs_per_node * np.asarray(patch.node_indices) + AXES.index(a)] = np.asarray(patch.weights, dtype=float)
            columns.append(f)
    if not columns:
        raise FlexcarInputError("static correction loads", [p.name for p in patches], "at least one interface patch and one axis")
    return np.column_stack(columns)


def _m_orthonormal(vectors: np.ndarray, mass: sp.spmatrix) -> np.ndarray:
    """An M-orthonormal basis of span(vectors) (Cholesky of the Gram matrix; full rank assumed)."""
    gram = vectors.T @ (mass @ vectors)
    chol = np.linalg.cholesky(0.5 * (gram + gram.T))
    return sla.solve_triangular(chol, vectors.T, lower=True).T


def residual_attachment_shapes(
    stiffness: sp.spmatrix,
    mass: sp.spmatrix,
    node_coordinates: np.ndarray,
    loads: np.ndarray,
    kept_modes: np.ndarray,
    factor,
    shift: float,
    tolerance: float = 1e-10,
    max_solves: int = 8,
) -> tuple[np.ndarray, dict]:
    """x = G_r f for every column f of ``loads`` (see module docstring).

    ``factor``: a :class:`~flexcar.fem.linear_solvers.SymmetricFactor` of K + ``shift`` M
    (``shift`` > 0, in rad^2/s^2); ``kept_modes``: M-orthonormal elastic modes whose share is
    removed. Returns the shapes (n_dof, n_loads), M-orthogonal to the rigid-body and kept modes,
    and a small report (solves per load, last relative change).
    """
    if shift <= 0.0:
        raise FlexcarInputError("shift", shift, "> 0 (factor of K + shift M)")
    rigid = _m_orthonormal(rigid_body_fields(node_coordinates, stiffness.shape[0]), mass)
    # V = [rigid, kept] is never formed, nor M V: for a 3.6 M-DOF shell model with 110 kept modes
    # each would be another 3 GB beside the factor. The two sets are M-orthogonal to each other
    # (free-free elastic modes are M-orthogonal to the rigid-body fields), so the projection onto
    # V is the sum of the projections onto each, and M symmetric gives (M V)^T x = V^T (M x).
    bases = [rigid] + ([kept_modes] if np.asarray(kept_modes).shape[1] else [])

    def along(y):  # V V^T y
        return sum(basis @ (basis.T @ y) for basis in bases)

    def purify(x):  # remove the rigid-body and kept-mode parts of x (M-orthogonal projection)
        return x - along(np.asarray(mass @ x))

    loads = np.asarray(loads, dtype=float)
    x_all = np.empty_like(loads)
    solves_max, change_max, error_max = 0, 0.0, 0.0
    # the loads a few at a time: each column's iteration is independent, and the n x width work
    # arrays (iterate, its product with M, the right-hand side, the solve's result) stay small
    for start in range(0, loads.shape[1], LOAD_BLOCK):
        b = loads[:, start:start + LOAD_BLOCK]
        b = b - np.asarray(mass @ along(b))  # f - M V V^T f: the inertia-relieved load without the kept modes' share
        x = purify(factor.solve(b))
        solves, change, previous, error = 1, np.inf, None, np.inf
        while solves < max_solves:
            x_new = purify(factor.solve(b + shift * np.asarray(mass @ x)))
            solves += 1
            change = float(np.max(np.linalg.norm(x_new - x, axis=0) / np.maximum(np.linalg.norm(x_new, axis=0), 1e-300)))
            x = x_new
            # the error shrinks geometrically by q = s / (omega^2 + s) per solve, so the error left in
            # x is about q * change with q estimated from two successive changes
            error = np.inf if previous is None else change * min(1.0, change / max(previous, 1e-300))
            previous = change
            if error < tolerance:
                break
        x_all[:, start:start + LOAD_BLOCK] = x
        solves_max, change_max, error_max = max(solves_max, solves), max(change_max, change), max(error_max, error)
    x, solves, change, error = x_all, solves_max, change_max, error_max
    if not error < tolerance:
        import warnings

        warnings.warn(f"static correction: the shifted iteration stopped after {solves} solves with an estimated "
                      f"relative error {error:.2g} (goal {tolerance:g}); the kept modes' cutoff is too low for the "
                      "factor's shift, or raise max_solves", RuntimeWarning, stacklevel=2)
    return x, {"solves_per_load": solves, "last_relative_change": change, "estimated_relative_error": error}


def rayleigh_ritz_shapes(shapes: np.ndarray, stiffness: sp.spmatrix, mass: sp.spmatrix,
                         rank_tolerance: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """M-orthonormal, K-orthogonal combinations of ``shapes`` (Rayleigh-Ritz in their span).

    Returns (frequencies_hz ascending, vectors (n_dof, r)); directions whose M-norm is below
    ``rank_tolerance`` of the largest (linearly dependent loads) are dropped.
    """
    k_s = shapes.T @ (stiffness @ shapes)
    m_s = shapes.T @ (mass @ shapes)
    return ritz_pairs(0.5 * (k_s + k_s.T), 0.5 * (m_s + m_s.T), shapes, rank_tolerance)


def ritz_pairs(k_s: np.ndarray, m_s: np.ndarray, shapes: np.ndarray, rank_tolerance: float = 1e-10):
    """Ritz pairs of (k_s, m_s) for the columns ``shapes`` (which may be reduced coordinates)."""
    scale = 1.0 / np.sqrt(np.maximum(np.diag(m_s), 1e-300))
    k_n, m_n = k_s * np.outer(scale, scale), m_s * np.outer(scale, scale)
    mu, w = np.linalg.eigh(m_n)
    independent = mu > rank_tolerance * mu.max()
    basis = w[:, independent] / np.sqrt(mu[independent])  # m_n-orthonormal
    k_b = basis.T @ k_n @ basis
    values, y = np.linalg.eigh(0.5 * (k_b + k_b.T))
    coefficients = scale[:, None] * (basis @ y)
    return np.sqrt(np.clip(values, 0.0, None)) / (2.0 * np.pi), shapes @ coefficients


@dataclass
class StaticCorrection:
    """Residual-flexibility shapes of a free-free basis (see module docstring)."""

    shapes: np.ndarray  #: (n_dof, r) M-orthonormal, K-orthogonal, orthogonal to rigid and kept modes
    frequencies_hz: np.ndarray  #: Ritz frequencies of the shapes (r,)
    load_labels: list  #: '<patch>:<axis>' of the loads the shapes span
    attachment_shapes: np.ndarray  #: (n_dof, n_loads) G_r f before Rayleigh-Ritz
    timings_s: dict = field(default_factory=dict)
    report: dict = field(default_factory=dict)


def static_correction_shapes(
    stiffness: sp.spmatrix,
    mass: sp.spmatrix,
    node_coordinates: np.ndarray,
    patches: Sequence[InterfacePatch],
    kept_modes: np.ndarray,
    factor,
    shift: float,
    axes: str = AXES,
    progress=None,
) -> StaticCorrection:
    """Inertia-relief residual attachment shapes for unit loads at the interface patches."""
    progress = progress or (lambda _m: None)
    t0 = time.perf_counter()
    loads = interface_loads(stiffness.shape[0], patches, axes,
                            dofs_per_node=stiffness.shape[0] // np.asarray(node_coordinates).shape[0])
    progress(f"static correction: residual flexibility for {loads.shape[1]} interface loads")
    attachment, report = residual_attachment_shapes(stiffness, mass, node_coordinates, loads, kept_modes, factor, shift)
    t1 = time.perf_counter()
    frequencies, shapes = rayleigh_ritz_shapes(attachment, stiffness, mass)
    return StaticCorrection(
        shapes=np.ascontiguousarray(shapes),
        frequencies_hz=frequencies,
        load_labels=interface_load_labels(patches, axes),
        attachment_shapes=attachment,
        timings_s={"solves": t1 - t0, "rayleigh_ritz": time.perf_counter() - t1},
        report=report,
    )
