"""Timing of one complete scenario: injection + filter + correction + compensation (prints, never asserts).

Usage: python benchmarks/bench_scenarios.py [--repeat 30]

Target (issue 5): one scenario with all 30 errors in <= 20 ms after import.  The first call
also computes the influence functions and the filter's covariance sequence, which depend only
on the flight, the correction time and the filter settings and are cached; it is timed
separately.  For context the script times one elementwise pass over an (N, 6, 30) array.
"""

import argparse
import time

import numpy as np

from timing import best_and_median


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=30)
    args = ap.parse_args(argv)
    from gspnav import scenarios
    from gspnav.flight import load_reference

    flight = load_reference()
    t0 = time.perf_counter()
    scenarios.run_scenario(flight, "all")
    first = (time.perf_counter() - t0) * 1e3
    print(f"first scenario (influence functions + covariance sequence + run): {first:8.1f} ms")
    for name in scenarios.THESIS_SCENARIOS:
        for variant in ("listing", "consistent"):
            scenarios.run_scenario(flight, name, variant=variant)          # warm the caches
            best, med = best_and_median(lambda: scenarios.run_scenario(flight, name, variant=variant), args.repeat)
            print(f"scenario {name:22s} {variant:10s}: best {best:6.1f} ms, median {med:6.1f} ms")
    best, med = best_and_median(lambda: scenarios.run_scenario(flight, "all", t_correction=200.0), 3)
    print(f"new correction time (covariance sequence recomputed once, then cached): best {best:.1f} ms")
    a = np.ones((flight.n, 6, 30))
    best, _ = best_and_median(lambda: a * 1.0001, 20)
    print(f"machine speed reference: one pass over an (N, 6, 30) array: {best:.2f} ms")


if __name__ == "__main__":
    main()
