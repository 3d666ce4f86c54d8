"""`flexcar reduce` on a user's mesh file (coarse carbody written as .vtu) with its config TOML."""

import json

import numpy as np
import pytest

from flexcar.cli.main import main
from flexcar.fem.interfaces import SENSOR_NAMES


@pytest.fixture(scope="module")
def user_mesh(tmp_path_factory):
    from flexcar.fem.mesh import build_carbody_mesh
    from flexcar.fem.meshio_io import write_mesh
    from flexcar.params import load_parameter_set

    folder = tmp_path_factory.mktemp("user_mesh")
    ps = load_parameter_set("carbody")
    mesh = build_carbody_mesh(ps, mesh__element_size=1.5)  # ~25 k DOF: coarse, for speed
    write_mesh(folder / "car.vtu", mesh)
    lines = ["[material]", "youngs_modulus = 1.1e10", "poisson_ratio = 0.3", "density = 430.0"]
    names = sorted({k.split(".")[1] for k in ps if k.startswith("interfaces.") and k.endswith(".point")})
    for n in names:
        half = [0.0, 0.0, 0.0] if n in SENSOR_NAMES else [0.6, 0.6, 0.005]  # coarse mesh: larger patches
        lines += [f"[interfaces.{n}]", f"point = {list(ps[f'interfaces.{n}.point'])}", f"patch_half_size = {half}"]
    (folder / "car.toml").write_text("\n".join(lines) + "\n")
    (folder / "reduction.toml").write_text(
        "[reduction]\n"
        'method = { value = "free-free", unit = "-", source = "test" }\n'
        'frequency_band = { value = 15.0, unit = "Hz", source = "test: small band keeps the run short" }\n'
        'cutoff_frequency = { value = 16.0, unit = "Hz", source = "test" }\n'
        'hcb_fixed_interface_modes = { value = 10, unit = "-", source = "test" }\n'
    )
    return folder


