"""The generated carbody as built: underframe members that bend like beams, equipment masses where
they sit, rigid-body properties from the FE mass against a lumped-mass sum, section measures.

Independent numbers: Euler-Bernoulli/Timoshenko cantilever deflection (Timoshenko & Gere,
Mechanics of Materials, ch. 9), a hand sum of point masses (parallel-axis theorem), and the
generator's own section data (areas, second moments) from the parameter set.
"""

import numpy as np
import pytest
from _fem_testing import cantilever_tip_deflection, strip_hex20

from flexcar.fem.assembly import assemble_system
from flexcar.fem.mesh import (CELL_SCALE_COMPONENTS, UNDERFRAME_PARTS, SolidMesh, build_carbody_mesh,
                              member_axial_modulus_ratio)
from flexcar.fem.rigid_body import rigid_body_properties
from flexcar.fem.section_checks import floor_local_ratio, modal_mass_at_points, section_amplitudes
from flexcar.params import load_parameter_set

PS = load_parameter_set("carbody")
E, NU = PS["material.youngs_modulus"], PS["material.poisson_ratio"]


def _member_cantilever(length, width, depth, n_cells, stiffness_ratio, cross_ratio):
    """A straight beam along x of n hex20 cells (one through width and depth), wall frame n = z,
    axial component at stiffness_ratio / kappa as the underframe generator sets a member."""
    points, hex20 = strip_hex20(length, width, depth, n_cells)
    axial = stiffness_ratio / member_axial_modulus_ratio(cross_ratio, NU)
    scale = np.tile([axial, cross_ratio * axial, cross_ratio * axial, stiffness_ratio, 1.0], (n_cells, 1))
    assert len(CELL_SCALE_COMPONENTS) == scale.shape[1]
    mesh = SolidMesh(points=points, cells=hex20, cell_type="hexahedron20", cell_part=np.array(["beam"] * n_cells),
                     cell_normal=np.tile([0.0, 0.0, 1.0], (n_cells, 1)), cell_scale=scale)
    params = {"material.youngs_modulus": E, "material.poisson_ratio": NU, "material.density": 2700.0,
              "stiffness.beam.transverse": 1.0}
    return mesh, assemble_system(mesh, params)


def test_member_cell_bends_with_the_section_second_moment():
    """A cross-beam's cells carry E I of its I-section: tip deflection of a cantilever against
    P L^3 / (3 E I) + P L / (k G A_s) (Timoshenko). Tolerance 2 %: quadratic hexahedra are exact
    for linear bending stress in straight cells; the rest is the end restraint and the shear term."""
    length, width, depth = 3.0, 0.3, PS["underframe.depth"]
    second_moment = PS["underframe.cross_beam_second_moment"]
    ratio = second_moment / (width * depth**3 / 12.0)
    mesh, system = _member_cantilever(length, width, depth, 12, ratio, PS["underframe.open_section_cross_stiffness"])
    load = 1000.0
    deflection = cantilever_tip_deflection(system, length, load)
    shear_area = ratio * width * depth * 5.0 / 6.0  # the transverse component carries G at the same ratio
    expected = load * length**3 / (3 * E * second_moment) + load * length / (E / (2 * (1 + NU)) * shear_area)
    assert deflection == pytest.approx(expected, rel=0.02)


def test_axial_modulus_ratio_is_one_for_isotropic_factors():
    assert member_axial_modulus_ratio(1.0, NU) == pytest.approx(1.0, rel=1e-12)
    assert 0.7 < member_axial_modulus_ratio(0.01, NU) < 0.8


@pytest.fixture(scope="module")
def coarse():
    mesh = build_carbody_mesh(PS, mesh__element_size=0.8)
    return mesh, assemble_system(mesh, PS)


def test_underframe_parts_and_section_areas(coarse):
    mesh, system = coarse
    assert set(UNDERFRAME_PARTS) <= set(mesh.part_names)
    # the sill cells carry the sill's section: its mass is rho A times its length (the inner region)
    x = mesh.points[mesh.cells[mesh.cell_part == "side_sill"]][:, :, 0]
    inner_length = x.max() - x.min()
    sill_mass = system.densities["side_sill"] * system.part_volume["side_sill"]
    expected = 2 * PS["material.density"] * PS["underframe.side_sill_area"] * inner_length
    assert sill_mass == pytest.approx(expected, rel=1e-9)


