"""Sparse eigen-solvers for a large shell carbody: all free-free modes below a cutoff (default 50 Hz).

    python benchmarks/bench_eigensolvers.py [--quick] [--nodes 50000,150000,600000]
        [--solvers superlu,pardiso,lobpcg,sliced] [--cutoff 50] [--window-memory-gb 3]
        [--max-memory-gb 12] [--timeout 1800] [--top-window auto|yes|no] [--json]
    python benchmarks/bench_eigensolvers.py --study block-solves --nodes 150000
    python benchmarks/bench_eigensolvers.py --study windows --nodes 150000 [--windows 24:49,24:38,30:44] [--tols 1e-10,1e-8]

Model: the parametric carbody as MITC4 quad shells (``flexcar.fem.shell_carbody``, 6 DOF per node),
meshed at the element size that gives about the requested node count; every solver of one size
gets the same mesh (same element size, deterministic generator).

Candidates, each in its own subprocess (peak memory = the child's ``VmHWM`` from
``/proc/self/status``, native allocations of SuperLU / MKL / ARPACK included):

- ``superlu``: scipy's SuperLU in symmetric mode (minimum degree on A^T + A, diagonal pivots),
  Sturm count from the signs of diag(U), ARPACK shift-invert Lanczos about sigma = -(2 pi 1 Hz)^2;
- ``pardiso``: MKL PARDISO (pypardiso), nested-dissection ordering: LDL^T of K - (2 pi f_c)^2 M for
  the Sturm count, Cholesky of K - sigma M for the same Lanczos iteration;
- ``lobpcg``: scipy's LOBPCG on K - sigma M with M, preconditioned by a pyamg smoothed-aggregation
  V-cycle (near-null space: the six rigid-body fields per node), as many vectors as the direct
  solvers found modes (it has no count of its own);
- ``sliced``: :func:`flexcar.fem.modes.free_free_modes_sliced` with PARDISO (one METIS ordering,
  an LDL^T per shift, Lanczos windows whose arrays stay within ``--window-memory-gb`` GiB, finished
  windows' shapes on disk; ``--top-window`` whether a window runs at the cutoff on the Sturm
  count's factorisation: ``auto``, the solver's choice, ``yes`` or ``no``, to compare the two).

Each case reports wall time (count + factorisation + Lanczos, mesh and assembly excluded, listed
apart), peak memory of the whole child (assembly included) and per phase (VmHWM reset through
``/proc/self/clear_refs`` before the count, the factorisation and the Lanczos run), modes found below the
cutoff, and the largest relative frequency difference from the first direct solver of that size.
The ``sliced`` case appends to each of the solver's progress lines (every factorisation and every
window) the resident memory then (VmRSS) and the peak since the line before (VmHWM, reset after
each line), so a window whose arrays grow shows by line; the JSON record keeps them
(``memory_trace``).
The slope is the least-squares exponent p of time ~ nodes^p over the sizes a solver ran. The
``sliced`` table adds the windows, factorisations, factor solves, CPU time, the load average at
the start and end of the case and where the memory goes.

A case is skipped at the larger sizes once it is clearly out: it ran over ``--timeout`` (lobpcg:
over 10 x the direct solver's time at that size), over ``--max-memory-gb`` (the child is killed
by the watchdog), or (lobpcg) did not converge.

Studies on one mesh (``--nodes``), for the settings of the spectrum slicing:

- ``block-solves``: one LDL^T of K - sigma M inside the band, then the time per column of PARDISO
  solves with 1, 4, 8, 16, 32 and 64 right-hand sides in one call against single solves (what a
  block Lanczos would gain per vector);
- ``windows``: one window at 0.6 x the cutoff, ARPACK shift-invert runs for the given
  ``k:ncv`` pairs and tolerances: factor solves, time and the span covered (the solves per mode
  decide the window's basis size).

The machine is shared: compare figures of one run (old and new in the same session, close
together, with the load average each run prints); the measured series are in the project's
closing notes. Figures belong to the run that printed them.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

QUICK_NODES = (5_000, 15_000, 40_000)
FULL_NODES = (50_000, 150_000, 600_000)


def _vm(field: str) -> float:
    """A /proc/self/status memory field (VmHWM, VmRSS) in GiB (the kB of the file / 2^20)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 2**20
    return float("nan")


