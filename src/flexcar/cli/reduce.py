"""``flexcar reduce``: build a reduced FFRF carbody from the FE mesh.

Mesh (generated from the carbody parameter set, or ``--mesh FILE`` with ``--config TOML``: solid
cells, or shell/beam/point-mass cells with their thicknesses, sections and masses per part as
for ``flexcar modes --mesh``, reduced on their 6 DOF per node, free-free only) -> FE assembly -> free-free or Craig-Bampton reduction -> check of the reduced body's free-free
frequencies against the full model below the frequency band -> ``carbody_reduced.npz`` in the
current folder (or ``--output``) and the full and reduced mode shapes beside it as .vtu for
ParaView. The reduced carbody shipped with flexcar is never overwritten. To use the new file:
``flexcar simulate --carbody-file PATH``, ``FLEXCAR_REDUCED_CARBODY=PATH`` (every command) or
``carbody.reduced_model`` in a vehicle parameter file passed with ``--vehicle FILE``; the vehicle
connects at the ``[interfaces.*]`` points of the config.
With ``static_correction_axes`` in the reduction settings (default "xyz") the free-free modes
are followed by inertia-relief residual-flexibility shapes for unit forces at every interface
point (flexcar.fem.static_correction).
"""

from __future__ import annotations

from flexcar.cli._output import print_json, print_table


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "reduce",
        help="build the reduced flexible carbody (default ./carbody_reduced.npz)",
        description=__doc__,
    )
    p.add_argument("--mesh", metavar="FILE", help="a mesh file meshio reads: solid cells, or shell/beam/point-mass cells (default: generate the carbody mesh)")
    p.add_argument("--config", metavar="TOML", help="parameter set (name or TOML): carbody parameters, or with --mesh the mesh's material and interfaces")
    p.add_argument("--reduction", metavar="TOML", default="carbody_reduction", help="reduction settings set (default: carbody_reduction)")
    p.add_argument("--method", choices=["free-free", "hcb"], help="reduction basis (default from the settings: free-free)")
    p.add_argument("--modes", type=int, metavar="N", help=f"free-free: elastic modes kept, 1 to {MAX_MODES} (default: all below "
                   f"the cutoff); hcb: fixed-interface modes, 0 to {MAX_MODES}")
    p.add_argument("--output", metavar="PATH", help="output .npz (default: carbody_reduced.npz in the current folder); the .vtu "
                   "mode shapes go beside it. Use it with flexcar simulate --carbody-file PATH, FLEXCAR_REDUCED_CARBODY=PATH or "
                   "carbody.reduced_model in a --vehicle file")
    p.add_argument("--no-mode-shapes", action="store_true", help="do not write the .vtu mode-shape files")
    p.add_argument("--window-memory-gb", type=float, default=None, metavar="GIB",
                   help=f"free-free: memory for one Lanczos window of the eigen-solve, GiB, {WINDOW_MEMORY_RANGE_GIB[0]:g} to "
                        f"{WINDOW_MEMORY_RANGE_GIB[1]:g} (default: the solver's, flexcar.fem.modes.WINDOW_MEMORY_BYTES, 2^30 bytes a "
                        "GiB); more means fewer windows and factorisations on a large model, and a higher peak")
    p.add_argument("--json", action="store_true", help="machine-readable report on stdout")
    p.set_defaults(func=run, option_names={"mesh file": "--mesh", "mesh config": "--config", "n_modes": "--modes"})


# More modal coordinates than this make the time integration of the vehicle impractically slow
# (the shipped reduction, flexcar/data/carbody_reduced.npz, has 61) and a mistyped count would first run a
# long eigen-solve.
MAX_MODES = 500
# the eigen-solver's window budget (its default is flexcar.fem.modes.WINDOW_MEMORY_BYTES, not imported
# here: that would load scipy for every command): below 0.01 GiB a window holds only a few vectors of a
# small model, above 1024 GiB no machine this runs on has the memory
WINDOW_MEMORY_RANGE_GIB = (0.01, 1024.0)


def output_path(output: str | None):
    """The reduced carbody file to write: ``--output``, else ``carbody_reduced.npz`` in the current folder."""
    from pathlib import Path

    from flexcar.fem.reduced_body import SHIPPED_REDUCED_FILE

    return Path(output) if output else Path.cwd() / SHIPPED_REDUCED_FILE


