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
           "window_size_for_memory", "mend_seam", "rigid_body_modes", "rigid_body_fields", "WINDOW_MEMORY_BYTES"]

#: default memory for one Lanczos run's arrays (bytes): the band solver's window budget, and that of
#: the reduction pipeline and ``flexcar reduce --window-memory-gb`` unless they are told otherwise
WINDOW_MEMORY_BYTES = 2e9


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


def lanczos_basis_size(n_dofs: int, n_wanted: int, memory_bytes: float = WINDOW_MEMORY_BYTES) -> int | None:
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


def _deflated_columns(k: int) -> int:
    """Known eigenvectors deflated from a window of k: k / 3 + 3. A window's shift is placed so
    that its run reaches halfway into them below the covered top (:func:`free_free_modes_sliced`),
    which leaves about k / 6 modes of margin each way for the density estimate (known modes
    reached beyond them are found again and dropped, which costs only their share of the run)."""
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


def _window_k(window_modes: int | None, n_dofs: int, memory_bytes: float, kind: str) -> int:
    """k of one Lanczos run of :func:`free_free_modes_sliced`: ``window_modes`` when given, else
    the largest k whose arrays fit ``memory_bytes`` for the ``kind`` of run: ``"single"`` (the
    whole band, ARPACK's default basis, :func:`window_size_for_memory`), ``"first"`` (a window
    without deflated vectors: the bottom and the top window) or ``"deflated"`` (the windows
    between them, :func:`_window_modes`)."""
    if window_modes is not None:
        return int(window_modes)
    if kind == "single":
        return window_size_for_memory(n_dofs, memory_bytes)
    return _window_modes(n_dofs, memory_bytes, deflated=(kind == "deflated"))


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

    def columns(self, j0: int, j1: int) -> np.ndarray:
        """A copy (RAM, Fortran order) of the stored modes j0 .. j1 - 1. From the file with a plain
        read (one contiguous stretch: a mode is one column), not through a mapping: a mapping's
        touched pages count as the process's resident memory until it is unmapped, the page
        cache of a read does not."""
        m = max(j1 - j0, 0)
        if self._file is not None:
            self._file.flush()
            if m == 0:
                return np.empty((self.n, 0), order="F")
            flat = np.fromfile(self._path, dtype=np.float64, count=self.n * m, offset=8 * self.n * j0)
            return flat.reshape((self.n, m), order="F")
        out = np.empty((self.n, m), order="F")
        start = 0
        for b in self._blocks:
            lo, hi = max(j0, start), min(j1, start + b.shape[1])
            if lo < hi:
                out[:, lo - j0 : hi - j0] = b[:, lo - start : hi - start]
            start += b.shape[1]
        return out

    def extend(self, other: "_ModeStore", replace_first: np.ndarray | None = None) -> None:
        """Append all of ``other``'s modes (their eigenvalues above this store's), its first
        columns replaced by ``replace_first``; ``other`` is emptied (its file removed). Copied 8
        columns at a time (:meth:`columns`: plain reads, nothing mapped)."""
        import os

        m = len(other.values)
        first = 0 if replace_first is None else replace_first.shape[1]
        for j0 in range(0, m, 8):
            j1 = min(m, j0 + 8)
            block = other.columns(j0, j1)
            if j0 < first:
                block[:, : min(first, j1) - j0] = replace_first[:, j0 : min(first, j1)]
            self.append(np.asarray(other.values[j0:j1]), block)
        if other._file is not None:
            other._file.close()
            os.remove(other._path)
            os.rmdir(other._dir)
            other._file = None
        other.values, other._blocks = [], []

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


