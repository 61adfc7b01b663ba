"""What every chapter's builders share: the :class:`Context` of derived data, the registry's :class:`Entry`.

A chapter module of :mod:`gspnav.display.figures` defines its builders as plain functions and lists its
entries explicitly in ``ENTRIES`` (made with :func:`entry`); nothing is registered as a side
effect of an import.  A chapter that runs several builders on the same flight makes one
:class:`Context` (``Context(flight)``) and passes it as their ``flight``, so that what they share is
computed once.  The chapters' names (:data:`CHAPTERS`), the kinds of entries (:data:`KINDS`) and the
settings several chapters share (the GNSS noise, the Monte Carlo runs) are here too.
"""

import functools
from dataclasses import dataclass

from gspnav.base import parallel as _parallel
from gspnav.display import workbench
from gspnav.estimation import correction
from gspnav.estimation.prepared import prepare
from gspnav.experiments import montecarlo, observability, scenarios
from gspnav.model import trajectory
from gspnav.model.flight import reference as _reference

#: The chapters, in the order of the book (``_toc.yml``).
CHAPTERS = ("reference_flight", "one_axis", "error_model", "derivation", "injection_correction",
            "kalman_estimation", "dashboard", "observability", "manoeuvre_observability", "montecarlo", "aiding",
            "error_state", "real_gnss", "own_flight", "errata", "thesis_figures")

#: Kinds of entries: a figure (PNG), a Markdown table, or a plain-text table (printed in the book).
KINDS = ("figure", "markdown", "text")


@dataclass(frozen=True)
class Entry:
    """One figure or table of the book.

    Attributes
    ----------
    name : str
        ``chapter.short_name``.
    chapter : str
        The notebook (one of ``CHAPTERS``).
    kind : {"figure", "markdown", "text"}
        What :attr:`builder` returns: a figure, a Markdown table, a plain-text table.
    description : str
        One line.
    builder : callable
        ``builder(flight) -> matplotlib.figure.Figure`` (kind ``figure``) or ``-> str``.
    alt : str
        A figure's alternative text: one or two sentences saying what it shows and its main
        reading, for a reader who cannot see it (the book's ``<img alt>``, set from here by
        ``book/_ext/gspnav_alt.py``; ``tests/display/test_figure_alt.py`` checks every figure's).
        Empty for a table.
    label : str
        The name of the book's figure that shows the entry (``fig-`` and the name with hyphens,
        unless the chapter names it otherwise).
    """

    name: str
    chapter: str
    kind: str
    description: str
    builder: object
    alt: str = ""
    label: str = ""

    @property
    def filename(self):
        """The file :func:`~gspnav.display.figures.write` writes: ``<name>.png`` (figure), ``<name>.md`` (table)."""
        return f"{self.name}.png" if self.kind == "figure" else f"{self.name}.md"


def entry(name, kind, description, builder, convert=None, *, alt="", label=None):
    """An :class:`Entry` (``convert``, if given, is applied to the builder's output).

    ``alt`` is a figure's alternative text; ``label`` the book's name of the figure (default
    ``fig-<name with hyphens>``).

    Raises
    ------
    ValueError
        ``name`` is not ``chapter.short_name`` of a chapter of ``CHAPTERS``, or ``kind`` is
        not one of :data:`KINDS`.
    """
    chapter = name.split(".")[0]
    if chapter not in CHAPTERS or kind not in KINDS or "." not in name:
        raise ValueError(f"registry entry {name!r} ({kind}): bad chapter or kind")
    label = ("fig-" + name.replace(".", "-").replace("_", "-")) if label is None else label
    return Entry(name, chapter, kind, description, builder if convert is None else _converted(builder, convert),
                 alt, label)


def _converted(fn, convert):
    @functools.wraps(fn)
    def builder(flight=None):
        return convert(fn(flight))
    return builder


