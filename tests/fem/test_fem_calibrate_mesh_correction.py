"""The corrected coarse search of flexcar calibrate (output space mapping) on a model known in closed form.

Toy: one Table 1 target at 10 Hz, two stiffness factors a and b. The "fine" mesh gives
f = 10 sqrt(a) b^0.1, the "coarse" mesh is stiffer by a discretisation error that itself depends on
the factors, f_c = 1.06 a^0.03 f (so one zero-order correction is not exact and the search must
iterate). The fine solution with the regularisation towards the prior (a, b) = (1, 1) is known: its
frequency is 10 Hz; the check is that the search gets there through corrected coarse runs with few
fine evaluations, which is what it is for (fine eigen-solves are the calibration's cost).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexcar.fem import calibrate

FINE, COARSE = "fine", "coarse"


def _frequency(system, factors):
    a, b = factors["wall.a"], factors["wall.b"]
    f = 10.0 * np.sqrt(a) * b**0.1
    return f * 1.06 * a**0.03 if system == COARSE else f


@pytest.fixture
def toy(monkeypatch):
    def solve(system, factors, n_modes):
        return np.array([_frequency(system, factors)]), np.eye(1), ["vertical bending"]

    def sensitivities(system, shapes, frequencies_hz, keys, factors):
        exponents = {"wall.a": 0.53 if system == COARSE else 0.5, "wall.b": 0.1}
        return np.array([[exponents[k] for k in keys]])

    monkeypatch.setattr(calibrate, "_solve", solve)
    monkeypatch.setattr(calibrate, "frequency_sensitivities", sensitivities)


def _search(max_corrections, budget=12):
    keys = ["wall.a", "wall.b"]
    state = {"factors": {"wall.a": 1.5, "wall.b": 1.0}}
    history: list = []

    def iterate(stage, name, iters, offsets=None, measured=None, first_iteration=0):
        last, converged = calibrate._gauss_newton(
            stage, state["factors"], keys, np.log([1.0, 1.0]), np.array([10.0]), ["vertical bending"], n_modes=1,
            max_iter=iters, tol=1e-4, alpha=1e-4, max_step=0.5, spectator_weight=1.0, history=history, stage=name,
            progress=False, offsets=offsets, measured=measured, first_iteration=first_iteration)
        state["factors"] = last[0]
        return last, converged

    measured_coarse: list = []
    iterate(COARSE, "coarse", 30, measured=measured_coarse)
    last, converged = calibrate._corrected_coarse_search(iterate, FINE, COARSE, measured_coarse, budget=budget,
                                                         max_corrections=max_corrections, max_iter_coarse=30)
    return last, converged, history


def test_corrected_coarse_runs_reach_the_fine_target_with_few_fine_solves(toy):
    (factors, f, *_), converged, history = _search(max_corrections=4)
    assert converged
    assert _frequency(FINE, factors) == pytest.approx(10.0, rel=1e-4)  # the iteration's tol
    fine = [h for h in history if h["stage"] == "default"]
    # the coarse mesh alone lands about 5.4 % off on the fine one. The fixed point of the zero-order
    # correction contracts the error by (d ln offset / d ln a) / (d ln f_c / d ln a) = 0.03 / 0.53
    # = 0.057 per round, so 5.4 % -> 0.3 % -> 0.02 % -> 1e-3 %: tol 1e-4 is met at the 4th fine solve
    assert fine[0]["errors_percent"][0] > 5.0
    errors = [h["errors_percent"][0] for h in fine]
    assert all(later < 0.1 * earlier for earlier, later in zip(errors, errors[1:]))
    assert len(fine) == 4
    assert [h["iteration"] for h in fine] == [0, 1, 2, 3]  # the fine evaluations numbered as rounds
    corrected = [h for h in history if h["stage"].startswith("coarse, corrected")]
    assert corrected and all(h["corrected_to_default_mesh"] for h in corrected)
    # each corrected run ends on its prediction of the fine mesh (converged: below tol = 0.01 %);
    # the fine evaluation that follows misses it by what the offset's dependence on a moves, which
    # is the contraction above times the error the round started from
    for k in range(1, 4):
        prediction = [h for h in corrected if h["stage"] == f"coarse, corrected {k}"][-1]["errors_percent"][0]
        assert prediction < 0.01
        assert abs(fine[k]["errors_percent"][0] - prediction) <= 0.1 * fine[k - 1]["errors_percent"][0]


def test_without_corrections_the_fine_mesh_iterates_itself(toy):
    (factors, f, *_), converged, history = _search(max_corrections=0, budget=5)
    assert converged
    assert _frequency(FINE, factors) == pytest.approx(10.0, rel=1e-4)
    assert not any(h["stage"].startswith("coarse, corrected") for h in history)
    # the budget counts the fine eigen-solves after the first, the fallback's repeat of it included
    assert sum(h["stage"] == "default" for h in history) <= 1 + 5


def test_a_check_only_the_fine_mesh_fails_goes_to_fine_gauss_newton(toy, monkeypatch):
    """The fine mesh has a second mode below the target (a spectator that breaks the paper's
    order) which the coarse mesh does not have. The rounds bring the target in (each moves the
    factors), then a corrected coarse run converges without moving: the search must not solve the
    fine mesh again at the same factors."""
    def solve(system, factors, n_modes):
        f = _frequency(system, factors)
        if system == FINE:
            return np.array([0.9 * f, f]), np.eye(2), ["2nd vertical bending", "vertical bending"]
        return np.array([f]), np.eye(1), ["vertical bending"]

    def sensitivities(system, shapes, frequencies_hz, keys, factors):
        exponents = {"wall.a": 0.53 if system == COARSE else 0.5, "wall.b": 0.1}
        return np.array([[exponents[k] for k in keys]] * len(frequencies_hz))

    monkeypatch.setattr(calibrate, "_solve", solve)
    monkeypatch.setattr(calibrate, "frequency_sensitivities", sensitivities)
    _, converged, history = _search(max_corrections=4, budget=4)
    assert not converged  # the spectator cannot be removed by stiffness factors that scale every mode alike
    fine = [h for h in history if h["stage"] == "default"]
    # target error 5.4 % -> 0.3 % -> 0.02 % -> 1e-3 % over rounds 0-3 (contraction 0.057, as above);
    # round 4's corrected run finds nothing to do (converged at its first evaluation): no fifth fine
    # solve at the factors of the fourth, and the one solve left of the budget is not spent on
    # fine Gauss-Newton, whose first evaluation would repeat it too
    fourth = [h for h in history if h["stage"] == "coarse, corrected 4"]
    assert len(fourth) == 1
    assert [h["iteration"] for h in fine] == [0, 1, 2, 3]
    assert fine[-1]["errors_percent"][0] < 0.01 and not fine[-1]["order_ok"]


def test_the_offsets_are_the_fine_minus_coarse_measurements():
    fine = calibrate._Measurement(np.array([0.01, np.nan]), {"vertical bending": np.array([0.9, 1.0, 1.1])}, 21.0)
    coarse = calibrate._Measurement(np.array([0.05, 0.02]), {"vertical bending": np.array([0.8, 1.0, 1.2])}, 20.0)
    offsets = calibrate.MeshOffsets.between(fine, coarse)
    np.testing.assert_allclose(offsets.frequency, [-0.04, 0.0], atol=1e-15)  # a label missing on one mesh: no offset
    np.testing.assert_allclose(offsets.section["vertical bending"], [0.1, 0.0, -0.1], atol=1e-15)
    assert offsets.floor == pytest.approx(np.log(21.0 / 20.0), rel=1e-14)
    no_floor = calibrate._Measurement(coarse.res, coarse.sections, None)
    assert calibrate.MeshOffsets.between(fine, no_floor).floor == 0.0


def test_the_regularisation_weight_is_the_largest_that_meets_the_aim():
    """Two factors, one target, the prior far away: with a fixed weight alpha the step's linear
    prediction stops short of the target by alpha |p - p0| / (|J|^2 + alpha) (one equation, the pull
    along J); the discrepancy step takes the largest weight of its ladder whose prediction lies within
    DISCREPANCY_AIM * tol."""
    jm = np.array([[0.3, 0.0]])
    rv = np.array([0.02])
    offset = np.array([3.5, 0.0])
    tol = 0.005
    dp, held, weight = calibrate._discrepancy_step(jm, rv, 1, offset, 1e-2, tol, np.zeros((0, 2)), np.zeros(0), np.zeros(0))
    assert held == []
    predicted = abs(rv[0] + jm[0] @ dp)
    assert predicted <= calibrate.DISCREPANCY_AIM * tol
    # the next larger weight of the ladder would not have met the aim: closed form of the 1-D step
    larger = weight * np.sqrt(10.0)
    j2 = 0.09
    predicted_larger = abs(rv[0] - 0.3 * (0.3 * rv[0] + larger * offset[0]) / (j2 + larger))
    assert predicted_larger > calibrate.DISCREPANCY_AIM * tol
    assert weight < 1e-2


def test_the_ladder_judges_the_step_the_iteration_takes():
    """A step longer than max_step is shortened before its prediction is judged: with max_step
    small, no weight reaches the aim and the one whose shortened step comes closest is taken."""
    jm = np.array([[0.3, 0.0]])
    rv = np.array([0.02])
    offset = np.array([3.5, 0.0])
    dp, held, weight = calibrate._discrepancy_step(jm, rv, 1, offset, 1e-2, 0.005, np.zeros((0, 2)), np.zeros(0), np.zeros(0),
                                                   max_step=0.01)
    assert np.abs(dp).max() <= 0.01 * (1 + 1e-12)
    # the shortened steps of every weight point the same way here (reduce r), so the best one is the
    # full-length step in the data's direction: r + 0.3 * (-0.01)
    assert abs(rv[0] + jm[0] @ dp) == pytest.approx(0.02 - 0.003, rel=1e-6)


def test_without_targets_the_weight_is_alpha_and_held_rows_are_kept():
    """No target rows (all labels missing): no ladder. A held inequality row is met by the step."""
    jm = np.array([[1.0, 1.0]]) / np.sqrt(2.0)
    rv = np.array([-0.3])
    g_rows, g_values, sense = np.array([[1.0, 0.0]]), np.array([0.05]), np.array([1.0])
    dp, held, weight = calibrate._discrepancy_step(jm, rv, 0, np.zeros(2), 1e-4, 0.005, g_rows, g_values, sense)
    assert weight == 1e-4
    assert held == [0]
    assert dp[0] == pytest.approx(-0.05, rel=1e-9)  # G dp = -g


def test_no_factor_goes_beyond_solid_aluminium(toy):
    """The factors' upper bound (1: solid aluminium through the wall's depth): a target that needs
    a b^0.2 = 1.69 (13 Hz on the fine toy) cannot be met with a, b <= 1; the iteration ends with
    both held at exactly 1 (the projection), does not claim convergence, and its history names the
    held bounds."""
    history: list = []
    last, converged = calibrate._gauss_newton(
        FINE, {"wall.a": 0.5, "wall.b": 0.5}, ["wall.a", "wall.b"], np.log([0.5, 0.5]), np.array([13.0]), ["vertical bending"],
        n_modes=1, max_iter=20, tol=1e-4, alpha=1e-4, max_step=0.5, spectator_weight=1.0, history=history, stage="fine",
        progress=False)
    assert not converged
    assert last[0]["wall.a"] == pytest.approx(calibrate.FACTOR_UPPER_BOUND, rel=1e-12)
    assert last[0]["wall.b"] == pytest.approx(calibrate.FACTOR_UPPER_BOUND, rel=1e-12)
    assert all(max(h["errors_percent"]) > 20.0 for h in history)  # 10 Hz at best against 13 Hz
    held = history[-2]["held_constraints"]
    assert "wall.a at its bound 1" in held and "wall.b at its bound 1" in held


def _fine_run(start, p0, target_hz, *, polish_step=None, upper_bounds=None, max_iter=30, tol=1e-4):
    history: list = []
    last, converged = calibrate._gauss_newton(
        FINE, dict(zip(["wall.a", "wall.b"], start)), ["wall.a", "wall.b"], np.log(p0), np.array([target_hz]),
        ["vertical bending"], n_modes=1, max_iter=max_iter, tol=tol, alpha=1e-4, max_step=0.5, spectator_weight=1.0,
        history=history, stage="fine", progress=False, upper_bounds=upper_bounds, polish_step=polish_step)
    return last, converged, history


def test_a_factor_at_its_bound_is_released_when_the_target_needs_less(toy):
    """Start with both factors exactly at the bound 1 (g = 0) and a target of 8 Hz that needs
    a b^0.2 = 0.64: the bound rows are tested for release (their multipliers say the target pulls
    inwards), the factors leave the bound and the target is met. Before the release test took
    g = 0 as a row to hold, the factors stayed at exactly 1."""
    last, converged, history = _fine_run([1.0, 1.0], [1.0, 1.0], 8.0)
    assert converged
    assert _frequency(FINE, last[0]) == pytest.approx(8.0, rel=2e-4)
    assert last[0]["wall.a"] < 0.99 and last[0]["wall.b"] < 1.0
    assert "wall.a at its bound 1" not in history[0]["held_constraints"]


def test_polish_reaches_the_smallest_change_not_the_first_feasible_point(monkeypatch):
    """A toy whose target is nonlinear in the factors, ln f = ln 10 + 0.5 u + 0.1 v + 0.4 u^2 with
    (u, v) = ln theta - ln theta_0 (prior theta_0 = (e^-1, e^-1)), and a target 10 e^0.15 that the prior
    misses. The smallest change that meets it is where u, v is parallel to the gradient
    (0.5 + 0.8 u, 0.1) (Lagrange). From the start (-0.3, -1.8) with tol 2 %, the first point that
    meets the target is off it (sin of the angle 0.026, error 1.7 %); polished until the step is
    below 1e-3 the angle's sine is below 0.005 (the remaining step) and the error below 0.1 %."""
    prior = np.array([-1.0, -1.0])

    def solve(system, factors, n_modes):
        u, v = np.log(factors["wall.a"]) - prior[0], np.log(factors["wall.b"]) - prior[1]
        return np.array([10.0 * np.exp(0.5 * u + 0.1 * v + 0.4 * u * u)]), np.eye(1), ["vertical bending"]

    def sensitivities(system, shapes, frequencies_hz, keys, factors):
        return np.array([[0.5 + 0.8 * (np.log(factors["wall.a"]) - prior[0]), 0.1]])

    monkeypatch.setattr(calibrate, "_solve", solve)
    monkeypatch.setattr(calibrate, "frequency_sensitivities", sensitivities)

    def run(polish_step):
        history: list = []
        last, converged = calibrate._gauss_newton(
            "fine", {"wall.a": np.exp(-0.3), "wall.b": np.exp(-1.8)}, ["wall.a", "wall.b"], prior,
            np.array([10.0 * np.exp(0.15)]), ["vertical bending"], n_modes=1, max_iter=40, tol=0.02, alpha=1e-4,
            max_step=0.5, spectator_weight=1.0, history=history, stage="fine", progress=False, polish_step=polish_step)
        d = np.log([last[0]["wall.a"], last[0]["wall.b"]]) - prior
        gradient = np.array([0.5 + 0.8 * d[0], 0.1])
        sine = abs(d[0] * gradient[1] - d[1] * gradient[0]) / np.linalg.norm(d) / np.linalg.norm(gradient)
        return converged, sine, history

    converged_first, sine_first, history_first = run(None)
    converged, sine, history = run(1e-3)
    assert converged_first and converged
    assert sine_first > 0.02 and max(history_first[-1]["errors_percent"]) > 1.0
    assert sine < 0.005 and max(history[-1]["errors_percent"]) < 0.1
    assert history[-1]["meets_criteria"] and history[-1]["step_length"] <= 1e-3


