"""Start-up of the dashboard in a fresh interpreter (prints, never asserts).

Usage: python benchmarks/bench_startup.py [--runs 5]

Each run is a new ``python`` process (this interpreter, this ``PYTHONPATH``) that times
``import gspnav`` with ``gspnav.display.dashboard`` and ``gspnav.display.workbench`` (which bring in
ipywidgets, influence and scenarios), then the first dashboard figure: a
:class:`gspnav.display.workbench.Workbench` on the reference flight and what
:func:`gspnav.display.workbench.render` does for the default state with the estimates panel closed,
as the dashboard's first cell does — its phases called one after the other and timed (compute,
limits, draw, encode, table).  Printed: the total and its phases (the libraries' imports one by one,
the package's own modules, the Workbench, matplotlib's import and the first render's phases).
The numba kernels come from their on-disk cache (``cache=True``): the
first run after a change of a kernel compiles it and is not representative, so one untimed run goes
first.  Goal (issue 15): median <= 1.5 s.  Then the floor under it (:func:`floor`): the same
libraries' imports, numba's first cached kernel and a first labelled matplotlib draw, without the
package.  :func:`startup` and :func:`floor` are called by ``bench_all.py``.
"""

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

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
from gspnav.display import dashboard, workbench as wb
lib["gspnav"] = mark()
bench = wb.Workbench()
workbench = mark()
import matplotlib.figure, matplotlib.backends.backend_agg
mpl = mark()
timings = {}
s = wb.validate(wb.State(), bench.flight)             # the phases of wb.render, one by one
result = wb.compute(s, bench)
timings["compute"] = mark()
bench.envelope(s)
timings["limits"] = mark()
rgba = wb.draw(s, result, bench)
timings["draw"] = mark()
wb.encode(rgba)
timings["encode"] = mark()
from gspnav.experiments import scenarios
scenarios.format_table(result)
timings["table"] = mark()
figure = sum(timings.values())
import json, sys
heavy = [m for m in ("matplotlib.pyplot", "sympy", "scipy.integrate", "tqdm") if m in sys.modules]
print(json.dumps({"import": sum(lib.values()), "libraries": lib, "workbench": workbench, "matplotlib": mpl,
                  "render": figure, "render_phases": timings, "figure": mpl + figure,
                  "total": marks[-1] - marks[0], "heavy": heavy,
                  "coverage_loaded": "coverage" in sys.modules}))
"""


#: The floor under any dashboard built on these libraries: what each fresh process of
#: :func:`floor` runs.  numpy, numba with one cached kernel loaded and called (numba's first
#: kernel of a process sets up its compiler's target, whatever the kernel), ipywidgets,
#: matplotlib's figure and Agg canvas, and a first draw of three empty axes labelled like the
#: dashboard's (mathtext), encoded as PNG: none of the package's work.
FLOOR_SNIPPET = """
import time
t0 = time.perf_counter()
import numpy as np
import numba
@numba.njit("f8(f8[::1])", cache=True)
def _floor_kernel(x):
    return x.sum()
_floor_kernel(np.ones(3))
import ipywidgets
import io
import matplotlib.figure, matplotlib.backends.backend_agg
fig = matplotlib.figure.Figure(figsize=(9.5, 6.2), dpi=72)
for k, ax in enumerate(fig.subplots(3, 1, sharex=True)):
    ax.set_ylabel(r"$\\delta r_%s$, m" % "xyz"[k])
    ax.plot(np.arange(2200.0), np.sin(np.arange(2200.0) / 300.0) * (k + 1), label="curve")
ax.legend()
fig.suptitle("floor")
matplotlib.backends.backend_agg.FigureCanvasAgg(fig)
fig.savefig(io.BytesIO(), format="png")
import json
print(json.dumps({"total": time.perf_counter() - t0}))
"""


def floor(runs=5):
    """Run :data:`FLOOR_SNIPPET` in ``runs`` fresh processes (after one untimed, which compiles
    its kernel into the cache); return the totals, s."""
    import tempfile
    out = []
    with tempfile.TemporaryDirectory(prefix="gspnav-floor-") as tmp:
        script = Path(tmp) / "floor.py"          # a file: numba caches the kernels of files only
        script.write_text(FLOOR_SNIPPET, encoding="utf-8")
        env = dict(os.environ, MPLBACKEND="Agg", NUMBA_CACHE_DIR=tmp)
        for i in range(runs + 1):
            run = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True, check=True)
            if i:
                out.append(json.loads(run.stdout.strip().splitlines()[-1])["total"])
    return out


def print_floor(totals, goal_s=1.5):
    print(f"    floor (numpy, numba's first cached kernel, ipywidgets, matplotlib, a first draw of three "
          f"labelled axes to PNG; no gspnav), median of {len(totals)}: {np.median(totals):.2f} s "
          f"(runs {', '.join(f'{t:.2f}' for t in totals)} s) — the goal's {goal_s:g} s minus this is what "
          f"the package's own work may take")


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
    print(f"start-up, fresh process, median of {len(rows)}: {med['total']:.2f} s (import gspnav + dashboard "
          f"{med['import']:.2f} s, Workbench {med['workbench']:.2f} s, first figure {med['figure']:.2f} s; "
          f"runs {each} s; heavy modules loaded: {heavy}) | goal <= {goal_s:g} s: "
          f"{'met' if med['total'] <= goal_s else 'NOT met'}")
    if rows and "libraries" in rows[0]:
        libs = ", ".join(f"{k} {np.median([r['libraries'][k] for r in rows]):.2f}" for k in rows[0]["libraries"])
        phases = ", ".join(f"{k} {np.median([r['render_phases'][k] for r in rows]) * 1e3:.0f} ms"
                           for k in ("compute", "limits", "draw", "encode"))
        print(f"    import, median s: {libs} (gspnav: its own modules, on top of the libraries; numba imported "
              f"coverage: {rows[0]['coverage_loaded']})")
        render = np.median([r["render"] for r in rows])
        print(f"    first figure, median: import matplotlib.figure + backend_agg "
              f"{np.median([r['matplotlib'] for r in rows]):.2f} s, render {render:.2f} s "
              f"({phases}; limits = the envelope's 7 scenarios, draw = the first full draw)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args(argv)
    print("load average (1, 5, 15 min): %.2f %.2f %.2f on %d CPUs" % (*os.getloadavg(), os.cpu_count()))
    print_startup(startup(args.runs))
    print_floor(floor(args.runs))


if __name__ == "__main__":
    main()
