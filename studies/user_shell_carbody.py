"""A user's own shell carbody, end to end: mesh file and config -> ``flexcar reduce`` -> ``flexcar simulate``.

    python studies/user_shell_carbody.py [--out results/user_shell_carbody] [--element-size 0.3]
        [--duration 6] [--seed 1]

What a structures department hands a vehicle-dynamics engineer is a shell mesh with its parts
named and a list of where the suspension and the equipment attach. This example plays both
sides with flexcar's own parametric carbody meshed as mid-surface MITC4 shells
(:mod:`flexcar.fem.shell_carbody`; thin-walled tube, no underframe, not calibrated to the paper):

1. ``carbody.inp``: the mesh as an Abaqus input file with one element set per wall (``floor``,
   ``side``, ``roof``, ``end``), written by meshio from plain arrays, as a pre-processor exports it;
2. ``carbody.toml``: the config a user writes for it: ``[material]``, ``[shell.parts.<set>]``
   (equivalent thickness, modulus and density of each double-skin extrusion, from the carbody
   set's wall data), ``[mass] total`` (the carbody set's mass, the fittings smeared over the
   shells) and ``[interfaces.<name>]`` for the vehicle's ten connection points and the four
   sensors;
3. ``flexcar reduce --mesh carbody.inp --config carbody.toml --output body.npz`` (here the same
   function, :func:`flexcar.fem.reduced_body.reduce_carbody`): every free-free mode below the
   reduction settings' cutoff plus the static-correction shapes, checked against the full 6-DOF
   model;
4. ``flexcar simulate --carbody-file body.npz`` (:func:`flexcar.vehicle.ride.ride_simulation`
   with ``carbody.reduced_model``): the paper's vehicle and absorber on that body.

Frame: flexcar's carbody frame has x forward, z up and the secondary-suspension seats at z = 0
(carbody.toml ``[interfaces.*]``). The shell floor is its mid-surface, 0.215 m above the solid
model's z = 0 (underframe depth plus half the floor depth), and this thin-walled model has no
underframe to carry the seats down there, so the mesh is written with its floor mid-surface at
z = 0: the seats sit on the floor, where the model has nodes (a user moves their mesh into the
vehicle's frame the same way, in the pre-processor). Connection patches: the seat and bracket
sizes of carbody.toml, widened to at least one element size either side so that every patch
holds two node lines in x and in y (an input error otherwise: a patch must carry a rotation).
Sensors: the carbody set's sensor positions moved to the nearest node of the floor (or of the
floor-to-side-wall corner for the side-sill companion), zero-size patches.

:func:`main` writes the two input files and ``body.npz`` to ``--out``; run as a script, it also
writes ``summary.json`` there (the reduction check, the body's rigid-body data and the ride
indices) and ``reduction_check.png`` (the reduced body's free-free frequencies against the full
model's). Element sizes up to :data:`MAX_ELEMENT_SIZE_M` (coarser, the widened patches overlap).

:func:`main` computes and returns a :class:`UserCarbodyResult`; nothing is computed on import.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: largest element size the example takes: above it the widened pivot and air-spring patches
#: (on the centre line and 1.23 m off it, at the same x) reach into each other
MAX_ELEMENT_SIZE_M = 0.6


@dataclass
class UserCarbodyResult:
    mesh_file: Path
    config_file: Path
    body_file: Path
    n_nodes: int
    reduce_report: dict
    body_mass_kg: float
    body_center_of_mass_m: np.ndarray
    ride: dict = field(default_factory=dict)

    def summary(self) -> dict:
        keys = ("n_dof_full", "n_modes", "n_static_correction_shapes", "modes_below_band", "max_error_below_band",
                "frequency_band_hz", "full_frequencies_hz", "reduced_frequencies_hz", "timings_s")
        return {"mesh_file": str(self.mesh_file), "config_file": str(self.config_file), "body_file": str(self.body_file),
                "n_nodes": self.n_nodes, "reduction": {k: self.reduce_report[k] for k in keys},
                "body_mass_kg": self.body_mass_kg, "body_center_of_mass_m": self.body_center_of_mass_m.tolist(),
                "sperling": self.ride.get("sperling"), "en12299": self.ride.get("en12299"),
                "real_time_factor_cpu": self.ride.get("real_time_factor_cpu")}


def write_user_files(folder: Path, element_size: float = 0.3, params=None) -> tuple[Path, Path, int]:
    """The shell carbody as a user would hand it over: ``carbody.inp`` (element set per wall) and
    ``carbody.toml`` (material, shell parts, mass, interfaces), see the module docstring.
    Returns the two paths and the node count."""
    import meshio
    import tomli_w

    from flexcar.errors import check_range
    from flexcar.fem.interfaces import INTERFACE_NAMES, SENSOR_NAMES
    from flexcar.fem.shell_carbody import build_shell_carbody
    from flexcar.params import load_parameter_set

    check_range("element_size", element_size, 0.005, MAX_ELEMENT_SIZE_M, unit="m")
    params = params if params is not None else load_parameter_set("carbody")
    mesh, config = build_shell_carbody(element_size, params)
    block = mesh.blocks[0]
    points = mesh.points.copy()
    floor = block.cells[block.cell_part == "floor"].ravel()
    floor_z = float(points[floor[0], 2])  # the floor is one plane: every floor node has this z
    points[:, 2] -= floor_z  # floor mid-surface -> the carbody frame's seat plane z = 0
    folder.mkdir(parents=True, exist_ok=True)
    mesh_file = folder / "carbody.inp"
    sets = {part: [np.flatnonzero(block.cell_part == part)] for part in np.unique(block.cell_part)}
    meshio.write(mesh_file, meshio.Mesh(points, [("quad", block.cells)], cell_sets=sets))

    user = {"material": {k: config[f"material.{k}"] for k in ("youngs_modulus", "poisson_ratio", "density")},
            "shell": {"parts": {part: {k: config[f"shell.parts.{part}.{k}"] for k in ("thickness", "youngs_modulus", "density")}
                                for part in sets}},
            "mass": {"total": config["mass.total"]}, "interfaces": {}}
    floor_nodes = np.unique(floor)
    for name in INTERFACE_NAMES:
        point = params[f"interfaces.{name}.point"]
        nominal = params[f"interfaces.{name}.patch_half_size"]
        user["interfaces"][name] = {"point": [float(point[0]), float(point[1]), 0.0],
                                    "patch_half_size": [max(float(nominal[0]), element_size), max(float(nominal[1]), element_size), 0.005]}
    side_nodes = np.unique(block.cells[block.cell_part == "side"].ravel())
    corner = np.intersect1d(floor_nodes, side_nodes)
    for name in SENSOR_NAMES:
        point = np.array(params[f"interfaces.{name}.point"], dtype=float)
        candidates = corner if name.startswith("side_sill") else floor_nodes
        nearest = candidates[np.argmin(np.linalg.norm(points[candidates, :2] - point[:2], axis=1))]
        user["interfaces"][name] = {"point": points[nearest].tolist(), "patch_half_size": [0.0, 0.0, 0.0]}
    config_file = folder / "carbody.toml"
    config_file.write_text("# the shell carbody of flexcar.fem.shell_carbody, config written by studies/user_shell_carbody.py\n"
                           + tomli_w.dumps(user))
    return mesh_file, config_file, int(points.shape[0])


def main(out="results/user_shell_carbody", element_size: float = 0.3, duration: float = 6.0, seed: int = 1,
         progress: bool = True) -> UserCarbodyResult:
    """Write the user's files, reduce them and run the vehicle on the result (module docstring)."""
    import sys

    from flexcar.fem.reduced_body import load_reduced_carbody, reduce_carbody
    from flexcar.vehicle.ride import ride_simulation

    folder = Path(out)
    mesh_file, config_file, n_nodes = write_user_files(folder, element_size)
    say = (lambda m: print(f"user_shell_carbody: {m}", file=sys.stderr)) if progress else None
    body_file = folder / "body.npz"
    _, report = reduce_carbody(parameters=str(config_file), mesh_file=mesh_file, output=body_file, mode_shapes=False,
                               progress=say)
    body = load_reduced_carbody(body_file)
    _, ride = ride_simulation(duration=duration, seed=seed, progress=progress,
                              overrides={"carbody.model": "flexible", "carbody.reduced_model": str(body_file.resolve())})
    return UserCarbodyResult(mesh_file, config_file, body_file, n_nodes, report, float(body.mass),
                             np.asarray(body.center_of_mass, dtype=float), ride)


