"""Execute notebooks in place so that their stored outputs are the ones the book shows.

Usage: python tools/execute_notebooks.py [notebooks/X.ipynb ...]   (default: all of notebooks/)

Each notebook runs in a fresh kernel with the working directory set to ``notebooks/``,
a fixed matplotlib backend and hash seed, so two runs give the same text outputs
(nbval compares them).  The file is rewritten atomically.

Live widgets: the saved widget state is dropped and every cell that displays a widget view gets
the tag ``remove-output``.  A saved state would make the static book load the widget manager
(require.js, @jupyter-widgets/html-manager) and show sliders that move without changing anything
(there is no kernel); instead, each interactive chapter shows a precomputed, kernel-free version
(:mod:`gspnav.display.static_widgets`) and says how to get the live one.
"""

import os
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
from gspnav.base.io import atomic_write_text  # noqa: E402

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def execute(path, timeout=900):
    path = Path(path).resolve()
    nb = nbformat.read(path, as_version=4)
    os.environ.setdefault("PYTHONHASHSEED", "0")
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):   # as tools/run_tests.py
        os.environ.setdefault(var, "1")
    os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"
    client = NotebookClient(nb, timeout=timeout, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        if cell.cell_type == "code" and any(WIDGET_VIEW in o.get("data", {}) for o in cell.get("outputs", [])):
            tags = cell.metadata.setdefault("tags", [])
            if "remove-output" not in tags:
                tags.append("remove-output")
    atomic_write_text(path, nbformat.writes(nb) + "\n")
    print(f"executed {path.relative_to(ROOT)}")


def main(argv):
    paths = argv or sorted(str(p) for p in (ROOT / "notebooks").glob("*.ipynb"))
    for p in paths:
        execute(p)


if __name__ == "__main__":
    main(sys.argv[1:])
