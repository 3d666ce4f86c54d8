"""Free-free modal analysis of the FE model: K phi = omega^2 M phi, phi^T M phi = 1.

The free-free stiffness is singular (six rigid-body modes), so the Lanczos iteration runs on the
shifted, inverted pencil (K - sigma M)^-1 M with a small *negative* shift sigma = -(2 pi f_s)^2:
K - sigma M = K + |sigma| M is positive definite and factorises without pivoting, and the
eigenvalues nearest the shift (the rigid modes and the low elastic modes) converge first
(Ericsson & Ruhe, Math. Comp. 35, 1980; ARPACK users' guide, mode 3). The factorisation uses
SuperLU with a symmetric ordering (``flexcar.fem.linear_solvers``): with scipy's default COLAMD
ordering the same solve is an order of magnitude slower [ref:flexcar-fe-prototype#6]. Large
models (from ``AUTO_PARDISO_MIN_DOFS`` DOF) use MKL PARDISO when ``pypardiso`` is installed
(``solver="auto"``, :func:`flexcar.fem.linear_solvers.factorize`).

"All modes below f_max": :func:`free_free_modes_below` counts them first with one LDL^T of
K - (2 pi f_max)^2 M (Sylvester's law of inertia, the Sturm sequence check; Bathe, Finite Element
Procedures, 2nd ed., sec. 11.4.3), then solves for exactly that many with
:func:`free_free_modes_sliced`: one Lanczos run over the whole band when its basis fits the memory
budget, else spectrum slicing (windows along the spectrum, each with its own shift and a small
basis, every window and the whole band checked against Sturm counts).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from flexcar.errors import FlexcarInputError, check_range

__all__ = ["free_free_modes", "free_free_modes_below", "free_free_modes_sliced", "count_modes_below", "lanczos_basis_size",
           "window_size_for_memory", "mend_seam", "rigid_body_modes", "rigid_body_fields"]


def free_free_modes(
    K: sp.spmatrix,
    M: sp.spmatrix,
    n_modes: int,
    *,
    n_rigid: int = 6,
    shift_hz: float = 1.0,
    rigid_limit_hz: float = 0.5,
    tol: float = 0.0,
    return_rigid: bool = False,
    factor=None,
    solver: str = "auto",
    ncv: int | None = None,
):
    """Lowest ``n_modes`` elastic free-free modes (the one free-free eigen-solver of flexcar.fem).

    Returns ``frequencies_hz`` (n_modes,) ascending and ``shapes`` (ndof, n_modes), mass-normalised
    (phi^T M phi = 1). The rigid-body modes (``n_rigid``, frequency below ``rigid_limit_hz``) are
    dropped; with ``return_rigid=True`` a third item holds the rigid-body frequencies found (a check
    of the model: they must be ~0). Fewer than ``n_rigid`` near-zero modes is reported as an error
    (the model is constrained somewhere), more as well (a mechanism or a disconnected mesh).
    ``factor``: a :class:`~flexcar.fem.linear_solvers.SymmetricFactor` of K - sigma M from an
    earlier call with the same shift (repeated solves; ``K`` may then be None, which lets a caller
    free it before the Lanczos run); ``tol``: ARPACK's relative accuracy
    (0 = machine precision; 1e-10 leaves frequency errors ~5e-11 and converges faster);
    ``solver``: the sparse factorisation, ``"auto"``, ``"superlu"`` or ``"pardiso"``
    (:func:`flexcar.fem.linear_solvers.factorize`); ``ncv``: ARPACK's Lanczos basis size.
    """
    from flexcar.fem.linear_solvers import factorize_shifted, shift_invert_eigsh

    n_modes = int(n_modes)
    if n_modes < 1:
        raise FlexcarInputError("n_modes", n_modes, ">= 1")
    if K is None and factor is None:
        raise FlexcarInputError("K", None, "a stiffness matrix (it may be None only with a factor of K - sigma M)")
    ndof = M.shape[0]
    if n_modes + n_rigid >= ndof:
        raise FlexcarInputError("n_modes", n_modes, f"< {ndof - n_rigid} (DOF count minus rigid modes)")
    check_range("shift_hz", shift_hz, 0, np.inf, low_inclusive=False, unit="Hz")
    sigma = -((2 * np.pi * shift_hz) ** 2)
    K = None if K is None else sp.csr_matrix(K)
    M = sp.csr_matrix(M)
    if factor is None:
        factor = factorize_shifted(K, M, sigma, solver=solver)
    values, vectors = shift_invert_eigsh(K, M, n_modes + n_rigid, shift=sigma, factor=factor, tol=tol, ncv=ncv)
    order = np.argsort(values)
    if not np.array_equal(order, np.arange(order.size)):
        values, vectors = values[order], vectors[:, order]
    freqs = np.sqrt(np.abs(values)) / (2 * np.pi) * np.sign(values)
    rigid = np.abs(freqs) < rigid_limit_hz
    if rigid.sum() != n_rigid:
        raise FlexcarInputError(
            "free-free model", f"{int(rigid.sum())} modes below {rigid_limit_hz} Hz",
            f"exactly {n_rigid} rigid-body modes",
            "fewer: the model is constrained; more: a mechanism or disconnected parts (check the mesh)",
        )
    elastic = ~rigid
    f = freqs[elastic]
    # the rigid modes are the lowest n_rigid (ascending values): the elastic ones a column slice,
    # a view rather than an n x k copy (a large model's largest array)
    phi = vectors[:, n_rigid:] if not rigid[n_rigid:].any() else vectors[:, elastic]
    # ARPACK returns M-orthonormal vectors; normalise again against round-off, in column chunks
    # (no n x k temporary) and in place
    norms = np.empty(phi.shape[1])
    for j in range(0, phi.shape[1], 8):
        block = phi[:, j : j + 8]
        norms[j : j + 8] = np.sqrt(np.einsum("ij,ij->j", block, M @ block))
    phi /= norms
    if return_rigid:
        return f, phi, freqs[rigid]
    return f, phi


def count_modes_below(K: sp.spmatrix, M: sp.spmatrix, frequency_hz: float, solver: str = "auto") -> int:
    """Number of eigenvalues omega^2 < (2 pi f)^2 of K phi = omega^2 M phi (rigid modes included):
    the negative pivots of K - (2 pi f)^2 M = L D L^T (Sylvester's law of inertia; Parlett, The
    Symmetric Eigenvalue Problem, sec. 3.3). PARDISO's pivoting LDL^T when ``solver`` resolves to
    it, else SuperLU with diagonal pivots; an error if neither gives an exact count."""
    from flexcar.fem.linear_solvers import factorize_shifted

    check_range("frequency_hz", frequency_hz, 0, np.inf, low_inclusive=False, unit="Hz")
    shift = (2.0 * np.pi * frequency_hz) ** 2
    factor = factorize_shifted(K, M, shift, solver=solver, positive_definite=False)
    count = factor.negative_pivots()
    if hasattr(factor, "release"):
        factor.release()
    if count is None and factor.solver == "pardiso":  # perturbed pivots: try SuperLU's diagonal pivots
        count = factorize_shifted(K, M, shift, solver="superlu").negative_pivots()
    if count is None:
        raise FlexcarInputError("Sturm count", f"{frequency_hz} Hz", "a shift where the LDL^T needs no off-diagonal or perturbed pivots",
                                "move the cutoff frequency slightly (it may sit on an eigenvalue)")
    return int(count)


def lanczos_basis_size(n_dofs: int, n_wanted: int, memory_bytes: float = 2e9) -> int | None:
    """ARPACK's Lanczos basis size: its default 2 k + 1 while that basis (n x ncv doubles) stays
    below ``memory_bytes``, else k + max(30, k / 3): on the shell carbody the smaller basis took no
    more factor solves than the default (benchmarks/bench_eigensolvers.py) and saves
    n x (k + 1 - max(30, k / 3)) doubles."""
    if n_dofs * (2 * n_wanted + 1) * 8 <= memory_bytes:
        return None
    return int(min(n_dofs - 1, n_wanted + max(30, n_wanted // 3)))


def window_size_for_memory(n_dofs: int, memory_bytes: float) -> int:
    """Largest number k of eigenpairs one shift-invert Lanczos run with ARPACK's default basis may
    ask for when its arrays stay within ``memory_bytes``: ncv = 2 k + 1 vectors (Lehoucq, Sorensen
    & Yang, ARPACK Users' Guide, sec. 4.3) plus the k Ritz vectors it returns, all n-vectors of
    doubles: (3 k + 1) n 8 bytes. At least 4. :func:`free_free_modes_sliced` solves the band in
    one such run when it holds at most this many modes (windows, with a smaller basis, otherwise)."""
    return int(max(4, (memory_bytes / (8.0 * n_dofs) - 1.0) // 3))


def _extra_basis(k: int) -> int:
    """Lanczos basis size minus k for a window: max(14, k / 2). On the shell carbody (k = 24,
    900 k DOF) ncv = k + 14 took 67 solves against 76 with ARPACK's default 2 k + 1 and 94 for
    k = 30 with ncv = 44 (benchmarks/bench_eigensolvers.py --study windows)."""
    return max(14, k // 2)


#: where a window's shift sits in its expected span of new eigenvalues: a third of them below it
#: keeps 2 h + 4 <= k (the run reaches down to the covered top) with a margin for the density
#: estimate, so that the shift rarely has to move down (another factorisation: on the 900 k-DOF
#: carbody a share of 0.36 moved one shift of five, 1/3 none), and the run's reach below the
#: covered top, about k / 3 modes at an even density, stays within the deflated vectors
_SHIFT_FRACTION = 1.0 / 3.0


def _deflated_columns(k: int) -> int:
    """Known eigenvectors deflated from a window of k: the run reaches below the covered top by
    about (1 - 2 _SHIFT_FRACTION) k = k / 3 modes (even density); k / 3 + 3 leaves a margin
    (known modes reached beyond them are found again and dropped, which costs only their share of
    the run)."""
    return k // 3 + 3


def _window_modes(n_dofs: int, memory_bytes: float, deflated: bool) -> int:
    """Largest k whose window arrays fit ``memory_bytes``: ARPACK's basis k + max(14, k / 2),
    the k Ritz vectors it returns, its 3 work vectors and (``deflated``) the k / 3 + 3 deflated
    known vectors, all n-vectors of doubles. At least 4."""
    columns = memory_bytes / (8.0 * n_dofs)
    k = 4
    while (k + 1) + (k + 1 + _extra_basis(k + 1)) + 3 + (_deflated_columns(k + 1) if deflated else 0) <= columns:
        k += 1
    return k


class _ModeStore:
    """Accepted eigenpairs in ascending order, in RAM or (``path`` given) appended column by column
    to a raw float64 file that is mapped (``np.memmap``, Fortran order: one mode contiguous) at
    the end. Written with plain file writes, so a finished window's vectors leave the process's
    resident memory (only the page cache holds them until the kernel writes them out)."""

    def __init__(self, n: int, directory: str | None):
        import os
        import tempfile

        self.n = n
        self.values: list[float] = []
        self._blocks: list[np.ndarray] = []
        self._file = None
        if directory is not None:
            self._dir = tempfile.mkdtemp(prefix="flexcar_modes_", dir=directory)
            self._path = os.path.join(self._dir, "modes.f64")
            self._file = open(self._path, "wb")

    def append(self, values: np.ndarray, vectors: np.ndarray) -> None:
        if values.size == 0:
            return
        self.values.extend(float(v) for v in values)
        if self._file is None:
            self._blocks.append(np.array(vectors, order="F", copy=True))
            return
        for j in range(vectors.shape[1]):
            self._file.write(np.ascontiguousarray(vectors[:, j]).tobytes())

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        import os

        values = np.asarray(self.values)
        if self._file is None:
            if not self._blocks:
                return values, np.zeros((self.n, 0), order="F")
            out = np.empty((self.n, values.size), order="F")
            j = 0
            for b in self._blocks:
                out[:, j : j + b.shape[1]] = b
                j += b.shape[1]
            self._blocks = []
            return values, out
        self._file.close()
        # mapped, then unlinked: the file's blocks are freed when the array is garbage-collected
        out = np.memmap(self._path, dtype=np.float64, mode="r+", shape=(self.n, values.size), order="F")
        os.remove(self._path)
        os.rmdir(self._dir)
        return values, out


def _m_normalise(phi: np.ndarray, M: sp.spmatrix) -> None:
    """phi^T M phi = 1 per column, in place and in chunks of 8 columns (no n x k temporary)."""
    for j in range(0, phi.shape[1], 8):
        block = phi[:, j : j + 8]
        block /= np.sqrt(np.einsum("ij,ij->j", block, M @ block))


def mend_seam(stiffness_matvec, M: sp.spmatrix, vectors_below: np.ndarray, vectors_above: np.ndarray,
              tolerance: float = 1e-8):
    """M-orthogonality across a seam between two Lanczos windows: ``(values, vectors, cross)``.

    ``vectors_below`` come from one window, ``vectors_above`` from the next (each block is
    M-orthonormal within itself, ARPACK). Eigenvectors of distinct eigenvalues from two runs are
    M-orthogonal only to about residual / gap, so a near-degenerate pair split by the seam can
    leave two nearly parallel vectors. ``cross`` = max |phi_a^T M phi_b| over the pairs; above
    ``tolerance`` both blocks are replaced by the Rayleigh-Ritz solution on their joint span
    (Q^T K Q y = theta Q^T M Q y, Parlett, The Symmetric Eigenvalue Problem, ch. 11), which is
    M-orthonormal and keeps the eigenvalues to the accuracy of the better of the two
    approximations (values then are the Ritz values omega^2, else None)."""
    import scipy.linalg as sla

    a = np.asarray(vectors_below)
    b = np.asarray(vectors_above)
    if a.shape[1] == 0 or b.shape[1] == 0:
        return None, None, 0.0
    cross = float(np.max(np.abs(a.T @ (M @ b))))
    if cross <= tolerance:
        return None, None, cross
    q = np.hstack([a, b])
    kq = stiffness_matvec(q)
    mq = M @ q
    k_r = q.T @ kq
    m_r = q.T @ mq
    values, y = sla.eigh(0.5 * (k_r + k_r.T), 0.5 * (m_r + m_r.T))
    return values, q @ y, cross


def free_free_modes_sliced(
    K: sp.spmatrix,
    M: sp.spmatrix,
    cutoff_hz: float,
    *,
    n_rigid: int = 6,
    shift_hz: float = 1.0,
    rigid_limit_hz: float = 0.5,
    tol: float = 1e-10,
    solver: str = "auto",
    memory_bytes: float = 2e9,
    window_modes: int | None = None,
    shifts_hz=None,
    include_first_above: bool = False,
    out_of_core: bool | None = None,
    temp_dir: str | None = None,
    orthogonality_tolerance: float = 1e-8,
    keep_factor: bool = False,
    max_modes: int | None = None,
    progress=None,
):
    """All elastic free-free modes below ``cutoff_hz`` by spectrum slicing: ``(frequencies_hz,
    shapes, info)``, shapes mass-normalised, ascending; rigid-body modes dropped. ``K`` may be a
    :class:`~flexcar.fem.linear_solvers.ShiftedPencil` of (K, M) built beforehand (the caller can
    then free the full K: only its upper triangle is used).

    Method (the shifted Lanczos with Sturm checks of Grimes, Lewis & Simon, SIAM J. Matrix Anal.
    Appl. 15, 1994, with ARPACK's single-vector shift-invert Lanczos in each window; Ericsson &
    Ruhe, Math. Comp. 35, 1980):

    1. One LDL^T of K - lambda_c M, lambda_c = (2 pi f_c)^2: its negative pivots are the number
       N_c of eigenvalues below the cutoff (Sylvester's law of inertia; Parlett, The Symmetric
       Eigenvalue Problem, sec. 3.3; Bathe, Finite Element Procedures, sec. 11.4.3).
    2. Windows along the spectrum. The first has the negative shift -(2 pi shift_hz)^2 (K - sigma M
       positive definite, the rigid-body modes nearest to it); each later one a shift sigma_j
       inside the spectrum. A shift-invert run at sigma_j that returns the k eigenvalues nearest
       to it has found every eigenvalue within the distance R_j of the farthest of them: it
       covers [sigma_j - R_j, sigma_j + R_j]. The windows do not overlap: the highest known
       eigenvectors (up to k / 3 + 3 of them) are deflated from the next run (projected out
       after every solve, :func:`flexcar.fem.linear_solvers.shift_invert_eigsh`), so its k
       eigenvalues nearest sigma_j are new ones; sigma_j is put a third of the way into the next k
       eigenvalues (density estimated from the count at the cutoff), and the factorisation's
       count N(sigma_j) tells how many new ones lie between the covered top and sigma_j, h, so
       that k >= 2 h + 4 (else sigma_j moves down). The run must reach down to the covered top
       (else it is rerun with a larger k); known eigenvalues it finds again (below the deflated
       ones) are recognised by their value, at or below the covered top, and dropped.
    3. Checks: at every shift and at the cutoff the number of accepted eigenvalues below it
       equals its Sturm count (every mode found exactly once), the rigid-body count is
       ``n_rigid``; the M-products of each window's new vectors with the deflated ones are
       recorded (``max_seam_cross_orthogonality``) and, above ``orthogonality_tolerance``,
       removed by a further projection.

    Window size: one run (ARPACK's default basis 2 k + 1) when the whole band fits
    :func:`window_size_for_memory` (``memory_bytes``); else windows of the largest k whose basis
    k + max(14, k / 2), Ritz vectors and deflated vectors fit ``memory_bytes``, or of
    ``window_modes`` when given. ``shifts_hz``: the
    interior shifts given instead of chosen (ascending, below the cutoff; for tests and studies:
    each is still checked by its Sturm count, and extra windows are added above the last one if
    needed). ``include_first_above``: also return the first mode above the cutoff.
    ``out_of_core``: finished windows' vectors go to a file in ``temp_dir`` (default: the system's
    temporary folder) and the shapes come back as a ``np.memmap`` of it (float64); None: when all
    the modes would take more than ``memory_bytes``. ``keep_factor``: leave the factor of
    K + (2 pi shift_hz)^2 M (factorised again at the end if later windows replaced it) in
    ``info["factor"]`` for static solves. ``max_modes``: an error when more elastic modes lie below
    the cutoff (checked after the count, before any Lanczos run). ``info``: ``below_cutoff`` (elastic modes below the
    cutoff), ``solver``, ``windows`` (per run: shift, Sturm count, k, ncv, deflated vectors, known modes found again, coverage, times),
    ``sturm_checks``, ``max_seam_cross_orthogonality``, ``factor_nonzeros``.
    """
    import time

    from flexcar.fem.linear_solvers import ShiftedPencil, shift_invert_eigsh

    say = progress or (lambda _m: None)
    check_range("cutoff_hz", cutoff_hz, 0, np.inf, low_inclusive=False, unit="Hz")
    check_range("shift_hz", shift_hz, 0, np.inf, low_inclusive=False, unit="Hz")
    M = sp.csr_matrix(M)
    n = M.shape[0]
    lam_c = (2.0 * np.pi * cutoff_hz) ** 2
    sigma_0 = -((2.0 * np.pi * shift_hz) ** 2)
    to_hz = lambda lam: float(np.sign(lam) * np.sqrt(abs(lam)) / (2.0 * np.pi))  # noqa: E731
    info: dict = {"windows": [], "sturm_checks": [], "max_seam_cross_orthogonality": 0.0}

    t0 = time.perf_counter()
    # K may be a ShiftedPencil already (a caller that frees the full K before the solve)
    pencil = K if isinstance(K, ShiftedPencil) else ShiftedPencil(K, M, solver=solver)
    info["solver"] = pencil.solver
    info["pencil_gb"] = pencil.memory_bytes / 2**30
    counts: dict[float, int] = {}

    def factor_at(shift: float, what: str):
        """Factorise K - shift M into ``pencil.factor`` and return (the shift used, seconds); a shift
        whose LDL^T needed perturbed pivots (no exact count) is moved up by 1e-4 relative, at most 5
        times. The factor is read from the pencil, not held here, so that the previous one can be
        freed before the next is built (one factor in memory at a time)."""
        for _ in range(6):
            t = time.perf_counter()
            count = pencil.factorize(shift).negative_pivots()
            info["factorisations"] = info.get("factorisations", 0) + 1
            if count is not None:
                counts[shift] = int(count)
                info.setdefault("factor_nonzeros", int(pencil.factor.fill_in))
                if hasattr(pencil.factor, "peak_memory_kb"):
                    info.setdefault("pardiso_memory_gb", pencil.factor.peak_memory_kb / 2**20)
                say(f"{what}: LDL^T of K - sigma M at {to_hz(shift):.3f} Hz, {count} eigenvalues below "
                    f"({time.perf_counter() - t:.1f} s)")
                return shift, time.perf_counter() - t
            shift = shift + 1e-4 * max(abs(shift), 1.0)
        raise FlexcarInputError("Sturm count", f"{to_hz(shift)} Hz", "a shift where the LDL^T needs no perturbed pivots",
                                "move the cutoff frequency slightly (it may sit on an eigenvalue)")

    lam_c, t_count = factor_at(lam_c, "Sturm count at the cutoff")
    n_c = counts[lam_c]
    info["time_count_s"] = t_count
    below = n_c - n_rigid
    if below < 1:
        raise FlexcarInputError("cutoff_hz", cutoff_hz, "above the first elastic mode", f"{n_c} modes lie below it")
    info["below_cutoff"] = int(below)
    if max_modes is not None and below > max_modes:
        pencil.release()
        raise FlexcarInputError("cutoff_hz", cutoff_hz, f"a band holding at most {max_modes} modes",
                                f"{below} elastic modes lie below it: lower the cutoff or check the model")
    want = n_c + (1 if include_first_above else 0)
    # one run over the whole band when ARPACK's default basis fits; else windows of k_max
    k_single = int(window_modes) if window_modes is not None else window_size_for_memory(n, memory_bytes)
    k_max = int(window_modes) if window_modes is not None else _window_modes(n, memory_bytes, deflated=True)
    if k_max < 1:
        raise FlexcarInputError("window_modes", window_modes, ">= 1")
    given = sorted(float((2.0 * np.pi * f) ** 2) for f in (shifts_hz or ()))
    if any(s <= 0.0 or s >= lam_c for s in given):
        raise FlexcarInputError("shifts_hz", list(shifts_hz), f"in (0, {cutoff_hz}) Hz")
    if out_of_core is None:
        out_of_core = want * n * 8.0 > memory_bytes
    if out_of_core and temp_dir is None:
        import tempfile

        temp_dir = tempfile.gettempdir()
    store = _ModeStore(n, temp_dir if out_of_core else None)
    info["out_of_core"] = bool(out_of_core)

    last_solves = [0]

    def lanczos(shift, k, deflate=None, single=False):
        k = int(min(k, n - 2))
        ncv = int(min(n - 1, 2 * k + 1 if single else k + _extra_basis(k)))
        t = time.perf_counter()
        stats: dict = {}
        values, vectors = shift_invert_eigsh(None, M, k, shift=shift, factor=pencil.factor, tol=tol, ncv=ncv, deflate=deflate,
                                             stats=stats)
        info["solves"] = info.get("solves", 0) + stats["solves"]
        last_solves[0] = stats["solves"]
        return values, vectors, ncv, time.perf_counter() - t

    # ---- window 0: negative shift, the lowest k eigenvalues (one-sided: nothing lies below it)
    sigma, t_fac = factor_at(sigma_0, "window 1")
    if counts[sigma] != 0:
        raise FlexcarInputError("free-free model", f"{counts[sigma]} eigenvalues below {to_hz(sigma):.2f} Hz",
                                "none (K + |sigma| M positive definite)", "K is not positive semi-definite")
    single = want <= k_single and not given
    if single:
        k = want
    else:  # the first window has no deflated vectors: its share of the budget goes to k
        k_first = int(window_modes) if window_modes is not None else _window_modes(n, memory_bytes, deflated=False)
        k = max(min(k_first, want + 2), 4)
    values, vectors, ncv, t_lz = lanczos(sigma, k, single=single)
    top = float(values[-1])  # every eigenvalue <= top found
    info["windows"].append({"shift_hz": to_hz(sigma), "count_below_shift": counts[sigma], "k": k, "ncv": ncv, "deflated": 0,
                            "coverage_hz": (to_hz(sigma), to_hz(top)), "solves": last_solves[0], "time_factor_s": t_fac,
                            "time_lanczos_s": t_lz})
    say(f"window 1: {k} modes up to {to_hz(top):.3f} Hz ({last_solves[0]} solves, {t_lz:.1f} s)")
    rigid = np.abs(np.sign(values) * np.sqrt(np.abs(values)) / (2 * np.pi)) < rigid_limit_hz
    if rigid.sum() != n_rigid or (n_rigid and not rigid[:n_rigid].all()):
        raise FlexcarInputError(
            "free-free model", f"{int(rigid.sum())} modes below {rigid_limit_hz} Hz", f"exactly {n_rigid} rigid-body modes",
            "fewer: the model is constrained; more: a mechanism or disconnected parts (check the mesh)",
        )
    _m_normalise(vectors, M)
    max_windows = 4 * int(np.ceil(want / max(k_max, 1))) + 10 + len(given)

    def complete(n_found_below_cutoff, new_values):
        # the found eigenvalues form one contiguous stretch from the bottom, so all below the
        # cutoff are there when their number is its Sturm count
        return n_found_below_cutoff == n_c and (not include_first_above or bool(np.any(new_values >= lam_c)))

    if complete(int(np.sum(values < lam_c)), values):
        keep = n_c + (1 if include_first_above else 0)
        store.append(values[n_rigid:keep], vectors[:, n_rigid:keep])
        del vectors
    else:
        # Later windows do not overlap the earlier ones: the highest known eigenvectors (at most
        # d_max, kept in RAM) are deflated from the next run (shift_invert_eigsh(deflate=...)), so
        # that its k eigenvalues nearest the shift are all new ones; a known eigenvalue below the
        # deflated ones that the run reaches again is recognised by its value (not above the
        # covered top) and dropped, and the Sturm count at every shift checks the bookkeeping.
        d_max = _deflated_columns(k_max)
        store.append(values[n_rigid:], vectors[:, n_rigid:])
        n_known = values.size  # accepted eigenvalues (rigid ones counted, not stored)
        keep_from = max(n_rigid, values.size - d_max)
        defl_values, defl = values[keep_from:].copy(), np.array(vectors[:, keep_from:], order="F")
        del vectors
        last_shift = sigma
        while True:
            if len(info["windows"]) >= max_windows:
                raise FlexcarInputError("spectrum slicing", f"{len(info['windows'])} windows", f"<= {max_windows}", "no progress")
            remaining = want - n_known
            next_given = [s for s in given if s > last_shift and s > top]
            f_top, f_c = to_hz(top), to_hz(lam_c)
            k = k_max if remaining + 4 > k_max else remaining + 4
            if next_given:
                shift = next_given[0]
            else:
                # the shift at _SHIFT_FRACTION of the next k eigenvalues (estimated from a
                # density linear in f between the covered top and the cutoff, about constant for
                # shell structures): that share of the run's modes lies below it, the rest above,
                # and its reach below the covered top falls among the deflated vectors
                density = max(n_c - n_known, 1) / max(f_c - f_top, 1e-9 * f_c)  # modes per Hz
                f_span = k / density
                if remaining + 4 <= k_max:
                    f_span = max(f_span, 1.02 * f_c - f_top)
                shift = (2 * np.pi * (f_top + _SHIFT_FRACTION * f_span)) ** 2
            for _attempt in range(8):
                shift, t_fac = factor_at(shift, f"window {len(info['windows']) + 1}")
                h = counts[shift] - n_known  # new eigenvalues in (top, shift)
                if h < 0:
                    raise FlexcarInputError("Sturm count", f"{counts[shift]} below {to_hz(shift):.4f} Hz",
                                            f">= {n_known} (found below {to_hz(top):.4f} Hz)", "inconsistent spectrum slicing")
                # the run must reach down to the covered top: 2 h + 4 eigenvalues when the
                # density is about even across the window (k grows up to k_max for that)
                if next_given or 2 * h + 4 <= max(k, k_max):
                    break
                shift = top + (shift - top) * max(0.3, 0.8 * (k - 4) / (2 * h))  # too many below: move down
            else:
                raise FlexcarInputError("spectrum slicing", f"{2 * h + 4} modes for a window", f"<= {k}", "no shift found")
            k = max(k, 2 * h + 4)
            for _attempt in range(4):
                values, vectors, ncv, t_lz = lanczos(shift, k, deflate=defl)
                radius = float(np.max(np.abs(values - shift)))
                low, high = shift - radius, shift + radius
                if low <= top:
                    break
                k = int(np.ceil(1.5 * k)) + 2  # the run did not reach down to the covered top: ask for more
                del vectors
            else:
                raise FlexcarInputError("spectrum slicing", f"window at {to_hz(shift):.3f} Hz", "a reach down to the covered top")
            _m_normalise(vectors, M)
            # at or below the covered top: known eigenvalues found again (the lowest: values ascend)
            j0 = int(np.sum(values <= top + 1e-9 * abs(top)))
            new_values = values[j0:]
            if n_known + int(np.sum(new_values < shift)) != counts[shift]:
                raise FlexcarInputError("spectrum slicing", f"{n_known + int(np.sum(new_values < shift))} modes below "
                                        f"{to_hz(shift):.4f} Hz", f"its Sturm count {counts[shift]}", "a window missed or repeated a mode")
            va = vectors[:, j0:]
            cross = 0.0
            if defl.shape[1] and va.shape[1]:
                cross = max(float(np.max(np.abs(defl.T @ (M @ va[:, c : c + 8])))) for c in range(0, va.shape[1], 8))
                if cross > orthogonality_tolerance:  # not expected (the run is projected): project again
                    va -= defl @ (defl.T @ (M @ va))
                    _m_normalise(va, M)
            info["max_seam_cross_orthogonality"] = max(info["max_seam_cross_orthogonality"], cross)
            info["windows"].append({"shift_hz": to_hz(shift), "count_below_shift": counts[shift], "k": k, "ncv": ncv,
                                    "deflated": int(defl.shape[1]), "found_again": j0,
                                    "coverage_hz": (to_hz(max(low, 0.0)), to_hz(high)), "cross_deflated": cross, "solves": last_solves[0],
                                    "time_factor_s": t_fac, "time_lanczos_s": t_lz})
            say(f"window {len(info['windows'])}: {k} modes around {to_hz(shift):.3f} Hz ({int(defl.shape[1])} deflated, "
                f"{j0} found again), covering {to_hz(max(low, 0.0)):.3f}-{to_hz(high):.3f} Hz ({last_solves[0]} solves, {t_lz:.1f} s)")
            del vectors
            top = high
            last_shift = shift
            if complete(n_known + int(np.sum(new_values < lam_c)), new_values):
                keep = n_c - n_known + (1 if include_first_above else 0)
                store.append(new_values[:keep], va[:, :keep])
                n_known += keep
                del va
                break
            if new_values.size == 0:
                raise FlexcarInputError("spectrum slicing", f"window at {to_hz(shift):.3f} Hz", "new modes", "no progress")
            store.append(new_values, va)
            n_known += new_values.size
            # the next run's deflated vectors: the d_max highest known ones
            take_new = min(d_max, new_values.size)
            take_old = min(d_max - take_new, defl.shape[1])
            parts_v = [defl_values[defl_values.size - take_old :], new_values[new_values.size - take_new :]]
            nxt = np.empty((n, take_old + take_new), order="F")
            nxt[:, :take_old] = defl[:, defl.shape[1] - take_old :]
            nxt[:, take_old:] = va[:, va.shape[1] - take_new :]
            del defl, va
            defl, defl_values = nxt, np.concatenate(parts_v)
        del defl
    info["time_total_s"] = time.perf_counter() - t0
    accepted, phi = store.result()
    # Sturm checks: at each factorised shift with positive value, the accepted eigenvalues
    # below it (rigid ones included) must be exactly its count
    all_values = np.concatenate([np.zeros(n_rigid), accepted])
    for shift, count in sorted(counts.items()):
        if shift <= 0.0 or (shift > top and shift != lam_c):  # above the coverage: not all found (the cutoff's count is)
            continue
        found = int(np.sum(all_values < shift))
        info["sturm_checks"].append({"shift_hz": to_hz(shift), "sturm_count": count, "found_below": found})
        if found != count:
            raise FlexcarInputError("spectrum slicing", f"{found} modes found below {to_hz(shift):.4f} Hz",
                                    f"its Sturm count {count}", "a window missed or repeated a mode")
    if np.any(np.diff(accepted) < 0):
        raise FlexcarInputError("spectrum slicing", "modes out of order", "ascending")
    freqs = np.sqrt(np.abs(accepted)) / (2 * np.pi) * np.sign(accepted)
    if keep_factor:
        if pencil.shift != sigma_0:
            pencil.factorize(sigma_0)
        info["factor"] = pencil.factor
    else:
        pencil.release()
    return freqs, phi, info


def free_free_modes_below(
    K: sp.spmatrix,
    M: sp.spmatrix,
    cutoff_hz: float,
    *,
    n_rigid: int = 6,
    shift_hz: float = 1.0,
    tol: float = 1e-10,
    solver: str = "auto",
    ncv: int | None = None,
    memory_bytes: float = 2e9,
    **options,
):
    """All elastic free-free modes below ``cutoff_hz``: ``(frequencies_hz, shapes, info)``.

    :func:`free_free_modes_sliced`: the count from one LDL^T at the cutoff (Sturm count), then
    one Lanczos run over the whole band when its arrays fit ``memory_bytes``, else windows
    along the spectrum. ``info``: ``below_cutoff`` (the count), ``solver`` and the windows'
    record. ``ncv`` is accepted for compatibility and ignored (each window takes 2 k + 1);
    ``options`` go to :func:`free_free_modes_sliced`.
    """
    del ncv
    f, phi, info = free_free_modes_sliced(K, M, cutoff_hz, n_rigid=n_rigid, shift_hz=shift_hz, tol=tol, solver=solver,
                                          memory_bytes=memory_bytes, **options)
    if f[-1] >= cutoff_hz and not options.get("include_first_above"):
        raise FlexcarInputError("free-free eigen-solve", f"{f[-1]:.4f} Hz", f"< cutoff {cutoff_hz} Hz", "Lanczos and the Sturm count disagree")
    return f, phi, info


def rigid_body_modes(node_coordinates: np.ndarray, reference=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(ndof, 6) rigid-body displacement fields (3 translations, 3 small rotations about
    ``reference``) in the interleaved DOF layout."""
    x = np.asarray(node_coordinates, dtype=float) - np.asarray(reference, dtype=float)
    n = x.shape[0]
    r = np.zeros((n, 3, 6))
    r[:, 0, 0] = r[:, 1, 1] = r[:, 2, 2] = 1.0
    # theta x r: rotation about x: (0, -z, y); about y: (z, 0, -x); about z: (-y, x, 0)
    r[:, 1, 3], r[:, 2, 3] = -x[:, 2], x[:, 1]
    r[:, 0, 4], r[:, 2, 4] = x[:, 2], -x[:, 0]
    r[:, 0, 5], r[:, 1, 5] = -x[:, 1], x[:, 0]
    return r.reshape(3 * n, 6)


def rigid_body_fields(node_coordinates: np.ndarray, n_dofs: int, reference=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(n_dofs, 6) rigid-body fields in the model's DOF layout, told by ``n_dofs`` per node:
    3 (solid nodes, :func:`rigid_body_modes`) or 6 (shell/beam nodes with rotations,
    :func:`flexcar.fem.shell_model.rigid_body_modes_6dof`)."""
    n = np.asarray(node_coordinates).shape[0]
    if n_dofs == 3 * n:
        return rigid_body_modes(node_coordinates, reference)
    if n_dofs == 6 * n:
        from flexcar.fem.shell_model import rigid_body_modes_6dof

        return rigid_body_modes_6dof(np.asarray(node_coordinates, dtype=float), reference)
    raise FlexcarInputError("DOF count", n_dofs, f"3 or 6 DOF per node: {3 * n} or {6 * n} for {n} nodes")


def labelled_modes(mesh, params, n_modes: int, progress: bool = True):
    """Assemble ``mesh`` with ``params``, solve its ``n_modes`` lowest free-free elastic modes and
    name them (:func:`flexcar.fem.classify.classify_modes`): ``(system, frequencies_hz, shapes,
    labels)``. The progress lines go to stderr (:class:`flexcar.terminal.Status`). A shell mesh
    (:class:`flexcar.fem.shell_model.ShellMesh`) gives a 6-DOF-per-node system and shapes; its
    labels come from the translations."""
    from flexcar.fem.assembly import assemble_system
    from flexcar.fem.classify import classify_modes
    from flexcar.terminal import Status

    shell = getattr(mesh, "dofs_per_node", 3) == 6  # flexcar.fem.shell_model: 3 translations + 3 rotations per node
    with Status("modes", enabled=progress) as status:
        status.step(f"assembly ({mesh.n_nodes} nodes)")
        if shell:
            from flexcar.fem.shell_model import assemble_shell_system

            system = assemble_shell_system(mesh, params, progress=progress)
        else:
            system = assemble_system(mesh, params, progress=progress)
        status.step(f"eigen-solve: {n_modes} elastic modes of {system.n_dofs} DOF")
        f, phi = free_free_modes(system.K, system.M, n_modes)
        status.step("naming the modes")
        labels = classify_modes(system.node_coordinates, phi[system.translation_dofs] if shell else phi, system.lumped_mass)
    return system, f, phi, labels
