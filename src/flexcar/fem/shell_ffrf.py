"""A shell/beam/point-mass model (6 DOF per node) as Exudyn's FFRF body (3 coordinates per node).

Exudyn's ``ObjectFFRFreducedOrder`` (Zwölfer & Gerstmayr, Acta Mech. 231, 2020) moves
mesh nodes by translations only: a mode is a (3 n,) field and the inertia invariants are sums of
a 3 n x 3 n mass matrix over the node positions and the mode rows (eq. 30-35 there; computed by
``exudyn.FEM.ObjectFFRFreducedOrderInterface``). A shell model's nodes also rotate, and its mass
matrix carries rotary inertia: rho t^3 / 12 per unit area on the shell rotations, the beams'
rotary terms, and the inertia tensors of point masses (equipment). How each part is mapped here:

* **Modes and reduced matrices**: the reduction basis Psi is computed on the full 6-DOF K and M
  (free-free modes and static-correction shapes, :mod:`flexcar.fem.reduction`); the reduced
  stiffness and mass are the 6-DOF projections Psi^T K Psi, Psi^T M Psi (Galerkin), so the
  reduced body has the 6-DOF model's frequencies. Exudyn gets the translational rows of Psi
  (3 per node: markers, sensors, drawing).
* **Rotary inertia onto translations**: the rotation of node i is replaced by the rotation of
  the best rigid fit of the translations of its element neighbours (node i and every node it
  shares an element with, the "1-ring"): theta_i = A_i^-1 sum_k w (r_k x u_k), r_k = x_k - xbar_i,
  A_i = sum_k w (|r_k|^2 I - r_k r_k^T), w = 1 / ring size (least-squares rigid fit; the small-
  rotation form of the best-rotation fit of Kabsch, Acta Cryst. A32 (1976) 922; the idea of an RBE3
  averaging element for its reference node). With u6 = T u3 (translations kept, rotations
  theta_i = G_i u3) the 3-DOF mass matrix is M3 = T^T M6 T, with the rotational rows of M6
  lumped per node first (block row sums, exact for rigid motion; keeps M3 sparse): each node's
  rotary inertia (point mass, beam, shell rho t^3 / 12) is spread over its ring as a
  translational mass distribution. The fit is exact for rigid motion (T R3 = R6), so M3 has
  the 6-DOF model's mass, centre of mass and inertia tensor exactly (R3^T M3 R3 = R6^T M6 R6;
  checked against ``ShellSystem.rigid_body_properties``). A ring whose
  nodes lie on a line (a node joined to beams only) cannot fix the rotation about that line; such
  nodes take their 2-ring, and rotations no ring resolves are dropped from M3 (counted in
  :class:`ShellFFRFReport`; the rigid-body check then shows the inertia lost).
* **Invariants**: Exudyn computes them from M3 and the translational rows; then the rigid-body
  ones (mass, centre of mass, inertia about the body origin) are set from the 6-DOF rigid mass
  matrix R6^T M6 R6 (equal to M3's where every node's rotary inertia is spread), the terms that
  are linear in the modal coordinates, the rigid-elastic coupling ``mPhitTPsi`` (translation) and
  ``mXRefTildePsi`` (rotation), are replaced by their exact 6-DOF projections -R6^T M6 Psi (for
  free-free modes and static-correction shapes both vanish: the mean-axis conditions, Shabana,
  Dynamics of Multibody Systems, ch. 5), and the reduced K, M by the 6-DOF projections. The terms
  quadratic in the deformation (``mPsiTildePsi`` and the other tilde products) keep M3.
* **Which nodes are spread**: by default every node with rotary inertia. ``flexcar reduce``
  spreads the nodes of beams and point masses only (concentrated rotary inertia); the shells'
  own rho t^3 / 12 per unit area (against rho t d^2 of the same area's translational mass at a
  distance d from an axis: a share t^2 / (12 d^2), 2e-6 of the largest rigid-mass entry on the
  test tube) then enters the rigid-body invariants through R6^T M6 R6 but not the quadratic
  terms. Why: a node's spread couples all nodes of its ring, so spreading
  every shell node makes M3 about 8x denser than M_tt on a quad mesh (measured: 50 176 nodes,
  1.35 M -> 11.2 M non-zeros) and Exudyn's invariant products as much slower.

For elastic deformation the ring fit is an average rotation, not the node's own: on the 25 m
shell tube of the tests it differs from the modes' nodal rotations by 13-20 % (norm over the
nodes) in the global modes, and it misses the rotation of modes that are a point mass turning on
its own node (local rotary modes of a rotary inertia attached to one node). It enters only the
second-order terms above; frequencies, rigid-body properties and the linear coupling are exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from flexcar.errors import FlexcarInputError

__all__ = ["ShellFFRFReport", "rotation_fit_map", "lumped_rotary_blocks", "translational_mass_equivalent", "apply_6dof_projection"]


@dataclass
class ShellFFRFReport:
    """How the 6-DOF mass reached the 3-DOF Exudyn body."""

    n_nodes_with_rotary_mass: int  #: nodes whose rotary inertia is spread over their ring
    n_nodes_on_2_ring: int
    n_unresolved_rotations: int
    rigid_mass_relative_error: float  #: max |R3^T M3 R3 - R6^T M6 R6| / max |R6^T M6 R6|

    def as_dict(self) -> dict:
        return {k: (float(v) if isinstance(v, float) else int(v)) for k, v in self.__dict__.items()}


def _node_adjacency(stiffness: sp.spmatrix, mass: sp.spmatrix, nodes: np.ndarray) -> sp.csr_matrix:
    """Rows ``nodes`` of the node graph (with the diagonal), (len(nodes), n), from the 6 x 6 block
    pattern of K and M: the nodes each shares an element with. Only those rows of K and M are
    read (a few nodes of a large model cost little)."""
    n_nodes = stiffness.shape[0] // 6
    nodes = np.asarray(nodes, dtype=np.int64)
    dofs = (6 * nodes[:, None] + np.arange(6)).ravel()
    rows, cols = [np.arange(nodes.size)], [nodes]
    for a in (stiffness, mass):
        coo = sp.csr_matrix(a)[dofs].tocoo()
        rows.append(coo.row // 6)
        cols.append(coo.col // 6)
    r, c = np.concatenate(rows), np.concatenate(cols)
    graph = sp.csr_matrix((np.ones(r.size), (r, c)), shape=(nodes.size, n_nodes))
    graph.data[:] = 1.0
    return graph


def _ring_fit(rings: sp.csr_matrix, coords: np.ndarray):
    """Per row of ``rings`` (a 0/1 node pattern, one row per fitted node): the ring's nodes,
    their offsets r_k from the ring centroid, the fit matrix A (3 x 3) and its smallest/largest
    eigenvalue ratio."""
    sub = rings.tocsr()
    sub.sort_indices()
    counts = np.diff(sub.indptr)
    owner = np.repeat(np.arange(sub.shape[0]), counts)
    ring = sub.indices
    centroid = (sub @ coords) / counts[:, None]
    r = coords[ring] - centroid[owner]
    w = 1.0 / counts[owner]
    outer = w[:, None, None] * (np.einsum("k,ij->kij", np.einsum("ki,ki->k", r, r), np.eye(3)) - np.einsum("ki,kj->kij", r, r))
    a = np.zeros((sub.shape[0], 3, 3))
    np.add.at(a, owner, outer)
    eig = np.linalg.eigvalsh(a)
    ratio = eig[:, 0] / np.maximum(eig[:, 2], 1e-300)
    return owner, ring, r, w, a, ratio


def rotation_fit_map(stiffness: sp.spmatrix, mass: sp.spmatrix, node_coordinates: np.ndarray,
                     rank_tolerance: float = 1e-8, nodes: np.ndarray | None = None) -> tuple[sp.csr_matrix, dict]:
    """T (6 n, 3 n): u6 = T u3, translations kept, the rotation of each node of ``nodes`` (default
    all; the others' rotation rows stay empty) the rigid fit of its ring's translations (module
    docstring). Returns T and counts (2-ring nodes, unresolved rotations)."""
    coords = np.asarray(node_coordinates, dtype=float)
    n = coords.shape[0]
    if stiffness.shape[0] != 6 * n:
        raise FlexcarInputError("DOF count", stiffness.shape[0], f"6 per node ({6 * n} for {n} nodes)")
    fitted = np.arange(n) if nodes is None else np.unique(np.asarray(nodes, dtype=np.int64))
    i3 = np.arange(3)
    tr_rows = (6 * np.arange(n)[:, None] + i3[None, :]).ravel()
    tr_cols = (3 * np.arange(n)[:, None] + i3[None, :]).ravel()
    if fitted.size == 0:
        return sp.csr_matrix((np.ones(tr_rows.size), (tr_rows, tr_cols)), shape=(6 * n, 3 * n)), \
            {"n_nodes_on_2_ring": 0, "n_unresolved_rotations": 0}
    graph = _node_adjacency(stiffness, mass, fitted)  # row k: the 1-ring of node fitted[k]
    owner, ring, r, w, a, ratio = _ring_fit(graph, coords)
    thin = np.flatnonzero(ratio < rank_tolerance)
    parts = [(owner, ring, r, w)]
    if thin.size:
        # nodes whose ring is collinear: refit on the 2-ring; drop their 1-ring entries
        keep = ~np.isin(owner, thin)
        parts = [(owner[keep], ring[keep], r[keep], w[keep])]
        first = graph[thin].tocsr()
        neighbours = np.unique(first.indices)
        two = (first[:, neighbours] @ _node_adjacency(stiffness, mass, neighbours)).tocsr()  # the 2-rings
        two.data[:] = 1.0
        o2, ring2, r2, w2, a2, _ = _ring_fit(two, coords)
        a = a.copy()
        a[thin] = a2
        parts.append((thin[o2], ring2, r2, w2))
    # A^-1 on the resolved directions only (pseudo-inverse: an unresolved axis gets no rotation)
    values, vectors = np.linalg.eigh(a)
    resolved = values > rank_tolerance * np.maximum(values[:, 2:3], 1e-300)
    inv = np.einsum("nij,nj,nkj->nik", vectors, np.where(resolved, 1.0 / np.where(resolved, values, 1.0), 0.0), vectors)
    row_blocks, col_blocks, data = [], [], []
    for own, rg, rr, ww in parts:
        skew = np.zeros((rr.shape[0], 3, 3))
        skew[:, 0, 1], skew[:, 0, 2] = -rr[:, 2], rr[:, 1]
        skew[:, 1, 0], skew[:, 1, 2] = rr[:, 2], -rr[:, 0]
        skew[:, 2, 0], skew[:, 2, 1] = -rr[:, 1], rr[:, 0]
        block = ww[:, None, None] * np.einsum("kij,kjl->kil", inv[own], skew)  # theta = sum A^-1 w skew(r) u
        row_blocks.append(fitted[own])
        col_blocks.append(rg)
        data.append(block)
    own, rg, blocks = np.concatenate(row_blocks), np.concatenate(col_blocks), np.concatenate(data)
    rot_rows = (6 * own[:, None, None] + 3 + i3[None, :, None]) * np.ones((1, 1, 3), dtype=np.int64)
    rot_cols = (3 * rg[:, None, None] + i3[None, None, :]) * np.ones((1, 3, 1), dtype=np.int64)
    t = sp.csr_matrix((np.concatenate([np.ones(tr_rows.size), blocks.ravel()]),
                       (np.concatenate([tr_rows, rot_rows.ravel()]), np.concatenate([tr_cols, rot_cols.ravel()]))),
                      shape=(6 * n, 3 * n))
    return t, {"n_nodes_on_2_ring": int(thin.size), "n_unresolved_rotations": int(np.sum(~resolved))}


def lumped_rotary_blocks(mass: sp.spmatrix) -> tuple[np.ndarray, np.ndarray]:
    """Per node the rotary inertia J_i = sum_j M_rr[i, j] and the translation-rotation coupling
    C_i = sum_j M_tr[i, j] (each (n, 3, 3)), the block row sums of the 6-DOF mass.

    For any motion whose nodal rotations are one common theta (rigid motion) the rotational
    terms of the kinetic energy are exactly sum_i theta^T J_i theta + 2 u_i^T C_i theta, so the
    lumped blocks keep the 6-DOF model's rigid-body mass matrix while coupling no two nodes.
    """
    m6 = sp.csr_matrix(mass)
    n = m6.shape[0] // 6
    t = (6 * np.arange(n)[:, None] + np.arange(3)).ravel()
    r = t + 3
    summing = sp.csr_matrix(np.tile(np.eye(3), (n, 1)))  # (3 n, 3): sums the node blocks of a row
    j = np.asarray((m6[r][:, r] @ summing).todense()).reshape(n, 3, 3)
    c = np.asarray((m6[t][:, r] @ summing).todense()).reshape(n, 3, 3)
    return 0.5 * (j + j.transpose(0, 2, 1)), c


def _block_diagonal(blocks: np.ndarray) -> sp.csr_matrix:
    n = blocks.shape[0]
    rows = (3 * np.arange(n)[:, None, None] + np.arange(3)[None, :, None]) * np.ones((1, 1, 3), dtype=np.int64)
    cols = (3 * np.arange(n)[:, None, None] + np.arange(3)[None, None, :]) * np.ones((1, 3, 1), dtype=np.int64)
    return sp.csr_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * n, 3 * n))


def translational_mass_equivalent(stiffness: sp.spmatrix, mass: sp.spmatrix, node_coordinates: np.ndarray,
                                  spread_nodes: np.ndarray | None = None) -> tuple[sp.csr_matrix, ShellFFRFReport]:
    """M3 (3 n x 3 n, symmetric): the translational block of M6 plus each node's lumped rotary
    inertia (:func:`lumped_rotary_blocks`) seen through the ring-fit rotation theta_i = G_i u
    of :func:`rotation_fit_map`:

        M3 = M_tt + G^T J G + C G + G^T C^T     (J, C block-diagonal per node)

    the T^T M T of the module docstring with the rotational rows lumped per node, so that a node's
    rotary inertia couples only the nodes of its ring (a 2-ring pattern, about 3x the non-zeros
    of M_tt on a quad mesh; the consistent rotational block would give a 3-ring, 16x). Exact for
    rigid motion (T R3 = R6 and the lumping is exact there): returned with the check of its
    rigid-body mass matrix against the 6-DOF one.

    ``spread_nodes`` (node indices; default every node): the nodes whose rotary inertia is spread;
    the others' is left out of M3 (its rigid-body share then shows in the check, and
    :func:`apply_6dof_projection` restores it in the rigid-body invariants)."""
    from flexcar.fem.modes import rigid_body_modes
    from flexcar.fem.shell_model import rigid_body_modes_6dof

    coords = np.asarray(node_coordinates, dtype=float)
    m6 = sp.csr_matrix(mass)
    n = coords.shape[0]
    t, counts = rotation_fit_map(stiffness, m6, coords, nodes=spread_nodes)
    rot = (6 * np.arange(n)[:, None] + 3 + np.arange(3)).ravel()
    tra = rot - 3
    fit = t[rot]  # (3 n, 3 n): nodal rotations from the translations (rows of the spread nodes)
    j, c = lumped_rotary_blocks(m6)
    if spread_nodes is not None:
        keep = np.zeros(n, dtype=bool)
        keep[np.asarray(spread_nodes, dtype=np.int64)] = True
        j[~keep], c[~keep] = 0.0, 0.0
    coupling = _block_diagonal(c) @ fit
    m3 = (m6[tra][:, tra] + fit.T @ _block_diagonal(j) @ fit + coupling + coupling.T).tocsr()
    m3 = (0.5 * (m3 + m3.T)).tocsr()
    m3.eliminate_zeros()
    r3, r6 = rigid_body_modes(coords), rigid_body_modes_6dof(coords)
    p3, p6 = r3.T @ (m3 @ r3), r6.T @ (m6 @ r6)
    error = float(np.abs(p3 - p6).max() / np.abs(p6).max())
    has_rotary = np.any(np.abs(j).reshape(n, -1) > 0, axis=1) | np.any(np.abs(c).reshape(n, -1) > 0, axis=1)
    report = ShellFFRFReport(int(np.sum(has_rotary)), counts["n_nodes_on_2_ring"], counts["n_unresolved_rotations"], error)
    return m3, report


def apply_6dof_projection(cms, basis: np.ndarray, stiffness: sp.spmatrix, mass: sp.spmatrix, node_coordinates: np.ndarray,
                          round_relative: float = 1e-13) -> None:
    """Replace in Exudyn's ``ObjectFFRFreducedOrderInterface`` ``cms`` the reduced K and M and the
    rigid-elastic coupling terms by the 6-DOF projections of ``basis`` (module docstring).

    Exudyn's definitions (exudyn.FEM): mPhitTPsi = Phit^T M Psi, Phit the three translation
    fields; mXRefTildePsi = xRefTilde^T M Psi with xRefTilde node-wise skew(x_i) = -(the rotation
    fields of :func:`flexcar.fem.modes.rigid_body_modes`), so in 6-DOF -R6_rot^T M6 Psi.
    ``round_relative``: Exudyn's own rounding of the reduced matrices (roundMassMatrix =
    roundStiffnessMatrix = 1e-13 in ObjectFFRFreducedOrderInterface).
    """
    from flexcar.fem.reduction import reduced_matrices
    from flexcar.fem.shell_model import rigid_body_modes_6dof

    k_r, m_r = reduced_matrices(basis, stiffness, mass)
    for a in (k_r, m_r):
        a[np.abs(a) < round_relative * np.abs(a).max()] = 0.0
    cms.stiffnessMatrixReduced, cms.massMatrixReduced = k_r, m_r
    if hasattr(cms, "massMatrixFFRFreduced"):
        cms.massMatrixFFRFreduced[cms.nODE2rigid:, cms.nODE2rigid:] = m_r
    r6 = rigid_body_modes_6dof(np.asarray(node_coordinates, dtype=float))
    coupling = np.asarray(mass @ r6).T @ basis  # (6, n_modes): R6^T M Psi without an n x n_modes M Psi
    cms.mPhitTPsi = np.ascontiguousarray(coupling[:3])
    cms.mXRefTildePsi = np.ascontiguousarray(-coupling[3:])
    # rigid-body invariants from the 6-DOF rigid mass matrix P = R6^T M6 R6 (read as in
    # flexcar.fem.rigid_body): inertia about the body origin and the centre of mass, with the
    # rotary inertia of the nodes not spread into M3
    from flexcar.fem.reduction_pipeline import skew_matrix_vectorised
    from flexcar.fem.rigid_body import properties_from_rigid_mass

    p6 = r6.T @ (mass @ r6)
    props = properties_from_rigid_mass(p6)
    cms.totalMass = float(props.mass_kg)
    cms.Mtt = props.mass_kg * np.eye(3)
    cms.chiU = np.asarray(props.center_of_mass_m, dtype=float)
    cms.chiUtilde = skew_matrix_vectorised(cms.chiU)
    cms.inertiaLocal = 0.5 * (p6[3:, 3:] + p6[3:, 3:].T)
