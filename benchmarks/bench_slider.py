"""Slider latency of the live dashboard, browser and kernel side (prints, never asserts).

Usage: python benchmarks/bench_slider.py [--moves 20] [--skip-browser] [--skip-kernel]

Browser side
    Serves ``notebooks/dashboard.ipynb`` with Voilà on 127.0.0.1 (template ``gspnav`` of
    ``tools/jupyter``, as ``tools/check_dashboard.py`` does) and runs ``benchmarks/bench_slider.mjs``
    in Debian's headless Chromium: ``--moves`` arrow-key moves of the correction-time slider and of
    the magnitude slider, each timed from the key release to the new figure decoded in the page.
Kernel side
    The same sequences of states through :func:`gspnav.widgets.render` on one
    :class:`gspnav.widgets.Workbench` (what the dashboard holds), with the phases timed by the
    ``timings`` argument of ``render``: compute (validation + scenario), limits (the fixed axis
    limits of a new experiment or magnitude), draw (matplotlib), encode (PNG), table.  Run on the
    code before issue 15 (no ``widgets.png_bytes``), the phases are those of the old full redraw.

Goal (issue 15): median <= 50 ms from release to figure; the scenario for a fresh correction time
<= 10 ms.  :func:`browser_latency` and :func:`kernel_split` are called by ``bench_all.py``.
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "_build" / "bench-slider"
sys.path.insert(0, str(ROOT / "tools"))

#: Step of the correction-time and magnitude sliders (gspnav.widgets.dashboard).
T_STEP_S, K_STEP = 0.5, 0.25


def _pct(values):
    v = np.asarray(values, dtype=float)
    return float(np.median(v)), float(np.percentile(v, 90))


def browser_latency(moves=20, src=ROOT / "src"):
    """Run the browser benchmark once; return ``{slider: {"decoded": [...], ...}}`` (ms) or ``None``.

    ``src`` is the folder whose ``gspnav`` the Voilà kernel imports (another checkout's, to compare).

    ``None`` (with a message) when Chromium, Node.js or Voilà is missing or the run failed.
    """
    from browser_env import BROWSER_DIR, find_node
    from check_dashboard import NOTEBOOK, VOILA_TEMPLATE, VOILA_TEMPLATES, _free_port, _stop, _wait_port
    node = find_node("slider benchmark")
    voila = Path(sys.executable).with_name("voila")
    if node is None or not voila.exists():
        print(f"slider benchmark: needs node, chromium and {voila} — skipped")
        return None
    assert (BROWSER_DIR / "node_modules" / "playwright-core").exists()
    OUT.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PYTHONHASHSEED="0")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(src), env.get("PYTHONPATH")]))
    env["JUPYTER_PATH"] = os.pathsep.join(filter(None, [str(VOILA_TEMPLATES), env.get("JUPYTER_PATH")]))
    port = _free_port()
    cmd = [str(voila), "--no-browser", "--Voila.ip=127.0.0.1", f"--port={port}",
           f"--template={VOILA_TEMPLATE}", str(ROOT / NOTEBOOK)]
    with open(OUT / "voila.log", "w") as log:
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            if not _wait_port(port, proc, 90):
                print(f"slider benchmark: Voilà did not start (log: {OUT / 'voila.log'})")
                return None
            run = subprocess.run([node, str(ROOT / "benchmarks" / "bench_slider.mjs"),
                                  f"http://127.0.0.1:{port}/", str(OUT), str(moves)],
                                 cwd=ROOT, capture_output=True, text=True, timeout=900)
        finally:
            _stop(proc)
    result = {}
    for line in run.stdout.splitlines():
        if line.startswith("RESULT "):
            result = json.loads(line[len("RESULT "):])
    if run.returncode != 0:
        print(f"slider benchmark: failed (exit {run.returncode}): {result.get('message')}\n{run.stderr[-2000:]}")
        return None
    (OUT / "result.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    return {name: {k: [r[f"{k}_ms"] for r in runs] for k in ("changed", "decoded", "painted")}
            for name, runs in result["sliders"].items()}


def state_sequences(moves=20):
    """The states the browser benchmark walks through, per slider (same keys as bench_slider.mjs)."""
    from gspnav import widgets
    base = widgets.State()
    ts = [base.t_correction_s - T_STEP_S * (i + 1) for i in range(moves)]
    ks, k = [], base.sigma_multiplier
    for i in range(moves):
        k = min(3.0, k + K_STEP) if i < 8 else max(-3.0, k - K_STEP)
        ks.append(k)
    return {"t_correction": [widgets.State(t_correction_s=t) for t in ts],
            "magnitude": [widgets.State(sigma_multiplier=k) for k in ks]}


def kernel_split(moves=20, flight=None):
    """Time :func:`gspnav.widgets.render` phase by phase along :func:`state_sequences`.

    Returns
    -------
    dict
        slider -> phase -> list of seconds (phases ``compute``, ``draw``, ``encode``, ``table``,
        ``total``).
    """
    from gspnav import widgets
    bench = widgets.Workbench(flight)
    widgets.render(widgets.State(), bench, estimates=False)      # the dashboard's first figure
    render = widgets.render if hasattr(widgets, "png_bytes") else _render_before
    out = {}
    for name, states in state_sequences(moves).items():
        rows = {k: [] for k in ("compute", "limits", "draw", "encode", "table", "total")}
        for s in states:
            timings = {}
            t0 = time.perf_counter()
            render(s, bench, estimates=False, timings=timings)
            total = time.perf_counter() - t0
            if render is _render_before:          # it draws twice (to time the draw alone): sum the phases
                total = sum(timings.values())
            rows["total"].append(total)
            for k in ("compute", "limits", "draw", "encode", "table"):
                rows[k].append(timings.get(k, 0.0))
        out[name] = rows
    return out


def _render_before(state, bench, estimates=False, timings=None):
    """What ``widgets.render`` did before issue 15 (autoscaled figure redrawn whole, ``savefig``),
    phase by phase: draw = set the data + a full Agg draw; encode = ``savefig`` (which draws again)
    minus that draw."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from gspnav import scenarios, widgets
    clock = time.perf_counter
    t0 = clock()
    s = widgets.validate(state, bench.flight)
    result = bench.compute(s)
    t1 = clock()
    fig = bench.curves_figure(s.quantity).update(result)
    FigureCanvasAgg(fig).draw()
    t2 = clock()
    widgets.figure_png(fig, widgets.DPI, close=False)
    t3 = clock()
    scenarios.format_table(result)
    t4 = clock()
    timings.update(compute=t1 - t0, draw=t2 - t1, encode=max(0.0, (t3 - t2) - (t2 - t1)), table=t4 - t3)


def print_browser(lat, goal_ms=50.0):
    for name, d in lat.items():
        med, p90 = _pct(d["decoded"])
        cmed, _ = _pct(d["changed"])
        pmed, _ = _pct(d["painted"])
        print(f"    browser, {name:12s} slider, {len(d['decoded'])} moves: key release -> figure decoded "
              f"median {med:6.1f} ms, p90 {p90:6.1f} ms (src changed {cmed:.1f}, painted {pmed:.1f} ms "
              f"median) | goal median <= {goal_ms:g} ms: {'met' if med <= goal_ms else 'NOT met'}")


def print_kernel(split):
    for name, rows in split.items():
        parts = ", ".join(f"{k} {np.median(v) * 1e3:.1f}" for k, v in rows.items() if k != "total")
        print(f"    kernel,  {name:12s} slider, {len(rows['total'])} moves: render median "
              f"{np.median(rows['total']) * 1e3:6.1f} ms, p90 {np.percentile(rows['total'], 90) * 1e3:6.1f} ms "
              f"({parts} ms median)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--moves", type=int, default=20)
    ap.add_argument("--skip-browser", action="store_true")
    ap.add_argument("--skip-kernel", action="store_true")
    ap.add_argument("--src", default=str(ROOT / "src"),
                    help="folder of the gspnav served to the browser (default: this checkout's src; "
                         "the kernel side imports the gspnav of PYTHONPATH)")
    args = ap.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    print("load average (1, 5, 15 min): %.2f %.2f %.2f on %d CPUs" % (*os.getloadavg(), os.cpu_count()))
    if not args.skip_kernel:
        print_kernel(kernel_split(args.moves))
    if not args.skip_browser:
        lat = browser_latency(args.moves, args.src)
        if lat:
            print_browser(lat)
    print("load average after (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
