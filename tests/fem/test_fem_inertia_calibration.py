"""The inertia calibration of flexcar calibrate: item masses and fitting shares inside their
plausible ranges, and what Table 2's inertias ask of the mass distribution.

Independent numbers: the definition of the inertia tensor for point masses (the second moments
sum m y^2 ... by direct summation), inertias the fit must recover when they come from a mass
distribution inside the ranges, and the mass balance (the total stays 32 t).
"""

import numpy as np
import pytest

from flexcar.errors import FlexcarInputError
from flexcar.fem.assembly import assemble_system
from flexcar.fem.calibrate import _mass_overrides, _mass_prior_view, inertia_targets
from flexcar.fem.mesh import build_carbody_mesh
from flexcar.fem.rigid_body import calibrate_item_masses, rigid_body_properties, second_moments
from flexcar.params import load_parameter_set

PRIOR = _mass_prior_view(load_parameter_set("carbody"))
NAMES = ("roll", "pitch", "yaw")


@pytest.fixture(scope="module")
def coarse():
    mesh = build_carbody_mesh(PRIOR, mesh__element_size=0.8)
    return mesh, assemble_system(mesh, PRIOR)


def _inside_ranges(result):
    for kind, values in (("masses", result["masses"]), ("shares", result["shares"])):
        for name, (lo, hi) in result["ranges"][kind].items():
            assert lo * (1 - 1e-9) <= values[name] <= hi * (1 + 1e-9), (kind, name)


def test_second_moments_of_point_masses_by_direct_summation():
    """Exact (round-off, 1e-9): for point masses the inertia diagonal about the centre of mass
    gives sum m x^2, sum m y^2, sum m z^2 through (J_y + J_z - J_x) / 2 and cyclically."""
    rng = np.random.default_rng(7)
    points = rng.uniform([-12.0, -1.6, -0.5], [12.0, 1.6, 3.6], size=(40, 3))
    masses = rng.uniform(10.0, 500.0, size=40)
    props = rigid_body_properties(masses, points)
    d = points - props.center_of_mass_m
    direct = {axis: float(masses @ d[:, i] ** 2) for i, axis in enumerate("xyz")}
    moments = second_moments(np.diag(props.inertia_kg_m2))
    assert moments == pytest.approx(direct, rel=1e-9)
    # Table 2's triple: pitch - yaw = sum m (z^2 - y^2) = 70 t m^2, roll = sum m (y^2 + z^2) = 120 t m^2
    assert second_moments([120e3, 1740e3, 1670e3]) == pytest.approx({"x": 1645e3, "y": 25e3, "z": 95e3}, rel=1e-12)


def test_fit_recovers_inertias_of_a_distribution_inside_the_ranges(coarse):
    """Targets made from masses inside the ranges (not the priors) are reachable: the fit meets them
    within 0.01 % (its Tikhonov pull towards the priors at alpha = 1e-6 moves them by about 1e-4 %), keeps
    every unknown inside its range and the total mass exact (1e-9)."""
    mesh, system = coarse
    moved = PRIOR.with_overrides({"mass.items.seats.mass": 2100.0, "mass.items.air_conditioning.mass": 950.0,
                                  "mass.nonstructural_share.floor": 0.2, "mass.nonstructural_share.side": 0.42,
                                  "mass.nonstructural_share.roof": 0.33, "mass.nonstructural_share.end": 0.05})
    other = assemble_system(mesh, moved)
    props = rigid_body_properties(other.M, other.node_coordinates)
    targets = dict(zip(NAMES, np.diag(props.inertia_kg_m2)))
    result = calibrate_item_masses(system, PRIOR, targets, alpha=1e-6)
    assert max(abs(v) for v in result["residual_percent"].values()) < 0.01
    _inside_ranges(result)
    again = assemble_system(mesh, PRIOR.with_overrides(_mass_overrides(result)))
    assert again.total_mass == pytest.approx(PRIOR["mass.total"], rel=1e-9)
    assert sum(result["shares"].values()) == pytest.approx(1.0, rel=1e-9)


def test_table2_roll_is_out_of_reach_inside_the_ranges_and_within_reach_without_them(coarse):
    """Table 2's roll inertia (120 t m^2) needs more mass high on the roof and less on the floor than
    the ranges allow: inside them the fit stops with unknowns at their range ends and the roll
    inertia more than 3 % low. With every range widened to prior / 3 .. prior * 3 the same fit comes
    within 3 %, so it is the ranges that hold it, not the solver."""
    mesh, system = coarse
    bounded = calibrate_item_masses(system, PRIOR, inertia_targets(), alpha=1e-3)
    _inside_ranges(bounded)
    assert bounded["residual_percent"]["roll"] < -3.0
    at_bound = bounded["at_bound"]
    assert at_bound["mass.items.seats.mass"] == "low" and at_bound["mass.nonstructural_share.roof"] == "high"
    # pitch and yaw are not what holds it: they stay within 3 %
    assert abs(bounded["residual_percent"]["pitch"]) < 3.0 and abs(bounded["residual_percent"]["yaw"]) < 3.0
    wide = {}
    for key in PRIOR:
        if key.startswith("calibration_range.mass_items."):
            prior = PRIOR[f"mass.items.{key.rsplit('.', 1)[1]}.mass"]
            wide[key] = [prior / 3.0, prior * 3.0]
        elif key.startswith("calibration_range.fittings_share."):
            prior = PRIOR[f"mass.nonstructural_share.{key.rsplit('.', 1)[1]}"]
            wide[key] = [prior / 3.0, min(1.0, prior * 3.0)]
    unbounded = calibrate_item_masses(system, PRIOR.with_overrides(wide), inertia_targets(), alpha=1e-3)
    assert max(abs(v) for v in unbounded["residual_percent"].values()) < 3.0
    # fewer kilograms on the floor than its seats weigh
    assert unbounded["masses"]["seats"] < PRIOR["calibration_range.mass_items.seats"][0]


def test_a_range_that_excludes_its_prior_is_an_input_error(coarse):
    _, system = coarse
    bad = PRIOR.with_overrides({"calibration_range.mass_items.seats": [2000.0, 2350.0]})
    with pytest.raises(FlexcarInputError, match="calibration_range.mass_items.seats"):
        calibrate_item_masses(system, bad, inertia_targets())
    inverted = PRIOR.with_overrides({"calibration_range.fittings_share.roof": [0.4, 0.2]})
    with pytest.raises(FlexcarInputError, match="calibration_range.fittings_share.roof"):
        calibrate_item_masses(system, inverted, inertia_targets())