def test_total_mass_and_items_where_they_sit(coarse):
    mesh, system = coarse
    assert system.total_mass == pytest.approx(PS["mass.total"], rel=1e-12)
    for name, nodal in system.item_masses.items():
        group = PS.group(f"mass.items.{name}")
        mirrored = {axis: bool(group.get(f"mirrored_{axis}")) for axis in "xy"}
        copies = (2.0 if mirrored["x"] else 1.0) * (2.0 if mirrored["y"] else 1.0)
        assert nodal.sum() == pytest.approx(copies * PS[f"mass.items.{name}.mass"], rel=1e-12), name
        for column, axis in enumerate("xy"):
            lo, hi = PS[f"mass.items.{name}.{axis}_range"]
            c = system.node_coordinates[nodal > 0, column]
            c = np.abs(c) if mirrored[axis] else c
            assert c.min() >= lo - 1e-9 and c.max() <= hi + 1e-9, (name, axis)
        if mirrored["y"]:  # one copy each side, alike
            y = system.node_coordinates[:, 1]
            assert nodal[y > 0].sum() == pytest.approx(nodal[y < 0].sum(), rel=1e-9), name
    # the seats stand either side of the aisle, none on it; the covering is laid wall to wall
    y = np.abs(system.node_coordinates[:, 1])
    assert y[system.item_masses["seats"] > 0].min() >= PS["mass.items.seats.y_range"][0] - 1e-9
    assert y[system.item_masses["floor_covering"] > 0].min() < PS["mass.items.seats.y_range"][0]
    # the air-conditioning units sit on the roof, the under-floor equipment on the hanging rails
    z = system.node_coordinates[:, 2]
    assert z[system.item_masses["air_conditioning"] > 0].min() > PS["geometry.side_wall_top"]
    assert z[system.item_masses["underfloor_equipment"] > 0].max() <= PS["underframe.depth"] + 1e-9


def test_rigid_body_properties_against_a_point_mass_sum(coarse):
    """The consistent-mass projection against the hand sum over the HRZ-lumped nodal masses
    (each rigid item's mass moved from its nodes to its own centre-of-mass height, keeping its
    footprint): the two integrate the same distribution by different rules; 3 % is the
    discretisation of the coarse mesh's lumping."""
    mesh, system = coarse
    props = rigid_body_properties(system.M, system.node_coordinates)
    assert props.mass_kg == pytest.approx(PS["mass.total"], rel=1e-9)
    m = system.lumped_mass.copy()
    x = system.node_coordinates
    points, masses = [x], [m]
    from flexcar.fem.nonstructural_mass import mass_items

    for it in mass_items(PS):
        if it.attachment != "rigid":
            continue
        nodal = system.item_masses[it.name]
        m = m - nodal  # the item's share of each node, lifted to the item's centre-of-mass height
        on = nodal > 0
        lifted = x[on].copy()
        lifted[:, 2] = it.center_of_mass_z
        points.append(lifted)
        masses.append(nodal[on])
    masses[0] = m
    pts, ms = np.vstack(points), np.concatenate(masses)
    total = ms.sum()
    cg = ms @ pts / total
    r = pts - cg
    hand = np.array([ms @ (r[:, 1] ** 2 + r[:, 2] ** 2), ms @ (r[:, 0] ** 2 + r[:, 2] ** 2), ms @ (r[:, 0] ** 2 + r[:, 1] ** 2)])
    assert total == pytest.approx(props.mass_kg, rel=1e-9)
    assert props.center_of_mass_m[2] == pytest.approx(cg[2], abs=0.03)
    assert np.diag(props.inertia_kg_m2) == pytest.approx(hand, rel=0.03)


