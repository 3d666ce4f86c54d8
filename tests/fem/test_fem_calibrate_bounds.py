"""The stiffness factors' upper bounds of flexcar calibrate (calibration_bound.*).

Independent numbers: the bending stiffness of a solid plate of the wall's depth, E d^3 / 12, and
that of the sandwich-integrated layer at factor theta, theta * bending_gain * E d^3 / 12, computed
here from the section's skins and webs by the parallel-axis theorem (not by flexcar.fem.sandwich).
"""

import pytest

from flexcar.errors import FlexcarInputError
from flexcar.fem.calibrate import CALIBRATION_PARAMETERS, FACTOR_UPPER_BOUND, calibrate_carbody, factor_upper_bounds
from flexcar.params import load_parameter_set

PS = load_parameter_set("carbody")


def test_a_plate_bound_is_the_solid_plate_of_the_walls_depth():
    """floor is bounded as a plate: at its bound the layer's bending stiffness equals a solid plate
    of its depth. The layer's bending at factor theta is theta x (the sandwich's own bending per unit
    membrane stiffness) x (solid membrane): theta * [h^3 - c^3 + (t_w / c) c^3] / 12 * h / (2 t_s + t_w)
    with c = h - 2 t_s the core depth; equal to h^3 / 12 at the bound (1e-12)."""
    bounds = factor_upper_bounds(PS, CALIBRATION_PARAMETERS)
    h, ts, tw = (PS[f"walls.floor.{k}"] for k in ("depth", "skin_thickness", "core_web_thickness"))
    core = h - 2 * ts
    sandwich_bending = (h**3 - core**3 + tw * core**2) / 12.0  # skins + smeared webs, E = 1
    layer_bending_at_one = sandwich_bending * h / (2 * ts + tw)  # the profile scaled to a mean of 1
    assert bounds["floor.circumferential"] * layer_bending_at_one == pytest.approx(h**3 / 12.0, rel=1e-12)
    assert 0.4 < bounds["floor.circumferential"] < 0.55
    # the components that smear frames deeper than the wall keep the membrane bound
    assert bounds["side.circumferential"] == bounds["roof.circumferential"] == FACTOR_UPPER_BOUND
    assert bounds["end.shear"] == FACTOR_UPPER_BOUND


def test_an_unknown_bound_kind_and_a_start_above_the_bound_are_input_errors():
    with pytest.raises(FlexcarInputError, match="calibration_bound.floor.shear"):
        factor_upper_bounds(PS.with_overrides({"calibration_bound.floor.shear": "beam"}), ["floor.shear"])


def test_a_start_above_its_bound_is_refused_before_any_mesh_is_built(monkeypatch):
    import flexcar.fem.mesh

    def no_mesh(*args, **kwargs):
        raise AssertionError("a mesh was built before the start was checked")

    monkeypatch.setattr(flexcar.fem.mesh, "build_carbody_mesh", no_mesh)
    above = PS.with_overrides({"calibration_start.floor.circumferential": 0.6})
    with pytest.raises(FlexcarInputError, match="calibration_start.floor.circumferential"):
        calibrate_carbody(above, progress=False)
    # a stored factor at its bound (rounded to 6 digits) is an admissible start
    bound = factor_upper_bounds(PS, ["floor.circumferential"])["floor.circumferential"]
    at_bound = PS.with_overrides({"calibration_start.floor.circumferential": round(bound, 6) + 1e-7})
    with pytest.raises(AssertionError, match="a mesh was built"):
        calibrate_carbody(at_bound, progress=False)