def _release_free_heap() -> None:
    """Hand the C heap's free memory back to the system (glibc's ``malloc_trim(0)``; nothing
    elsewhere). A Lanczos run leaves freed n-vectors (one per factor solve: below glibc's largest
    mmap threshold, 32 MiB, they come from the heap) that the heap keeps; without this, the
    window at the cutoff left the bottom window's run starting 0.05 GiB higher than the same run
    with nothing before it (150 k-node carbody, 0.9 M DOF)."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        libc.malloc_trim(0)
    except (OSError, AttributeError, TypeError):
        pass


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
    memory_bytes: float = WINDOW_MEMORY_BYTES,
    window_modes: int | None = None,
    shifts_hz=None,
    include_first_above: bool = False,
    out_of_core: bool | None = None,
    temp_dir: str | None = None,
    orthogonality_tolerance: float = 1e-8,
    keep_factor: bool = False,
    max_modes: int | None = None,
    top_window: bool | None = None,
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
    2. The top window (``top_window``): a run at sigma = lambda_c on that same factorisation,
       before the next shift replaces it, so that the count needs no factorisation of its own.
       A shift-invert run at sigma that returns the k eigenvalues nearest to it has found every
       eigenvalue within the distance R of the farthest of them: it covers [sigma - R, sigma + R];
       its modes below the cutoff (and the first above, with ``include_first_above``) are kept.
       Its price is the modes it finds above the cutoff (0.45 k when it reaches down to 0.8 f_c,
       for a density even in f: up to sqrt(2 - 0.8^2) f_c = 1.17 f_c);
       ``top_window=None`` runs it when the planned windows show that it saves a factorisation
       and the measured time of one factorisation is above that of the solves those modes cost.
    3. The bottom window: the negative shift -(2 pi shift_hz)^2 (K - sigma M positive definite,
       the rigid-body modes nearest to it).
    4. Windows between them, each with a shift sigma_j inside the spectrum. They do not overlap:
       the highest known eigenvectors (up to k / 3 + 3 of them) are deflated from the next run
       (projected out after every solve, :func:`flexcar.fem.linear_solvers.shift_invert_eigsh`),
       so its k eigenvalues nearest sigma_j are new ones. The run covers an interval symmetric in
       eigenvalue about sigma_j, so sigma_j is put at the midpoint between lambda_low, halfway
       into the deflated eigenvalues below the covered top, and the eigenvalue lambda_u up to
       which k - 2 new modes are expected (density even in f, estimated from the exact count of
       modes still missing between the covered top and the top window): the run reaches down into
       the deflated vectors and finds no known mode again. The factorisation's count N(sigma_j)
       gives the new eigenvalues below sigma_j, h, exactly; when h and the density it implies
       need more than k eigenvalues to reach the covered top, sigma_j moves down to where they
       fit (another factorisation). A run that does not reach down to the covered top is rerun
       with a larger k. When the missing modes fit one window (N_c minus the modes found), its
       shift is the eigenvalue midpoint of the gap, its k their number plus 2, and the top
       window's lowest vectors are deflated too (the two stretches' vectors M-orthogonal at the
       seam). Known eigenvalues a run finds again (below the deflated ones, or in the top
       window's coverage) are recognised by their value and dropped.
    5. Checks: at every shift the number of accepted eigenvalues below it equals its Sturm count,
       and at the cutoff (a shift above every accepted eigenvalue below it) all accepted below it
       equal N_c (every mode found exactly once: a mismatch is an error); the rigid-body count is
       ``n_rigid``; the M-products of each window's new vectors with the deflated ones, and of the
       two stretches at their seam, are recorded (``max_seam_cross_orthogonality``) and, above
       ``orthogonality_tolerance``, removed by a further projection.

    Window size: one run (ARPACK's default basis 2 k + 1) when the whole band fits
    :func:`window_size_for_memory` (``memory_bytes``); else windows of the largest k whose basis
    k + max(14, k / 2), Ritz vectors and deflated vectors fit ``memory_bytes``, or of
    ``window_modes`` when given (:func:`_window_k`; the bottom and the top window, without
    deflated vectors, take a larger k from the same budget). ``memory_bytes`` in bytes; the
    memory figures in ``info`` (``*_gb``) are GiB (2^30 bytes). ``shifts_hz``: the
    interior shifts given instead of chosen (ascending, below the cutoff; for tests and studies:
    each is still checked by its Sturm count, extra windows are added above the last one if
    needed, and there is no top window: the count at the cutoff is then a factorisation of its
    own). ``top_window``: True / False force the window at the cutoff on or off, None decides
    (2. above). ``include_first_above``: also return the first mode above the cutoff.
    ``out_of_core``: finished windows' vectors go to a file in ``temp_dir`` (default: the system's
    temporary folder) and the shapes come back as a ``np.memmap`` of it (float64); None: when all
    the modes would take more than ``memory_bytes``. ``keep_factor``: leave the factor of
    K + (2 pi shift_hz)^2 M (factorised again at the end if later windows replaced it) in
    ``info["factor"]`` for static solves. ``max_modes``: an error when more elastic modes lie below
    the cutoff (checked after the count, before any Lanczos run). ``info``: ``below_cutoff`` (elastic modes below the
    cutoff), ``solver``, ``windows`` (per run in the order run: shift, Sturm count, k, ncv, deflated vectors, known modes found
    again, coverage, times), ``sturm_checks``, ``max_seam_cross_orthogonality``, ``factor_nonzeros``, ``factorisations`` (LDL^T
    in all, the count's included), ``shifts_moved`` (of those, the ones for a shift that had to move), ``solves``, ``top_window``
    and ``top_window_plan`` (the planned factorisations with and without it, the modes expected above the cutoff, the
    measured times), ``pencil_gb`` and ``pardiso_memory_gb`` (GiB).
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
            info["shifts_moved"] = info.get("shifts_moved", 0) + 1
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
    # one run over the whole band when ARPACK's default basis fits; else windows
    k_single = _window_k(window_modes, n, memory_bytes, "single")
    k_max = _window_k(window_modes, n, memory_bytes, "deflated")
    k_first = _window_k(window_modes, n, memory_bytes, "first")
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

    f_c = to_hz(lam_c)
    lam_of = lambda f: (2.0 * np.pi * f) ** 2  # noqa: E731
    single = want <= k_single and not given
    # ---- the top window: on the count's own factorisation (K - lambda_c M), before it is replaced.
    # Used when the bottom window cannot hold the band (and no shifts are given): it covers the
    # band's top, [lambda_c - R, lambda_c + R], so the count at the cutoff costs no factorisation of
    # its own. Its modes wait in a store of their own and join the others at the end.
    use_top = not single and not given and want + 2 > k_first and top_window is not False
    upper = None
    low_t = lam_c  # lowest eigenvalue value the top window covers (the cutoff when there is none)
    if use_top:
        # the modes it must reach below the cutoff: those the bottom window will not hold (about
        # k_first), plus 4 of overlap; the density from the count, n_c / f_c modes per Hz (low for a
        # shell whose density rises with f: the window then reaches lower, into the overlap)
        rest = n_c - k_first + 4
        density = max(n_c - n_rigid, 1) / f_c

        def held(f_low):  # modes of a run at the cutoff that reaches down to f_low: (below, above)
            return density * (f_c - f_low), density * (to_hz(2.0 * lam_c - lam_of(f_low)) - f_c)

        below_rest, above = held(max(f_c - rest / density, 0.0))
        k_top = int(max(4, min(k_first, np.ceil(below_rest + above) + 2)))
        lo, hi = 0.0, f_c  # the reach of k_top modes (bisection: held() grows as f_low falls)
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if sum(held(mid)) > k_top else (lo, mid)
        useful, above = held(hi)
        # planned windows between the bottom and the top stretch: each finds about k_max new
        # modes (its run reaches into the deflated vectors and no further), the last one at most
        # k_max - 2. Without the top window the count is a factorisation of its own; with it, the
        # run spends `above` modes beyond the cutoff, which pays when it saves a factorisation.
        # Measured on the shell carbody (benchmarks/bench_eigensolvers.py, 300 k DOF, windows of
        # 20-25): the top window cost about 4 factor solves per mode above the cutoff, and a
        # refactorisation (the ordering reused) about half the count's first factorisation
        f_without = 2 + int(np.ceil(max(0, want - k_first + 2) / k_max)) if want > k_first else 2
        f_with = 2 + int(np.ceil(max(0.0, want - k_first - useful + 2) / k_max)) if want > k_first + useful else 2
        info["top_window_plan"] = {"factorisations_without": f_without, "factorisations_with": f_with, "modes_above": float(above)}
        if top_window is None:
            use_top = f_with < f_without
            if use_top:
                probe = np.random.default_rng(0).standard_normal(n)
                t = time.perf_counter()
                pencil.factor.solve(probe)
                t_solve = time.perf_counter() - t
                info["top_window_plan"].update(time_solve_s=t_solve, time_factor_s=t_count)
                use_top = (f_without - f_with) * 0.5 * t_count > 4.0 * above * t_solve
    info["top_window"] = bool(use_top)
    if use_top:
        values, vectors, ncv, t_lz = lanczos(lam_c, k_top)
        radius = float(np.max(np.abs(values - lam_c)))
        low_t = lam_c - radius
        _m_normalise(vectors, M)
        keep = int(np.sum(values < lam_c))
        if include_first_above:
            if keep == values.size:
                raise FlexcarInputError("spectrum slicing", f"window at the cutoff {f_c:.3f} Hz", "a mode above the cutoff")
            keep += 1
        upper = _ModeStore(n, temp_dir if out_of_core else None)
        upper.append(values[:keep], vectors[:, :keep])
        upper_values = values[:keep].copy()
        del vectors
        _release_free_heap()  # the run's freed vectors, before the bottom window's factorisation and run
        info["windows"].append({"shift_hz": f_c, "count_below_shift": n_c, "k": k_top, "ncv": ncv, "deflated": 0, "found_again": 0,
                                "coverage_hz": (to_hz(max(low_t, 0.0)), to_hz(lam_c + radius)), "solves": last_solves[0],
                                "time_factor_s": 0.0, "factor": "the count's", "time_lanczos_s": t_lz})
        say(f"window at the cutoff (the count's LDL^T): {k_top} modes, covering {to_hz(max(low_t, 0.0)):.3f}-"
            f"{to_hz(lam_c + radius):.3f} Hz ({last_solves[0]} solves, {t_lz:.1f} s)")
    n_upper_below = int(np.sum(upper_values < lam_c)) if use_top else 0
    cut_t = low_t * (1.0 - 1e-9)  # with the top window: values from here up are its modes

    # ---- the bottom window: negative shift, the lowest k eigenvalues (one-sided: nothing lies below it)
    sigma, t_fac = factor_at(sigma_0, "bottom window")
    if counts[sigma] != 0:
        raise FlexcarInputError("free-free model", f"{counts[sigma]} eigenvalues below {to_hz(sigma):.2f} Hz",
                                "none (K + |sigma| M positive definite)", "K is not positive semi-definite")
    k = want if single else (k_first if use_top else max(min(k_first, want + 2), 4))
    values, vectors, ncv, t_lz = lanczos(sigma, k, single=single)
    top = float(values[-1])  # every eigenvalue <= top found
    info["windows"].append({"shift_hz": to_hz(sigma), "count_below_shift": counts[sigma], "k": k, "ncv": ncv, "deflated": 0,
                            "found_again": 0, "coverage_hz": (to_hz(sigma), to_hz(top)), "solves": last_solves[0],
                            "time_factor_s": t_fac, "time_lanczos_s": t_lz})
    say(f"bottom window: {k} modes up to {to_hz(top):.3f} Hz ({last_solves[0]} solves, {t_lz:.1f} s)")
    rigid = np.abs(np.sign(values) * np.sqrt(np.abs(values)) / (2 * np.pi)) < rigid_limit_hz
    if rigid.sum() != n_rigid or (n_rigid and not rigid[:n_rigid].all()):
        raise FlexcarInputError(
            "free-free model", f"{int(rigid.sum())} modes below {rigid_limit_hz} Hz", f"exactly {n_rigid} rigid-body modes",
            "fewer: the model is constrained; more: a mechanism or disconnected parts (check the mesh)",
        )
    _m_normalise(vectors, M)
    max_windows = 4 * int(np.ceil(want / max(k_max, 1))) + 10 + len(given)
    d_max = _deflated_columns(k_max)

    def complete(n_found_below_cutoff, new_values):
        # the found eigenvalues form one contiguous stretch from the bottom, so all below the
        # cutoff are there when their number is its Sturm count
        return n_found_below_cutoff == n_c and (not include_first_above or bool(np.any(new_values >= lam_c)))

    def check_total(n_lower):
        # the count at the cutoff (a shift above every accepted eigenvalue below it) against the
        # modes accepted below it: the bottom stretch and the top window's
        if n_lower + n_upper_below != n_c:
            raise FlexcarInputError("spectrum slicing", f"{n_lower + n_upper_below} modes below the cutoff {f_c:.4f} Hz",
                                    f"its Sturm count {n_c}", "a window missed or repeated a mode")

    head = None  # the top window's lowest vectors (RAM), deflated from the window that closes the gap
    if use_top and top >= low_t:  # the bottom window reaches into the top window's coverage: done
        j1 = int(np.sum(values < cut_t))
        check_total(j1)
        store.append(values[n_rigid:j1], vectors[:, n_rigid:j1])
        seam_tail = np.array(vectors[:, max(n_rigid, j1 - 8) : j1], order="F")
        del vectors
    elif not use_top and complete(int(np.sum(values < lam_c)), values):
        keep = n_c + (1 if include_first_above else 0)
        store.append(values[n_rigid:keep], vectors[:, n_rigid:keep])
        del vectors
    else:
        # Later windows do not overlap the earlier ones: the highest known eigenvectors (at most
        # d_max, kept in RAM) are deflated from the next run (shift_invert_eigsh(deflate=...)), so
        # that its k eigenvalues nearest the shift are all new ones; a known eigenvalue below the
        # deflated ones that the run reaches again is recognised by its value (not above the
        # covered top) and dropped, and the Sturm count at every shift checks the bookkeeping.
        j1 = values.size if not use_top else int(np.sum(values < cut_t))
        store.append(values[n_rigid:j1], vectors[:, n_rigid:j1])
        n_known = j1  # accepted eigenvalues (rigid ones counted, not stored)
        keep_from = max(n_rigid, j1 - d_max)
        defl_values, defl = values[keep_from:j1].copy(), np.array(vectors[:, keep_from:j1], order="F")
        del vectors
        last_shift = sigma
        while True:
            if len(info["windows"]) >= max_windows:
                raise FlexcarInputError("spectrum slicing", f"{len(info['windows'])} windows", f"<= {max_windows}", "no progress")
            next_given = [s for s in given if s > last_shift and s > top]
            f_top, f_end = to_hz(top), to_hz(low_t)
            # modes still to find between the covered top and the top window (or the cutoff)
            gap = n_c - n_known - n_upper_below
            extra = 2 if (include_first_above and not use_top) else 0
            closing = not next_given and gap + 2 + extra <= k_max and top < low_t
            lam_low = top  # where the run is meant to reach down to (halfway into the deflated vectors)
            if defl_values.size:
                lam_low = 0.5 * (top + float(defl_values[0]))
            if next_given:
                shift = next_given[0]
            elif closing:
                # one window holds the rest: its shift halfway (in eigenvalue) between the covered
                # top and the top window's coverage, so that the gap's modes are its nearest
                shift = 0.5 * (top + low_t)
            elif top >= lam_c:  # only the first mode above the cutoff is missing (no top window)
                shift = top * (1.0 + 1e-3)
            else:
                # A shift-invert run covers an interval symmetric in eigenvalue about its shift. The
                # run's k eigenvalues are the new ones from the covered top up to lambda_u = 2 sigma
                # - lambda_low: lambda_u from the density (even in f, as for shell structures,
                # estimated from the gap's count), sigma at the midpoint of [lambda_low, lambda_u]
                density = max(gap, 1) / max(f_end - f_top, 1e-9 * f_c)  # modes per Hz
                lam_u = lam_of(f_top + (k_max - 2) / density)
                shift = min(0.5 * (lam_low + lam_u), 0.5 * (top + low_t))
                if shift <= top:  # a sparse stretch above a wide deflated one: reach down to the top only
                    shift = 0.5 * (top + min(lam_u, low_t))
            for _attempt in range(8):
                shift, t_fac = factor_at(shift, f"window {len(info['windows']) + 1}")
                h = counts[shift] - n_known  # new eigenvalues in (top, shift)
                if h < 0:
                    raise FlexcarInputError("Sturm count", f"{counts[shift]} below {to_hz(shift):.4f} Hz",
                                            f">= {n_known} (found below {to_hz(top):.4f} Hz)", "inconsistent spectrum slicing")
                if next_given:
                    k = k_max if gap + 4 > k_max else gap + 4
                    k = max(k, 2 * h + 4)
                    break
                if closing or top >= lam_c:
                    k = gap + 2 + extra if closing else 4
                    break
                # the modes above the shift within its distance to the covered top, from the
                # density between the top and the shift (exact count h): the run must reach them
                f_s = to_hz(shift)
                local = h / (f_s - f_top) if h > 0 and f_s > f_top else max(gap, 1) / max(f_end - f_top, 1e-9 * f_c)
                k_need = int(np.ceil(h + local * (to_hz(2.0 * shift - top) - f_s))) + 2
                if k_need <= k_max:
                    k = k_max  # the largest run the memory allows: a short one that must be rerun costs more
                    break
                # too dense: the shift moves down to where k_max - 2 new modes at the density just
                # counted fill the run (the same placement as above, with the measured density)
                shift = max(0.5 * (lam_low + lam_of(f_top + (k_max - 2) / local)), top + 0.3 * (shift - top))
                info["shifts_moved"] = info.get("shifts_moved", 0) + 1
            else:
                raise FlexcarInputError("spectrum slicing", f"{k_need} modes for a window", f"<= {k_max}", "no shift found")
            if closing and head is None and use_top:
                # the top window's lowest vectors, deflated too: the run's vectors are M-orthogonal
                # to them and it does not find them again
                d_up = min(d_max // 2, upper_values.size)
                head = upper.columns(0, d_up)
            deflate = defl
            if head is not None:
                # the deflated set as one array, the known vectors below and the top window's
                # lowest as views of it: neither is held a second time beside it during the run
                take = min(defl.shape[1], d_max - head.shape[1])
                deflate = np.empty((n, take + head.shape[1]), order="F")
                deflate[:, :take] = defl[:, defl.shape[1] - take :]
                deflate[:, take:] = head
                defl, head = deflate[:, :take], deflate[:, take:]
                defl_values = defl_values[defl_values.size - take :]
            for _attempt in range(4):
                values, vectors, ncv, t_lz = lanczos(shift, k, deflate=deflate)
                radius = float(np.max(np.abs(values - shift)))
                low, high = shift - radius, shift + radius
                if low <= top:
                    break
                k = int(np.ceil(1.5 * k)) + 2  # the run did not reach down to the covered top: ask for more
                del vectors
            else:
                raise FlexcarInputError("spectrum slicing", f"window at {to_hz(shift):.3f} Hz", "a reach down to the covered top")
            _m_normalise(vectors, M)
            # at or below the covered top: known eigenvalues found again (the lowest: values ascend);
            # from the top window's coverage up: its modes
            j0 = int(np.sum(values <= top + 1e-9 * abs(top)))
            j1 = values.size if not use_top else max(j0, int(np.sum(values < cut_t)))
            new_values = values[j0:j1]
            if n_known + int(np.sum(new_values < shift)) != counts[shift]:
                raise FlexcarInputError("spectrum slicing", f"{n_known + int(np.sum(new_values < shift))} modes below "
                                        f"{to_hz(shift):.4f} Hz", f"its Sturm count {counts[shift]}", "a window missed or repeated a mode")
            va = vectors[:, j0:j1]
            cross = 0.0
            if deflate.shape[1] and va.shape[1]:  # against the vectors the run was projected against
                cross = max(float(np.max(np.abs(deflate.T @ (M @ va[:, c : c + 8])))) for c in range(0, va.shape[1], 8))
                if cross > orthogonality_tolerance:  # not expected (the run is projected): project again,
                    for c in range(0, va.shape[1], 8):  # 8 columns at a time (no n x k temporaries)
                        va[:, c : c + 8] -= deflate @ (deflate.T @ (M @ va[:, c : c + 8]))
                    _m_normalise(va, M)
            del deflate
            info["max_seam_cross_orthogonality"] = max(info["max_seam_cross_orthogonality"], cross)
            n_defl = int(defl.shape[1]) + (0 if head is None else int(head.shape[1]))
            info["windows"].append({"shift_hz": to_hz(shift), "count_below_shift": counts[shift], "k": k, "ncv": ncv,
                                    "deflated": n_defl, "found_again": j0 + (values.size - j1),
                                    "coverage_hz": (to_hz(max(low, 0.0)), to_hz(high)), "cross_deflated": cross, "solves": last_solves[0],
                                    "time_factor_s": t_fac, "time_lanczos_s": t_lz})
            say(f"window {len(info['windows'])}: {k} modes around {to_hz(shift):.3f} Hz ({n_defl} deflated, "
                f"{j0 + values.size - j1} found again), covering {to_hz(max(low, 0.0)):.3f}-{to_hz(high):.3f} Hz "
                f"({last_solves[0]} solves, {t_lz:.1f} s)")
            del vectors
            _release_free_heap()
            top = high
            last_shift = shift
            if use_top and top >= low_t:  # the gap is closed
                check_total(n_known + new_values.size)
                store.append(new_values, va)
                n_known += new_values.size
                seam_tail = np.array(va[:, max(0, va.shape[1] - 8) :] if va.shape[1] else defl[:, max(0, defl.shape[1] - 8) :], order="F")
                del va
                break
            if not use_top and complete(n_known + int(np.sum(new_values < lam_c)), new_values):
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
    if use_top:
        # the top window's modes join the others; the seam between the two stretches is checked
        # for M-orthogonality (the closing window was projected against the top window's lowest
        # vectors; a bottom window that reached the top window's coverage was not)
        d_up = min(8, upper_values.size)
        first = upper.columns(0, d_up)
        cross = 0.0
        if seam_tail.shape[1] and d_up:
            cross = float(np.max(np.abs(seam_tail.T @ (M @ first))))
            if cross > orthogonality_tolerance:
                first -= seam_tail @ (seam_tail.T @ (M @ first))
                _m_normalise(first, M)
        info["max_seam_cross_orthogonality"] = max(info["max_seam_cross_orthogonality"], cross)
        del seam_tail, head
        store.extend(upper, replace_first=first)
        del first
        top = max(top, lam_c)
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
    memory_bytes: float = WINDOW_MEMORY_BYTES,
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
