"""Mass of the carbody: aluminium structure, equipment where it sits, and smeared fittings.

Table 2 of the paper gives the car body mass, 32 t (without the under-chassis device, which is a
separate body hung at four brackets). The aluminium structure of a 25 m high-speed car is only a
fraction of it. The rest must sit where it sits in the car, not at one point and not smeared
over the floor, or the mode shapes, the frequencies, the device's modal mass and the rigid-body
inertias of Table 2 come out wrong. Two kinds of non-structural mass:

* **Equipment items** (``[mass.items.<name>]``): seats and floor covering on the floor, the other
  under-floor equipment on the hanging rails, the air-conditioning units on the roof, the end
  equipment at the ends. Each item has a mass and a box holding the nodes it is fixed to (of its
  attachment part); it adds inertia but no stiffness. ``mirrored_x`` / ``mirrored_y`` repeat it at
  -x (one per car end) / -y (one per side of the aisle), its mass being that of one copy. Two
  attachments:

  - ``distributed`` (seats and covering standing on the floor): nodal point masses on its nodes in
    proportion to their lumped (HRZ) weight (Nastran CONM2 on every node); the item follows the
    floor wherever it bends.
  - ``rigid`` (a box: air-conditioning unit, under-floor equipment, cabinet): a rigid body whose
    centre of mass c sits at the box centre in x, y and at its own height ``center_of_mass_z``
    (under-floor boxes hang below their rails, roof units stand on the roof), following the
    rigid-body motion of its attachment nodes fitted by weighted least squares (the
    interpolation of Nastran's RBE3): u_c = t + theta x (c - x_bar), t the weighted mean of the
    nodes' displacements, theta the rotation that fits them best. Its mass matrix is
    m T^T T + T_theta^T J T_theta with T the (3, 3 n) map to u_c, T_theta the map to theta, and
    J the inertia of its mass spread horizontally like its nodes about c (its footprint).

  For lumped nodal weights (``FESystem.lumped_mass``) every item is spread over its nodes.
* **Fittings** (linings, insulation, glazing, cabling, ducts): whatever the total leaves, smeared
  over the wall parts as an added density by ``mass.nonstructural_share.<part>``, the usual
  "non-structural mass" (NSM) of shell models:

    rho_part = rho_aluminium * aluminium_fraction_part + share_part * (m_total - m_structure - m_items) / V_part
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from flexcar.errors import FlexcarInputError, check_range

__all__ = ["MassItem", "mass_items", "item_nodal_masses", "item_mass_matrix", "structural_densities", "part_densities"]


def _get(params: Mapping, key: str, default=None):
    try:
        return params[key]
    except (KeyError, FlexcarInputError):
        return default


@dataclass(frozen=True)
class MassItem:
    """One equipment item: ``mass`` kg on the nodes of ``part`` inside the box ``low``..``high`` (m)."""

    name: str
    mass: float
    part: str
    low: np.ndarray
    high: np.ndarray
    mirrored_x: bool  # the same item again at -x (one per car end / bogie)
    center_of_mass_z: float  # m, body frame; x, y at the box centre (rigid attachment)
    attachment: str  # "distributed" or "rigid"
    mirrored_y: bool = False  # the same item again at -y (one per side of the aisle)

    @property
    def copies(self) -> int:
        """How many times the item is placed (``mass`` is one copy's)."""
        return (2 if self.mirrored_x else 1) * (2 if self.mirrored_y else 1)

    @property
    def total_mass(self) -> float:
        return self.mass * self.copies


def mass_items(params: Mapping) -> list[MassItem]:
    """The ``[mass.items.<name>]`` entries of a parameter set (none: an empty list)."""
    try:
        keys = list(params)
    except TypeError:
        return []
    names = sorted({k.split(".")[2] for k in keys if k.startswith("mass.items.") and k.count(".") == 3})
    out = []
    for n in names:
        base = f"mass.items.{n}"
        mass = check_range(f"{base}.mass", _get(params, f"{base}.mass"), 0, 1e6, low_inclusive=False, unit="kg")
        part = _get(params, f"{base}.part")
        if not isinstance(part, str):
            raise FlexcarInputError(f"{base}.part", part, "the name of the part the item is fixed to")
        box = []
        for axis in "xyz":
            r = _get(params, f"{base}.{axis}_range")
            try:
                lo, hi = (float(v) for v in r)
            except (TypeError, ValueError):
                raise FlexcarInputError(f"{base}.{axis}_range", r, "[low, high] in m") from None
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                raise FlexcarInputError(f"{base}.{axis}_range", r, "finite [low, high] with low < high")
            box.append((lo, hi))
        low, high = np.array([b[0] for b in box]), np.array([b[1] for b in box])
        cz = check_range(f"{base}.center_of_mass_z", _get(params, f"{base}.center_of_mass_z", 0.5 * (low[2] + high[2])), -5.0, 10.0, unit="m")
        attachment = _get(params, f"{base}.attachment", "distributed")
        if attachment not in ("distributed", "rigid"):
            raise FlexcarInputError(f"{base}.attachment", attachment, "'distributed' or 'rigid'")
        mirrored_in = {}
        for axis, name in enumerate("xy"):
            flag = bool(_get(params, f"{base}.mirrored_{name}", False))
            # boxes are closed: one starting on its mirror plane would share that plane's nodes with its copy
            if flag and low[axis] <= 1e-9:
                raise FlexcarInputError(f"{base}.{name}_range", [float(low[axis]), float(high[axis])],
                                        f"{name} > 0 for an item mirrored in {name} (its copy at -{name} would share nodes with it)")
            mirrored_in[name] = flag
        out.append(MassItem(n, mass, part, low, high, mirrored_in["x"], cz, attachment, mirrored_in["y"]))
    return out


def _mirror(box, axis: int):
    lo, hi = box
    lo2, hi2 = lo.copy(), hi.copy()
    lo2[axis], hi2[axis] = -hi[axis], -lo[axis]
    return lo2, hi2


def _boxes(item: MassItem) -> list[tuple[np.ndarray, np.ndarray]]:
    """The boxes of every copy of the item (module docstring)."""
    boxes = [(item.low, item.high)]
    for axis, mirrored in ((0, item.mirrored_x), (1, item.mirrored_y)):
        if mirrored:
            boxes += [_mirror(b, axis) for b in boxes]
    return boxes


def _inside(item: MassItem, lo, hi, node_coordinates, w) -> np.ndarray:
    tol = 1e-9
    inside = np.all((node_coordinates >= lo - tol) & (node_coordinates <= hi + tol), axis=1) & (w > 0)
    if not inside.any():
        raise FlexcarInputError(f"mass.items.{item.name}", [lo.round(3).tolist(), hi.round(3).tolist()],
                                f"a box holding nodes of part '{item.part}'")
    return inside


def item_mass_matrix(item: MassItem, node_coordinates: np.ndarray, part_weights: Mapping[str, np.ndarray], mass: float | None = None):
    """(3 n, 3 n) sparse mass matrix of the item: m T^T T per copy (module docstring)."""
    import scipy.sparse as sp

    m = item.mass if mass is None else mass
    n = node_coordinates.shape[0]
    if item.attachment == "distributed":
        return sp.diags(np.repeat(item_nodal_masses(item, node_coordinates, part_weights, m), 3)).tocsr()
    if item.part not in part_weights:
        raise FlexcarInputError(f"mass.items.{item.name}.part", item.part, f"one of {sorted(part_weights)}")
    w_all = part_weights[item.part]
    total = sp.csr_matrix((3 * n, 3 * n))
    for lo, hi in _boxes(item):
        idx = np.flatnonzero(_inside(item, lo, hi, node_coordinates, w_all))
        w = w_all[idx] / w_all[idx].sum()
        x = node_coordinates[idx]
        x_bar = w @ x
        r = x - x_bar
        a = np.einsum("i,ij,ik->jk", w, r, r)
        a = np.trace(a) * np.eye(3) - a  # sum w (|r|^2 I - r r^T)
        if np.linalg.cond(a) > 1e12:
            raise FlexcarInputError(f"mass.items.{item.name}", [lo.round(3).tolist(), hi.round(3).tolist()],
                                    "a box whose nodes are not on one line (their rotation must be defined)")
        c = np.array([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), item.center_of_mass_z]) - x_bar
        # theta = A^-1 sum w_i r_i x u_i  ->  (3, 3 k) map; u_c = t + theta x c = t - c x theta
        skew = lambda v: np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        a_inv = np.linalg.inv(a)
        theta_map = np.hstack([a_inv @ (wi * skew(ri)) for wi, ri in zip(w, r)])
        t_map = np.hstack([wi * np.eye(3) for wi in w])
        t = t_map - skew(c) @ theta_map  # (3, 3 k)
        dofs = (3 * idx[:, None] + np.arange(3)).ravel()
        spread = r.copy()
        spread[:, 2] = 0.0  # the footprint, at the item's own height
        j = m * np.einsum("i,ij,ik->jk", w, spread, spread)
        j = np.trace(j) * np.eye(3) - j
        block = m * (t.T @ t) + theta_map.T @ j @ theta_map
        rows, cols = np.meshgrid(dofs, dofs, indexing="ij")
        total = total + sp.csr_matrix((block.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * n, 3 * n))
    return total