def _reset_peak() -> None:
    """Reset VmHWM to the current resident size (Linux: write 5 to /proc/self/clear_refs), so the
    next reading is the peak of one phase."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        pass


def run_case(nodes: int, solver: str, cutoff: float, n_modes: int | None, out: Path, budget_gb: float = 3.0,
             tol: float = 1e-8, top_window: bool | None = None) -> None:
    """Child: build, assemble, solve; write a JSON record (and the frequencies) to ``out``."""
    import scipy.sparse as sp

    from flexcar.fem.modes import count_modes_below, free_free_modes, lanczos_basis_size
    from flexcar.fem.linear_solvers import factorize_shifted
    from flexcar.fem.shell_carbody import build_shell_carbody, element_size_for_nodes
    from flexcar.fem.shell_model import assemble_shell_system

    rec = {"target_nodes": nodes, "solver": solver}
    t0 = time.perf_counter()
    h = element_size_for_nodes(nodes)
    mesh, config = build_shell_carbody(h)
    system = assemble_shell_system(mesh, config)
    K, M, coordinates = system.K, system.M, system.node_coordinates
    del mesh, system  # keep K, M and the nodes only
    rec.update(element_size_m=h, nodes=int(coordinates.shape[0]), dofs=int(K.shape[0]), nnz_K=int(K.nnz),
               time_build_s=time.perf_counter() - t0, peak_gb_after_assembly=_vm("VmHWM"))
    print(f"[{solver} {rec['nodes']} nodes] assembled in {rec['time_build_s']:.1f} s, {rec['peak_gb_after_assembly']:.2f} GiB", file=sys.stderr, flush=True)
    shift_hz = 1.0
    sigma = -((2 * np.pi * shift_hz) ** 2)
    rec["load_start"] = os.getloadavg()[0]
    t1 = time.perf_counter()
    c1 = time.process_time()  # CPU time of all the process's threads (MKL's included)
    if solver == "sliced":
        from flexcar.fem.linear_solvers import ShiftedPencil
        from flexcar.fem.modes import free_free_modes_sliced

        _reset_peak()
        pencil = ShiftedPencil(K, M, solver="pardiso")
        del K  # only its upper triangle (in the pencil) is needed from here on
        rec["time_pencil_s"] = time.perf_counter() - t1
        trace: list = []  # per progress line: resident memory now and the peak since the line before

        def say(m):
            # VmRSS now (the window's arrays mostly freed again) and VmHWM since the previous line
            # (the peak of the factorisation or Lanczos run it reports), then VmHWM reset
            rss, hwm = _vm("VmRSS"), _vm("VmHWM")
            trace.append({"line": m, "rss_gb": rss, "peak_gb": hwm})
            print(f"[sliced] {m} | RSS {rss:.2f} GiB, peak since the last line {hwm:.2f} GiB", file=sys.stderr, flush=True)
            _reset_peak()
        f, phi, info = free_free_modes_sliced(pencil, M, cutoff, solver="pardiso", tol=tol, memory_bytes=budget_gb * 2**30,
                                              out_of_core=True, progress=say, **({} if top_window is None else {"top_window": top_window}))
        t4 = time.perf_counter()
        below = int(info["below_cutoff"])
        windows = info["windows"]
        n_dof = M.shape[0]
        rec.update(
            time_count_s=info["time_count_s"], time_factor_s=sum(w["time_factor_s"] for w in windows),
            time_lanczos_s=sum(w["time_lanczos_s"] for w in windows), converged=True, n_windows=len(windows),
            top_window=info.get("top_window"), top_window_plan=info.get("top_window_plan"),
            n_factorisations=info.get("factorisations", len(info["sturm_checks"]) + 1), window_k=[w["k"] for w in windows],
            solves=info.get("solves"),
            sturm_count=int(info["sturm_checks"][-1]["sturm_count"]), sturm_ok=all(c["sturm_count"] == c["found_below"] for c in info["sturm_checks"]),
            max_seam_cross=info["max_seam_cross_orthogonality"], factor_nonzeros=info.get("factor_nonzeros"),
            factor_values_gb=8.0 * info.get("factor_nonzeros", 0) / 2**30, pardiso_memory_gb=info.get("pardiso_memory_gb"),
            pencil_gb=info["pencil_gb"], window_arrays_gb=max(8.0 * (w["ncv"] + w["k"] + w.get("deflated", 0)) * n_dof for w in windows) / 2**30,
            modes_gb=8.0 * n_dof * below / 2**30, memory_budget_gb=budget_gb, tol=tol, memory_trace=trace,
            peak_gb_lanczos=max([_vm("VmHWM")] + [t["peak_gb"] for t in trace]),
        )
        del phi
    elif solver in ("superlu", "pardiso"):
        _reset_peak()
        below = count_modes_below(K, M, cutoff, solver=solver) - 6
        rec["peak_gb_count"] = _vm("VmHWM")
        t2 = time.perf_counter()
        print(f"[{solver}] {below} elastic modes below {cutoff} Hz (Sturm count {t2 - t1:.1f} s)", file=sys.stderr, flush=True)
        _reset_peak()
        factor = factorize_shifted(K, M, sigma, solver=solver)
        rec["peak_gb_factor"] = _vm("VmHWM")
        t3 = time.perf_counter()
        print(f"[{solver}] factorisation of K - sigma M {t3 - t2:.1f} s, phase peak {rec['peak_gb_factor']:.2f} GiB "
              f"(count phase {rec['peak_gb_count']:.2f} GiB)", file=sys.stderr, flush=True)
        rec["factor_nonzeros"] = int(factor.fill_in)
        if solver == "pardiso":
            rec["pardiso_memory_gb"] = factor.peak_memory_kb / 2**20
        ncv = lanczos_basis_size(K.shape[0], below + 6)
        rec["lanczos_basis"] = ncv or 2 * (below + 6) + 1
        del K  # not applied by the shift-invert Lanczos (flexcar.fem.linear_solvers.shift_invert_eigsh)
        _reset_peak()
        f, phi = free_free_modes(None, M, below, shift_hz=shift_hz, tol=1e-10, factor=factor, ncv=ncv)
        rec["peak_gb_lanczos"] = _vm("VmHWM")
        t4 = time.perf_counter()
        rec.update(time_count_s=t2 - t1, time_factor_s=t3 - t2, time_lanczos_s=t4 - t3, converged=True)
    else:
        import pyamg
        import scipy.sparse.linalg as spla

        from flexcar.fem.shell_model import rigid_body_modes_6dof

        below = int(n_modes)
        k_shift = (K - sigma * M).tocsr()
        ml = pyamg.smoothed_aggregation_solver(sp.bsr_matrix(k_shift, blocksize=(6, 6)), B=rigid_body_modes_6dof(coordinates),
                                               max_coarse=2000)
        t2 = time.perf_counter()
        rng = np.random.default_rng(0)
        x0 = rng.standard_normal((K.shape[0], below + 6 + 10))  # 10 guard vectors: the highest wanted ones converge too
        values, vectors, history = spla.lobpcg(k_shift, x0, B=M, M=ml.aspreconditioner(), largest=False, tol=1e-8, maxiter=300,
                                               retResidualNormsHistory=True)
        t3 = time.perf_counter()
        values = np.sort(values) + sigma
        freqs = np.sign(values) * np.sqrt(np.abs(values)) / (2 * np.pi)
        f = freqs[6 : 6 + below]
        res = np.asarray(history[-1])[: below + 6]
        rec.update(time_count_s=0.0, time_factor_s=t2 - t1, time_lanczos_s=t3 - t2, lobpcg_iterations=len(history),
                   lobpcg_max_residual=float(np.max(res)), converged=bool(np.max(res) < 1e-6), amg_levels=len(ml.levels))
    rec["load_end"] = os.getloadavg()[0]
    phase_peaks = [rec.get(k, 0.0) for k in ("peak_gb_after_assembly", "peak_gb_count", "peak_gb_factor", "peak_gb_lanczos")]
    rec.update(time_solve_s=time.perf_counter() - t1, cpu_solve_s=time.process_time() - c1, peak_gb=max(phase_peaks + [_vm("VmHWM")]), modes_below_cutoff=int(np.sum(f < cutoff)), n_modes=int(below))
    np.save(out.with_suffix(".npy"), np.asarray(f))
    out.write_text(json.dumps(rec))


def _watch(proc: subprocess.Popen, limit_gb: float, state: dict) -> None:
    """Kill the child when its resident memory passes ``limit_gb`` GiB (2^30 bytes; records the peak seen)."""
    status = Path(f"/proc/{proc.pid}/status")
    while proc.poll() is None:
        try:
            for line in status.read_text().splitlines():
                if line.startswith("VmRSS:"):
                    rss = int(line.split()[1]) / 2**20
                    state["rss_peak"] = max(state.get("rss_peak", 0.0), rss)
                    if rss > limit_gb:
                        state["killed"] = f"memory > {limit_gb} GiB"
                        proc.kill()
        except (FileNotFoundError, ProcessLookupError):
            break
        time.sleep(0.5)


def run_parent(args) -> int:
    nodes_list = [int(float(n)) for n in args.nodes.split(",")] if args.nodes else list(QUICK_NODES if args.quick else FULL_NODES)
    solvers = [s.strip() for s in args.solvers.split(",")]
    bad = [s for s in solvers if s not in ("superlu", "pardiso", "lobpcg", "sliced")]
    if bad:
        print(f"--solvers: {bad[0]!r} not among superlu, pardiso, lobpcg, sliced", file=sys.stderr)
        return 2
    records, out_of_race = [], {}
    tmp = Path(tempfile.mkdtemp(prefix="bench_eigensolvers_"))
    for nodes in nodes_list:
        reference, ref_solver, n_modes, reference_time = None, None, None, None
        for solver in solvers:
            if solver in out_of_race:
                records.append({"target_nodes": nodes, "solver": solver, "skipped": out_of_race[solver]})
                continue
            if solver == "lobpcg" and n_modes is None:
                records.append({"target_nodes": nodes, "solver": solver, "skipped": "needs the mode count of a direct solver"})
                continue
            out = tmp / f"{solver}_{nodes}.json"
            cmd = [sys.executable, __file__, "--case", "--nodes", str(nodes), "--solvers", solver, "--cutoff", str(args.cutoff),
                   "--out", str(out), "--window-memory-gb", str(args.window_memory_gb), "--tol", str(args.tol),
                   "--top-window", args.top_window] + (["--n-modes", str(n_modes)] if n_modes else [])
            print(f"== {solver} at ~{nodes} nodes", file=sys.stderr, flush=True)
            # an iterative candidate gets 10x the direct solver's time at this size (at least 60 s):
            # slower than that it is out whatever it would reach
            timeout = args.timeout if solver != "lobpcg" else min(args.timeout, max(60.0, 10.0 * reference_time))
            proc = subprocess.Popen(cmd, stdout=sys.stderr, stderr=sys.stderr)
            state: dict = {}
            watcher = threading.Thread(target=_watch, args=(proc, args.max_memory_gb, state), daemon=True)
            watcher.start()
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
                state["killed"] = f"time > {timeout:.0f} s" + (f" (10 x {ref_solver})" if solver == "lobpcg" else "")
            watcher.join(timeout=2)
            if state.get("killed") or proc.returncode != 0 or not out.exists():
                why = state.get("killed") or f"exit {proc.returncode}"
                records.append({"target_nodes": nodes, "solver": solver, "failed": why, "rss_peak_gb": state.get("rss_peak")})
                out_of_race[solver] = f"out at {nodes} nodes ({why})"
                continue
            rec = json.loads(out.read_text())
            f = np.load(out.with_suffix(".npy"))
            if reference is None and solver != "lobpcg":
                reference, ref_solver, n_modes, reference_time = f, solver, rec["n_modes"], rec["time_solve_s"]
            if reference is not None and f.size == reference.size:
                rec["max_rel_diff"] = float(np.max(np.abs(f / reference - 1.0)))
                rec["compared_with"] = ref_solver
            elif reference is not None:
                rec["max_rel_diff"] = None
                rec["compared_with"] = f"{ref_solver}: {f.size} against {reference.size} modes"
            if solver == "lobpcg" and not rec.get("converged"):
                out_of_race[solver] = f"not converged at {nodes} nodes (residual {rec['lobpcg_max_residual']:.1e})"
            records.append(rec)
            print(json.dumps(rec), file=sys.stderr, flush=True)
    for solver in solvers:  # slope of log time against log nodes
        ok = [r for r in records if r["solver"] == solver and "time_solve_s" in r]
        slope = float(np.polyfit(np.log([r["nodes"] for r in ok]), np.log([r["time_solve_s"] for r in ok]), 1)[0]) if len(ok) >= 2 else None
        mem_slope = float(np.polyfit(np.log([r["nodes"] for r in ok]), np.log([r["peak_gb"] for r in ok]), 1)[0]) if len(ok) >= 2 else None
        for r in ok:
            r["slope"] = slope
            r["memory_slope"] = mem_slope
    load = os.getloadavg()
    if args.json:
        print(json.dumps({"cutoff_hz": args.cutoff, "load_average": load, "cases": records}))
        return 0
    print(f"all free-free modes below {args.cutoff:g} Hz, shell carbody (MITC4); load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print("times in s (count: Sturm count, factor: Cholesky of K - sigma M, lanczos: ARPACK); memory: peak of the"
          " child, then per phase (assembly, count, factor, lanczos), GiB")
    head = (f"{'nodes':>8} {'DOF':>9} {'solver':>8} {'time s':>8} {'count':>6} {'factor':>7} {'lanczos':>8} "
            f"{'peak GiB':>8} {'asm':>7} {'count':>7} {'factor':>7} {'lanczos':>7} {'modes':>6} {'max rel diff':>13} {'slope':>6}")
    print(head)
    for r in records:
        if "time_solve_s" not in r:
            print(f"{r['target_nodes']:>8} {'':>9} {r['solver']:>8}  {r.get('failed') or r.get('skipped')}")
            continue
        if "compared_with" not in r or r["compared_with"] == r["solver"]:
            diff = "reference"
        else:
            diff = "n/a" if r.get("max_rel_diff") is None else f"{r['max_rel_diff']:.1e}"
        slope = "-" if r.get("slope") is None else f"{r['slope']:.2f}"
        gb = [r.get(k) for k in ("peak_gb_after_assembly", "peak_gb_count", "peak_gb_factor", "peak_gb_lanczos")]
        gb_text = " ".join("      -" if v is None else f"{v:>7.2f}" for v in gb)
        print(f"{r['nodes']:>8} {r['dofs']:>9} {r['solver']:>8} {r['time_solve_s']:>8.1f} {r['time_count_s']:>6.1f} {r['time_factor_s']:>7.1f} "
              f"{r['time_lanczos_s']:>8.1f} {r['peak_gb']:>8.2f} {gb_text} {r['modes_below_cutoff']:>6} {diff:>13} {slope:>6}")
    sliced = [r for r in records if r["solver"] == "sliced" and "time_solve_s" in r]
    if sliced:
        print("\nspectrum slicing (PARDISO, one METIS ordering, LDL^T per shift, window Lanczos arrays within "
              f"{sliced[0]['memory_budget_gb']:g} GiB, finished windows on disk): where the time and memory go")
        print(f"{'nodes':>8} {'DOF':>9} {'modes':>5} {'Sturm':>5} {'ok':>3} {'win':>3} {'LDLs':>4} {'solves':>6} {'time s':>7} {'count':>6} "
              f"{'factors':>7} {'lanczos':>7} {'cpu s':>7} {'peak':>6} {'factor':>6} {'PARDISO':>7} {'pencil':>6} {'window':>6} {'modes':>6} "
              f"{'load':>9} {'t slope':>7} {'m slope':>7}")
        for r in sliced:
            mem = " ".join(f"{r[k]:>6.2f}" if r.get(k) is not None else "     -" for k in ("factor_values_gb",))
            print(f"{r['nodes']:>8} {r['dofs']:>9} {r['modes_below_cutoff']:>5} {r['sturm_count'] - 6:>5} {'yes' if r['sturm_ok'] else 'NO':>3} "
                  f"{r['n_windows']:>3} {r['n_factorisations']:>4} {r.get('solves') or 0:>6} {r['time_solve_s']:>7.1f} {r['time_count_s']:>6.1f} {r['time_factor_s']:>7.1f} "
                  f"{r['time_lanczos_s']:>7.1f} {r.get('cpu_solve_s', float('nan')):>7.1f} {r['peak_gb']:>6.2f} {mem} "
                  f"{r.get('pardiso_memory_gb') or float('nan'):>7.2f} "
                  f"{r['pencil_gb']:>6.2f} {r['window_arrays_gb']:>6.2f} {r['modes_gb']:>6.2f} "
                  f"{r['load_start']:>4.1f}-{r['load_end']:<4.1f} {r['slope'] if r['slope'] is not None else float('nan'):>7.2f} "
                  f"{r['memory_slope'] if r['memory_slope'] is not None else float('nan'):>7.2f}")
        print("cpu s = CPU time of the case's threads over the span of time s; "
              "GiB: peak = VmHWM of the case (assembly included); factor = 8 B x the factor's non-zeros; PARDISO = its "
              "reported peak (iparm 15-17); pencil = triangles of K and M on one pattern; window = the largest window's "
              "ARPACK basis + Ritz vectors + deflated vectors; LDLs = factorisations (count included); solves = factor solves of the Lanczos runs; modes = all shapes (written to disk, not resident); Sturm = elastic count "
              "at the cutoff; ok: every shift's count equals the modes found below it")
    return 0


def _study_system(nodes: int):
    """The mesh of ``nodes`` nodes assembled: (M as csr, the PARDISO pencil of K and M)."""
    import scipy.sparse as sp

    from flexcar.fem.linear_solvers import ShiftedPencil
    from flexcar.fem.shell_carbody import build_shell_carbody, element_size_for_nodes
    from flexcar.fem.shell_model import assemble_shell_system

    mesh, config = build_shell_carbody(element_size_for_nodes(nodes))
    system = assemble_shell_system(mesh, config)
    M = sp.csr_matrix(system.M)
    pencil = ShiftedPencil(system.K, M, solver="pardiso")
    print(f"{mesh.n_nodes} nodes, {M.shape[0]} DOF; load average {os.getloadavg()[0]:.2f}", flush=True)
    return M, pencil


def run_study(args) -> int:
    """``--study block-solves`` or ``--study windows`` (module docstring); prints its figures."""
    from flexcar.fem.linear_solvers import shift_invert_eigsh

    nodes = int(float(args.nodes or 150_000))
    M, pencil = _study_system(nodes)
    shift_hz = 0.6 * args.cutoff
    shift = (2 * np.pi * shift_hz) ** 2
    t = time.perf_counter()
    factor = pencil.factorize(shift)
    print(f"LDL^T of K - sigma M at {shift_hz:g} Hz: {time.perf_counter() - t:.1f} s, {factor.negative_pivots()} eigenvalues below",
          flush=True)
    n = M.shape[0]
    if args.study == "block-solves":
        rng = np.random.default_rng(0)
        rhs = np.asfortranarray(rng.standard_normal((n, 64)))
        factor.solve(rhs[:, 0])  # first solve (PARDISO's solve work space)
        best: dict[int, float] = {}
        for _repeat in range(2):
            t = time.perf_counter()
            for j in range(8):
                factor.solve(rhs[:, j])
            best[1] = min(best.get(1, np.inf), (time.perf_counter() - t) / 8)
            for b in (4, 8, 16, 32, 64):
                t = time.perf_counter()
                factor.solve(rhs[:, :b])
                best[b] = min(best.get(b, np.inf), (time.perf_counter() - t) / b)
        print(f"{'rhs':>4} {'ms per column':>14} {'gain':>6}   (best of 2; load average {os.getloadavg()[0]:.2f})")
        for b, sec in best.items():
            print(f"{b:>4} {sec * 1e3:>14.1f} {best[1] / sec:>6.2f}")
        return 0
    pairs = [tuple(int(v) for v in p.split(":")) for p in args.windows.split(",")]
    tols = [float(v) for v in args.tols.split(",")]
    print(f"{'k':>4} {'ncv':>4} {'tol':>8} {'solves':>6} {'time s':>7} {'span Hz':>16} {'max rel diff':>12} {'load':>5}")
    reference: dict[int, np.ndarray] = {}
    for k, ncv in pairs:
        for tol in tols:
            stats: dict = {}
            t = time.perf_counter()
            values, vectors = shift_invert_eigsh(None, M, k, shift=shift, factor=factor, tol=tol, ncv=ncv, stats=stats)
            dt = time.perf_counter() - t
            del vectors
            f = np.sqrt(np.abs(values)) / (2 * np.pi)
            ref = reference.setdefault(k, f)
            print(f"{k:>4} {ncv:>4} {tol:>8.0e} {stats['solves']:>6} {dt:>7.1f} {f[0]:>7.2f}-{f[-1]:<8.2f} "
                  f"{np.max(np.abs(f / ref - 1)):>12.1e} {os.getloadavg()[0]:>5.2f}", flush=True)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help=f"small sizes {QUICK_NODES} instead of {FULL_NODES}")
    p.add_argument("--nodes", default=None, help="comma-separated target node counts")
    p.add_argument("--solvers", default="superlu,pardiso,lobpcg")
    p.add_argument("--cutoff", type=float, default=50.0, help="Hz")
    p.add_argument("--max-memory-gb", type=float, default=12.0, help="GiB (2^30 bytes) of resident memory per case (watchdog)")
    p.add_argument("--timeout", type=float, default=1800.0, help="s per case")
    p.add_argument("--window-memory-gb", type=float, default=3.0,
                   help="sliced: GiB (2^30 bytes) for one window's Lanczos arrays (basis, Ritz vectors, deflated vectors), sets the window size")
    p.add_argument("--tol", type=float, default=1e-8,
                   help="sliced: ARPACK's relative tolerance (1e-8, what flexcar.fem.reduction uses: eigenvalues to <= ~1e-8 relative)")
    p.add_argument("--top-window", choices=("auto", "yes", "no"), default="auto",
                   help="sliced: a window at the cutoff on the Sturm count's factorisation (auto: when it saves a factorisation "
                        "and the time of the modes it finds above the cutoff is below that of one factorisation)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--study", choices=("block-solves", "windows"), default=None, help="a study on one mesh instead (module docstring)")
    p.add_argument("--windows", default="24:49,24:38,30:44", help="--study windows: k:ncv pairs")
    p.add_argument("--tols", default="1e-10,1e-8", help="--study windows: ARPACK tolerances")
    p.add_argument("--case", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--out", default=None, help=argparse.SUPPRESS)
    p.add_argument("--n-modes", type=int, default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if not 0 < args.cutoff < 1e4:
        print(f"--cutoff: {args.cutoff} outside (0, 10000) Hz", file=sys.stderr)
        return 2
    if args.study:
        return run_study(args)
    if args.case:
        run_case(int(args.nodes), args.solvers, args.cutoff, args.n_modes, Path(args.out), args.window_memory_gb, args.tol,
                 {"auto": None, "yes": True, "no": False}[args.top_window])
        return 0
    return run_parent(args)


if __name__ == "__main__":
    sys.exit(main())