def test_reduce_user_mesh_writes_checked_body_and_mode_shapes(user_mesh, capsys):
    import meshio

    from flexcar.fem.reduced_body import StaleReductionError, load_reduced_carbody

    out = user_mesh / "fem" / "car_reduced.npz"
    rc = main(["reduce", "--mesh", str(user_mesh / "car.vtu"), "--config", str(user_mesh / "car.toml"),
               "--reduction", str(user_mesh / "reduction.toml"), "--output", str(out), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert rc == 0 and report["within_1_percent"]
    assert report["modes_below_band"] >= 1
    # free-free basis = the full model's own modes: errors only from eigen-solver tolerance
    assert max(abs(e) for e in report["relative_errors"]) < 1e-6
    body = load_reduced_carbody(out)
    assert body.n_modes == report["n_modes"]
    assert set(body.sensor_points) == set(SENSOR_NAMES)  # the floor points and the side-sill companion
    full = meshio.read(user_mesh / "fem" / "car_reduced_modes_full.vtu")
    reduced = meshio.read(user_mesh / "fem" / "car_reduced_modes_reduced.vtu")
    assert len(full.point_data) == len(reduced.point_data) == report["modes_below_band"]
    first = sorted(full.point_data)[0]
    assert full.point_data[first].shape == (full.points.shape[0], 3)
    # a changed mesh file makes the saved reduction stale
    (user_mesh / "car.vtu").write_bytes((user_mesh / "car.vtu").read_bytes() + b"\n")
    with pytest.raises(StaleReductionError):
        load_reduced_carbody(out)


def test_reduce_mesh_without_config_is_a_one_line_error(user_mesh, capsys):
    rc = main(["reduce", "--mesh", str(user_mesh / "car.vtu")])
    assert rc == 2
    assert "--config" in capsys.readouterr().err


def test_reduce_reports_interface_without_nodes(user_mesh, tmp_path, capsys):
    text = (user_mesh / "car.toml").read_text().replace("point = [1.2, 0.9, 0.0]", "point = [1.2, 0.9, -0.5]", 1)
    (tmp_path / "bad.toml").write_text(text)
    rc = main(["reduce", "--mesh", str(user_mesh / "car.vtu"), "--config", str(tmp_path / "bad.toml"),
               "--reduction", str(user_mesh / "reduction.toml"), "--output", str(tmp_path / "r.npz")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "device_1_left" in err and "nearest node" in err


def test_reduce_craig_bampton_reports_upper_bounds(user_mesh, tmp_path, capsys):
    rc = main(["reduce", "--mesh", str(user_mesh / "car.vtu"), "--config", str(user_mesh / "car.toml"),
               "--reduction", str(user_mesh / "reduction.toml"), "--method", "hcb", "--modes", "10",
               "--output", str(tmp_path / "hcb.npz"), "--no-mode-shapes", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert rc == (0 if report["within_1_percent"] else 1)  # exit status says whether the 1 % check passed
    assert report["n_static_modes"] == 6 * 9  # 10 interfaces, the first one carries the frame
    # Rayleigh-Ritz: reduced frequencies never fall below the full model's
    assert min(report["relative_errors"]) >= -1e-9
    assert report["highest_reduced_frequency_hz"] > 10 * report["frequency_band_hz"]  # static interface modes
    assert not (tmp_path / "hcb_modes_full.vtu").exists()


def test_reduce_with_static_correction_appends_the_shapes(user_mesh, tmp_path, capsys):
    from flexcar.fem.reduced_body import load_reduced_carbody

    settings = (user_mesh / "reduction.toml").read_text()
    (tmp_path / "corrected.toml").write_text(
        settings + 'static_correction_axes = { value = "z", unit = "-", source = "test: vertical loads only" }\n')
    out = tmp_path / "corrected.npz"
    rc = main(["reduce", "--mesh", str(user_mesh / "car.vtu"), "--config", str(user_mesh / "car.toml"),
               "--reduction", str(tmp_path / "corrected.toml"), "--output", str(out), "--json", "--no-mode-shapes"])
    report = json.loads(capsys.readouterr().out)
    assert rc == 0 and report["within_1_percent"]
    body = load_reduced_carbody(out)
    n_interfaces = len(body.interface_points)
    # one shape per interface and axis, after the modes; Ritz frequencies above the cutoff (16 Hz)
    assert report["n_static_correction_shapes"] == body.n_static_correction == n_interfaces
    assert body.n_free_free_modes + body.n_static_correction == body.n_modes == report["n_modes"]
    assert min(report["static_correction_frequencies_hz"]) > report["highest_reduced_frequency_hz"]
    _, m_r = body.reduced_matrices()
    np.testing.assert_allclose(m_r, np.eye(body.n_modes), atol=1e-9)  # M-orthonormal columns
    (tmp_path / "bad.toml").write_text(
        settings + 'static_correction_axes = { value = "zq", unit = "-", source = "test" }\n')
    rc = main(["reduce", "--mesh", str(user_mesh / "car.vtu"), "--config", str(user_mesh / "car.toml"),
               "--reduction", str(tmp_path / "bad.toml"), "--output", str(tmp_path / "bad.npz")])
    err = [line for line in capsys.readouterr().err.splitlines() if "error" in line]
    assert rc == 2 and len(err) == 1 and "reduction.static_correction_axes" in err[0]


def test_reduce_window_memory_reaches_the_band_solver_and_bad_values_are_one_line(user_mesh, tmp_path, capsys, monkeypatch):
    """``--window-memory-gb`` is the band solver's budget for one Lanczos window (GiB, 2^30 bytes);
    a value outside 0.01-1024 GiB is one error line naming the option, before any work."""
    import flexcar.fem.modes as modes

    budgets = []
    band_solver = modes.free_free_modes_sliced

    def spy(*args, **kwargs):
        budgets.append(kwargs["memory_bytes"])
        return band_solver(*args, **kwargs)

    monkeypatch.setattr(modes, "free_free_modes_sliced", spy)
    common = ["reduce", "--mesh", str(user_mesh / "car.vtu"), "--config", str(user_mesh / "car.toml"),
              "--reduction", str(user_mesh / "reduction.toml"), "--no-mode-shapes", "--json"]
    assert main(common + ["--output", str(tmp_path / "a.npz"), "--window-memory-gb", "0.05"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["within_1_percent"] and budgets == [0.05 * 2**30]
    for bad in ("0", "-1", "nan", "2000"):
        assert main(common + ["--output", str(tmp_path / "b.npz"), "--window-memory-gb", bad]) == 2
        captured = capsys.readouterr()
        lines = captured.err.strip().splitlines()
        assert captured.out == "" and len(lines) == 1 and "--window-memory-gb" in lines[0] and "Traceback" not in captured.err
    assert not (tmp_path / "b.npz").exists() and len(budgets) == 1