def item_nodal_masses(item: MassItem, node_coordinates: np.ndarray, part_weights: Mapping[str, np.ndarray], mass: float | None = None) -> np.ndarray:
    """(n_nodes,) nodal masses of one item: ``mass`` (default the item's, per copy) spread over
    the nodes of its part inside its box (and the mirrored box) by their lumped weights."""
    if item.part not in part_weights:
        raise FlexcarInputError(f"mass.items.{item.name}.part", item.part, f"one of {sorted(part_weights)}")
    w = part_weights[item.part]
    m = item.mass if mass is None else mass
    out = np.zeros(node_coordinates.shape[0])
    for lo, hi in _boxes(item):
        inside = _inside(item, lo, hi, node_coordinates, w)
        out[inside] += m * w[inside] / w[inside].sum()
    return out


def structural_densities(params: Mapping, parts, density: float) -> dict[str, float]:
    """Aluminium density of each part: density x its aluminium share of the depth, from the
    sandwich section (``walls.<part>.skin_thickness``, ``.core_web_thickness``, ``.depth``:
    (2 t_s + t_w) / h, :mod:`flexcar.fem.sandwich`) or from ``walls.<part>.aluminium_fraction``
    (default 1); a part may state one of the two, not both."""
    from flexcar.fem.sandwich import SandwichSection

    out = {}
    for p in parts:
        skin = _get(params, f"walls.{p}.skin_thickness", None)
        fraction = _get(params, f"walls.{p}.aluminium_fraction", None)
        if skin is not None and fraction is not None:
            raise FlexcarInputError(f"walls.{p}.aluminium_fraction", fraction,
                                    f"absent when walls.{p}.skin_thickness is given (the fraction follows from the section)")
        if skin is not None:
            fraction = SandwichSection(float(_get(params, f"walls.{p}.depth", float("nan"))), float(skin),
                                       float(_get(params, f"walls.{p}.core_web_thickness", float("nan")))).aluminium_fraction
        out[p] = density * check_range(f"walls.{p}.aluminium_fraction", 1.0 if fraction is None else fraction, 0, 1, low_inclusive=False)
    return out


