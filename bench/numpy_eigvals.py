#!/usr/bin/env python3
"""A whole `huntmap map` of N x N x both groups against a batched
numpy.linalg.eigvals sweep of the same characteristic polynomials, in one script.

    python3 bench/numpy_eigvals.py [--size 2048] [--sample 131072] [--repeats 3] [--precision f64|f32] [--huntmap PATH]

Needs numpy (optional for the rest of huntmap: `pip install numpy`) and a release
build (`cargo build --release`). The grid is `huntmap bench`'s: speed 5-250 ft/s x
eps2 0.01-100 (log), g = 0.5, kappa = 1, here both groups (lateral and yaw) of the
built-in vehicle. numpy computes the eigenvalues of each polynomial's companion
matrix (6 x 6 complex), in batches, on as many processes as this process may
run on CPUs (huntmap uses as many threads). numpy is timed on an evenly spread sample of the
grid's polynomials (--sample, default 131072 of the 8.4 million) and its rate
applied to the whole grid; huntmap runs the whole grid, writing the field to a
temporary directory. The two alternate, --repeats times. Both rates are given
per wall second and per CPU-second (numpy: the workers' own CPU time for the
timed chunks, from time.process_time; huntmap: user + system of the whole
command, from getrusage), best and median, and the ratios best to best and
median to median.
"""
import argparse
import multiprocessing as mp
import os
import resource
import subprocess
import sys
import tempfile
import time

# the built-in vehicle wickens1965 (vehicles/wickens1965.toml), non-dimensional
ALPHA, RHO, SIGMA, H, J = 4.0 / 7.0, 4.4, 68.82, 3.6, 0.628
MU, MU_LAT, EPS2G, V0_FT_S = 16.64, 16.64, 0.6539, 100.0


def coefficients(np, v, eps2, rho_b, g=0.5, kappa=1.0, eta=0.0):
    """Ascending coefficients of P(s) (src/cpu/stability.rs `coefficients`)."""
    w = 1.0 / v
    z0 = MU * MU_LAT * ALPHA * np.ones_like(v)
    z1 = EPS2G * MU * w
    z2 = EPS2G * kappa * J + MU * MU_LAT * w * w
    z3 = kappa * (MU_LAT * J + MU) * w
    z4 = kappa * kappa * J * np.ones_like(v)
    half = rho_b * 0.5
    zero = np.zeros_like(v)
    r = [zero, zero, half * z0, half * z1, half * z2, half * z3, half * z4]
    q = [z0, z1, z2, z3 + half * MU * w, z4 + half * kappa * J, zero, zero]
    c = np.empty((v.size, 7), dtype=complex)
    for k in range(7):
        c[:, k] = r[k] + eps2 * q[k] + 1j * eps2 * g * q[k]
        if k > 0:
            c[:, k] += eta * q[k - 1]
    return c


def sample_points(np, size, sample):
    """Evenly spread (speed index, eps2 index, group) of the grid."""
    total = 2 * size * size
    idx = np.linspace(0, total - 1, min(sample, total)).astype(np.int64)
    group = idx // (size * size)
    rest = idx % (size * size)
    iy, ix = rest // size, rest % size
    speed = 5.0 + (250.0 - 5.0) * ix / (size - 1)
    eps2 = np.exp(np.log(0.01) + (np.log(100.0) - np.log(0.01)) * iy / (size - 1))
    rho_b = np.where(group == 0, RHO, SIGMA / (H * H))
    return speed / V0_FT_S, eps2, rho_b