def test_section_measures_on_synthetic_shapes(coarse):
    """A rigid vertical translation moves the section as one (all amplitudes 1, no floor-local
    motion) and its modal mass at any points is the body mass; a field that lifts only the floor
    centreline is floor-local."""
    mesh, system = coarse
    x = system.node_coordinates
    g = mesh.params
    heave = np.zeros(system.n_dofs)
    heave[2::3] = 1.0 / np.sqrt(system.total_mass)  # mass-normalised rigid heave
    amp = section_amplitudes(x, heave, g)
    assert amp["direction"] == "z"
    assert [amp[k] for k in ("floor_centre", "side_sill", "roof_crown")] == pytest.approx([1.0, 1.0, 1.0], rel=1e-12)
    assert floor_local_ratio(x, heave, g, [-6.0, 0.0, 6.0]) == pytest.approx(0.0, abs=1e-12)
    brackets = [PS[f"interfaces.device_{i}_{s}.point"] for i in (1, 2) for s in ("left", "right")]
    assert modal_mass_at_points(x, heave, brackets, "z") == pytest.approx(system.total_mass, rel=1e-12)
    bump = heave.copy()
    z_floor = g["underframe.depth"] + g["walls.floor.depth"]
    lifted = np.isclose(x[:, 1], 0.0) & np.isclose(x[:, 2], z_floor)
    bump[3 * np.flatnonzero(lifted) + 2] *= 3.0
    # floor centre 3, sills and roof 1 (units of the heave): relative motion 2 over the largest 3
    assert floor_local_ratio(x, bump, g, [0.0]) == pytest.approx(2.0 / 3.0, rel=1e-12)
    twist = np.zeros(system.n_dofs)
    twist[2::3] = np.sign(x[:, 1])  # left up, right down: the four brackets have no mean motion
    assert modal_mass_at_points(x, twist, brackets, "z") is None


def test_inertia_calibration_predicts_the_assembled_model(coarse):
    """Second method: the inertias the calibration reports for its masses against the rigid-body
    projection of the system assembled anew with those masses (round-off only, 1e-9). Started
    from a system assembled with other masses than the prior (as the second calibration stage
    is), the result must not change."""
    from flexcar.fem.calibrate import _mass_overrides, inertia_targets
    from flexcar.fem.rigid_body import calibrate_item_masses

    mesh, system = coarse
    targets = inertia_targets()
    result = calibrate_item_masses(system, PS, targets)
    moved = PS.with_overrides(_mass_overrides(result))
    again = assemble_system(mesh, moved)
    props = rigid_body_properties(again.M, again.node_coordinates)
    assert again.total_mass == pytest.approx(PS["mass.total"], rel=1e-12)
    assert [props.principal_axis_inertias[k] for k in ("roll", "pitch", "yaw")] == pytest.approx(
        [result["inertia"][k] for k in ("roll", "pitch", "yaw")], rel=1e-9)
    from_moved = calibrate_item_masses(again, PS, targets)
    assert from_moved["masses"] == pytest.approx(result["masses"], rel=1e-6)


