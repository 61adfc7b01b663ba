"""Record the smallest text of every figure of the registry (``data/figures/text_sizes.json``).

``python tools/record_figure_text.py`` builds every figure of :data:`gspnav.display.figures.FIGURES`
(a small Monte Carlo: a figure's text does not depend on the number of runs), measures each
figure's smallest text (:func:`gspnav.display.figures.legibility.record_of`) and writes the record
the render check reads (``tools/check_offline_render.py``).  ``tests/display/test_figures.py``
compares the committed record with the registry's figures.
"""

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from gspnav.base import io  # noqa: E402
from gspnav.display import figures  # noqa: E402
from gspnav.display.figures import context, legibility  # noqa: E402
from gspnav.model import flight  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: Runs of each Monte Carlo experiment (as the unit test's registry build).
MC_RUNS = 40


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "data" / Path(*legibility.RECORD)))
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    ctx = context.Context(flight.reference(), mc_runs=MC_RUNS, workers=1)
    built = {name: e.builder(ctx) for name, e in figures.FIGURES.items() if e.kind == "figure"}
    io.atomic_write_text(Path(a.out), legibility.render(built))
    print(f"{a.out}: {len(built)} figures, {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