#: GNSS noise of the noise-matched filter set-up of the observability and Monte Carlo chapters.
NOISE_R_M, NOISE_V_MPS = 5.0, 0.2
#: Runs and seed of the Monte Carlo chapter.
MC_RUNS, MC_SEED = 1000, 0
#: Worker processes of the chapters' Monte Carlo runs: none, this process.  Measured on a two-core
#: machine, the Monte Carlo chapter's 8 experiments of 1000 runs take 7.1 s here against 8.0 s on a
#: LocalCluster of 2 workers (10 against 18 s of CPU: starting the workers costs more than they save
#: at this size); campaigns (``python -m gspnav montecarlo --campaign --workers N``) are for more.
WORKERS = 1


def _markdown(table):
    """The Markdown of an :class:`gspnav.errata.Table` (what the book renders)."""
    return table._repr_markdown_()


class Context:
    """The derived data several builders share, computed on first use and held by the caller.

    :func:`~gspnav.display.figures.write` and :func:`~gspnav.display.figures.build` make one per
    call and pass it to every builder, so a whole build computes each analysis once; a builder
    called with a plain flight (or nothing) makes its own.  Nothing is kept between calls at module level.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight, optional
        Default: the reference flight.
    mc_runs : int
        Runs of each Monte Carlo experiment (the chapter's ``MC_RUNS``; the unit tests use
        fewer).
    workers : int
        Worker processes of the Monte Carlo runs: with more than one, the runs larger than
        :data:`gspnav.experiments.montecarlo.SYNC_MAX_RUNS` share one LocalCluster (:attr:`scheduler`),
        started on the first of them; :meth:`close` stops it.
    """

    def __init__(self, flight=None, *, mc_runs=None, workers=None):
        self.flight = _reference() if flight is None else flight
        self.mc_runs = MC_RUNS if mc_runs is None else int(mc_runs)
        self.workers = WORKERS if workers is None else int(workers)
        self._memo = {}
        self._cluster = None

    @property
    def scheduler(self):
        """The ``distributed.Client`` of the context's worker processes (``None`` with one worker).

        Started on first use and shared by every later run of this context, so that a chapter's
        Monte Carlo experiments start the workers once, not once per experiment.
        """
        if self.workers <= 1:
            return None
        if self._cluster is None:
            cluster = _parallel.Cluster(self.workers)
            cluster.start()
            self._cluster = cluster
        return self._cluster.client

    def parallel(self, n_runs):
        """Keywords of :func:`gspnav.experiments.montecarlo.run_montecarlo` for ``n_runs`` runs.

        The shared :attr:`scheduler`, or this process for a small run.
        """
        if n_runs <= montecarlo.SYNC_MAX_RUNS or self.workers <= 1:
            return {"workers": 1}
        return {"scheduler": self.scheduler}

    def close(self):
        """Stop the worker processes, if :attr:`scheduler` started them (the derived data stays)."""
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def _get(self, key, make):
        if key not in self._memo:
            self._memo[key] = make()
        return self._memo[key]

    @property
    def prepared(self):
        """:func:`gspnav.estimation.prepared.prepare` of the flight (default filter settings)."""
        return self._get("prepared", lambda: prepare(self.flight))

    def generated(self):
        """:func:`gspnav.model.trajectory.generate` (the generator's own flight)."""
        return self._get("generated", trajectory.generate)

    def observability(self, noisy=False):
        """The consistent set-up's :func:`gspnav.experiments.observability.analyze` (``noisy``: GNSS-noise R)."""
        opts = dict(gnss_sigma_r_m=NOISE_R_M, gnss_sigma_v_mps=NOISE_V_MPS) if noisy else {}
        return self._get(("observability", bool(noisy)),
                         lambda: observability.analyze(self.prepared, "consistent", **opts))

    def mc_experiments(self):
        """Every scenario × variant, ``mc_runs`` nonlinear runs."""
        def make():
            return {f"{sc} / {v}": montecarlo.run_montecarlo(self.prepared, sc, v, self.mc_runs, MC_SEED,
                                                              **self.parallel(self.mc_runs))
                    for sc in scenarios.THESIS_SCENARIOS for v in correction.VARIANTS}
        return self._get("mc_experiments", make)

    def mc_consistency(self):
        """The consistency runs (scenario ``all``)."""
        def make():
            noisy = dict(gnss_sigma_r_m=NOISE_R_M, gnss_sigma_v_mps=NOISE_V_MPS,
                         P0_scale=montecarlo.P0_SCALE_MATCHED)
            runs = {
                "linear, P0 and R matched": dict(injection="linear", **noisy),
                "nonlinear, P0 and R matched": dict(injection="nonlinear", **noisy),
                "nonlinear, listing variant (P − KHP), matched": dict(injection="nonlinear", variant="listing",
                                                                       **noisy),
                "nonlinear, the thesis's P0 = I, R = 1e-4·I, no noise": dict(injection="nonlinear"),
            }
            return {k: montecarlo.run_montecarlo(self.prepared, "all", o.pop("variant", "consistent"),
                                                 self.mc_runs, MC_SEED + 1, **self.parallel(self.mc_runs), **o)
                    for k, o in runs.items()}
        return self._get("mc_consistency", make)


