"""Start-up of the dashboard in a fresh interpreter (prints, never asserts).

Usage: python benchmarks/bench_startup.py [--runs 5]

Each run is a new ``python`` process (this interpreter, this ``PYTHONPATH``) that times
``import gspnav`` with ``gspnav.widgets`` (which brings in influence and scenarios), then the first
dashboard figure: a :class:`gspnav.widgets.Workbench` on the reference flight and one
:func:`gspnav.widgets.render` of the default state with the estimates panel closed, as the
dashboard's first cell does.  Printed: the total and its phases (the libraries' imports one by one,
the package's own modules, the Workbench, matplotlib's import and the first render's phases).  The numba kernels come from their on-disk cache (``cache=True``): the
first run after a change of a kernel compiles it and is not representative, so one untimed run goes
first.  Goal (issue 15): median <= 1.5 s.  :func:`startup` is called by ``bench_all.py``.
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

#: What each fresh process runs; it prints the phases in seconds as JSON.  The libraries the
#: package imports are imported one by one first, each timed alone (the total is the same as
#: importing them through ``gspnav``; the phases say where it goes); ``gspnav`` is then the rest.
SNIPPET = """
import time
marks = [time.perf_counter()]
def mark():
    marks.append(time.perf_counter())
    return marks[-1] - marks[-2]
lib = {}
import numpy
lib["numpy"] = mark()
import numba
lib["numba"] = mark()
import scipy.linalg
lib["scipy.linalg"] = mark()
import ipywidgets
lib["ipywidgets"] = mark()
import gspnav
from gspnav import widgets
lib["gspnav"] = mark()
bench = widgets.Workbench()
workbench = mark()
import matplotlib.figure, matplotlib.backends.backend_agg
mpl = mark()
timings = {}
widgets.render(widgets.State(), bench, estimates=False, timings=timings)
figure = mark()
import json, sys
heavy = [m for m in ("matplotlib.pyplot", "sympy", "scipy.integrate", "tqdm") if m in sys.modules]
print(json.dumps({"import": sum(lib.values()), "libraries": lib, "workbench": workbench, "matplotlib": mpl,
                  "render": figure, "render_phases": timings, "figure": mpl + figure,
                  "total": marks[-1] - marks[0], "heavy": heavy,
                  "coverage_loaded": "coverage" in sys.modules}))
"""


def startup(runs=5):
    """Run :data:`SNIPPET` in ``runs`` fresh processes (after one untimed); return the list of dicts."""
    env = dict(os.environ, MPLBACKEND="Agg")
    out = []
    for i in range(runs + 1):
        run = subprocess.run([sys.executable, "-c", SNIPPET], env=env, capture_output=True, text=True,
                             check=True)
        if i:
            out.append(json.loads(run.stdout.strip().splitlines()[-1]))
    return out


def print_startup(rows, goal_s=1.5):
    med = {k: float(np.median([r[k] for r in rows])) for k in ("import", "workbench", "figure", "total")}
    each = ", ".join(f"{r['total']:.2f}" for r in rows)
    heavy = sorted(set(sum((r["heavy"] for r in rows), [])))
    print(f"start-up, fresh process, median of {len(rows)}: {med['total']:.2f} s (import gspnav + widgets "
          f"{med['import']:.2f} s, Workbench {med['workbench']:.2f} s, first figure {med['figure']:.2f} s; "
          f"runs {each} s; heavy modules loaded: {heavy}) | goal <= {goal_s:g} s: "
          f"{'met' if med['total'] <= goal_s else 'NOT met'}")
    if rows and "libraries" in rows[0]:
        libs = ", ".join(f"{k} {np.median([r['libraries'][k] for r in rows]):.2f}" for k in rows[0]["libraries"])
        phases = ", ".join(f"{k} {np.median([r['render_phases'][k] for r in rows]) * 1e3:.0f} ms"
                           for k in ("compute", "limits", "draw", "encode"))
        print(f"    import, median s: {libs} (gspnav: its own modules, on top of the libraries; numba imported "
              f"coverage: {rows[0]['coverage_loaded']})")
        print(f"    first figure, median: import matplotlib.figure + backend_agg "
              f"{np.median([r['matplotlib'] for r in rows]):.2f} s, render {np.median([r['render'] for r in rows]):.2f} s "
              f"({phases}; limits = the envelope's 7 scenarios, draw = the first full draw)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args(argv)
    print("load average (1, 5, 15 min): %.2f %.2f %.2f on %d CPUs" % (*os.getloadavg(), os.cpu_count()))
    print_startup(startup(args.runs))


if __name__ == "__main__":
    main()
