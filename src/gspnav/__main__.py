"""Command line of the workbook: ``python -m gspnav {figures,montecarlo} ...``.

``figures``
    Regenerate every figure (PNG) and table (Markdown) of the book into a folder
    (:mod:`gspnav.figures`).
``montecarlo``
    Run seeded Monte Carlo experiments (:mod:`gspnav.montecarlo`) and write per-run CSV, a JSON
    summary and the chapter's figures.
"""

import argparse
import sys
import time

_MC_DESCRIPTION = """\
Monte Carlo runs of one of the thesis's experiments: every run draws the scenario's errors
from the 3-sigma preset (sigma = 3-sigma/3, the listing's normrnd(0, x/3)) and, if asked,
white GNSS noise; then it injects them (the listing's nonlinear model, or z = -H p with
--injection linear), runs the Kalman filter up to the correction time, resets to GNSS and
compensates.  Written to --out: <stem>.csv (one row per run: drawn errors in SI, end-of-flight
errors of the three curves, reductions, mean NIS, final NEES), <stem>.json (settings,
percentiles, NEES/NIS against their 95 % chi-square bands) and <stem>_*.png (histograms and
consistency plots).  The result depends on --runs and --seed only (not on --workers)."""


def _montecarlo_parser(sub):
    from gspnav import correction, montecarlo, scenarios
    p = sub.add_parser("montecarlo", help="seeded Monte Carlo runs of one experiment",
                       description=_MC_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=1000, help="number of runs (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="seed of every random draw (default 0)")
    p.add_argument("--scenario", default="all", choices=list(scenarios.THESIS_SCENARIOS),
                   help="which parameters are drawn (default all); the others are zero")
    p.add_argument("--variant", default="consistent", choices=list(correction.VARIANTS),
                   help="filter and compensation rules (default consistent)")
    p.add_argument("--injection", default="nonlinear", choices=list(montecarlo.INJECTIONS),
                   help="truth model (default nonlinear; linear gives filter statistics only)")
    p.add_argument("--gnss-sigma-r", type=float, default=0.0, metavar="M",
                   help="GNSS position noise per axis, m (default 0: the thesis)")
    p.add_argument("--gnss-sigma-v", type=float, default=0.0, metavar="MPS",
                   help="GNSS velocity noise per axis, m/s (default 0)")
    p.add_argument("--matched-prior", action="store_true",
                   help="P0 = I/9, the variance of the draws (the listing's P0 = I is 9x larger)")
    p.add_argument("--t-correction", type=float, default=correction.T_CORRECTION_S, metavar="S",
                   help=f"correction time, s (default {correction.T_CORRECTION_S})")
    p.add_argument("--workers", type=int, default=montecarlo.default_workers(),
                   help="worker processes (default: the CPUs, at most 8)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--no-figures", action="store_true", help="write only the CSV and JSON files")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def _montecarlo(args):
    import matplotlib
    matplotlib.use("Agg")
    from pathlib import Path
    from gspnav import io, montecarlo, plots
    from gspnav.flight import load_reference
    from gspnav.widgets import figure_png
    flight = load_reference()
    t0 = time.perf_counter()
    res = montecarlo.run_montecarlo(
        flight, args.scenario, args.variant, args.runs, args.seed, injection=args.injection,
        t_correction=args.t_correction, gnss_sigma_r_m=args.gnss_sigma_r, gnss_sigma_v_mps=args.gnss_sigma_v,
        P0_scale=montecarlo.P0_SCALE_MATCHED if args.matched_prior else 1.0, workers=args.workers,
        progress=not args.quiet)
    elapsed = time.perf_counter() - t0
    paths = montecarlo.write_results(res, args.out)
    label = f"{args.scenario} / {args.variant} / {args.injection}"
    if not args.no_figures:
        stem = paths[0].stem
        c = montecarlo.consistency(res)
        figs = {"nees": plots.plot_consistency(res.t_updates_s, {label: c["anees"][1:]}, c["nees_band"],
                                               "average NEES", "NEES averaged over the runs"),
                "nis": plots.plot_consistency(res.t_updates_s, {label: c["anis"]}, c["nis_band"],
                                              "average NIS", "NIS averaged over the runs")}
        if res.end_dr_m is not None:
            figs["end_dr"] = plots.plot_end_error_histograms({label: res})
            figs["reduction"] = plots.plot_reduction_histograms({label: res})
        for name, fig in figs.items():
            path = Path(args.out) / f"{stem}_{name}.png"
            io.atomic_write_bytes(path, figure_png(fig))
            paths.append(path)
    print(f"{res.n_runs} runs in {elapsed:.2f} s ({res.n_runs / elapsed:.0f} runs/s, {args.workers} workers)")
    if res.end_dr_m is not None:
        print(montecarlo.summary_markdown({label: res}))
    print(montecarlo.consistency_markdown({label: res}))
    for p in paths:
        print(f"wrote {p}")
    return 0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(
        prog="python -m gspnav", description=__doc__.split("\n\n")[0] + "\n\n" + __doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", metavar="{figures,montecarlo}")
    sub.add_parser("figures", help="regenerate every figure and table of the book (see: figures --help)",
                   add_help=False)
    _montecarlo_parser(sub)
    if argv and argv[0] == "figures":
        from gspnav import figures
        return figures.main(argv[1:])
    args = ap.parse_args(argv)
    if args.command is None:
        ap.print_help()
        return 2
    try:
        return _montecarlo(args)
    except ValueError as exc:
        ap.exit(2, f"python -m gspnav montecarlo: error: {exc}\n")


if __name__ == "__main__":
    sys.exit(main())