def run(args) -> int:
    import sys

    from contextlib import nullcontext

    from flexcar.cli._output import check_mesh_config, check_output_file, file_errors, load_set, read_mesh_checked
    from flexcar.errors import FlexcarInputError, check_range
    from flexcar.fem.reduced_body import reduce_carbody
    from flexcar.terminal import Status

    if args.window_memory_gb is not None:
        check_range("--window-memory-gb", args.window_memory_gb, *WINDOW_MEMORY_RANGE_GIB, unit="GiB")
    if args.modes is not None and not 0 <= args.modes <= MAX_MODES:
        raise FlexcarInputError("--modes", args.modes, f"0 to {MAX_MODES} (>= 1 for free-free)")
    if args.mesh and not args.config:
        raise FlexcarInputError("--config", None, "a TOML file with material data and interface points", "required with --mesh")
    output = output_path(args.output)
    check_output_file(output, "--output")
    npz = output.with_suffix(".npz")  # written as <output>.npz, the .vtu mode shapes beside it
    targets = [npz] + ([] if args.no_mode_shapes else [npz.with_name(npz.stem + s) for s in ("_modes_full.vtu", "_modes_reduced.vtu")])
    for target in targets:
        check_output_file(target, "--output")
    settings = load_set(args.reduction, "--reduction")
    if args.modes is not None and args.modes == 0 and (args.method or settings["reduction.method"]) == "free-free":
        raise FlexcarInputError("--modes", args.modes, f"1 to {MAX_MODES} for free-free (0 only for hcb)")
    if args.mesh:
        check_mesh_config(args.config, "--config")
        read_mesh_checked(args.mesh, "--mesh")
    else:
        load_set(args.config or "carbody", "--config")
    # one line rewritten on a terminal; in a log one line per step, not piled-up bar updates
    bar = Status("reduce")

    def progress(message: str) -> None:
        bar.step(message)

    mesh_errors = (file_errors("--mesh", args.mesh, labels=("mesh cell", "mesh conn", "mesh nodes", "mesh points", "quadratic"))
                   if args.mesh else nullcontext())
    try:
        with mesh_errors:
            _, report = reduce_carbody(
                parameters=args.config or "carbody",
                reduction=args.reduction,
                mesh_file=args.mesh,
                method=args.method,
                n_modes=args.modes,
                output=output,
                mode_shapes=not args.no_mode_shapes,
                progress=progress,
                **({} if args.window_memory_gb is None else {"window_memory_bytes": args.window_memory_gb * 2**30}),
            )
    finally:
        bar.close()
    ok = report["max_error_below_band"] <= 0.01
    report["within_1_percent"] = ok
    if args.json:
        print_json(report)
    else:
        rows = [
            [i + 1, f_full, f_red, 100.0 * e]
            for i, (f_full, f_red, e) in enumerate(zip(report["full_frequencies_hz"], report["reduced_frequencies_hz"], report["relative_errors"]))
        ]
        print_table(rows, header=["mode", "full FE [Hz]", "reduced [Hz]", "error [%]"],
                    title=f"free-free modes below {report['frequency_band_hz']:g} Hz ({report['method']}, {report['n_modes']} modal coordinates, {report['n_dof_full']} FE DOF)")
        print(f"highest reduced frequency: {report['highest_reduced_frequency_hz']:.1f} Hz")
        shapes = report.get("static_correction_frequencies_hz") or []
        if shapes:
            print(f"static correction: {len(shapes)} residual-flexibility shapes at the interfaces "
                  f"(Ritz frequencies {min(shapes):.0f} to {max(shapes):.0f} Hz) after the "
                  f"{report['n_modes'] - len(shapes)} modes")
        print(f"time: {report['timings_s']['total']:.1f} s, peak memory {report['peak_memory_mb']:.0f} MB")
        for f in report["files"]:
            print(f"wrote {f}")
    if not ok:
        print(f"flexcar reduce: warning: reduced frequencies deviate by {100 * report['max_error_below_band']:.2f} % "
              f"(> 1 %) below {report['frequency_band_hz']:g} Hz: use more modes", file=sys.stderr)
        return 1
    return 0
