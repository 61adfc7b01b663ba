"""Timings of gspnav.kalman for the thesis's filter size (prints; not a test).

308 updates (one per 16 cycles up to Tkor = 295.5 s), m = 6, n = 30.
Run: ``python benchmarks/bench_kalman.py``.
"""

import timeit

import numpy as np

from gspnav import kalman as kf


def best_ms(fn, repeat=7):
    fn()
    return min(timeit.repeat(fn, number=1, repeat=repeat)) * 1e3


def main():
    rng = np.random.default_rng(1)
    M, m, n = 308, 6, 30
    t = np.linspace(0.96, 295.5, M) / 295.5
    scales = 10.0 ** rng.uniform(-3, 2, n)
    H = scales * rng.normal(size=(m, n)) * t[:, None, None] ** rng.integers(1, 4, n)
    R, P0, x0 = 1e-4 * np.eye(m), np.eye(n), np.zeros(n)
    x_true = rng.normal(size=n)
    z = np.einsum("kij,j->ki", H, x_true) + 1e-2 * rng.normal(size=(M, m))
    zb = z[None] + 1e-2 * rng.normal(size=(30, M, m))
    Hb = H[None] * (1 + 0.01 * rng.normal(size=(30, 1, 1, n)))
    cov = kf.covariance_sequence(H, R, P0)
    rows = [
        ("run_filter Joseph (1 run)", lambda: kf.run_filter(z, H, R, x0, P0)),
        ("run_filter listing form (1 run)", lambda: kf.run_filter(z, H, R, x0, P0, form="listing")),
        ("covariance_sequence only", lambda: kf.covariance_sequence(H, R, P0)),
        ("run_filter with cached covariance (1 run)", lambda: kf.run_filter(z, H, R, x0, P0, covariance=cov)),
        ("run_filter, 30 runs, shared H", lambda: kf.run_filter(zb, H, R, x0, P0)),
        ("run_filter, 30 runs, per-run H", lambda: kf.run_filter(zb, Hb, R, x0, P0)),
        ("batch_least_squares (1 run)", lambda: kf.batch_least_squares(z, H, R, x0, P0)),
    ]
    for name, fn in rows:
        print(f"{name:45s} {best_ms(fn, repeat=3 if 'per-run' in name else 7):9.2f} ms")
    res = kf.run_filter(z, H, R, x0, P0)
    ls = kf.batch_least_squares(z, H, R, x0, P0)
    print(f"recursive vs batch: |dx|/|x| = {np.linalg.norm(res.x[-1] - ls.x) / np.linalg.norm(ls.x):.2e}, "
          f"|dP|/|P| = {np.linalg.norm(res.P[-1] - ls.P) / np.linalg.norm(ls.P):.2e}; "
          f"cond(J) = {ls.cond_information:.2e}, cond(DJD) = {ls.cond_equilibrated:.2e}")


if __name__ == "__main__":
    main()
