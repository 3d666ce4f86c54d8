"""``flexcar calibrate``: update the carbody FE model's wall stiffness factors against Table 1.

Runs :func:`flexcar.fem.calibrate.calibrate_carbody` (regularised Gauss-Newton, coarse mesh
first, then the default mesh through the coarse one corrected by the default mesh's results) and writes the calibrated factors, the residuals and an
explanation into a copy of the parameter set: ``./<set>_calibrated.toml`` in the current folder
by default, or ``--output``. The parameter sets shipped with flexcar are never changed. Use the
result with ``flexcar modes --params FILE`` and ``flexcar reduce --config FILE`` (then the
reduced carbody as ``flexcar reduce --help`` says).
"""

from __future__ import annotations

from flexcar.cli.modes import ELEMENT_SIZE_RANGE_M


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "calibrate",
        help="calibrate the carbody FE model to the paper's Table 1 modes",
        description="Regularised Gauss-Newton on the wall stiffness factors so that the five Table 1 modes match; "
        "writes the calibrated set to ./<set>_calibrated.toml (current folder) or --output, never into the shipped "
        "sets. Pass it back with `flexcar modes --params FILE` or `flexcar reduce --config FILE`.",
    )
    p.add_argument("--params", default="carbody", help="parameter set name or TOML path (default: carbody)")
    p.add_argument("--output", default=None, help="where to write the calibrated set (default: ./<set>_calibrated.toml in "
                   "the current folder, e.g. carbody_calibrated.toml; a shipped set is never overwritten)")
    p.add_argument("--coarse-size", type=float, default=0.8, help="element size of the first stage in m, "
                   f"{ELEMENT_SIZE_RANGE_M[0]:g} to {ELEMENT_SIZE_RANGE_M[1]:g} (0 = skip; default 0.8)")
    p.add_argument("--element-size", type=float, default=None, help="element size of the final stage in m, "
                   f"{ELEMENT_SIZE_RANGE_M[0]:g} to {ELEMENT_SIZE_RANGE_M[1]:g} (default: mesh.element_size)")
    p.add_argument("--tol", type=float, default=0.005, help="goal on the largest relative error, > 0 to 0.5 (default 0.005)")
    p.add_argument("--max-iterations", type=int, default=12, help="eigen-solves of the final mesh after its first, 1 to 100 "
                   "(default 12): up to 4 rounds of the coarse mesh corrected by the final mesh's results (up to 15 "
                   "Gauss-Newton steps each, continued from the first point that meets the criteria until the step is "
                   "below 1 %%), each ending in one, then Gauss-Newton on the final mesh if those did not "
                   "converge")
    p.add_argument("--dry-run", action="store_true", help="do not write the parameter file")
    p.add_argument("--json", action="store_true", help="machine-readable result on stdout")
    p.set_defaults(func=run, option_names={"parameter key": "--params", "parameter group": "--params"})