def eig_chunk(args):
    """Solves one chunk; returns (unstable count, the worker's CPU seconds for it)."""
    t0 = time.process_time()
    import numpy as np

    v, eps2, rho_b = args
    c = coefficients(np, v, eps2, rho_b)
    n = 6
    comp = np.zeros((v.size, n, n), dtype=complex)
    comp[:, 1:, :-1] = np.eye(n - 1)
    comp[:, :, -1] = -c[:, :n] / c[:, n : n + 1]
    ev = np.linalg.eigvals(comp)
    # the largest growth rate of the physical roots (Im s > 0), as huntmap maps
    growth = np.where(ev.imag > 0, ev.real, -np.inf).max(axis=1)
    return int((growth > 0).sum()), time.process_time() - t0


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int, default=2048, help="grid points along each axis")
    ap.add_argument("--sample", type=int, default=131072, help="polynomials numpy solves")
    ap.add_argument("--huntmap", default="target/release/huntmap", help="the huntmap binary")
    ap.add_argument("--repeats", type=int, default=3,
                    help="numpy and huntmap runs, alternating (best and median are printed)")
    ap.add_argument("--precision", choices=["f64", "f32"], default="f64",
                    help="huntmap's kernel precision (f32: the f32 lanes, points whose roots fail "
                         "their checks recomputed in f64; numpy is f64 either way)")
    a = ap.parse_args()
    try:
        import numpy as np
    except ImportError:
        sys.exit("numpy is not installed (pip install numpy); it is optional")
    # the CPUs this process may run on, as rayon counts them (affinity)
    procs = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    total = 2 * a.size * a.size

    v, eps2, rho_b = sample_points(np, a.size, a.sample)
    chunks = [(v[i::procs * 8], eps2[i::procs * 8], rho_b[i::procs * 8]) for i in range(procs * 8)]
    n = v.size
    np_rates, hm_rates = [], []
    with mp.get_context("fork").Pool(procs) as pool, tempfile.TemporaryDirectory() as d:
        pool.map(eig_chunk, chunks[:procs])  # warm the workers (imports), not timed
        cmd = [a.huntmap, "map", "--x", f"speed:5:250:{a.size}", "--y", f"eps2:0.01:100:{a.size}:log",
               "--fixed", "g=0.5", "--fixed", "kappa=1", "--group", "both", "--backend", "cpu",
               "--precision", a.precision, "--field", os.path.join(d, "f.npy"), "--quiet"]
        for r in range(max(a.repeats, 1)):
            # numpy: the workers' own CPU time for the timed chunks (a pool's CPU
            # time reaches RUSAGE_CHILDREN only when it ends, warm-up included)
            w0 = time.perf_counter()
            cpu = sum(c for _, c in pool.map(eig_chunk, chunks))
            np_wall = time.perf_counter() - w0
            np_rates.append((n / np_wall, n / max(cpu, 1e-9)))
            # huntmap: the whole command, start to end (its CPU time reaches
            # RUSAGE_CHILDREN when it exits)
            path = os.path.join(d, "f.npy")
            if os.path.exists(path):
                os.remove(path)
            c0, w0 = cpu_children(), time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            hm_wall = time.perf_counter() - w0
            hm_cpu = cpu_children() - c0
            hm_rates.append((total / hm_wall, total / hm_cpu))
            print(f"run {r + 1}: numpy {n / np_wall:,.0f} /s, {n / max(cpu, 1e-9):,.0f} per CPU-second; "
                  f"huntmap {total / hm_wall:,.0f} /s, {total / hm_cpu:,.0f} per CPU-second; "
                  f"x{(total / hm_cpu) / (n / max(cpu, 1e-9)):.1f} per CPU-second")

    def best_median(xs):
        xs = sorted(xs)
        m = len(xs)
        return xs[-1], (xs[m // 2] if m % 2 else 0.5 * (xs[m // 2 - 1] + xs[m // 2]))

    (npw_b, npw_m), (npc_b, npc_m) = (best_median([r[k] for r in np_rates]) for k in (0, 1))
    (hmw_b, hmw_m), (hmc_b, hmc_m) = (best_median([r[k] for r in hm_rates]) for k in (0, 1))
    runs = len(np_rates)
    print(f"numpy.linalg.eigvals, companion matrices, {procs} processes, {n} polynomials per run, "
          f"{runs} run(s) alternating with huntmap, best / median: {npw_b:,.0f} / {npw_m:,.0f} /s, "
          f"{npc_b:,.0f} / {npc_m:,.0f} per CPU-second")
    print(f"huntmap map {a.size} x {a.size} x both groups (CPU backend, {a.precision}, field written), "
          f"{total} polynomials per run, best / median: {hmw_b:,.0f} / {hmw_m:,.0f} /s, "
          f"{hmc_b:,.0f} / {hmc_m:,.0f} per CPU-second")
    print(f"ratio huntmap / numpy, best to best (median to median): x{hmw_b / npw_b:.1f} (x{hmw_m / npw_m:.1f}) "
          f"per wall second, x{hmc_b / npc_b:.1f} (x{hmc_m / npc_m:.1f}) per CPU-second")


if __name__ == "__main__":
    main()