def _ctx(source):
    """``source`` if it is a :class:`Context`, else a new one for the flight (or the reference)."""
    return source if isinstance(source, Context) else Context(source)


def _flight(source):
    """The flight of a :class:`Context`, a flight, or the reference flight for ``None``."""
    if isinstance(source, Context):
        return source.flight
    return _reference() if source is None else source


def _source(source):
    """What :func:`gspnav.experiments.scenarios.run_scenario` takes: the context's prepared data, or the flight."""
    return source.prepared if isinstance(source, Context) else _flight(source)


def _check_result(result, scenario, variant, argument="result"):
    if result.scenario != scenario or result.variant != variant:
        raise ValueError(f"{argument}: expected the run of scenario {scenario!r} with variant {variant!r}, "
                         f"got {result.scenario!r} / {result.variant!r}")
    return result


def _run(flight, result, scenario, variant="consistent", **options):
    """``result`` if given (checked), else :func:`gspnav.experiments.scenarios.run_scenario`."""
    if result is None:
        return scenarios.run_scenario(_source(flight), scenario, variant=variant, **options)
    return _check_result(result, scenario, variant)


# ----------------------------------------------------------------------------- kernel-free sliders
def slider_default(flight=None, scenario="all"):
    """The three-curve figure and the table of the kernel-free sliders' default frame.

    Correction at 295.5 s, every parameter of ``scenario`` at 1 × 3σ, thesis settings for the
    rest (:class:`gspnav.display.workbench.State` defaults; :func:`gspnav.display.static_widgets.frames`).

    Returns
    -------
    fig : matplotlib.figure.Figure
    table : str
    """
    return workbench.curves(workbench.State(groups=workbench.groups_of(scenario)), _flight(flight))


def _slider_figure(flight=None, *, scenario):
    return slider_default(flight, scenario)[0]


def _slider_table(flight=None, *, scenario):
    return slider_default(flight, scenario)[1]


def slider_entries(chapter, scenario, what, figure="slider", table="slider_table"):
    """The two entries (figure, table) of a page's kernel-free sliders' default frame.

    The figure is the book's ``fig-<chapter>-static-sliders``; its alternative text describes the
    default frame and says that the sliders change it.
    """
    state = f"default frame ({what}, 295.5 s, 1 × 3σ)"
    alt = (f"Three panels, one per launch axis, of the reference minus on-board position error with {what} "
           "at 1 × 3σ: the inertial curve grows to the end of the flight, the correction at 295.5 s "
           "resets it, and the third curve adds the compensation of the Kalman estimates. The "
           "two sliders above change the correction time and the error magnitude; the table below "
           "gives the end-of-flight errors of the frame shown.")
    return (entry(f"{chapter}.{figure}", "figure", f"kernel-free sliders, {state}: the figure",
                  functools.partial(_slider_figure, scenario=scenario), alt=alt,
                  label=f"fig-{chapter.replace('_', '-')}-static-sliders"),
            entry(f"{chapter}.{table}", "text", f"kernel-free sliders, {state}: the table",
                  functools.partial(_slider_table, scenario=scenario)))