def plot_reduction_check(result: UserCarbodyResult, path: Path) -> Path:
    import matplotlib.pyplot as plt

    from flexcar.results import save_figure

    full = np.asarray(result.reduce_report["full_frequencies_hz"])
    reduced = np.asarray(result.reduce_report["reduced_frequencies_hz"])
    fig, (ax_f, ax_e) = plt.subplots(1, 2, figsize=(10, 4))
    ax_f.plot(full, "o", mfc="none", label="full 6-DOF model")
    ax_f.plot(reduced, "x", label="reduced body (Exudyn)")
    ax_f.set(xlabel="elastic mode", ylabel="frequency (Hz)", title=f"{result.n_nodes} nodes, elastic modes below {result.reduce_report['frequency_band_hz']:g} Hz")
    ax_f.legend()
    ax_e.semilogy(np.abs(reduced / full - 1) + 1e-16, ".")
    ax_e.set(xlabel="elastic mode", ylabel="|reduced / full - 1|", title="reduction check")
    return save_figure(fig, path)


if __name__ == "__main__":
    import argparse
    import json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/user_shell_carbody")
    parser.add_argument("--element-size", type=float, default=0.3, help=f"m, at most {MAX_ELEMENT_SIZE_M}")
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    result = main(args.out, args.element_size, args.duration, args.seed)
    summary = result.summary()
    (Path(args.out) / "summary.json").write_text(json.dumps(summary, indent=2))
    plot_reduction_check(result, Path(args.out) / "reduction_check.png")
    print(json.dumps({k: summary[k] for k in ("n_nodes", "body_mass_kg", "sperling")}, indent=2))