def test_a_plate_bound_holds_a_factor_at_one_over_the_bending_gain(toy):
    """An upper bound below 1 (the "plate" kind) holds the factor there, and the other factor
    takes the rest of the target. f = 10 sqrt(a) b^0.1 from the prior (0.2, 0.5): a target of
    10 Hz needs b^0.1 = 2 with a at 0.25, b = 1024 beyond its own bound 1, so neither converges and
    both end at their bounds. A target of 4.9 Hz: the smallest change without the bound would take
    a to 0.272; with it, a = 0.25 and b = 0.98^10 = 0.817 (exact for this separable toy)."""
    bounds = {"wall.a": 0.25, "wall.b": 1.0}
    last, converged, _ = _fine_run([0.2, 0.5], [0.2, 0.5], 10.0, upper_bounds=bounds)
    assert not converged
    assert last[0]["wall.a"] == pytest.approx(0.25, rel=1e-12) and last[0]["wall.b"] == pytest.approx(1.0, rel=1e-12)
    last, converged, _ = _fine_run([0.2, 0.5], [0.2, 0.5], 4.9, upper_bounds=bounds, polish_step=1e-4)
    assert converged
    assert last[0]["wall.a"] == pytest.approx(0.25, rel=1e-12)
    assert last[0]["wall.b"] == pytest.approx(0.98**10, rel=1e-3)  # the target within tol = 1e-4 in f


