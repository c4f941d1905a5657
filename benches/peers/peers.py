"""Peers beside mcvar (benches/peers/run.sh): ducc0's general adjoint SHT on S²
and FINUFFT's type-1 on T², on the points mcvar wrote, one thread, with the
accuracy of each against mcvar's exact estimator (its direct SH sum, its exact
periodogram kernel), max over l or ω of |P̃ − P|/P.

usage: peers.py sphere POINTS.npy L MCVAR_OUTDIR
       peers.py sphere-threads POINTS.npy L MCVAR_OUTDIR
       peers.py torus  POINTS.npy K MCVAR_OUTDIR
Prints `name seconds max-relative-error` lines (best of 3 after a warm-up).
"""
import sys
import time

import numpy as np


def best_of(reps, f):
    out = f()
    best = float("inf")
    for _ in range(reps):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def max_rel(a, exact):
    return float(np.max(np.abs(a - exact) / np.maximum(np.abs(exact), 1e-300)))


def sphere(points, lmax, outdir):
    import ducc0

    p = points[0]
    n = p.shape[0]
    theta = np.arctan2(np.hypot(p[:, 0], p[:, 1]), p[:, 2])
    phi = np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi)
    loc = np.ascontiguousarray(np.stack([theta, phi], axis=1))
    ones = np.ones((1, n))
    exact = np.load(f"{outdir}/direct.npy")
    # healpy order: index of (l, m) is m(2L+1−m)/2 + l.
    m_of = np.concatenate([np.full(lmax + 1 - m, m) for m in range(lmax + 1)])
    l_of = np.concatenate([np.arange(m, lmax + 1) for m in range(lmax + 1)])
    w = np.where(m_of == 0, 1.0, 2.0)

    def spectrum(eps):
        alm = ducc0.sht.adjoint_synthesis_general(
            map=ones, spin=0, lmax=lmax, loc=loc, epsilon=eps, nthreads=1
        )[0]
        s = np.bincount(l_of, weights=w * np.abs(alm) ** 2, minlength=lmax + 1)
        return 4 * np.pi * s / (n * (2 * np.arange(lmax + 1) + 1))

    for eps in (1e-12, 1e-10, 3e-10, 1e-9, 3e-9, 1e-8):
        t, ps = best_of(3, lambda: spectrum(eps))
        print(f"ducc0-{eps:.0e} {t:.6f} {max_rel(ps, exact):.3e}")


def sphere_threads(points, lmax, outdir):
    """ducc0 at 1e-10 on the first realization, 1 and 2 threads (its own
    parallel transform), seconds per spectrum."""
    import ducc0

    p = points[0]
    theta = np.arctan2(np.hypot(p[:, 0], p[:, 1]), p[:, 2])
    phi = np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi)
    loc = np.ascontiguousarray(np.stack([theta, phi], axis=1))
    ones = np.ones((1, p.shape[0]))
    for threads in (1, 2):
        t, _ = best_of(
            3,
            lambda: ducc0.sht.adjoint_synthesis_general(
                map=ones, spin=0, lmax=lmax, loc=loc, epsilon=1e-10, nthreads=threads
            ),
        )
        print(f"ducc0-1e-10-{threads}-threads {t:.6f}")


def torus(points, k, outdir):
    import finufft

    p = points[0]
    n = p.shape[0]
    exact = np.load(f"{outdir}/exact.npy")
    # mcvar's S(ω) = Σ e^{−2πiω·x}: FINUFFT's type 1 with isign −1 at 2π·x,
    # modes −K..K on each axis (its default CMCL order), ω_x the first axis.
    x = 2 * np.pi * p[:, 0]
    y = 2 * np.pi * p[:, 1]
    c = np.ones(n, dtype=np.complex128)
    plan = finufft.Plan(1, (2 * k + 1, 2 * k + 1), eps=1e-9, isign=-1, nthreads=1)
    plan.setpts(x, y)

    def periodogram():
        f = plan.execute(c)
        return (np.abs(f) ** 2 / n).ravel()

    t, pg = best_of(3, periodogram)
    pg[pg.size // 2] = n  # the DC entry, as mcvar sets it
    print(f"finufft-1e-9 {t:.6f} {max_rel(pg, exact):.3e}")


if __name__ == "__main__":
    mode, path, size, outdir = sys.argv[1:5]
    pts = np.load(path)
    {"sphere": sphere, "sphere-threads": sphere_threads, "torus": torus}[mode](
        pts, int(size), outdir
    )
