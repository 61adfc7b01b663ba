"""Timings of gspnav.model.platform and gspnav.model.injection on the reference flight (prints; not a test).

Run: ``python benchmarks/bench_injection.py``.
"""

import time
import timeit

import numpy as np


def best_ms(fn, number=1, repeat=7):
    """Best time of ``fn`` in ms, after one warm-up call (imports, compiled kernels)."""
    fn()
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e3


def main():
    t0 = time.perf_counter()
    from gspnav.model import errors, navigation
    from gspnav.model import injection as inj
    from gspnav.model import platform as plat
    from gspnav.model.flight import load_reference
    flight = load_reference()
    print(f"import + load_reference: {(time.perf_counter() - t0) * 1e3:.1f} ms, N = {flight.n}")

    p = errors.LISTING_3SIGMA_VECTOR
    rng = np.random.default_rng(0)
    batch = np.stack([errors.sample(p, rng) for _ in range(30)])
    wc = flight.wdot * (1 + p[21:24]) + p[24:27]
    om = plat.drift_increments(wc, p, flight.dt)

    rows = [
        ("platform product, series (1 set)", lambda: plat.ordered_product(om)),
        ("platform product, sequential loop (1 set)", lambda: plat.ordered_product_sequential(om)),
        ("measured_wdot listing (1 set)", lambda: plat.measured_wdot(flight, p)),
        ("measured_wdot exact (1 set)", lambda: plat.measured_wdot(flight, p, model="exact")),
        ("measured_wdot listing (30 sets)", lambda: plat.measured_wdot(flight, batch)),
        ("propagate_deviation (1 set)",
         lambda: inj.propagate_deviation(flight, np.zeros_like(flight.wdot) + 1e-5, dv0=p[27:30])),
        ("simulate_telemetry deviation (1 set)", lambda: inj.simulate_telemetry(flight, p)),
        ("simulate_telemetry deviation (30 sets)", lambda: inj.simulate_telemetry(flight, batch)),
        ("navigation.integrate (1 set)", lambda: navigation.integrate(flight, flight.wdot)),
        ("simulate_telemetry sequential (1 set)",
         lambda: inj.simulate_telemetry(flight, p, integrator="sequential")),
        ("simulate_telemetry sequential (30 sets)",
         lambda: inj.simulate_telemetry(flight, batch, integrator="sequential")),
    ]
    for name, fn in rows:
        rep = 2 if "sequential" in name or "integrate" in name else 7
        print(f"{name:45s} {best_ms(fn, repeat=rep):9.2f} ms")

    seq = plat.ordered_product_sequential(om)
    ser = plat.ordered_product(om, minus_identity=False)
    print(f"series vs sequential product, max |diff|: {np.abs(seq - ser).max():.2e}")
    r1, v1 = inj.simulate_telemetry(flight, p, integrator="sequential")
    r2, v2 = inj.simulate_telemetry(flight, p)
    print(f"deviation vs sequential: max |dr| {np.abs(r1 - r2).max():.2e} m, "
          f"max |dv| {np.abs(v1 - v2).max():.2e} m/s")


if __name__ == "__main__":
    main()
