"""Model updating of the carbody FE model against Table 1 (regularised Gauss-Newton).

The shell's equivalent moduli are not known a priori: a double-skin extrusion with ring frames
is orthotropic and its smeared stiffness depends on details the parametric mesh does not hold
(profile webs, cross-beams, pillars, cant rails, window frames). As in FE model updating practice
(Friswell & Mottershead, Finite Element Model Updating in Structural Dynamics, 1995, ch. 7;
Mottershead, Link & Friswell, MSSP 25, 2011) a few *physical* parameters are adjusted so that
the model's modes match measured/reference ones: here the factors ``theta`` of the wall stiffness
components (``stiffness.<part>.<component>``, see :mod:`flexcar.fem.assembly`), in logarithms
(they are positive and act multiplicatively).

* Targets: the five Table 1 modes, found *by name* with :mod:`flexcar.fem.classify` (the lowest
  mode of each label), residual r_i = ln(f_i / f_paper_i); plus every other mode below the fifth
  target ("spectators", which would break the paper's order) with r = w ln(f / f_cut) while
  f < f_cut, pushing it above the breathing mode.
* A structural inequality: every mode dominated by the floor plate (``floor_local_ratio`` above
  ``FLOOR_LOCAL_THRESHOLD``, :mod:`flexcar.fem.section_checks`) below 1.02
  ``criteria.floor_local_min_frequency`` is held at the aim g = ln(f / (1.01 f_min)) = 0, none once
  it is above 1.02 f_min (``FLOOR_AIM``, ``FLOOR_RELEASE``); the iteration is converged only when none is below the bound. The criterion is the carbody's own
  design requirement (floor modes clear of the body's global modes), not a vehicle result.
* A shape inequality: in the first vertical and the first lateral bending (``SECTION_MODE_LABELS``)
  the floor centreline, the side sills and the roof crown at mid-length move within
  1 +- ``criteria.section_amplitude_tolerance`` of their mean (a section mode,
  :mod:`flexcar.fem.section_checks`); a point beyond 0.90 tol is held at g = s - (1 +- 0.95 tol) = 0 (``SECTION_AIM``, ``SECTION_RELEASE``). Its Jacobian
  needs the derivative of the mode shape, from the computed modes by the modal method of Fox &
  Kapoor (:func:`mode_shape_sensitivities`).
* Sensitivities are analytic (Fox & Kapoor, AIAA J. 6, 1968): with K = sum theta_j K_j and
  mass-normalised phi, d lambda / d theta_j = phi^T K_j phi, so
  d ln f / d ln theta_j = theta_j phi^T K_j phi / (2 lambda) (the derived Poisson factor adds half
  its own term to each of its two parents). One eigen-solve per iteration, no finite differences.
* Bounds: no factor above its upper bound (:func:`factor_upper_bounds`, from
  ``calibration_bound.<part>.<component>``). ``membrane``: 1, the modulus of solid aluminium through
  the wall's depth, which no wall's membrane exceeds. ``plate``: also no bending stiffness above a
  solid plate of the wall's depth; the sandwich integration (:mod:`flexcar.fem.sandwich`) makes a
  layer at factor 1 ``bending_gain`` (about 2.1) times as stiff in bending as that plate, so the
  bound is 1 / bending_gain. ``plate`` is the bound of a component that stands for the extrusion
  alone; ``membrane`` that of a component that also smears members deeper than the wall (ring
  frames, posts), whose bending the plate does not bound. A factor within ``max_step`` of its bound
  is held there (a constraint of the step, released by its multiplier like the other rows), so
  that no step crosses it; each step is also projected back onto it (Nocedal & Wright 2006,
  sec. 16.7). Where the targets would need more, the one-layer wall lacks a load path the real
  structure has, and the calibration says so (it does not converge) instead of making a wall
  stiffer than its material.
* Step: (J^T J + alpha I) dp = -(J^T r + alpha (p - p0)), with the active rows of the
  inequalities (violated, or inside their aim) as linearised equality constraints G dp = -g of the
  step (an active-set Gauss-Newton step, solved through its KKT system). Tikhonov regularisation towards the
  starting values p0 (the problem has more parameters than targets and is not unique: the
  regularisation picks the smallest change), step length limited to ``max_step`` in ln theta. The
  weight alpha is chosen per step by the discrepancy principle (Morozov 1966): the largest of a
  ladder from ``alpha`` down to ``alpha`` / 1000 whose step (shortened to ``max_step``) brings the
  linearised target errors to half the tolerance, else the one that comes closest
  (:func:`_discrepancy_step`); a fixed weight left the iteration stalled at the point where its
  pull towards the prior balanced the targets' (0.5-1 % on the default mesh). The price: with a
  weak pull the factors move further from their prior where the data ask for it (the stored
  notes give each factor's ratio to its prior).
* Stop: not at the first point that meets the tolerance and the inequalities, which depends on
  the path, but once a step from such a point is shorter than ``polish_step`` in ln theta (a
  stationary point of the regularised, constrained step: the smallest change that meets the
  targets); the last point that met them is the result if the iterations run out first.
* Stages: the iteration runs on a coarse mesh first (cheap eigen-solves). The default mesh is then
  reached by space mapping with an output correction (Bandler et al. 2004): the default mesh is
  solved once at the coarse result, the differences between what the two meshes measure there
  (ln f of each target, the section amplitudes, ln f of the lowest floor-plate mode;
  :class:`MeshOffsets`) are added to what the coarse mesh measures, and the corrected coarse mesh
  iterates again; one default-mesh eigen-solve per round, until the default mesh itself meets the
  tolerance and the inequalities. The meshes differ by their discretisation, which changes slowly
  with the factors, so each round removes most of the remaining error. The floor offset is that
  of each mesh's lowest floor-plate mode, applied to every floor-plate mode of the coarse mesh (an
  approximation where the two lowest are not the same mode; the default mesh's own evaluation
  decides convergence). If a few rounds do not get there, or a corrected run does not move (the
  default mesh fails a check the coarse one cannot see), Gauss-Newton continues on the default mesh.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Mapping, NamedTuple, Sequence

import numpy as np

from flexcar.errors import FlexcarInputError
from flexcar.fem.section_checks import FLOOR_LOCAL_THRESHOLD, SECTION_POINTS, SectionSampler

#: the Table 1 modes whose section at mid-length must move as a whole (criteria.section_amplitude_tolerance)
SECTION_MODE_LABELS = ("vertical bending", "lateral bending")

# Working set of the two inequalities (active-set method, Nocedal & Wright 2006, sec. 16.5): a row
# joins the step's equality constraints beyond its release threshold and is held at its aim, which
# lies strictly inside the activation zone, so that a row sitting at its aim stays in the working
# set instead of dropping out and being pushed back across the bound by the next free step.
FLOOR_AIM, FLOOR_RELEASE = 1.01, 1.02  # held at 1.01 f_min while below 1.02 f_min
SECTION_AIM, SECTION_RELEASE = 0.95, 0.90  # held at |s - 1| = 0.95 tol while beyond 0.90 tol
#: the stiffness factors' upper bound of kind "membrane": a factor scales the smeared moduli of a
#: layer whose density is the aluminium share of its depth, so 1 is the modulus of solid aluminium
#: through the depth, which no wall's membrane exceeds (factor_upper_bounds gives the "plate" bound)
FACTOR_UPPER_BOUND = 1.0
#: the kinds of upper bound a stiffness factor can have (calibration_bound.<part>.<component>)
BOUND_KINDS = ("membrane", "plate")
#: a converged iteration stops once its next step is shorter than this in ln theta (1 %)
POLISH_STEP = 0.01
#: a start may exceed its bound by this share: a stored factor at its bound is rounded to 6 digits
START_BOUND_TOLERANCE = 1e-6

__all__ = [
    "CALIBRATION_PARAMETERS",
    "CalibrationResult",
    "MeshOffsets",
    "outside_section_band",
    "calibrate_carbody",
    "table1_targets",
    "identify_table1_modes",
    "frequency_sensitivities",
    "store_calibration",
    "factor_upper_bounds",
]

#: stiffness factors the calibration adjusts (ln theta); the others stay at their set values
CALIBRATION_PARAMETERS = (
    "floor.longitudinal",
    "floor.circumferential",
    "floor.shear",
    "side.longitudinal",
    "side.circumferential",
    "side.shear",
    "roof.longitudinal",
    "roof.circumferential",
    "roof.shear",
    "end.circumferential",
    "end.shear",
)


EXPLANATION = (
    "Walls are one solid layer per double-skin extrusion, integrated through the depth as a sandwich "
    "(flexcar.fem.sandwich); their smeared orthotropic moduli (longitudinal skins/profiles, circumferential ring "
    "frames, in-plane shear) are not known from the drawing-free geometry, so they are updated so that the lowest "
    "mode of each Table 1 family matches the paper (residuals above), no floor-plate mode lies below "
    "criteria.floor_local_min_frequency and the first vertical and lateral bending move the floor centreline, side sills "
    "and roof crown at mid-length within 1 +- criteria.section_amplitude_tolerance of their mean (inequalities; "
    "calibration.floor_local_lowest_frequency and calibration.section_amplitudes_* say whether they hold). "
    "No factor exceeds its upper bound (calibration_bound.*): 1, the modulus of solid aluminium through the wall's depth, "
    "and for a component that stands for the extrusion alone ('plate') 1 / bending_gain, the bending stiffness of a solid "
    "plate of the wall's depth (the sandwich integration makes a layer at 1 about 2.1 times as stiff in bending). "
    "The mass comes first: the item masses and fitting shares are fitted to Table 2's inertias at 32 t, each inside "
    "its range calibration_range.* (calibration.rigid_body_inertia_errors says how close that comes and which masses "
    "sit at a range end); the stiffness is then updated with that mass. "
    "Regularised towards the start values calibration_start.* (Tikhonov, ln theta): the problem has more parameters "
    "than targets and this picks the smallest change (the iteration goes on from the first point that meets the "
    "targets until its step is below 1 %), and a re-run from the same start reproduces the result. "
    "Reading of the result: each factor's note gives its ratio to the prior; a factor far above its prior, or at its "
    "upper bound, marks stiffness that the smeared wall lacks and a target or an inequality (floor, section) asks for "
    "(a factor scales the membrane and the bending stiffness of its component together): the one-layer wall model "
    "then lacks a load path of the real structure, and the factor stands in for it."
)


def table1_targets(params: Mapping) -> tuple[list[str], np.ndarray]:
    """Paper Table 1 labels and frequencies (Hz) from the parameter set."""
    labels = list(params["paper.mode_labels"])
    freqs = np.asarray(params["paper.mode_frequencies"], dtype=float)
    if len(labels) != freqs.size:
        raise FlexcarInputError("paper.mode_labels", labels, f"{freqs.size} labels, one per frequency")
    return labels, freqs


def bound_kind(params, key: str) -> str:
    """The kind of upper bound ``calibration_bound.<key>`` states for a stiffness factor, "membrane" when absent."""
    name = f"calibration_bound.{key}"
    return params[name] if params is not None and name in set(params) else "membrane"


def refuse_starts_above_bounds(starts: Mapping[str, float], upper_bounds: Mapping[str, float], params, name_of) -> None:
    """An input error for the first start (sorted by key) above its upper bound by more than
    ``START_BOUND_TOLERANCE``; ``name_of(key)`` names the parameter the start came from."""
    above = sorted(k for k, v in starts.items() if v > upper_bounds[k] * (1 + START_BOUND_TOLERANCE))
    if above:
        k = above[0]
        raise FlexcarInputError(name_of(k), starts[k], f"a start at most its upper bound {upper_bounds[k]:.6g} "
                                f"(calibration_bound.{k}: {bound_kind(params, k)})")


def factor_upper_bounds(params, keys: Sequence[str]) -> dict[str, float]:
    """Upper bound of each stiffness factor ``<part>.<component>`` of ``keys``, by the kind that
    ``calibration_bound.<part>.<component>`` states (``BOUND_KINDS``; "membrane" when absent):
    "membrane" 1 (``FACTOR_UPPER_BOUND``, solid aluminium through the depth); "plate"
    1 / bending_gain of the part's sandwich section (:func:`flexcar.fem.sandwich.bending_gain`): the
    bending stiffness of a solid plate of the wall's depth, E d^3 / 12, which a double-skin wall of
    that depth cannot exceed (its skins are at most the whole depth)."""
    from flexcar.fem.assembly import wall_section
    from flexcar.fem.sandwich import bending_gain

    out = {}
    for key in keys:
        kind = bound_kind(params, key)
        if kind not in BOUND_KINDS:
            raise FlexcarInputError(f"calibration_bound.{key}", kind, " or ".join(f"'{k}'" for k in BOUND_KINDS))
        out[key] = FACTOR_UPPER_BOUND
        if kind == "plate":
            out[key] = FACTOR_UPPER_BOUND / bending_gain(wall_section(params, key.split(".")[0]))
    return out


def identify_table1_modes(labels: Sequence[str], target_labels: Sequence[str]) -> list[int | None]:
    """Index of the lowest mode carrying each target label (None where none does)."""
    out = []
    for t in target_labels:
        idx = [i for i, lab in enumerate(labels) if lab == t]
        out.append(idx[0] if idx else None)
    return out


def _stiffness_derivative_terms(system, keys: Sequence[str], factors: Mapping[str, float]) -> list[list[tuple[float, object]]]:
    """dK / d ln theta_j for each key as a list of (coefficient, part stiffness matrix): theta_j K_j,
    plus half the derived Poisson term theta_p K_p of the part where the key is a parent of it
    (theta_p is the geometric mean of its two parents, d ln theta_p / d ln theta_j = 1/2)."""
    from flexcar.fem.assembly import DERIVED_COMPONENTS, derived_factors

    full = derived_factors(factors)
    out = []
    for key in keys:
        part, comp = key.rsplit(".", 1)
        terms = [(full[key], system.part_stiffness[key])]
        for dcomp, parents in DERIVED_COMPONENTS.items():
            dkey = f"{part}.{dcomp}"
            if comp in parents and dkey in system.part_stiffness:
                terms.append((0.5 * full[dkey], system.part_stiffness[dkey]))
        out.append(terms)
    return out


def _apply(terms, vectors: np.ndarray) -> np.ndarray:
    return sum(c * (k @ vectors) for c, k in terms)


def frequency_sensitivities(system, shapes: np.ndarray, frequencies_hz: np.ndarray, keys: Sequence[str], factors: Mapping[str, float]) -> np.ndarray:
    """(n_modes, n_keys) d ln f / d ln theta (analytic, module docstring)."""
    lam = (2 * np.pi * np.asarray(frequencies_hz)) ** 2
    jac = np.zeros((shapes.shape[1], len(keys)))
    for j, terms in enumerate(_stiffness_derivative_terms(system, keys, factors)):
        jac[:, j] = np.einsum("ij,ij->j", shapes, _apply(terms, shapes)) / (2 * lam)
    return jac


def mode_shape_sensitivities(system, shapes: np.ndarray, frequencies_hz: np.ndarray, mode: int, keys: Sequence[str],
                             factors: Mapping[str, float], selector: np.ndarray) -> np.ndarray:
    """(n_rows, n_keys) d (selector phi_mode) / d ln theta: the derivative of a mass-normalised mode
    shape, read at a few DOFs, by the modal method of Fox & Kapoor (AIAA J. 6, 1968; with a
    stiffness-only parameter the mass-normalisation term vanishes):
    d phi_i = sum_{j != i} phi_j (phi_j^T dK phi_i) / (lambda_i - lambda_j) over the computed modes.
    The expansion is truncated to those modes, which makes it an approximation that is best for the
    nearby modes a shape mixes with; in a Gauss-Newton iteration it is only the Jacobian, the residual
    itself is evaluated on the exact modes. Rigid-body modes add nothing (dK of a strain component
    vanishes on rigid motion); pairs closer than 1e-9 in lambda (symmetric partners of another
    symmetry class, where phi_j^T dK phi_i is zero too) are left out."""
    lam = (2 * np.pi * np.asarray(frequencies_hz)) ** 2
    gap = lam[mode] - lam
    use = np.abs(gap) > 1e-9 * lam[mode]
    read = selector @ shapes[:, use]  # (n_rows, n_used)
    jac = np.zeros((selector.shape[0], len(keys)))
    for j, terms in enumerate(_stiffness_derivative_terms(system, keys, factors)):
        coupling = shapes[:, use].T @ _apply(terms, shapes[:, mode])
        jac[:, j] = read @ (coupling / gap[use])
    return jac


def section_amplitude_sensitivities(system, shapes: np.ndarray, frequencies_hz: np.ndarray, mode: int, keys: Sequence[str],
                                    factors: Mapping[str, float], selector) -> np.ndarray:
    """(n_points, n_keys) d s_p / d ln theta of the section amplitudes s_p = v_p / mean(v), v = selector
    phi_mode: d s_p = (d v_p - s_p d mean(v)) / mean(v), with d v from :func:`mode_shape_sensitivities`."""
    values = selector @ shapes[:, mode]
    mean = values.mean()
    dv = mode_shape_sensitivities(system, shapes, frequencies_hz, mode, keys, factors, selector)
    return (dv - (values / mean)[:, None] * dv.mean(axis=0)[None, :]) / mean


def outside_section_band(amplitude: float, tolerance: float) -> bool:
    """True when a section amplitude (a point's displacement over the mean of the section points)
    lies outside 1 +- ``tolerance``: the section criterion (criteria.section_amplitude_tolerance)."""
    return abs(amplitude - 1.0) > tolerance


@dataclass
class CalibrationResult:
    """Calibrated factors with the Table 1 comparison and the iteration history."""

    factors: dict[str, float]
    start_factors: dict[str, float]
    target_labels: list[str]
    target_hz: np.ndarray
    model_hz: np.ndarray
    model_index: list
    residual_percent: np.ndarray
    order_ok: bool
    labels: list[str]
    frequencies_hz: np.ndarray
    history: list = field(default_factory=list)
    converged: bool = False
    n_dofs: int = 0
    element_size: float = 0.0
    elapsed_s: float = 0.0
    mass: dict | None = None  # inertia calibration (flexcar.fem.rigid_body.calibrate_item_masses), None without items
    floor_local_min_hz: float | None = None  # the structural criterion (criteria.floor_local_min_frequency), None without it
    lowest_floor_local_hz: float | None = None  # lowest computed floor-plate mode of the final model, None if none computed
    section_tolerance: float | None = None  # the section criterion (criteria.section_amplitude_tolerance), None without it
    section_amplitudes: dict = field(default_factory=dict)  # {label: {floor_centre, side_sill, roof_crown}} of the final model
    upper_bounds: dict = field(default_factory=dict)  # each calibrated factor's upper bound (factor_upper_bounds)

    @property
    def stationary(self) -> bool:
        """True when the last Gauss-Newton step computed (on any mesh) was shorter than the polish
        step, so the factors are the regularised solution and not only a point that meets the criteria."""
        steps = [h for h in self.history if "step_length" in h]
        return bool(steps) and bool(steps[-1].get("stationary"))

    @property
    def factors_at_bound(self) -> dict[str, float]:
        """The calibrated factors that end at their upper bound, with the bound."""
        return {k: b for k, b in self.upper_bounds.items() if self.factors.get(k, 0.0) >= b * (1 - 1e-9)}

    @property
    def section_criterion_met(self) -> bool | None:
        """True when every section point of the labelled section modes lies within 1 +- tolerance of
        the mean; None without a criterion."""
        if self.section_tolerance is None:
            return None
        if set(self.section_amplitudes) != set(SECTION_MODE_LABELS):
            return False
        return not any(outside_section_band(a, self.section_tolerance) for v in self.section_amplitudes.values() for a in v.values())

    @property
    def floor_criterion_met(self) -> bool | None:
        """True when no floor-plate mode lies below the bound: the lowest computed one is above it, or
        none was found and every computed mode reaches the bound (the eigen-solve saw far enough);
        None without a criterion."""
        if self.floor_local_min_hz is None:
            return None
        if self.lowest_floor_local_hz is not None:
            return bool(self.lowest_floor_local_hz >= self.floor_local_min_hz)
        return bool(self.frequencies_hz.size and self.frequencies_hz.max() >= self.floor_local_min_hz)


def _solve(system, factors, n_modes):
    from flexcar.fem.classify import classify_modes
    from flexcar.fem.modes import free_free_modes

    K = system.stiffness_for(factors)
    f, phi = free_free_modes(K, system.M, n_modes)
    labels = classify_modes(system.node_coordinates, phi, system.lumped_mass)
    return f, phi, labels


class MeshOffsets(NamedTuple):
    """What the default mesh measures minus what the coarse mesh measures, at the same factors: the
    zero-order output correction of space mapping (Bandler et al. 2004, "output space mapping"), so
    that Gauss-Newton steps on the cheap coarse mesh aim at the default mesh's values.

    ``frequency``: per Table 1 target, ln(f_default / f_coarse) (0 where either mesh misses the
    label); ``section``: per section-mode label, s_default - s_coarse at each section point;
    ``floor``: ln of the lowest floor-plate mode, default over coarse (0 where either has none)."""

    frequency: np.ndarray
    section: dict
    floor: float

    @staticmethod
    def between(fine, coarse) -> "MeshOffsets":
        """Offsets from two :class:`_Measurement` s at the same factors."""
        frequency = np.nan_to_num(fine.res - coarse.res, nan=0.0)
        section = {label: np.asarray(fine.sections[label]) - np.asarray(coarse.sections[label])
                   for label in fine.sections if label in coarse.sections}
        floor = 0.0
        if fine.lowest_floor_hz is not None and coarse.lowest_floor_hz is not None:
            floor = float(np.log(fine.lowest_floor_hz / coarse.lowest_floor_hz))
        return MeshOffsets(frequency, section, floor)


class _Measurement(NamedTuple):
    """What one evaluation measured, uncorrected: ln(f / f_target) per target, the section amplitudes
    per section-mode label, the lowest floor-plate mode (None if none was computed)."""

    res: np.ndarray
    sections: dict
    lowest_floor_hz: float | None


class _SectionMode(NamedTuple):
    """A section mode of one iteration: its index, label, amplitudes (SECTION_POINTS order) and
    the selector of its section values (flexcar.fem.section_checks.section_selector)."""

    mode: int
    label: str
    amplitudes: np.ndarray
    selector: object


def _working_set_step(lhs, rhs, g_rows, g_values, sense):
    """The Gauss-Newton step lhs dp = rhs with the inequality rows of the hold zone as equality
    constraints g_rows dp = -g_values, and the rows it keeps.

    The constrained step solves the KKT system [lhs G^T; G 0] [dp; lam] = [rhs; -g] (Nocedal &
    Wright 2006, sec. 16.1; least squares in case held rows are dependent). A held row on its
    feasible side of the aim or at it (sense * g <= 0; ``sense`` +1 where g <= 0 is feasible, -1
    where g >= 0 is; a factor projected onto its bound sits at g = 0) is released when its
    multiplier sense * lam is negative: the targets would move it inwards, and holding it would
    push it out to the aim or keep it there. One release at a time, the most negative
    first, then the step is solved again (the working-set update of an active-set method,
    sec. 16.5). A row beyond its aim is always held.
    """
    n = lhs.shape[0]
    keep = list(range(len(g_values)))
    while keep:
        g_mat = g_rows[keep]
        kkt = np.block([[lhs, g_mat.T], [g_mat, np.zeros((len(keep), len(keep)))]])
        solution = np.linalg.lstsq(kkt, np.concatenate([rhs, -g_values[keep]]), rcond=None)[0]
        multipliers = sense[keep] * solution[n:]
        inside = sense[keep] * g_values[keep] <= 0.0
        releasable = [(m, k) for m, k, free in zip(multipliers, keep, inside) if free and m < 0.0]
        if not releasable:
            return solution[:n], keep
        keep.remove(min(releasable)[1])
    return np.linalg.solve(lhs, rhs), []


#: the Tikhonov weights a step tries, largest first (each a factor sqrt(10) below the previous), and
#: what the step's linear prediction of the largest target error must reach, as a share of the tolerance
ALPHA_STEPS = 7
DISCREPANCY_AIM = 0.5


def _discrepancy_step(jm, rv, n_targets, offset_from_prior, alpha, tol, g_rows, g_values, sense, max_step=np.inf):
    """The regularised step with its Tikhonov weight chosen by the discrepancy principle (Morozov
    1966): the largest of ``alpha``, ``alpha`` / sqrt(10), ... (``ALPHA_STEPS`` values, down to
    ``alpha`` / 1000) whose step, shortened to ``max_step`` in ln theta as the iteration takes it,
    brings the linearised target residuals (the first ``n_targets`` rows, ln f / f_target) within
    ``DISCREPANCY_AIM`` * ``tol``; if none does, the weight whose shortened step predicts the
    smallest target error. The weight pulls the factors towards their prior (the smallest change);
    held fixed, its pull is a residual of its own that the iteration cannot remove: alpha |p - p0|
    against J^T r, which for factors far from the prior (|ln theta - ln theta_0| ~ 3.5) and J ~ 0.3
    at r = 0.5 % is a quarter of the data's pull at 1e-4. Chosen per step, the pull is as strong as
    the tolerance allows and no stronger. Without targets the weight is ``alpha``. Returns the
    (shortened) step, the inequality rows held and the weight used."""
    n = jm.shape[1]
    jtj, jtr = jm.T @ jm, jm.T @ rv
    aim = DISCREPANCY_AIM * tol
    best = None
    for k in range(ALPHA_STEPS if n_targets else 1):
        weight = alpha * 10.0 ** (-0.5 * k)
        dp, held = _working_set_step(jtj + weight * np.eye(n), -(jtr + weight * offset_from_prior), g_rows, g_values, sense)
        length = np.abs(dp).max() if dp.size else 0.0
        if length > max_step:
            dp = dp * (max_step / length)
        predicted = float(np.max(np.abs(rv[:n_targets] + jm[:n_targets] @ dp))) if n_targets else 0.0
        if best is None or predicted < best[0]:
            best = (predicted, dp, held, float(weight))
        if predicted <= aim:
            return dp, held, float(weight)
    return best[1], best[2], best[3]


def _gauss_newton(system, factors, keys, p0, targets, target_labels, *, n_modes, max_iter, tol, alpha, max_step,
                  spectator_weight, history, stage, progress, floor_local=None, floor_local_min_hz=None,
                  section=None, section_tolerance=None, offsets: MeshOffsets | None = None, measured: list | None = None,
                  t0: float | None = None, first_iteration: int = 0, upper_bounds: Mapping[str, float] | None = None,
                  polish_step: float | None = None):
    """Gauss-Newton iterations from ``factors`` (module docstring); returns the last evaluation
    ``(factors, f, phi, labels, idx, res, order_ok, section amplitudes)`` and whether it converged.
    ``offsets``: added to what this mesh measures before it is compared with the targets and the
    inequalities (a corrected coarse mesh standing in for the default one); ``res`` and the section
    amplitudes returned are this mesh's own, uncorrected; ``measured`` (a list) receives the
    :class:`_Measurement` of the last evaluation; ``t0``: the clock the history's ``elapsed_s`` counts from;
    ``first_iteration``: the number the history and the progress give the first evaluation;
    ``upper_bounds``: each factor's bound (default ``FACTOR_UPPER_BOUND`` for all); ``polish_step``:
    None stops at the first evaluation that meets the targets and the inequalities, a length in
    ln theta continues from there until the step is shorter (module docstring), returning the last
    evaluation that met them if ``max_iter`` comes first."""
    p = np.array([np.log(factors[k]) for k in keys])
    ln_upper = np.log([FACTOR_UPPER_BOUND if upper_bounds is None else float(upper_bounds[k]) for k in keys])
    p = np.minimum(p, ln_upper)  # a start above its bound is projected onto it (calibrate_carbody refuses such a start)
    last = None
    met = None  # (evaluation, measurement) of the last evaluation that met the targets and the inequalities
    t0 = time.perf_counter() if t0 is None else t0
    for it in range(max_iter + 1):
        cur = dict(factors)
        cur.update({k: float(np.exp(v)) for k, v in zip(keys, p)})
        f, phi, labels = _solve(system, cur, n_modes)
        idx = identify_table1_modes(labels, target_labels)
        missing = [t for t, i in zip(target_labels, idx) if i is None]
        found = [i for i in idx if i is not None]
        res_own = np.array([np.log(f[i] / ft) if i is not None else np.nan for i, ft in zip(idx, targets)])
        res = res_own + offsets.frequency if offsets is not None else res_own
        f_cut = 1.01 * targets.max()
        spectators = [j for j in range(len(f)) if j not in found and f[j] < f_cut]
        # floor-plate modes below the structural floor criterion (an inequality): violated below the
        # bound, held as a constraint at 1 % above it (its aim) while they are below the aim
        floor_modes = ([j for j, ratio in enumerate(floor_local(phi)) if ratio > FLOOR_LOCAL_THRESHOLD]
                       if floor_local is not None else [])
        floor_scale = float(np.exp(offsets.floor)) if offsets is not None else 1.0  # the default mesh's floor modes
        f_floor = {j: floor_scale * f[j] for j in floor_modes}
        low_floor = [j for j in floor_modes if f_floor[j] < floor_local_min_hz]
        floor_active = [j for j in floor_modes if f_floor[j] < FLOOR_RELEASE * floor_local_min_hz]
        # section modes: the section points outside 1 +- tolerance of their mean (an inequality too)
        section_modes, own_sections = [], {}
        if section is not None:
            for label in SECTION_MODE_LABELS:
                i = idx[target_labels.index(label)] if label in target_labels else None
                if i is not None:
                    amplitudes, selector = section(phi[:, i])
                    own_sections[label] = np.asarray(amplitudes, dtype=float)
                    if offsets is not None and label in offsets.section:
                        amplitudes = own_sections[label] + offsets.section[label]
                    section_modes.append(_SectionMode(i, label, amplitudes, selector))
        section_violations = [(m.label, point) for m in section_modes
                              for point, a in enumerate(m.amplitudes) if outside_section_band(a, section_tolerance)]
        err = np.abs(np.expm1(res)) * 100
        order_ok = not missing and idx == sorted(idx) and idx == list(range(len(targets)))
        entry = {"stage": stage, "iteration": first_iteration + it, "errors_percent": np.round(err, 3).tolist(), "labels_found": idx,
                 "spectators_below_cut": len(spectators), "order_ok": bool(order_ok),
                 "floor_local_modes_below_min_hz": [round(float(f_floor[j]), 3) for j in low_floor],
                 "section_amplitudes": {m.label: dict(zip(SECTION_POINTS, np.round(m.amplitudes, 3).tolist()))
                                        for m in section_modes},
                 "corrected_to_default_mesh": offsets is not None,
                 "elapsed_s": round(time.perf_counter() - t0, 1)}
        history.append(entry)
        if progress:
            sections = "; ".join(f"{m.label} {np.round(m.amplitudes, 2).tolist()}" for m in section_modes)
            print(f"  [{stage}] it {first_iteration + it}"
                  + (" (the default mesh predicted; order and spectators of this mesh)" if offsets is not None else "")
                  + f": errors % {np.round(err, 2).tolist()}, order ok {order_ok}, "
                  f"spectators {len(spectators)}, floor-local below {floor_local_min_hz} Hz {len(low_floor)}, missing {missing}"
                  + (f", section (floor centre, side sill, roof crown) {sections}" if section_modes else ""),
                  file=sys.stderr, flush=True)
        last = (cur, f, phi, labels, idx, res_own, order_ok, own_sections)
        measurement = _Measurement(res_own, own_sections, min((f[j] for j in floor_modes), default=None))
        if measured is not None:
            measured[:] = [measurement]
        meets = not missing and np.nanmax(err) < tol * 100 and order_ok and not low_floor and not section_violations
        entry["meets_criteria"] = bool(meets)
        if meets:
            met = (last, measurement)
            if polish_step is None:
                return last, True
        if it == max_iter:
            break
        jac_all = frequency_sensitivities(system, phi, f, keys, cur)
        rows, r = [], []
        for i, ri in zip(idx, res):
            if i is not None:
                rows.append(jac_all[i])
                r.append(ri)
        for j in spectators:
            rows.append(spectator_weight * jac_all[j])
            r.append(spectator_weight * np.log(f[j] / f_cut))
        # the inequalities' rows in the hold zone are equality constraints of the step (G dp = -g),
        # not residuals traded off against the targets (a least-squares compromise would land on the
        # wrong side); sense +1 where g <= 0 is the feasible side, -1 where g >= 0 is
        con_rows, con, sense, names = [], [], [], []
        for j in floor_active:  # aimed above the bound, so that round-off and the next modes keep it above
            con_rows.append(jac_all[j])
            con.append(np.log(f_floor[j] / (FLOOR_AIM * floor_local_min_hz)))
            sense.append(-1.0)
            names.append(f"floor mode {f_floor[j]:.2f} Hz")
        for section_mode in section_modes:
            amplitudes = section_mode.amplitudes
            active = [point for point, a in enumerate(amplitudes) if outside_section_band(a, SECTION_RELEASE * section_tolerance)]
            if len(active) == len(amplitudes):
                # the amplitudes sum to their count (each is its value over the mean), so their
                # derivative rows sum to zero: all held at once they are dependent and their aims
                # inconsistent; the point nearest its aim is left free
                active.remove(min(active, key=lambda point: abs(abs(amplitudes[point] - 1.0) - SECTION_AIM * section_tolerance)))
            if not active:
                continue
            ds = section_amplitude_sensitivities(system, phi, f, section_mode.mode, keys, cur, section_mode.selector)
            for point in active:  # aimed inside the band
                a = amplitudes[point]
                side = np.sign(a - 1.0)
                con_rows.append(ds[point])
                con.append(a - (1.0 + side * SECTION_AIM * section_tolerance))
                sense.append(side)
                names.append(f"{section_mode.label}: {SECTION_POINTS[point]}")
        for k, key in enumerate(keys):  # the bound is an inequality too: held within one step of it
            if p[k] + max_step >= ln_upper[k]:
                con_rows.append(np.eye(len(keys))[k])
                con.append(p[k] - ln_upper[k])
                sense.append(1.0)
                names.append(f"{key} at its bound {np.exp(ln_upper[k]):.4g}")
        if missing:
            # a target family is not among the computed modes: the section is too soft or the
            # family lies above the computed band; lift everything softly towards the targets
            rows.append(np.ones(len(keys)) / np.sqrt(len(keys)))
            r.append(-0.3)
        jm, rv = np.array(rows), np.array(r)
        dp, held, alpha_used = _discrepancy_step(jm, rv, len(found), p - p0, alpha, tol, np.array(con_rows), np.array(con),
                                                 np.array(sense), max_step=max_step)
        entry["held_constraints"] = [names[k] for k in held]
        entry["regularisation"] = alpha_used
        # the step taken: dp (already shortened to max_step by _discrepancy_step) projected onto the
        # bounds; a factor released from its bound together with another may cross it (the working
        # set drops rows one at a time and adds none back), and the projection then cuts its step
        taken = np.minimum(p + dp, ln_upper) - p
        entry["step_length"] = float(np.abs(taken).max()) if taken.size else 0.0
        entry["projected"] = bool(np.any(taken < dp - 1e-15))
        if held:  # how far the step taken falls short of its held rows' linearisation
            entry["held_constraint_residual"] = float(np.max(np.abs(np.array(con_rows)[held] @ taken + np.array(con)[held])))
        if meets and entry["step_length"] <= polish_step:
            entry["stationary"] = True
            return last, True  # stationary: the smallest change that meets the targets
        p = p + taken
    if met is not None:  # the iterations ran out while polishing: the last point that met the criteria
        if measured is not None:
            measured[:] = [met[1]]
        return met[0], True
    return last, False


def _corrected_coarse_search(iterate, fine, coarse, measured_coarse: list, *, budget: int, max_corrections: int,
                             max_iter_coarse: int, measured_fine: list | None = None):
    """The default (fine) mesh reached through corrected coarse runs (output space mapping with a
    zero-order correction, Bandler et al. 2004): evaluate the fine mesh at the current factors; if
    it has not converged, take the offsets :class:`MeshOffsets` between it and the coarse mesh's last
    evaluation (at the same factors), iterate the coarse mesh with them, and evaluate the fine mesh
    again at the result. Each round costs one fine eigen-solve; converged when the fine mesh meets
    the targets and the inequalities. Gauss-Newton on the fine mesh takes the rest of ``budget``
    (the fine eigen-solves after the first; its first evaluation repeats the last round's) after
    ``max_corrections`` rounds without convergence, or as soon as a corrected run does not move the
    factors: then the fine mesh fails a check the corrected coarse one cannot see (a mode order, a
    missing label or a floor-plate mode that only the fine mesh has).

    ``iterate(stage, name, max_iter, offsets=None, measured=None, first_iteration=0)`` runs
    :func:`_gauss_newton` on ``stage`` (``fine`` or ``coarse``) from the current factors and moves
    them to its result; ``measured_coarse`` holds the coarse mesh's :class:`_Measurement` at the
    current factors, ``measured_fine`` (a list, if given) receives the fine mesh's of the last fine
    evaluation. Returns the last fine evaluation and whether it converged."""
    measured_fine = [] if measured_fine is None else measured_fine
    rounds = 0
    while True:
        last, converged = iterate(fine, "default", 0, measured=measured_fine, first_iteration=rounds)
        if converged or rounds == max_corrections or budget <= 0:
            break
        corrected, _ = iterate(coarse, f"coarse, corrected {rounds + 1}", max_iter_coarse,
                               offsets=MeshOffsets.between(measured_fine[0], measured_coarse[0]), measured=measured_coarse)
        if all(np.isclose(corrected[0][k], last[0][k], rtol=1e-12, atol=0.0) for k in last[0]):
            break  # nothing for the fine mesh to solve again at
        budget -= 1
        rounds += 1
    if not converged and budget > 1:
        last, converged = iterate(fine, "default", budget - 1, measured=measured_fine, first_iteration=rounds)
    return last, converged


def calibrate_carbody(
    params=None,
    *,
    parameters: Sequence[str] = CALIBRATION_PARAMETERS,
    coarse_element_size: float | None = 0.8,
    element_size: float | None = None,
    n_modes: int = 24,
    tol: float = 0.005,
    alpha: float = 1e-4,
    max_step: float = 0.5,
    spectator_weight: float = 1.0,
    max_iter_coarse: int = 15,
    max_iter_fine: int = 12,
    max_corrections: int = 4,
    mass_alpha: float = 1e-3,
    polish_step: float | None = POLISH_STEP,
    progress: bool = True,
) -> CalibrationResult:
    """Calibrate the stiffness factors so that the five Table 1 modes match (see module docstring).

    ``tol`` is the goal on the largest relative frequency error (3 % is the acceptance bound; the
    iteration aims lower so the stored model has margin). With a coarse stage, the default mesh is
    reached by up to ``max_corrections`` corrected coarse runs (:class:`MeshOffsets`, up to
    ``max_iter_coarse`` Gauss-Newton steps each), each followed by one eigen-solve on the default
    mesh; if that has not converged, Gauss-Newton continues on the default mesh itself
    (:func:`_corrected_coarse_search`). ``max_iter_fine`` bounds the default mesh's eigen-solves
    after its first (rounds and its own iterations together). ``polish_step``: a converged coarse or
    default-mesh iteration continues until its step is shorter (:func:`_gauss_newton`; None stops at
    the first point that meets the criteria). Returns a :class:`CalibrationResult`; :func:`store_calibration` writes it into a
    parameter file.
    """
    from flexcar.fem.assembly import assemble_system
    from flexcar.fem.mesh import build_carbody_mesh
    from flexcar.fem.nonstructural_mass import mass_items
    from flexcar.fem.rigid_body import calibrate_item_masses
    from flexcar.params import load_parameter_set

    t0 = time.perf_counter()
    ps = load_parameter_set("carbody") if params is None else (load_parameter_set(params) if isinstance(params, str) else params)
    target_labels, targets = table1_targets(ps)
    keys = list(parameters)
    history: list = []
    mass_prior = _mass_prior_view(ps) if mass_items(ps) else None  # before any stage moves the masses
    # the criteria read (and range-checked) before any mesh or assembly is built
    floor_min = floor_local_min_frequency(ps)
    section_tol = section_amplitude_tolerance(ps)
    upper_bounds = factor_upper_bounds(ps, keys)
    present = set(ps)
    # a start above its bound is refused before any mesh is built (the stiffness.* fallback is
    # checked once the system holds the set's factors)
    refuse_starts_above_bounds({k: float(ps[f"calibration_start.{k}"]) for k in keys if f"calibration_start.{k}" in present},
                               upper_bounds, ps, lambda k: f"calibration_start.{k}")
    state = {"ps": ps, "factors": None, "start": None, "p0": None}

    def build(stage, h):
        """Mesh and system of a stage (masses calibrated to Table 2 on that mesh) and its section sampler."""
        mesh = build_carbody_mesh(state["ps"], mesh__element_size=h)
        system = assemble_system(mesh, state["ps"], progress=progress)
        mass_result = None
        if mass_items(state["ps"]):
            # the mass first: the inertias do not depend on the stiffness, the frequencies do
            mass_result = calibrate_item_masses(system, mass_prior, inertia_targets(), alpha=mass_alpha)
            state["ps"] = state["ps"].with_overrides(_mass_overrides(mass_result), source="flexcar calibrate: inertia calibration")
            system = assemble_system(mesh, state["ps"], progress=progress)
            if progress:
                print("calibration stage '%s': inertias %s %% off Table 2 after the mass calibration" % (
                    stage, ", ".join(f"{k} {v:+.2f}" for k, v in mass_result["residual_percent"].items())),
                    file=sys.stderr, flush=True)
        if state["factors"] is None:
            factors = {k: v for k, v in system.factors.items() if not k.endswith(".poisson")}
            unknown = [k for k in keys if k not in factors]
            if unknown:
                raise FlexcarInputError("calibration parameters", unknown, f"keys among {sorted(factors)}")
            # the documented start values (prior) make a re-run reproduce the stored result
            present = set(state["ps"])  # (ParameterSet raises on unknown keys, so test membership on its key set)
            for k in keys:
                if f"calibration_start.{k}" in present:
                    factors[k] = float(state["ps"][f"calibration_start.{k}"])
            # the start actually used: calibration_start.*, else the set's stiffness.*
            refuse_starts_above_bounds({k: factors[k] for k in keys}, upper_bounds, state["ps"],
                                       lambda k: f"calibration_start.{k}" if f"calibration_start.{k}" in present else f"stiffness.{k}")
            state["factors"], state["start"] = factors, dict(factors)
            state["p0"] = np.array([np.log(factors[k]) for k in keys])
        if progress:
            print(f"calibration stage '{stage}': element size {h} m, {system.n_dofs} DOF", file=sys.stderr, flush=True)
        # the section points of this stage's mesh, looked up once for all its iterations
        sampler = SectionSampler(mesh, system) if floor_min is not None or section_tol is not None else None
        return system, sampler, mass_result

    def iterate(mesh_stage, stage, iters, offsets=None, measured=None, first_iteration=0):
        system, sampler = mesh_stage
        last, converged = _gauss_newton(
            system, state["factors"], keys, state["p0"], targets, target_labels, n_modes=n_modes, max_iter=iters, tol=tol,
            alpha=alpha, max_step=max_step, spectator_weight=spectator_weight, history=history, stage=stage,
            progress=progress, floor_local=sampler.floor_local_ratios if floor_min is not None else None,
            floor_local_min_hz=floor_min,
            section=(lambda shape: sampler.section_values(shape)[1:]) if section_tol is not None else None,
            section_tolerance=section_tol, offsets=offsets, measured=measured, t0=t0, first_iteration=first_iteration,
            upper_bounds=upper_bounds, polish_step=polish_step)
        state["factors"] = {k: last[0][k] for k in state["factors"]}
        return last, converged

    coarse = None
    if coarse_element_size:
        system_c, sampler_c, _ = build("coarse", coarse_element_size)
        measured_c: list = []
        iterate((system_c, sampler_c), "coarse", max_iter_coarse, measured=measured_c)
        coarse = (system_c, sampler_c, measured_c)
    fine = element_size or ps["mesh.element_size"]
    system, sampler, mass_result = build("default", fine)
    measured_f: list = []  # the last default-mesh evaluation's measurement (its lowest floor-plate mode)
    if coarse is None:
        last, converged = iterate((system, sampler), "default", int(max_iter_fine), measured=measured_f)
    else:
        last, converged = _corrected_coarse_search(iterate, (system, sampler), coarse[:2], coarse[2], budget=int(max_iter_fine),
                                                   max_corrections=max_corrections, max_iter_coarse=max_iter_coarse,
                                                   measured_fine=measured_f)
    cur, f, phi, labels, idx, res, order_ok, sections = last
    lowest = measured_f[0].lowest_floor_hz
    lowest_floor = None if lowest is None else float(lowest)
    result = CalibrationResult(
        factors=dict(state["factors"]), start_factors=dict(state["start"]), target_labels=target_labels, target_hz=targets,
        model_hz=np.array([f[i] if i is not None else np.nan for i in idx]), model_index=idx,
        residual_percent=np.expm1(res) * 100, order_ok=bool(order_ok), labels=labels, frequencies_hz=f,
        history=history, converged=converged, n_dofs=system.n_dofs, element_size=fine, mass=mass_result,
        floor_local_min_hz=floor_min, lowest_floor_local_hz=lowest_floor,
        section_tolerance=section_tol, section_amplitudes={k: dict(zip(SECTION_POINTS, map(float, v))) for k, v in sections.items()},
        upper_bounds=upper_bounds,
    )
    result.elapsed_s = time.perf_counter() - t0
    return result


def floor_local_min_frequency(params) -> float | None:
    """The structural criterion on floor-plate modes (``criteria.floor_local_min_frequency``, Hz),
    None if the set states none."""
    from flexcar.errors import check_range
    from flexcar.fem.mesh import has_parameter

    if not has_parameter(params, "criteria.floor_local_min_frequency"):
        return None

    return check_range("criteria.floor_local_min_frequency", params["criteria.floor_local_min_frequency"], 0, 200,
                       low_inclusive=False, unit="Hz")


def section_amplitude_tolerance(params) -> float | None:
    """The section criterion (``criteria.section_amplitude_tolerance``, a fraction of the mean), None
    if the set states none."""
    from flexcar.errors import check_range
    from flexcar.fem.mesh import has_parameter

    if not has_parameter(params, "criteria.section_amplitude_tolerance"):
        return None
    return check_range("criteria.section_amplitude_tolerance", params["criteria.section_amplitude_tolerance"], 0, 1,
                       low_inclusive=False)


def inertia_targets() -> dict[str, float]:
    """Table 2's roll, pitch and yaw inertias of the car body (kg m^2), stated once in the vehicle set."""
    from flexcar.params import load_parameter_set

    v = load_parameter_set("vehicle")
    return {k: float(v[f"carbody.{k}_inertia"]) for k in ("roll", "pitch", "yaw")}


def _mass_prior_view(ps):
    """The parameter set with the item masses and fitting shares at their documented priors
    (``calibration_start.mass_items.*``, ``calibration_start.fittings_share.*``) if stored, so that a
    re-run starts from the same prior and reproduces the stored result."""
    present = set(ps)
    over = {}
    for key in present:
        if key.startswith("calibration_start.mass_items."):
            over[f"mass.items.{key.rsplit('.', 1)[1]}.mass"] = ps[key]
        elif key.startswith("calibration_start.fittings_share."):
            over[f"mass.nonstructural_share.{key.rsplit('.', 1)[1]}"] = ps[key]
    return ps.with_overrides(over, source="calibration prior") if over else ps


def _mass_overrides(mass_result: dict) -> dict:
    over = {f"mass.items.{n}.mass": float(m) for n, m in mass_result["masses"].items()}
    over.update({f"mass.nonstructural_share.{p}": float(v) for p, v in mass_result["shares"].items()})
    return over


def store_calibration(result: CalibrationResult, params, path) -> "object":
    """Write the calibrated factors, the Table 1 comparison and an explanation into a copy of the
    parameter set saved at ``path`` (atomic write). Returns the new ParameterSet."""
    from flexcar.params import Parameter, load_parameter_set

    ps = load_parameter_set("carbody") if params is None else (load_parameter_set(params) if isinstance(params, str) else params)
    new = {}
    present = set(ps)
    for key, value in result.factors.items():
        if key not in CALIBRATION_PARAMETERS:
            continue
        old = ps.parameter(f"stiffness.{key}")
        start_key = f"calibration_start.{key}"
        if start_key not in present:  # first calibration: keep the documented start value (the prior)
            new[start_key] = Parameter(old.value, old.unit, old.source, "start value and regularisation prior of flexcar calibrate")
        start = result.start_factors[key]
        new[f"stiffness.{key}"] = Parameter(
            round(float(value), 6), "-",
            "flexcar calibrate: regularised Gauss-Newton against paper Table 1 (flexcar.fem.calibrate)",
            f"x {value / start:.3f} from the start value {start:.4g} ({start_key})"
            + (f"; at its upper bound {result.upper_bounds[key]:.4g} (calibration_bound.{key})" if key in result.factors_at_bound else ""))
    model = [None if not np.isfinite(v) else round(float(v), 4) for v in result.model_hz]
    err = [None if not np.isfinite(v) else round(float(v), 3) for v in result.residual_percent]
    new["calibration.model_frequencies"] = Parameter(model, "Hz", "flexcar calibrate on the default mesh",
                                                     "lowest mode of each Table 1 label, same order as paper.mode_frequencies")
    new["calibration.errors"] = Parameter(err, "%", "flexcar calibrate: (model - paper) / paper")
    new["calibration.order_ok"] = Parameter(bool(result.order_ok), "-", "flexcar calibrate",
                                            "true when the five Table 1 modes are the first five elastic modes, in the paper's order")
    n_default = sum(1 for h in result.history if h["stage"] == "default")
    n_coarse = len(result.history) - n_default
    new["calibration.converged"] = Parameter(
        bool(result.converged), "-", "flexcar calibrate",
        f"true when the largest Table 1 error fell below the iteration's aim (calibrate_carbody's tol) with the "
        f"inequalities met on the default mesh, after {n_default} eigen-solves of the default mesh and {n_coarse} of the "
        f"coarse one; the errors above say how close it came otherwise; the last step "
        f"{'was' if result.stationary else 'was not'} below the polish step (stationary: {result.stationary})")
    new["calibration.n_dofs"] = Parameter(int(result.n_dofs), "-", "flexcar calibrate: mesh used for the final iterations")
    new["calibration.element_size"] = Parameter(float(result.element_size), "m", "flexcar calibrate")
    new["calibration.parameters"] = Parameter(list(CALIBRATION_PARAMETERS), "-", "flexcar.fem.calibrate.CALIBRATION_PARAMETERS",
                                              "stiffness factors adjusted (ln theta); transverse and the others stay at their set values")
    new["calibration.explanation"] = Parameter(EXPLANATION, "-", "flexcar.fem.calibrate module docstring")
    if result.floor_local_min_hz is not None:
        new["calibration.floor_local_lowest_frequency"] = Parameter(
            None if result.lowest_floor_local_hz is None else round(result.lowest_floor_local_hz, 3), "Hz",
            "flexcar calibrate on the default mesh: lowest computed mode dominated by the floor plate (flexcar.fem.section_checks)",
            f"bound criteria.floor_local_min_frequency = {result.floor_local_min_hz:g} Hz; met: {result.floor_criterion_met}")
    if result.section_tolerance is not None:
        for label, amplitudes in result.section_amplitudes.items():
            new[f"calibration.section_amplitudes_{label.replace(' ', '_')}"] = Parameter(
                [round(float(amplitudes[k]), 3) for k in SECTION_POINTS], "-",
                "flexcar calibrate on the default mesh: displacement at mid-length in the mode's dominant direction / mean of the "
                "three (flexcar.fem.section_checks)",
                f"{', '.join(SECTION_POINTS)}; bound 1 +- criteria.section_amplitude_tolerance = {result.section_tolerance:g}; "
                f"met by both section modes: {result.section_criterion_met}")
    if result.mass is not None:
        _store_mass_calibration(result.mass, ps, new)
    out = ps.with_parameters(new)
    write_parameter_file(out, path)
    return out


def _store_mass_calibration(mass: dict, ps, new: dict) -> None:
    from flexcar.fem.rigid_body import range_ends_text
    from flexcar.params import Parameter

    present = set(ps)
    source = "flexcar calibrate: item masses and fitting shares fitted to paper Table 2's inertias inside calibration_range.* (flexcar.fem.rigid_body)"

    def keep_prior(key: str, start_key: str) -> float:
        """Store the documented value as the prior on the first calibration; return the prior."""
        if start_key in present:
            return float(ps[start_key])
        old = ps.parameter(key)
        new[start_key] = Parameter(old.value, old.unit, old.source, "prior of the inertia calibration (flexcar calibrate)")
        return float(old.value)

    for name, m in mass["masses"].items():
        start_key = f"calibration_start.mass_items.{name}"
        keep_prior(f"mass.items.{name}.mass", start_key)
        prior = mass["prior"][name]
        new[f"mass.items.{name}.mass"] = Parameter(round(float(m), 1), "kg", source,
                                                   f"x {m / prior:.3f} from the prior {prior:.0f} kg ({start_key})")
    for part, share in mass["shares"].items():
        start_key = f"calibration_start.fittings_share.{part}"
        prior = keep_prior(f"mass.nonstructural_share.{part}", start_key)
        new[f"mass.nonstructural_share.{part}"] = Parameter(round(float(share), 5), "-", source, f"prior {prior:.3g} ({start_key})")
    new["calibration.rigid_body_inertia"] = Parameter([round(mass["inertia"][k], 0) for k in ("roll", "pitch", "yaw")], "kg*m^2",
                                                      "flexcar calibrate: consistent-mass rigid-body inertia about the centre of mass",
                                                      "roll, pitch, yaw; targets paper Table 2 (vehicle set carbody.*_inertia)")
    held = range_ends_text(mass["at_bound"])
    new["calibration.rigid_body_inertia_errors"] = Parameter(
        [round(mass["residual_percent"][k], 3) for k in ("roll", "pitch", "yaw")], "%", "flexcar calibrate: (model - Table 2) / Table 2",
        f"each mass inside calibration_range.*; at a range end: {held}")
    moments = mass["second_moments"]
    new["calibration.second_moments"] = Parameter(
        [round(moments["model"][k], 0) for k in ("x", "y", "z")], "kg*m^2",
        "flexcar calibrate: sum m x^2, sum m y^2, sum m z^2 about the centre of mass, from the inertias (flexcar.fem.rigid_body.second_moments)",
        "Table 2's three inertias imply " + ", ".join(f"{moments['target'][k]:.0f}" for k in ("x", "y", "z")) + " kg m^2")
    new["calibration.center_of_mass"] = Parameter([round(float(c), 4) for c in mass["center_of_mass_m"]], "m",
                                                  "flexcar calibrate: centre of mass of the car body (body frame)")
    new["calibration.fittings_mass"] = Parameter(round(mass["fittings_kg"], 1), "kg",
                                                 "flexcar calibrate: total - structure - items, smeared by mass.nonstructural_share")


def _toml_value(v) -> str:
    import tomli_w

    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return tomli_w.dumps({"x": v}).strip()[len("x = "):]


def write_parameter_file(ps, path) -> None:
    """Save a parameter set with one inline table per parameter (``key = { value = ..., unit = ...,
    source = ... }`` under ``[group]`` headers), the layout of the hand-written sets; atomic write."""
    import tomllib

    import tomli_w

    groups: dict[str, list[str]] = {}
    for key in ps:
        p = ps.parameter(key)
        group, leaf = key.rsplit(".", 1) if "." in key else ("", key)
        entry = {"value": p.value, "unit": p.unit, "source": p.source}
        if p.note:
            entry["note"] = p.note
        items = []
        for k, v in entry.items():
            items.append(f"{k} = {_toml_value(v)}")
        groups.setdefault(group, []).append(f"{leaf} = {{ {', '.join(items)} }}")
    lines = []
    if ps.description:
        lines.append(tomli_w.dumps({"description": ps.description}).strip())
    for group, entries in groups.items():
        lines.append("")
        if group:
            lines.append(f"[{group}]")
        lines.extend(entries)
    text = "\n".join(lines) + "\n"
    tomllib.loads(text)  # never write a file that does not read back
    from flexcar.results import write_text

    write_text(path, text)
