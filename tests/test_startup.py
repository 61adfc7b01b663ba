"""Start-up: importing the package and drawing the first dashboard figure loads no heavy module it does not use."""

import json
import os
import subprocess
import sys

#: Modules the dashboard never needs: they are imported by the functions that use them.
HEAVY = ("matplotlib.pyplot", "sympy", "scipy.integrate", "scipy.stats", "tqdm")


def _modules_after(code):
    env = dict(os.environ, MPLBACKEND="Agg")
    run = subprocess.run([sys.executable, "-c", code + "\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"],
                         env=env, capture_output=True, text=True, check=True)
    return set(json.loads(run.stdout.strip().splitlines()[-1]))


def test_import_loads_no_heavy_module():
    loaded = _modules_after("import gspnav, gspnav.model.influence, gspnav.experiments.scenarios, "
                            "gspnav.display.dashboard, gspnav.display.plots")
    assert {"gspnav.display.dashboard", "gspnav.display.workbench", "ipywidgets"} <= loaded
    assert sorted(set(HEAVY) & loaded) == []


def test_import_defers_matplotlib_until_a_figure_is_drawn():
    loaded = _modules_after("import gspnav, gspnav.display.dashboard, gspnav.display.plots, "
                            "gspnav.display.static_widgets")
    assert "gspnav.display.static_widgets" in loaded
    assert sorted(m for m in loaded if m == "matplotlib" or m.startswith("matplotlib.")) == []


def test_first_dashboard_figure_loads_no_heavy_module():
    loaded = _modules_after("from gspnav.display import workbench\n"
                            "png = workbench.render(workbench.State(groups=('bias',)), estimates=False).figure_png\n"
                            "assert png.startswith(b'\\x89PNG')")
    assert {"matplotlib.figure", "matplotlib.backends.backend_agg"} <= loaded
    assert sorted(set(HEAVY) & loaded) == []
    assert "ipywidgets" not in loaded                   # the computing side needs no front end


def test_only_the_dashboard_loads_ipywidgets():
    loaded = _modules_after("import gspnav.display.workbench, gspnav.display.static_widgets, gspnav.display.figures")
    assert "gspnav.display.workbench" in loaded and "gspnav.display.figures" in loaded
    assert sorted(m for m in loaded if m == "ipywidgets" or m.startswith("ipywidgets.")) == []
