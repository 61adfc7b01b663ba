"""Timings of gspnav.estimation.kalman on the thesis's filter problem (prints; not a test).

307 updates (one per 16 cycles up to Tkor = 295.5 s), m = 6, n = 30, H = the 3σ-normalized
influence functions of the reference flight.
Run: ``python benchmarks/bench_kalman.py``.
"""

import timeit

import numpy as np

from gspnav.estimation import kalman as kf
from gspnav.estimation import least_squares as lsq


def best_ms(fn, repeat=7):
    fn()
    return min(timeit.repeat(fn, number=1, repeat=repeat)) * 1e3


def thesis_problem():
    """The thesis's filter on the reference flight: 307 updates, 3σ-normalized H, all errors at +3σ."""
    from gspnav.model import errors, influence, injection
    from gspnav.model.flight import load_reference
    f = load_reference()
    idx = 16 * np.arange(1, 400)
    idx = idx[f.t[idx] <= 295.5]
    H = influence.influence_functions(f)[idx] * errors.LISTING_NORMALIZER_SI
    r, v = injection.simulate_telemetry(f, errors.LISTING_3SIGMA_VECTOR)
    z = np.concatenate([f.r - r, f.v - v], axis=-1)[idx]
    return z, H


def main():
    rng = np.random.default_rng(1)
    z, H = thesis_problem()
    M, m, n = H.shape
    print(f"thesis problem: M = {M} updates, m = {m}, n = {n}")
    R, P0, x0 = 1e-4 * np.eye(m), np.eye(n), np.zeros(n)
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
        ("batch_least_squares (1 run)", lambda: lsq.batch_least_squares(z, H, R, x0, P0)),
    ]
    for name, fn in rows:
        print(f"{name:45s} {best_ms(fn, repeat=3 if 'per-run' in name else 7):9.2f} ms")
    ls = lsq.batch_least_squares(z, H, R, x0, P0)
    for form in ("joseph", "listing"):
        res = kf.run_filter(z, H, R, x0, P0, form=form)
        print(f"recursive ({form}) vs batch QR: |dx|/|x| = "
              f"{np.linalg.norm(res.x[-1] - ls.x) / np.linalg.norm(ls.x):.2e}, "
              f"|dP|/|P| = {np.linalg.norm(res.P[-1] - ls.P) / np.linalg.norm(ls.P):.2e}")
    print(f"cond(J) = {ls.cond_information:.2e}, cond(D J D) = {ls.cond_equilibrated:.2e}")


if __name__ == "__main__":
    main()