def test_when_the_polish_runs_out_the_last_point_that_met_the_criteria_is_returned(monkeypatch):
    """The nonlinear toy of the polish test (ln f = ln 10 + 0.5 u + 0.1 v + 0.4 u^2) with a polish
    step no step reaches (1e-12) and 4 iterations: the target is met on the way, the iterations run
    out while polishing, and the result is an evaluation that met the target, the measurement
    handed back is that evaluation's (its residual gives its frequency), and the result says it
    did not end stationary."""
    prior = np.array([-1.0, -1.0])

    def frequency(factors):
        u, v = np.log(factors["wall.a"]) - prior[0], np.log(factors["wall.b"]) - prior[1]
        return 10.0 * np.exp(0.5 * u + 0.1 * v + 0.4 * u * u)

    def solve(system, factors, n_modes):
        return np.array([frequency(factors)]), np.eye(1), ["vertical bending"]

    def sensitivities(system, shapes, frequencies_hz, keys, factors):
        return np.array([[0.5 + 0.8 * (np.log(factors["wall.a"]) - prior[0]), 0.1]])

    monkeypatch.setattr(calibrate, "_solve", solve)
    monkeypatch.setattr(calibrate, "frequency_sensitivities", sensitivities)
    target = 10.0 * np.exp(0.15)
    history, measured = [], []
    last, converged = calibrate._gauss_newton(
        "fine", {"wall.a": np.exp(-0.3), "wall.b": np.exp(-1.8)}, ["wall.a", "wall.b"], prior, np.array([target]),
        ["vertical bending"], n_modes=1, max_iter=4, tol=0.02, alpha=1e-4, max_step=0.5, spectator_weight=1.0,
        history=history, stage="fine", progress=False, measured=measured, polish_step=1e-12)
    assert converged
    assert any(h["meets_criteria"] for h in history) and not any(h.get("stationary") for h in history)
    assert frequency(last[0]) == pytest.approx(target, rel=0.02)
    assert target * np.exp(measured[0].res[0]) == pytest.approx(frequency(last[0]), rel=1e-12)
    result = calibrate.CalibrationResult(factors=last[0], start_factors=dict(last[0]), target_labels=["vertical bending"],
                                         target_hz=np.array([target]), model_hz=np.array([frequency(last[0])]), model_index=[0],
                                         residual_percent=np.zeros(1), order_ok=True, labels=["vertical bending"],
                                         frequencies_hz=np.array([frequency(last[0])]), history=history, converged=True)
    assert result.stationary is False
