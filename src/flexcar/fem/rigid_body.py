"""Rigid-body properties of an FE model from its mass matrix, and the calibration of the
equipment masses to target inertias.

Mass, centre of mass and inertia tensor are the rigid-body projection of the consistent mass
matrix: with R the (ndof, 6) rigid displacement fields about the origin (3 translations, 3 small
rotations, :func:`flexcar.fem.modes.rigid_body_modes`), P = R^T M R is the 6 x 6 rigid mass
matrix (Shabana, Dynamics of Multibody Systems, 4th ed., sec. 5.3 [ref:shabana]: the FFRF
inertia shape integrals). Its blocks give m, the first moments m c (c the centre of mass) and the inertia about
the origin J_O; the inertia about the centre of mass is J_O - m (|c|^2 I - c c^T) (parallel-axis
theorem). P is linear in the part densities and the item masses, which makes the inertia
calibration below a small least-squares problem on sums that are assembled once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from flexcar.errors import FlexcarInputError

__all__ = ["RigidBodyProperties", "rigid_mass_matrix", "rigid_body_properties", "calibrate_item_masses", "calibration_ranges",
           "range_ends_text", "second_moments", "INERTIA_NAMES", "INERTIA_TOLERANCE"]

#: the diagonal of the inertia tensor about the centre of mass, in the order x, y, z
INERTIA_NAMES = ("roll", "pitch", "yaw")
#: the carbody's acceptance band for its inertias around paper Table 2 (relative; flexcar's criterion)
INERTIA_TOLERANCE = 0.03


@dataclass(frozen=True)
class RigidBodyProperties:
    mass_kg: float
    center_of_mass_m: np.ndarray
    inertia_kg_m2: np.ndarray  # (3, 3) about the centre of mass, body axes

    @property
    def principal_axis_inertias(self) -> dict[str, float]:
        """Roll, pitch and yaw inertia (the diagonal about the centre of mass, kg m^2)."""
        return {n: float(self.inertia_kg_m2[i, i]) for i, n in enumerate(INERTIA_NAMES)}

    def as_dict(self) -> dict:
        d = {"mass_kg": self.mass_kg, "center_of_mass_m": self.center_of_mass_m.tolist()}
        d.update({f"{n}_inertia_kg_m2": v for n, v in self.principal_axis_inertias.items()})
        return d


def rigid_mass_matrix(mass: sp.spmatrix | np.ndarray, node_coordinates: np.ndarray) -> np.ndarray:
    """6 x 6 rigid mass matrix about the origin, P = R^T M R; a (n,) array is read as nodal point
    masses (one value for the three DOFs of each node)."""
    from flexcar.fem.modes import rigid_body_modes

    r = rigid_body_modes(node_coordinates)
    if isinstance(mass, np.ndarray) and mass.ndim == 1:
        return r.T @ (np.repeat(mass, 3)[:, None] * r)
    return r.T @ (mass @ r)


def properties_from_rigid_mass(p: np.ndarray) -> RigidBodyProperties:
    m = float(p[0, 0])
    if not m > 0:
        raise FlexcarInputError("mass", m, "> 0 kg")
    # first moments: P[1, 5] = sum m x, P[2, 3] = sum m y, P[0, 4] = sum m z (rotation fields of rigid_body_modes)
    c = np.array([p[1, 5], p[2, 3], p[0, 4]]) / m
    j = p[3:, 3:] - m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    return RigidBodyProperties(m, c, 0.5 * (j + j.T))


def rigid_body_properties(mass: sp.spmatrix | np.ndarray, node_coordinates: np.ndarray) -> RigidBodyProperties:
    """Mass, centre of mass and inertia about it of an FE mass matrix (or nodal point masses)."""
    return properties_from_rigid_mass(rigid_mass_matrix(mass, node_coordinates))


def second_moments(inertia_diagonal) -> dict[str, float]:
    """The mass's second moments about the centre of mass, sum m x^2, sum m y^2, sum m z^2 (kg m^2),
    from the diagonal of the inertia tensor (roll J_x, pitch J_y, yaw J_z): J_x = sum m (y^2 + z^2)
    and cyclically (the definition of the inertia tensor, Shabana sec. 5.3 [ref:shabana]), so
    sum m x^2 = (J_y + J_z - J_x) / 2 and cyclically. They say where the mass must lie to give the
    three inertias: a negative value, or a lateral moment below what the width allows, marks a triple
    that no mass distribution of the body gives."""
    jx, jy, jz = (float(v) for v in inertia_diagonal)
    return {"x": 0.5 * (jy + jz - jx), "y": 0.5 * (jx + jz - jy), "z": 0.5 * (jx + jy - jz)}


def calibration_ranges(params: Mapping, mass_priors: Mapping[str, float], share_priors: Mapping[str, float], *,
                       max_ratio: float = 3.0) -> dict:
    """Plausible ranges of the inertia calibration's unknowns: ``{"masses": {item: (lo, hi) kg per
    copy}, "shares": {part: (lo, hi)}}`` for the items and parts of ``mass_priors`` (kg per copy) and
    ``share_priors``, from ``calibration_range.mass_items.<item>`` and
    ``calibration_range.fittings_share.<part>`` (each a [low, high] pair with its reason in the
    parameter set), else the prior / ``max_ratio`` .. prior * ``max_ratio`` (a share at most 1)."""
    present = set(params)

    def pair(key, prior, cap):
        if key in present:
            value = params[key]
            lo, hi = (float(v) for v in value) if isinstance(value, (list, tuple)) and len(value) == 2 else (np.nan, np.nan)
            if not (0.0 < lo <= hi <= cap):
                raise FlexcarInputError(key, value, f"[low, high] with 0 < low <= high{' <= 1' if cap == 1.0 else ''}")
            if not lo <= prior <= hi:
                raise FlexcarInputError(key, value, f"a range that holds its prior {prior:g}")
            return lo, hi
        return prior / max_ratio, min(prior * max_ratio, cap)

    return {"masses": {n: pair(f"calibration_range.mass_items.{n}", float(m), np.inf) for n, m in mass_priors.items()},
            "shares": {p: pair(f"calibration_range.fittings_share.{p}", float(sh), 1.0) for p, sh in share_priors.items()}}


def range_ends_text(at_bound: Mapping[str, str]) -> str:
    """The unknowns of :func:`calibrate_item_masses` at a range end, as its ``at_bound`` holds them:
    ``"mass.items.seats.mass (low), ..."`` or ``"none"`` (the CLI and the stored note say it alike)."""
    return ", ".join(f"{key} ({end})" for key, end in at_bound.items()) or "none"


def calibrate_item_masses(system, params: Mapping, targets: Mapping[str, float], *, items: Sequence[str] | None = None,
                          alpha: float = 1e-2, max_ratio: float = 3.0, shares: bool = True) -> dict:
    """Item masses and fitting shares that bring the roll/pitch/yaw inertias (kg m^2) nearest the
    targets at the set total mass, each inside its plausible range.

    Unknowns: ln m of each named item (default: all) and, with ``shares``, ln of each part's share
    of the fittings (``mass.nonstructural_share``: where the glazing, linings, ducts and cables sit
    is no better known than the items); the fittings take what the total leaves, so the total mass
    stays. Objective: sum of ln(J_k / J_target_k)^2 plus a Tikhonov term alpha |ln m - ln m_prior|^2
    towards the priors of the parameter set (more unknowns than targets: the smallest change).
    Constraints: every unknown inside its range (:func:`calibration_ranges`: what the item or the
    share can physically be, so that a target the body cannot reach is missed, and said so, rather
    than met with masses where none sit), the shares summing to 1, the fittings >= 0; solved by
    SLSQP (Kraft 1988, scipy). Returns ``{"masses": {name: kg per copy}, "shares": {part: share},
    "prior": {...}, "ranges": {...}, "at_bound": {parameter key: "low" | "high"}, "inertia": {...},
    "target": {...}, "residual_percent": {...}, "within_tolerance": every inertia within
    ``INERTIA_TOLERANCE`` of its target, "second_moments": {"model": ..., "target": ...},
    "fittings_kg": ..., "center_of_mass_m": ..., "mass_kg": ...}``.
    """
    from scipy.optimize import minimize

    from flexcar.fem.nonstructural_mass import _get, mass_items, structural_densities

    all_items = {it.name: it for it in mass_items(params)}
    names = list(items) if items is not None else sorted(all_items)
    unknown = [n for n in names if n not in all_items]
    if unknown or not names:
        raise FlexcarInputError("calibration items", unknown or names, f"names among {sorted(all_items)}")
    x = system.node_coordinates
    # per unit mass of one copy: the system's matrices hold the masses it was assembled with
    # (not necessarily the prior's), so divide by those
    assembled = {n: float(system.item_masses[n].sum()) / all_items[n].copies for n in names}
    unit_items = {n: rigid_mass_matrix(system.item_matrices[n] / assembled[n], x) for n in names}
    fixed_items = sum((rigid_mass_matrix(v, x) for n, v in system.item_matrices.items() if n not in names), np.zeros((6, 6)))
    fixed_mass = sum(float(v.sum()) for n, v in system.item_masses.items() if n not in names)
    parts = list(system.part_mass)
    rho = float(params["material.density"])
    structural_density = structural_densities(params, parts, rho)
    part_rigid = {p: rigid_mass_matrix(system.part_mass[p], x) for p in parts}
    structure = sum(structural_density[p] * part_rigid[p] for p in parts)
    share0 = {p: float(_get(params, f"mass.nonstructural_share.{p}", 0.0)) for p in parts}
    share_parts = [p for p in parts if share0[p] > 0]
    fittings_unit = {p: part_rigid[p] / system.part_volume[p] for p in share_parts}
    total = float(params["mass.total"])
    copies = np.array([float(all_items[n].copies) for n in names])
    n_items = len(names)
    free_shares = share_parts if shares else []
    ranges = calibration_ranges(params, {n: all_items[n].mass for n in names}, {p: share0[p] for p in free_shares},
                                max_ratio=max_ratio)
    prior = np.log([all_items[n].mass for n in names] + [share0[p] for p in free_shares])
    low = np.log([ranges["masses"][n][0] for n in names] + [ranges["shares"][p][0] for p in free_shares])
    high = np.log([ranges["masses"][n][1] for n in names] + [ranges["shares"][p][1] for p in free_shares])
    target = np.array([float(targets[k]) for k in INERTIA_NAMES])

    def split(v):
        m = np.exp(v[:n_items])
        sh = dict(share0)
        sh.update({p: float(s) for p, s in zip(free_shares, np.exp(v[n_items:]))})
        total_share = sum(sh[p] for p in share_parts)
        return m, {p: sh[p] / total_share for p in share_parts}

    def fittings_of(v):
        return total - system.structural_mass - fixed_mass - float(copies @ np.exp(v[:n_items]))

    def assemble(v):
        m, sh = split(v)
        p = structure + fixed_items + sum(mi * unit_items[n] for n, mi in zip(names, m))
        return p + fittings_of(v) * sum(sh[q] * fittings_unit[q] for q in share_parts)

    def objective(v):
        r = np.log(np.diag(properties_from_rigid_mass(assemble(v)).inertia_kg_m2) / target)
        d = v - prior
        return float(r @ r + alpha * (d @ d))

    constraints = [{"type": "ineq", "fun": lambda v: fittings_of(v) / total}]  # the fittings cannot be negative
    if free_shares:  # the shares of the parts that carry fittings sum to 1
        constraints.append({"type": "eq", "fun": lambda v: float(np.exp(v[n_items:]).sum()) - 1.0})
    sol = minimize(objective, np.clip(prior, low, high), method="SLSQP", bounds=list(zip(low, high)),
                   constraints=constraints, options={"ftol": 1e-15, "maxiter": 1000})
    fittings = fittings_of(sol.x)
    if fittings < -1e-6 * total:
        raise FlexcarInputError("mass.items", {n: round(float(v)) for n, v in zip(names, np.exp(sol.x[:n_items]))},
                                f"items that leave the fittings a mass >= 0 inside calibration_range.* (they leave {fittings:.0f} kg)",
                                "lower the item priors or raise mass.total")
    feasible = bool(np.all(sol.x >= low - 1e-9) and np.all(sol.x <= high + 1e-9)
                    and (not free_shares or abs(float(np.exp(sol.x[n_items:]).sum()) - 1.0) < 1e-9))
    # SLSQP's status 8 ("positive directional derivative for linesearch") is its line search
    # failing to improve at the tight ftol, typically at the optimum; the point is used when it is feasible
    if not feasible or sol.status not in (0, 8):
        raise RuntimeError(f"the inertia calibration's SLSQP fit stopped without a feasible optimum: {sol.message} "
                           f"(status {sol.status})")
    props = properties_from_rigid_mass(assemble(sol.x))
    j = np.diag(props.inertia_kg_m2)
    masses, final_shares = split(sol.x)
    at_bound = {}  # keyed by the parameter each unknown is
    keys = [f"mass.items.{n}.mass" for n in names] + [f"mass.nonstructural_share.{p}" for p in free_shares]
    for label, v, lo, hi in zip(keys, sol.x, low, high):
        if v <= lo + 1e-6:
            at_bound[label] = "low"
        elif v >= hi - 1e-6:
            at_bound[label] = "high"
    return {
        "masses": {n: float(v) for n, v in zip(names, masses)},
        "shares": final_shares,
        "prior": {n: all_items[n].mass for n in names},
        "ranges": ranges,
        "at_bound": at_bound,
        "inertia": {k: float(v) for k, v in zip(INERTIA_NAMES, j)},
        "target": {k: float(v) for k, v in zip(INERTIA_NAMES, target)},
        "residual_percent": {k: float(100 * (v / t - 1)) for k, v, t in zip(INERTIA_NAMES, j, target)},
        "within_tolerance": bool(np.all(np.abs(j / target - 1.0) <= INERTIA_TOLERANCE)),
        "second_moments": {"model": second_moments(j), "target": second_moments(target)},
        "fittings_kg": float(fittings),
        "center_of_mass_m": props.center_of_mass_m.tolist(),
        "mass_kg": props.mass_kg,
    }
