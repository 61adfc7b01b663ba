"""Helpers every figure module shares: the palette, the default size, new axes, event marks, finishing a figure."""


#: Default size of a single-panel figure, inches.
FIGSIZE = (8.0, 3.6)

#: The package's colours, the colour-blind-safe palette of Okabe & Ito (2008, "Color Universal Design"):
#: blue, orange, bluish green, vermillion, reddish purple, sky blue, yellow, black.  ``PALETTE[k]``
#: replaces matplotlib's ``"Ck"`` (same hue family where there is one).  Under protanopia and
#: deuteranopia (Machado et al. 2009) any two stay at least 11.6 apart (CIEDE2000; orange and yellow,
#: deuteranopia), where the default cycle's orange and green fall to 1.3 and its red and green to 4.6
#: (``tests/display/test_figures.py`` checks every figure of the registry).
PALETTE = ("#0072b2", "#e69f00", "#009e73", "#d55e00", "#cc79a7", "#56b4e9", "#f0e442", "#000000")
#: Dash patterns of the colour cycle's rounds: curves 1-8 solid, 9-16 dashed, ... (more curves than colours).
LINESTYLES = ("-", "--", ":", "-.")


# --- helpers -----------------------------------------------------------------------------------
def colour_cycle():
    """The property cycle of every axes: :data:`PALETTE`'s colours, then again dashed, and so on.

    A line drawn with an explicit colour but no dash pattern still takes the cycle's next dash
    pattern: one axes with more than eight such lines gives them ``ls`` itself.
    """
    from cycler import cycler
    return cycler(linestyle=LINESTYLES) * cycler(color=PALETTE)


def subplots(*args, **kwargs):
    """``matplotlib.pyplot.subplots`` with :func:`colour_cycle` on every axes (same arguments, same result).

    The cycle is set on the axes themselves, not in ``rcParams``: a figure has the package's colours
    whatever the caller's matplotlib settings and whatever ran before.
    """
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(*args, **kwargs)
    cycle = colour_cycle()
    for ax in fig.axes:
        ax.set_prop_cycle(cycle)
    return fig, axes


def legend_beside(ax, **kwargs):
    """The legend of ``ax`` outside its plotting area, to its right, top-aligned: it covers no curve.

    For axes whose curves fill every corner (a legend inside would hide data wherever it went);
    ``tight_layout`` and the constrained layout leave room for it.  ``kwargs`` go to
    matplotlib's ``Axes.legend``.
    """
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)


def legend_below(fig, ax, ncol, fontsize=8):
    """The entries of ``ax``'s legend as one legend of the figure, under its panels in rows of
    ``ncol``: it covers no curve of any panel.

    Returns
    -------
    float
        The height the legend takes at the bottom of the figure, inches (leave it free:
        ``_finish_titled(fig, bottom_in=...)``).
    """
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=ncol, fontsize=fontsize,
               frameon=False, borderaxespad=0.2)
    rows = -(-len(labels) // ncol)
    return rows * 1.5 * fontsize / 72.0 + 0.1


def mark_events(ax, events_s, labels=None, annotate=True, merge_s=15.0):
    """Draw a dashed vertical line at each event time, with labels.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    events_s : dict of str to float
        Event name -> time, s (events at t <= 0 are not drawn).
    labels : dict of str to str, optional
        Display labels (default: the names).
    annotate : bool
        Write the labels (rotated, at the top of the axes).
    merge_s : float
        Events closer than this to the first event of their group share one label, joined by
        ", " (staging events come in clusters).  Keep labels short (a few characters).
    """
    labels = labels or {}
    groups = []
    for name, t in sorted(events_s.items(), key=lambda kv: kv[1]):
        if t <= 0:
            continue
        ax.axvline(t, color="0.55", lw=0.7, ls="--", zorder=0)
        if groups and t - groups[-1][0] < merge_s:
            groups[-1][1].append(labels.get(name, name))
        else:
            groups.append((t, [labels.get(name, name)]))
    if annotate:
        for t, names in groups:
            ax.text(t, 0.97, ", ".join(names) + " ", rotation=90, va="top", ha="right", fontsize=7,
                    color="0.35", transform=ax.get_xaxis_transform(), clip_on=True)


def _finish(fig, bottom_in=0.0):
    import matplotlib.pyplot as plt
    fig.tight_layout(rect=(0, bottom_in / fig.get_figheight(), 1, 1))
    plt.close(fig)   # returned, not shown twice by the inline backend
    return fig


def _finish_titled(fig, bottom_in=0.0):
    """Like :func:`_finish`, leaving room for a suptitle (and ``bottom_in`` inches at the bottom)."""
    import matplotlib.pyplot as plt
    fig.tight_layout(rect=(0, bottom_in / fig.get_figheight(), 1, 1 - 0.35 / fig.get_figheight()))
    plt.close(fig)
    return fig