def run(args) -> int:
    import sys

    from flexcar.cli._output import print_json, print_table
    from flexcar.errors import check_range
    from flexcar.fem.calibrate import CALIBRATION_PARAMETERS, FACTOR_UPPER_BOUND, calibrate_carbody, store_calibration
    from flexcar.fem.rigid_body import INERTIA_TOLERANCE, range_ends_text
    from flexcar.cli._output import check_output_file, load_set

    check_range("--tol", args.tol, 0, 0.5, low_inclusive=False)
    check_range("--max-iterations", args.max_iterations, 1, 100)
    if args.coarse_size != 0:
        check_range("--coarse-size", args.coarse_size, *ELEMENT_SIZE_RANGE_M, unit="m", hint="0 skips the coarse stage")
    if args.element_size is not None:
        check_range("--element-size", args.element_size, *ELEMENT_SIZE_RANGE_M, unit="m")
    ps = load_set(args.params, "--params")
    output = calibrated_output(args.output, ps)
    if not args.dry_run:
        check_output_file(output, "--output")
    result = calibrate_carbody(ps, coarse_element_size=args.coarse_size or None, element_size=args.element_size,
                               tol=args.tol, max_iter_fine=args.max_iterations, progress=True)  # progress goes to stderr
    written = None
    if not args.dry_run:
        store_calibration(result, ps, output)
        written = str(output)
    rows = [
        {"index": (i + 1) if i is not None else None, "label": lab, "frequency_hz": f, "paper_hz": t, "error_percent": e}
        for lab, i, f, t, e in zip(result.target_labels, result.model_index, result.model_hz, result.target_hz, result.residual_percent)
    ]
    if args.json:
        print_json({"table1": rows, "order_ok": result.order_ok, "converged": result.converged, "factors": result.factors,
                    "upper_bounds": result.upper_bounds, "factors_at_bound": sorted(result.factors_at_bound),
                    "stationary": result.stationary,
                    "floor_criterion": {"min_hz": result.floor_local_min_hz, "lowest_floor_local_hz": result.lowest_floor_local_hz,
                                        "met": result.floor_criterion_met},
                    "section_criterion": {"tolerance": result.section_tolerance, "amplitudes": result.section_amplitudes,
                                          "met": result.section_criterion_met},
                    "rigid_body": _rigid_body_summary(result.mass),
                    "n_dofs": result.n_dofs, "elapsed_s": result.elapsed_s, "written": written,
                    "history": result.history})
    else:
        print_table([[r["index"], r["label"], r["frequency_hz"], r["paper_hz"], r["error_percent"]] for r in rows],
                    header=["mode", "label", "model Hz", "paper Hz", "error %"], title="Table 1 after calibration")
        print(f"order as in the paper: {result.order_ok}; {result.n_dofs} DOF; {result.elapsed_s:.0f} s")
        if result.floor_local_min_hz is not None:
            print(f"lowest floor-plate mode: {result.lowest_floor_local_hz} Hz (bound {result.floor_local_min_hz:g} Hz; met: {result.floor_criterion_met})")
        if result.section_tolerance is not None:
            for label, amplitudes in result.section_amplitudes.items():
                print(f"{label} at mid-length: " + ", ".join(f"{k.replace('_', ' ')} {v:.2f}" for k, v in amplitudes.items())
                      + f" of the mean (bound 1 +- {result.section_tolerance:g})")
        if result.mass is not None:
            m = result.mass
            print("rigid-body inertia (roll, pitch, yaw): " + ", ".join(
                f"{m['inertia'][k] / 1e3:.1f} t m^2 ({m['residual_percent'][k]:+.2f} % from Table 2)" for k in ("roll", "pitch", "yaw")))
        if written:
            print(f"written: {written}")
    status = 0
    # results, not input errors: what the targets ask of this wall model, said where a user reads it
    at_bound = result.factors_at_bound
    if at_bound:
        print("flexcar calibrate: note: " + ", ".join(f"stiffness.{k} at its bound {b:.4g}" for k, b in at_bound.items())
              + f" ({FACTOR_UPPER_BOUND:g}: solid aluminium through the wall's depth; below it: a solid plate of that depth in "
              "bending, calibration_bound.*): the smeared wall lacks a load path that the targets or the inequalities ask for",
              file=sys.stderr)
    if result.converged and not result.stationary:
        print("flexcar calibrate: note: the criteria are met, but the iterations ran out before the step fell below the "
              "polish step: the factors are a point that meets them, not the smallest change from the priors "
              "(raise --max-iterations)", file=sys.stderr)
    far = {k: v / result.start_factors[k] for k, v in result.factors.items()
           if k in CALIBRATION_PARAMETERS and not 0.1 <= v / result.start_factors[k] <= 10.0}
    if far:
        print("flexcar calibrate: note: more than 10 times from the prior: "
              + ", ".join(f"stiffness.{k} x {r:.3g}" for k, r in far.items()), file=sys.stderr)
    weights = [h["regularisation"] for h in result.history if h.get("regularisation") is not None]
    if weights:
        print(f"flexcar calibrate: regularisation weight per step {min(weights):.2g} to {max(weights):.2g} "
              "(discrepancy principle)", file=sys.stderr)
    if result.mass is not None and not result.mass["within_tolerance"]:
        m = result.mass
        moments = m["second_moments"]
        print("flexcar calibrate: warning: rigid-body inertia beyond "
              f"{100.0 * INERTIA_TOLERANCE:g} % of Table 2 (" + ", ".join(f"{k} {v:+.1f} %" for k, v in m["residual_percent"].items())
              + ") with every mass inside calibration_range.*; at a range end: " + range_ends_text(m["at_bound"])
              + ". Second moments sum m y^2, sum m z^2 about the centre of mass: model "
              f"{moments['model']['y'] / 1e3:.1f}, {moments['model']['z'] / 1e3:.1f} t m^2, Table 2's inertias imply "
              f"{moments['target']['y'] / 1e3:.1f}, {moments['target']['z'] / 1e3:.1f} t m^2", file=sys.stderr)
    if not (result.converged or max(abs(e) for e in result.residual_percent) < 3.0):
        print("flexcar calibrate: warning: Table 1 not matched within 3 %", file=sys.stderr)
        status = 1
    if result.floor_criterion_met is False:
        print(f"flexcar calibrate: warning: a floor-plate mode lies at {result.lowest_floor_local_hz} Hz, below "
              f"criteria.floor_local_min_frequency = {result.floor_local_min_hz:g} Hz", file=sys.stderr)
        status = 1
    if result.section_criterion_met is False:
        print("flexcar calibrate: warning: the section points of the bending modes are not within "
              f"1 +- criteria.section_amplitude_tolerance = {result.section_tolerance:g} of their mean: "
              + "; ".join(f"{label} {', '.join(f'{v:.2f}' for v in a.values())}" for label, a in result.section_amplitudes.items()),
              file=sys.stderr)
        status = 1
    return status


def _rigid_body_summary(mass: dict | None) -> dict | None:
    """The inertia calibration for --json: inertias, their errors, the masses at a range end, the second moments."""
    from flexcar.fem.rigid_body import INERTIA_TOLERANCE

    if mass is None:
        return None
    keys = ("masses", "shares", "at_bound", "inertia", "target", "residual_percent", "within_tolerance", "second_moments",
            "fittings_kg", "center_of_mass_m", "mass_kg")
    out = {k: mass[k] for k in keys}
    out["ranges"] = {kind: {k: list(v) for k, v in values.items()} for kind, values in mass["ranges"].items()}
    out["tolerance_percent"] = 100.0 * INERTIA_TOLERANCE
    return out


def calibrated_output(output: str | None, ps) -> "Path":
    """Where the calibrated set goes: ``output``, else ``./<set name>_calibrated.toml``; never a
    file of the parameter sets shipped with flexcar."""
    from importlib import resources
    from pathlib import Path

    from flexcar.errors import FlexcarInputError

    path = Path(output) if output else Path.cwd() / f"{ps.name}_calibrated.toml"
    shipped = Path(str(resources.files("flexcar.params") / "data")).resolve()
    if path.resolve().parent == shipped:
        raise FlexcarInputError("--output", str(path), "a file outside the installed package",
                                hint="the shipped parameter sets are read-only data; the default is ./<set>_calibrated.toml")
    return path