def part_densities(params: Mapping, part_volume: Mapping[str, float], density: float, items_mass: float = 0.0) -> tuple[dict[str, float], float]:
    """Effective density of each part (kg/m^3) and the structural mass (kg).

    Without ``mass.total`` in ``params`` only the structure (aluminium fraction default 1) counts.
    The shares are normalised over the parts present; a total below the structural mass plus the
    items' mass is an error.
    """
    structural = structural_densities(params, part_volume, density)
    m_struct = sum(structural[p] * part_volume[p] for p in part_volume)
    total = _get(params, "mass.total")
    if total is None:
        return structural, m_struct
    total = check_range("mass.total", total, 0, 1e7, low_inclusive=False, unit="kg")
    if total < m_struct + items_mass:
        raise FlexcarInputError("mass.total", total, f">= structural mass {m_struct:.0f} kg + equipment items {items_mass:.0f} kg",
                                "lower the walls' aluminium fractions or the items' masses, or raise the total mass")
    shares = {p: check_range(f"mass.nonstructural_share.{p}", _get(params, f"mass.nonstructural_share.{p}", 0.0), 0, 1) for p in part_volume}
    s = sum(shares.values())
    extra = total - m_struct - items_mass
    if s <= 0:
        if extra > 1e-9 * total:
            raise FlexcarInputError("mass.nonstructural_share", shares, "shares with a positive sum over the parts")
        return structural, m_struct
    densities = {p: structural[p] + extra * shares[p] / s / part_volume[p] for p in part_volume}
    return densities, m_struct
