"""Timings of the influence functions and of the derivation + emission (prints, never asserts).

Usage: python benchmarks/bench_influence.py [--repeat 20]

Targets (issue 4): all 30 influence functions on the full flight <= 10 ms after import;
derivation + emission <= 30 s.  For context the script also times one elementwise pass
over an array of the size of H (N, 6, 30), which shows how fast the machine is right now.
"""

import argparse
import time

import numpy as np
from timing import best_and_median


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--skip-derive", action="store_true")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    from gspnav.model import influence
    from gspnav.model.generated import navigation_step as ns
    print(f"import gspnav.model.influence: {(time.perf_counter() - t0) * 1e3:.1f} ms")
    from gspnav.model.flight import load_reference
    flight, src = load_reference(), "data/reference_flight"
    n = flight.n
    print(f"flight: {src}, N = {n} samples, dt = {flight.dt} s")

    ref = np.random.default_rng(0).standard_normal((n, 6, 30))
    print("reference: one elementwise pass over (N, 6, 30): %.2f ms (best), %.2f ms (median)"
          % best_and_median(lambda: ref * 2.0, args.repeat))
    t0 = time.perf_counter()
    influence.influence_functions(flight)               # first call: loads (or compiles) the kernel
    print(f"first call after import (the kernel is loaded at import): {(time.perf_counter() - t0) * 1e3:.1f} ms")
    rows = [
        ("influence_functions (all 30, gravity on)", lambda: influence.influence_functions(flight)),
        ("influence_functions (gravity off)", lambda: influence.influence_functions(flight, gravity=False)),
        ("  acceleration_jacobian (generated)", lambda: influence.acceleration_jacobian(flight)),
        ("  gravity_gradient_along (generated)", lambda: influence.gravity_gradient_along(flight)),
    ]
    G = influence.gravity_gradient_along(flight)[:-1]
    M = ns.step_jacobian(flight.dt, G)
    J = influence.acceleration_jacobian(flight)
    x0 = np.zeros((6, 30))
    out = np.empty((n, 6, 30))
    rows.append(("  step matrices M (generated)", lambda: ns.step_jacobian(flight.dt, G)))
    rows.append(("  compiled recursion over time", lambda: influence._recursion_kernel(M, J, x0, flight.dt, True, out)))
    rows.append(("thesis G0 approximation", lambda: influence.influence_functions_g0(flight)))
    for label, fn in rows:
        b, m = best_and_median(fn, args.repeat)
        print(f"{label:48s} {b:8.2f} ms (best) {m:8.2f} ms (median)")

    if not args.skip_derive:
        from gspnav.regen import derive
        t0 = time.perf_counter()
        derive.render()
        print(f"derivation + emission (derive.render): {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