def test_rigid_item_is_a_point_mass_at_its_centre_plus_its_footprint(coarse):
    """Exact (round-off, 1e-9): the rigid projection of a rigid item's mass matrix is a point mass
    m at its centre of mass plus the planar inertia of its footprint, because the RBE3-type fit
    reproduces any rigid motion of its nodes; the matrix is symmetric positive semi-definite."""
    from flexcar.fem.nonstructural_mass import item_mass_matrix, mass_items
    from flexcar.fem.rigid_body import rigid_mass_matrix

    mesh, system = coarse
    x = system.node_coordinates
    item = next(it for it in mass_items(PS) if it.name == "air_conditioning")
    single = type(item)(item.name, item.mass, item.part, item.low, item.high, False, item.center_of_mass_z, "rigid")
    m_item = item_mass_matrix(single, x, system.part_lumped)
    p = rigid_mass_matrix(m_item, x)
    nodes = np.flatnonzero(system.item_masses[item.name] * (x[:, 0] > 0) > 0)
    w = system.part_lumped[item.part][nodes] / system.part_lumped[item.part][nodes].sum()
    x_bar = w @ x[nodes]
    c = np.array([0.5 * (item.low[0] + item.high[0]), 0.5 * (item.low[1] + item.high[1]), item.center_of_mass_z])
    r = x[nodes] - x_bar
    r[:, 2] = 0.0
    j = item.mass * np.einsum("i,ij,ik->jk", w, r, r)
    j = np.trace(j) * np.eye(3) - j
    expected = rigid_mass_matrix(np.zeros(1), np.zeros((1, 3)))  # 6 x 6 zeros
    expected = expected + rigid_mass_matrix(np.array([item.mass]), c[None, :])
    expected[3:, 3:] += j
    np.testing.assert_allclose(p, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    dense = m_item[np.ix_((3 * nodes[:, None] + np.arange(3)).ravel(), (3 * nodes[:, None] + np.arange(3)).ravel())].toarray()
    np.testing.assert_allclose(dense, dense.T, rtol=0, atol=1e-12 * np.abs(dense).max())
    assert np.linalg.eigvalsh(dense).min() >= -1e-9 * np.abs(dense).max()


def test_generated_members_carry_their_section_stiffness(coarse):
    """Per cross-beam of the generated mesh, the cells' bending scale times the cell's own
    b d^3 / 12 sums to the section's I / kappa (kappa: the wall law's axial modulus, applied by
    the generator), independently of how the beam splits over cells; the same for a rail along x."""
    mesh, _ = coarse
    d = PS["underframe.depth"]
    kappa = member_axial_modulus_ratio(PS["underframe.open_section_cross_stiffness"], NU)
    corners = mesh.points[mesh.cells[:, :8]]
    x0, x1 = corners[:, :, 0].min(axis=1), corners[:, :, 0].max(axis=1)
    y0, y1 = corners[:, :, 1].min(axis=1), corners[:, :, 1].max(axis=1)
    circ, lon = CELL_SCALE_COMPONENTS.index("circumferential"), CELL_SCALE_COMPONENTS.index("longitudinal")
    beam_x = 1.2  # a cross-beam line (1.5 pitches from mid-car); the cells between the rails carry only it
    on = (mesh.cell_part == "cross_beam") & (x0 <= beam_x + 1e-9) & (x1 >= beam_x - 1e-9) & (np.abs(0.5 * (y0 + y1)) < 0.3)
    i_sum = {}
    for k in np.flatnonzero(on):
        i_sum.setdefault(round(0.5 * (y0[k] + y1[k]), 6), 0.0)
        i_sum[round(0.5 * (y0[k] + y1[k]), 6)] += mesh.cell_scale[k, circ] * (x1[k] - x0[k]) * d**3 / 12.0
    assert i_sum and all(v == pytest.approx(PS["underframe.cross_beam_second_moment"] / kappa, rel=1e-9) for v in i_sum.values())
    rail_y = PS["underframe.hanging_rail_y"]
    along = (mesh.cell_part == "hanging_rail") & (y0 <= rail_y + 1e-9) & (y1 >= rail_y - 1e-9) & (x0 >= 4.0) & (x1 <= 7.0)
    per_x = {}
    for k in np.flatnonzero(along):
        key = round(0.5 * (x0[k] + x1[k]), 6)
        per_x[key] = per_x.get(key, 0.0) + mesh.cell_scale[k, lon] * (y1[k] - y0[k]) * d**3 / 12.0
    assert per_x and all(v == pytest.approx(PS["underframe.hanging_rail_second_moment"] / kappa, rel=1e-9) for v in per_x.values())


@pytest.mark.parametrize("item, axis, box_range", [
    ("seats", "y", [-0.3, 1.55]), ("seats", "y", [0.0, 1.55]),
    ("underfloor_equipment", "x", [-1.0, 6.0]), ("underfloor_equipment", "x", [0.0, 6.0]),
])
def test_a_mirrored_item_must_lie_off_its_mirror_plane_on_the_positive_side(item, axis, box_range):
    """A mirrored item whose box reaches its mirror plane would share nodes with its copy: an input
    error naming the range (boxes are closed: one from 0 shares the plane's nodes)."""
    from flexcar.errors import FlexcarInputError
    from flexcar.fem.nonstructural_mass import mass_items

    assert PS[f"mass.items.{item}.mirrored_{axis}"] is True
    with pytest.raises(FlexcarInputError, match=f"mass.items.{item}.{axis}_range.*would share nodes"):
        mass_items(PS.with_overrides({f"mass.items.{item}.{axis}_range": box_range}))
