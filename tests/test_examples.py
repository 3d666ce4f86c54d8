"""The scripts in studies/ are examples that must keep working: each is imported (which computes
nothing: the work is in ``main()``, the command line under ``if __name__ == "__main__":``) and run
on a small input, and one number of its result is checked against an independent one.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def load_study(name: str):
    spec = importlib.util.spec_from_file_location(f"study_{name}", STUDIES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_fig5_peak_lies_on_the_duffing_backbone():
    """Fig 5 at the nearly linear level F̂e = 0.02: the HB amplitude peak against the closed form.

    For the corrected eq 16, G(A, Ω) = (n1 A + ¾ n3 A³ − Ω² A)² + (2ζΩA)² = F̂e², the largest
    amplitude is where ∂G/∂Ω = 0 at fixed A: n1 + ¾ n3 A² − Ω² = 2ζ², and then
    F̂e² = 4ζ²A²(Ω² + ζ²) (for n3 = 0 the linear oscillator's peak at Ω² = n1 − 2ζ²). Solved here
    by fixed-point iteration with the paper's design values n1 = 0.125, n3 = 0.0625, ζ = 0.06
    (errata 7): Ω = 0.3574, A = 0.4599. The printed, swapped eq 16 (errata 2) would put the peak
    near √n3 = 0.25 instead.
    """
    study = load_study("fig5_transmissibility")
    level, points = 0.02, 400
    result = study.main(levels=(level,), points=points, sweep_points=5, harmonics=3, progress=False)
    n1, n3, zeta = 0.125, 0.0625, 0.06
    params = result.parameters
    assert (params.n1, params.n3, params.zeta) == pytest.approx((n1, n3, zeta), rel=1e-9)
    omega_peak = math.sqrt(n1)
    for _ in range(200):
        amplitude_peak = level / (2 * zeta * math.sqrt(omega_peak**2 + zeta**2))
        omega_peak = math.sqrt(n1 + 0.75 * n3 * amplitude_peak**2 - 2 * zeta**2)
    curve = result.curves[0]
    amplitude = np.where(curve.stable, curve.amplitude, np.nan)
    i, _ = np.unravel_index(np.nanargmax(amplitude), amplitude.shape)
    step = (1.0 - 0.05) / (points - 1)
    # the grid's largest amplitude is within half a step of the peak, where the resonance curve is
    # flat to second order: with a half-power width 2ζΩ ≈ 0.044 and a step of 0.0024 the
    # amplitude is below the peak by less than 0.2 %; 0.5 % leaves room for the discrete maximum
    assert abs(curve.omega[i] - omega_peak) <= step
    assert np.nanmax(amplitude) == pytest.approx(amplitude_peak, rel=5e-3)
    assert len(result.rows()) == 1 and result.rows()[0]["level"] == level


def test_fig8_engine_check_engines_agree(tmp_path):
    """The frequency engine against the time engine at one point (rigid carbody, 12 s: 2 Sperling
    segments after settling). Their agreement within 5 % is the criterion the Fig 8 check is made
    for (the report quotes it); one time-domain seed scatters by about 1-2 % (flexcar's
    frequency-validation stage, 3 seeds), well inside it."""
    study = load_study("fig8_engine_check")
    result = study.main(grid_hz=[9.0], out=tmp_path, duration_s=12.0, carbody="rigid", workers=1, progress=False)
    relative = result.max_relative_difference
    assert set(relative) == {"lateral", "vertical", "mean"}
    assert max(relative.values()) < 0.05, relative
    assert result.time_points_computed == 1 and len(result.rows()) == 1
    assert 1.0 < result.maps_time["mean"][0, 0] < 4.0  # a Sperling index of a ride at 350 km/h


def test_fig2_negative_stiffness_range_is_eq_5(tmp_path):
    """Fig 2's negative-stiffness range of each h0/t against eq 5 in closed form:
    x/t in ((3α − √(3α² − 6))/3, (3α + √(3α² − 6))/3), the roots of k_d (eq 4)."""
    result = load_study("fig2_disc_spring").main()
    ranges = result.negative_stiffness_ranges
    checked = 0
    for alpha, (lo, hi) in ranges.items():
        a = float(alpha)
        if a <= math.sqrt(2.0):
            continue
        root = math.sqrt(3.0 * a * a - 6.0)
        assert lo == pytest.approx((3.0 * a - root) / 3.0, rel=1e-9)
        assert hi == pytest.approx((3.0 * a + root) / 3.0, rel=1e-9)
        checked += 1
    assert checked >= 2 and result.plot(tmp_path / "fig2.png").stat().st_size > 1000


def test_fig4_meets_the_eq_20_target_at_equilibrium(tmp_path):
    """Fig 4: at equilibrium the absorber's stiffness is eq 20's target (2π 9 Hz)² 6400 kg / 4
    exactly (the design's own condition), and the +10 % band follows from k_a = k_t (1 + 3 (k3/k_t) u²)."""
    result = load_study("fig4_absorber_stiffness").main(9.0, 12.0)
    design = result.design
    target = (2.0 * math.pi * 9.0) ** 2 * 6400.0 / 4.0
    assert result.stiffness_at_equilibrium == pytest.approx(target, rel=1e-9)
    from flexcar.absorber.mounts import NewAbsorberMount

    k3 = float(NewAbsorberMount.from_design(design).cubic_stiffness[2])  # vertical (x, y, z)
    assert k3 > 0.0
    assert result.displacement_within_10_percent == pytest.approx(math.sqrt(0.1 * target / (3.0 * k3)), rel=1e-3)
    # and on the drawn curve itself: k_a at the grid point nearest u10 within the grid's step of 1.1 k_t
    i = int(np.argmin(np.abs(result.displacement_m - result.displacement_within_10_percent)))
    assert result.k_absorber[i] == pytest.approx(1.1 * target, rel=0.02)
    assert result.plot(tmp_path / "fig4.png").stat().st_size > 1000


def test_table3_thickness_is_the_printed_one():
    """Table 3 with the paper's load convention: t = 3.07 mm as printed (to its 3 digits), and the
    per-point convention gives a spring about 4 x thinner (errata 5: each disc carries a quarter)."""
    result = load_study("table3_design").main()
    rows = {r["quantity"]: r for r in result.printed_rows("paper")}
    value, printed = rows["disc_spring.thickness"]["flexcar"], rows["disc_spring.thickness"]["paper"]
    assert printed == 3.07e-3 and value == pytest.approx(printed, abs=0.005e-3)
    per_point = {r["quantity"]: r["flexcar"] for r in result.printed_rows("per-point")}["disc_spring.thickness"]
    assert 3.5 < value / per_point < 4.5


def test_carbody_modes_mass_matrix_carries_table_2_mass():
    """The carbody study's assembled mass matrix moves the paper's Table 2 car-body mass, 32 t, in
    a rigid translation: 1ᵀ M 1 over the x (and z) displacements (the consistent mass matrix of
    the structure plus the equipment and fittings reproduces the rigid body's mass exactly, so
    round-off only: 1e-9). A coarse mesh (1 m elements) and no eigen-solve keep the test at a few
    seconds; the mass does not depend on the mesh (the fittings make up the total)."""
    result = load_study("carbody_modes").main(element_size=1.0, n_modes=0)
    mass = result["system"].M
    n = mass.shape[0]
    for axis in (0, 2):
        translation = np.zeros(n)
        translation[axis::3] = 1.0
        assert translation @ (mass @ translation) == pytest.approx(32000.0, rel=1e-9)
    assert result["system"].n_dofs == n and result["rows"] == []


def test_comfort_example_sine_index_is_the_gbt_formula():
    """GB/T 5599-2019 for one sine: W = 3.57 (A³ F(f) / f)^(1/10), A the amplitude in m/s²,
    vertical F(f) = 0.325 f² on 0.5-5.9 Hz (the standard's frequency correction). 0.1 m/s² at 2 Hz:
    F = 1.3, W = 3.57 (6.5e-4)^0.1 = 1.7140. The 2 Hz sine lies on an FFT bin of every 5 s segment,
    so the rectangular-window amplitude is exact: round-off only (1e-9)."""
    rows = load_study("comfort_example").part2()
    row = next(r for r in rows if r[0] == "sine 0.1 m/s2 at 2 Hz" and r[1] == "vertical")
    amplitude, f0 = 0.1, 2.0
    expected = 3.57 * (amplitude**3 * 0.325 * f0**2 / f0) ** 0.1
    assert row[2] == pytest.approx(expected, rel=1e-9)
    assert row[5] == pytest.approx(1.0, abs=1e-9)  # a pure sine: no segment-length dependence


def test_contact_geometry_free_wheelset_follows_klingel():
    """The free wheelset integrated on the nonlinear contact force element against Klingel's
    kinematic wavelength L = 2π √(b r0 / λe) at the 1 mm starting amplitude. Klingel neglects the
    wheelset's inertia and the creep forces' lag, a correction of order (V / V_critical)² at 10 m/s,
    and λe changes with the amplitude along the run: 3 % covers both (measured: −0.6 %)."""
    result = load_study("contact_geometry").main(cases={"cn_1353": {"track.flange_back": 1.353}})
    wheelset = result["free_wheelset"]
    assert wheelset["wavelength_m"] == pytest.approx(wheelset["klingel_wavelength_m"], rel=0.03)
    # the wavelength of the S1002 / 60E1 1:40 wheelset of about λe = 0.015 is long: 25-35 m
    assert 25.0 < wheelset["wavelength_m"] < 35.0


def test_track_irregularity_rms_is_the_band_integral_of_ore_b176():
    """The German low-interference vertical realisation's rms against the band integral of the
    published ORE B176 spectrum S_v = A_v Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²)) with A_v = 4.032e-7 m² rad/m,
    Ωc = 0.8246 rad/m, Ωr = 0.0206 rad/m, over the 2-200 m band (integrated here by quadrature).
    The realisation's harmonics have fixed amplitudes, each carrying the spectrum's integral over
    its frequency bin, so its mean square is the band integral for any seed: what remains is the
    quadrature's error (about 1e-8 relative) and round-off; 1e-6 (measured 7e-11)."""
    from scipy.integrate import quad

    summary = load_study("track_irregularity").main(length_m=2000.0, seed=1)
    a_v, omega_c, omega_r = 4.032e-7, 0.8246, 0.0206
    psd = lambda w: a_v * omega_c**2 / ((w**2 + omega_r**2) * (w**2 + omega_c**2))  # noqa: E731
    expected = math.sqrt(quad(psd, 2 * math.pi / 200.0, 2 * math.pi / 2.0, limit=200)[0])
    rms = summary["spectra"]["german-low"]["rms_m"]["vertical"]["realised"]
    assert rms == pytest.approx(expected, rel=1e-6)


def test_en12299_psd_bias_gamma_model_meets_the_time_domain():
    """EN 12299 N_MV of a flat 0.5-40 Hz vertical PSD two ways: the time domain (filters, 5 s
    blocks, the 95th percentile of each 5 min zone; 2 records of 1500 s = 10 zones) and the PSD
    route with the Gamma model of the block mean square (Bendat & Piersol's variance of a
    mean-square estimate). They agree within 4 standard errors of the time-domain mean plus 1 %
    for the model's remainder (the sample percentile of 60 blocks lies below the quantile;
    +0.4 % measured over 50 zones). The 'rms' model neglects the block scatter and reads low by
    more than that scatter (−5.9 % measured)."""
    study = load_study("en12299_psd_bias")
    result = study.main(seeds=2, duration_s=1500.0, cases={"flat": study.CASES["flat 0.5-40 Hz"]})["flat"]
    time_mean, error = result["time"], result["time_standard_error"]
    assert result["zones"] == 10 and 0.0 < error < 0.02 * time_mean
    assert abs(result["gamma"] - time_mean) <= 4.0 * error + 0.01 * time_mean
    assert result["rms"] < time_mean - 4.0 * error


def test_en12299_engines_vehicle_time_domain_meets_the_short_zone_frequency_engine():
    """EN 12299 N_MV (mean over the floor points) of one 11 s time-domain run (1 s settling, then
    one zone of 2 blocks of 5 s; rigid carbody) against the frequency engine read as a zone of 2
    blocks, a second method. Tolerance from 8 seeds x 11 s measured with this study: one seed's
    N_MV scatters by 3.5 % (relative standard deviation), and the frequency engine reads +0.2 %
    above the 8-seed mean, whose own standard error is 1.2 %; 3 x 3.5 % + 1.2 % = 12 %. The
    long-zone value (+14 % above the 8-seed mean: a 95th percentile of 2 blocks lies below the
    long-zone quantile) is further from seed 1 (measured −4.5 % from the 2-block value) than that."""
    study = load_study("en12299_engines_vehicle")
    result = study.main(seeds=(1,), duration_s=11.0, carbody="rigid", progress=False)
    run = result["time_runs"][0]["en12299"]
    assert result["blocks"] == 2 and run["blocks_per_zone"] == 2 and run["zone_s"] == 10.0
    time_value = run["n_mv"]["mean"]
    assert time_value == pytest.approx(result["frequency_zone"]["mean"], rel=0.12)
    assert abs(time_value / result["frequency"]["en12299"]["n_mv"]["mean"] - 1.0) > 0.12


def test_carbody_as_built_rigid_body_is_the_stored_calibration():
    """The as-built carbody's rigid-body properties from its assembled mass matrix: mass 32 t (paper
    Table 2, the set's total, round-off only: 1e-9); roll / pitch / yaw inertias as the inertia
    calibration stored them for the set's 0.38 m mesh (calibration.rigid_body_inertia: fitted to
    Table 2's 120 / 1740 / 1670 t m² with every mass inside its plausible range). The 1 m mesh used
    here (no eigen-solve, a few seconds) places the walls' mass on fewer, coarser elements, which
    moves the inertias (measured −0.5 / −0.1 / −0.2 % on this calibration): 1.5 %. Pitch and yaw
    lie within Table 2's 3 % (the calibration's band on its mesh) plus that shift. The car is
    symmetric about its centre plane: the centre of mass lies on it (round-off, 1e-9 m)."""
    from flexcar.params import load_parameter_set

    out = load_study("carbody_as_built").main(element_size=1.0, n_modes=0)
    rigid = out["rigid_body"]
    stored = load_parameter_set("carbody")["calibration.rigid_body_inertia"]
    assert rigid["mass_kg"] == pytest.approx(32000.0, rel=1e-9)
    assert abs(rigid["center_of_mass_m"][1]) < 1e-9
    for key, calibrated in zip(("roll", "pitch", "yaw"), stored):
        assert rigid[f"{key}_inertia_kg_m2"] == pytest.approx(calibrated, rel=0.015), key
    for key, table_2 in (("pitch", 1740e3), ("yaw", 1670e3)):
        assert rigid[f"{key}_inertia_kg_m2"] == pytest.approx(table_2, rel=0.045), key
    assert out["modes"] == [] and out["mac"] == {}


def test_vertical_middle_sensitivity_one_case_against_the_engine():
    """One case of the sensitivity study (rigid carbody, mounts 9/12 Hz, the paper's damping
    ratio 0.06). The study's car-middle index is GB/T 5599's per-harmonic sum over the equivalent
    amplitudes of the PSD read as deterministic lines; the frequency engine reads the same PSD as a
    Gaussian signal, whose expected index is larger by the Rayleigh factor E[A³]/a³ = Γ(5/2) inside
    the 10th root, Γ(5/2)^0.1 = 1.0289, less a variance correction below it (second-order delta
    method, flexcar.comfort.spectral): the ratio lies in (1, 1.0289]. The bands tile the comfort
    band 0.5-40 Hz except the 40 Hz bin itself: shares sum to 1 within 1e-6."""
    study = load_study("vertical_middle_sensitivity")
    overrides = {"carbody.model": "rigid"}
    rows = study.main(cases=[("paper damping", {}, 9.0, 0.06)], base_overrides=overrides, progress=False)
    (row,) = rows
    assert len(row) == len(study.HEADER) and row[0] == "paper damping"
    middle = row[2]
    assert sum(row[4:]) == pytest.approx(1.0, abs=1e-6)
    from flexcar.analysis.hanging_sweep import FrequencySweepEngine

    engine_middle = FrequencySweepEngine(overrides).evaluate(9.0, 12.0, 0.06)["vertical"]["middle"]
    assert 1.0 < engine_middle / middle <= math.gamma(2.5) ** 0.1 * (1 + 1e-12)


def test_wheelrail_pairing_conicity_two_methods_agree():
    """One pairing (S1002 / 60E1 1:40, flange back 1360 mm), rigid carbody, no ride: the
    equivalent conicity at 3 mm by EN 15302's harmonic linearisation against Klingel's integration
    of the rolling-radius difference over one kinematic cycle, a second method; the two readings
    of λe differ by the profiles' nonlinearity over the cycle, a few per cent for these smooth
    profiles: 3 %. The least-damped eigenvalue's frequency and damping ratio are those of its
    printed eigenvalue λ: |Im λ| / 2π and −Re λ / |λ| (round-off, 1e-9)."""
    summary = load_study("wheelrail_pairing").main(["s1002-60e1-1360"], amplitudes_m=(0.003,),
                                                   overrides={"carbody.model": "rigid"}, ride=False)
    row = summary["s1002-60e1-1360"]
    harmonic = row["conicity_harmonic"]["3mm"]
    assert 0.05 < harmonic < 0.4  # a new S1002 wheel on a 1:40 rail
    assert harmonic == pytest.approx(row["conicity_3mm_klingel"], rel=0.03)
    assert [s["linearisation"] for s in row["stability"]] == ["centred", "harmonic_3mm"] and "frequency_engine" not in row
    for mode in row["stability"]:
        real, imag = mode["eigenvalue"]
        assert mode["frequency_hz"] == pytest.approx(abs(imag) / (2 * math.pi), rel=1e-9)
        assert mode["damping_ratio"] == pytest.approx(-real / math.hypot(real, imag), rel=1e-9)
        assert mode["stable"] == (real < 0.0)


def test_floor_plate_sensitivity_device_sees_less_modal_mass_on_the_floor_plate(tmp_path):
    """Both carbodies of the floor-plate study reduced on a coarse mesh (1.2 m, 10 free-free modes,
    no static correction: about 30 s of CPU) and evaluated at one Fig 8 point (frequency engine).

    Independent estimate: a uniform free-free Euler-Bernoulli beam of the car's 32 t and 24.5 m,
    first bending mode (βL = 4.730, scaled to unit mean square), moves by |φ| = 1.173 at the
    brackets (1.2 m from mid-length): a drive-point modal mass of 32 t / 1.173² = 23.3 t. The
    hanger carbody's brackets hang from the underframe and follow the car's section, so the device
    sees about the beam's modal mass; the beam leaves out the car's non-uniform mass along its
    length and its shear flexibility: 1.0-1.5 x the beam's. On the floor plate the brackets sit
    on a plate that bends between the side walls as the car bends (its centre line moved about
    2.2 x the side sills, [ref:flexcar-fe-prototype#10]), so they move more per unit modal mass
    and the device sees less mass, about half the beam's, outside that band: 0.3-0.5 x the
    hanger's, μ 2-3 x larger and Den Hartog's f/(1+μ) lower. Both keep Table 1's vertical bending
    (11.625 Hz) within 3 % on this mesh.

    Regression: the floor-plate carbody's modal mass on this mesh, 11570.97 kg (the
    carbody_floor_plate set is frozen: it changes only with the carbody set's mass, material or
    length it refers to, or with the FE code); 1e-6 for the eigen-solver's round-off across
    machines. Last changed from 11425.58 kg (as the study was written) when the roof cells took
    the arch normal as their thickness direction instead of the vertical (flexcar.fem.mesh)."""
    from scipy.optimize import brentq

    study = load_study("floor_plate_sensitivity")
    result = study.main(out=tmp_path, grid_hz=(9.0,), time_domain=False, element_size=1.2, n_modes=10,
                        reduction_overrides={"reduction.static_correction_axes": "", "reduction.frequency_band": 13.0},
                        progress=False)
    hanger, plate = (result.carbodies[n] for n in ("hanger", "floor_plate"))
    assert tmp_path in hanger.reduced_file.parents and tmp_path in plate.reduced_file.parents  # not the shipped file
    beta_l = brentq(lambda b: math.cos(b) * math.cosh(b) - 1.0, 4.5, 5.0)
    sigma = (math.cosh(beta_l) - math.cos(beta_l)) / (math.sinh(beta_l) - math.sin(beta_l))
    length, mass, bracket_x = 24.5, 32000.0, 1.2

    def phi(s):  # the beam's first free-free bending mode, s = x / L from one end
        return np.cosh(beta_l * s) + np.cos(beta_l * s) - sigma * (np.sinh(beta_l * s) + np.sin(beta_l * s))

    s = np.linspace(0.0, 1.0, 20001)
    beam_modal_mass = mass * float(np.trapezoid(phi(s) ** 2, s)) / float(phi(0.5 + bracket_x / length)) ** 2
    assert beam_modal_mass == pytest.approx(23250.0, rel=1e-3)
    m_hanger, m_plate = hanger.bending["modal_mass_kg"], plate.bending["modal_mass_kg"]
    assert 1.0 < m_hanger / beam_modal_mass < 1.5, m_hanger
    assert not 1.0 < m_plate / beam_modal_mass < 1.5, m_plate
    assert 0.3 < m_plate / m_hanger < 0.5, (m_plate, m_hanger)
    for c in (hanger, plate):
        b = c.bending
        assert b["label"] == "vertical bending" and b["frequency_hz"] == pytest.approx(11.625, rel=0.03)
        assert b["mass_ratio"] == pytest.approx(6400.0 / b["modal_mass_kg"], rel=1e-12)
        assert b["optimal_frequency_hz"] == pytest.approx(b["frequency_hz"] / (1.0 + b["mass_ratio"]), rel=1e-12)
        assert 1.0 < c.fig8.maps["mean"][0, 0] < 4.0  # a Sperling index of a ride at 350 km/h
    assert m_plate == pytest.approx(11570.97, rel=1e-6)
    rows = result.rows()
    assert rows[0][0].startswith("first vertical bending") and all(len(r) == len(study.TABLE_HEADER) for r in rows)
    assert not any(r[0].startswith("Table 4") for r in rows)  # no time domain asked for


def test_user_shell_carbody_end_to_end_keeps_the_configured_mass_where_the_mesh_puts_it(tmp_path):
    """The user-mesh example end to end on a coarse mesh (0.5 m elements, about 2 k nodes; about
    10 s): mesh file and config written, ``flexcar reduce``'s pipeline, the vehicle on the body.

    Independent numbers, from the two written files alone (the mesh read back with meshio, the
    config with tomllib): every quad is planar (tube quads are rectangles between two x lines,
    end-wall quads lie in x = const), so its area and centroid are those of its two triangles.
    The structural mass is sum rho_p t_p A_e per part; mass.total's rest is spread in proportion
    to area (what ``[mass] total`` promises). The body's mass must equal mass.total (which fixes
    only the sum), its centre of mass the mass-weighted centroid of the quads (by symmetry only
    its height says anything) and its inertia about the origin the exact integral of
    rho_A (|r|^2 I - r r^T) over the triangles (the edge-midpoint rule is exact for quadratics)
    plus the shells' rotary inertia rho t^3 / 12 per area on all three rotations: a consistent
    bilinear mass matrix integrates mass, first and second moments exactly, so only round-off is
    left (1e-9 relative; 1e-9 of the car's length for the position). The inertia depends on which
    set each quad is in and on each part's thickness and density. The vehicle's connection points
    and sensors are the config's, on the floor mid-surface z = 0.

    Regression: the full model's lowest elastic frequency on this mesh, 6.049301 Hz (the uncalibrated
    thin-walled tube; it moves with the carbody set's geometry, openings, wall data, material or
    mass.total, which the shell model reads, and with the shell element), 1e-6 for the
    eigen-solver's round-off across machines; set when the example was written."""
    import tomllib

    import meshio

    study = load_study("user_shell_carbody")
    result = study.main(out=tmp_path / "user", element_size=0.5, duration=6.0, progress=False)
    mesh = meshio.read(result.mesh_file)
    config = tomllib.loads(result.config_file.read_text())
    points, quads = mesh.points, mesh.cells_dict["quad"]
    a, b, c, d = (points[quads[:, i]] for i in range(4))
    area_abc = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    area_acd = 0.5 * np.linalg.norm(np.cross(c - a, d - a), axis=1)
    area = area_abc + area_acd
    centroid = ((a + b + c) * area_abc[:, None] + (a + c + d) * area_acd[:, None]) / (3.0 * area[:, None])
    per_area = np.zeros(len(quads))
    rotary_per_area = np.zeros(len(quads))
    for part, sets in mesh.cell_sets_dict.items():  # element set -> {cell type: cell indices}
        shell = config["shell"]["parts"][part]
        per_area[sets["quad"]] = shell["density"] * shell["thickness"]
        rotary_per_area[sets["quad"]] = shell["density"] * shell["thickness"] ** 3 / 12.0
    assert np.all(per_area > 0)  # every quad in one of the four sets
    total = config["mass"]["total"]
    per_area += (total - float(per_area @ area)) / area.sum()
    expected_center = (per_area * area) @ centroid / total
    second_moment = np.zeros((3, 3))  # sum of rho_A * integral of r r^T dA
    for p, q, r, tri_area in ((a, b, c, area_abc), (a, c, d, area_acd)):
        for mid in (0.5 * (p + q), 0.5 * (q + r), 0.5 * (r + p)):
            second_moment += np.einsum("e,ei,ej->ij", per_area * tri_area / 3.0, mid, mid)
    expected_inertia = np.trace(second_moment) * np.eye(3) - second_moment + float(rotary_per_area @ area) * np.eye(3)
    from flexcar.fem.reduced_body import load_reduced_carbody

    body = load_reduced_carbody(result.body_file)
    assert result.body_mass_kg == pytest.approx(total, rel=1e-9)
    np.testing.assert_allclose(result.body_center_of_mass_m, expected_center, rtol=0, atol=1e-9 * 24.5)
    assert expected_center[2] > 0.5  # the roof weighs: the centre of mass lies well above the floor
    np.testing.assert_allclose(body.inertia_about_origin, expected_inertia, rtol=0, atol=1e-9 * np.abs(expected_inertia).max())
    placed = {**body.interface_points, **body.sensor_points}
    assert set(placed) == set(config["interfaces"])
    for name, values in config["interfaces"].items():
        np.testing.assert_allclose(placed[name], values["point"], atol=1e-12)
        assert values["point"][2] == 0.0
    assert result.reduce_report["max_error_below_band"] < 1e-6
    for direction in ("lateral", "vertical"):
        values = [result.ride["sperling"][direction][p] for p in ("leading", "middle", "rear")]
        assert all(0.5 < v < 5.0 for v in values)  # Sperling's scale: 1 very good .. 4.5 unfit
    assert result.reduce_report["full_frequencies_hz"][0] == pytest.approx(6.049301, rel=1e-6)
