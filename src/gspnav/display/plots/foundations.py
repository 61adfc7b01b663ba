"""Figures of the foundations: the reference flight, the derivation, its worked examples, the thesis's geometry
figures."""


import numpy as np

from gspnav.display.plots.common import FIGSIZE, PALETTE, _finish, _finish_titled, legend_beside, mark_events, subplots


# --- chapter "The reference flight" ------------------------------------------------------------
def plot_flight_profile(t_s, height_m, speed_mps, ground_speed_mps, fpa_deg, ground_fpa_deg,
                        events_s=None, labels=None):
    """Height, speed and flight-path angle against time (three panels).

    Parameters
    ----------
    t_s : array_like, shape (N,)
    height_m : array_like, shape (N,)
        Geodetic height, m.
    speed_mps, ground_speed_mps : array_like, shape (N,)
        Inertial and Earth-relative speed, m/s.
    fpa_deg, ground_fpa_deg : array_like, shape (N,)
        Inertial and Earth-relative flight-path angle, deg.
    events_s, labels : dict, optional
        Events to mark (see :func:`~gspnav.display.plots.common.mark_events`).
    """
    fig, axes = subplots(3, 1, figsize=(8.0, 8.0), sharex=True)
    axes[0].plot(t_s, np.asarray(height_m) / 1e3, color=PALETTE[0])
    axes[0].set_ylabel("height $h$ above ellipsoid, km")
    axes[1].plot(t_s, np.asarray(speed_mps) / 1e3, color=PALETTE[1], label="inertial")
    axes[1].plot(t_s, np.asarray(ground_speed_mps) / 1e3, color=PALETTE[2], label="Earth-relative")
    axes[1].set_ylabel("speed $|v|$, km/s")
    axes[1].legend(loc="upper left", fontsize=9)
    axes[2].plot(t_s, fpa_deg, color=PALETTE[1], label="inertial")
    axes[2].plot(t_s, ground_fpa_deg, color=PALETTE[2], label="Earth-relative")
    axes[2].set_ylabel("flight-path angle, deg")
    axes[2].set_xlabel("time from lift-off, s")
    axes[2].legend(loc="upper right", fontsize=9)
    for k, ax in enumerate(axes):
        ax.grid(alpha=0.3)
        if events_s:
            mark_events(ax, events_s, labels, annotate=(k == 0))
    return _finish(fig)


def plot_apparent_acceleration(t_s, wdot_mps2, events_s=None, labels=None):
    """Apparent acceleration (specific force) per launch axis against time.

    Parameters
    ----------
    t_s : array_like, shape (N,)
    wdot_mps2 : array_like, shape (N, 3)
        Apparent acceleration in launch-inertial axes, m/s^2.
    events_s, labels : dict, optional
    """
    w = np.asarray(wdot_mps2)
    fig, ax = subplots(figsize=FIGSIZE)
    for i, name in enumerate("xyz"):
        ax.plot(t_s, w[:, i], lw=1.0, label=rf"$\dot W_{name}$")
    ax.set_xlabel("time from lift-off, s")
    ax.set_ylabel(r"apparent acceleration $\dot W$, m/s$^2$")
    ax.grid(alpha=0.3)
    legend_beside(ax, fontsize=9)
    if events_s:
        mark_events(ax, events_s, labels)
    return _finish(fig)


def plot_g_load(t_s, g_load, events_s=None, labels=None, limit=None):
    """Load factor (|specific force| / g0) against time.

    Parameters
    ----------
    t_s, g_load : array_like, shape (N,)
    events_s, labels : dict, optional
    limit : float, optional
        A published limit to draw as a horizontal line, g.
    """
    fig, ax = subplots(figsize=FIGSIZE)
    ax.plot(t_s, g_load, color=PALETTE[3])
    if limit is not None:
        ax.axhline(limit, color=PALETTE[3], ls=":", lw=1.0, label=f"limit {limit:g} g")
        ax.legend(loc="upper left", fontsize=8)
    ax.set_xlabel("time from lift-off, s")
    ax.set_ylabel(r"load factor $|\dot W|/g_0$")
    ax.grid(alpha=0.3)
    if events_s:
        mark_events(ax, events_s, labels)
    return _finish(fig)


def plot_integrator_residual(t_s, dr_m, dv_mps, label="", events_s=None, labels=None):
    """Norm of a position and a velocity difference against time (two panels, log scale).

    Parameters
    ----------
    t_s : array_like, shape (N,)
    dr_m, dv_mps : array_like, shape (N, 3)
        Position (m) and velocity (m/s) differences.
    label : str
        What the difference is (used in the title).
    events_s, labels : dict, optional
    """
    dr = np.sqrt(np.sum(np.asarray(dr_m) ** 2, axis=-1))
    dv = np.sqrt(np.sum(np.asarray(dv_mps) ** 2, axis=-1))
    t = np.asarray(t_s)
    pos = t > 0                      # the differences start from zero at lift-off
    fig, axes = subplots(2, 1, figsize=(8.0, 5.0), sharex=True)
    axes[0].semilogy(t[pos], np.maximum(dr[pos], 1e-12), color=PALETTE[0])
    axes[0].set_ylabel(r"$|\Delta r|$, m")
    axes[1].semilogy(t[pos], np.maximum(dv[pos], 1e-15), color=PALETTE[1])
    axes[1].set_ylabel(r"$|\Delta v|$, m/s")
    axes[1].set_xlabel("time from lift-off, s")
    if label:
        axes[0].set_title(label, fontsize=10)
    for k, ax in enumerate(axes):
        ax.grid(alpha=0.3, which="both")
        if events_s:
            mark_events(ax, events_s, labels, annotate=(k == 0))
    return _finish(fig)

def plot_relative_difference(t_s, H_ref, approximations, columns, names, t_mark_s=None):
    """Error of approximate influence functions relative to the column's maximum, log scale.

    Parameters
    ----------
    t_s : array_like, shape (N,)
    H_ref : array_like, shape (N, 6, 30)
        Reference influence functions.
    approximations : dict of str to array_like (N, 6, 30)
        Label -> approximate influence functions.
    columns : sequence of int
    names : sequence of str, length 30
    t_mark_s : float, optional
        A time to mark (e.g. the correction instant 295.5 s).

    The drawn quantity is max over the 3 components of |H_approx − H_ref|(t) divided by
    max over t and components of |H_ref| (position and velocity separately), dimensionless.
    """
    R = np.asarray(H_ref)
    fig, axes = subplots(1, 2, figsize=(9.0, 3.6), sharex=True)
    styles = ["-", "--", ":", "-."]
    for si, (lab, A) in enumerate(approximations.items()):
        A = np.asarray(A)
        for ci, j in enumerate(columns):
            for k, sl in enumerate((slice(0, 3), slice(3, 6))):
                ref = np.abs(R[:, sl, j]).max()
                d = np.abs(A[:, sl, j] - R[:, sl, j]).max(axis=1) / ref
                axes[k].semilogy(t_s, np.maximum(d, 1e-12), color=PALETTE[ci], ls=styles[si % 4], lw=1.0,
                                 label=f"{names[j]}, {lab}")
    axes[0].set_ylabel("relative error of δr (per column max)")
    axes[1].set_ylabel("relative error of δv (per column max)")
    for ax in axes:
        ax.set_xlabel("time from lift-off, s")
        ax.set_ylim(1e-8, 1.0)
        ax.grid(alpha=0.3, which="both")
        if t_mark_s is not None:
            ax.axvline(t_mark_s, color="0.4", lw=0.8, ls="--")
    axes[1].legend(fontsize=8, loc="lower right", ncol=1)
    return _finish(fig)

# --- chapter "Derivation": worked examples (gspnav.model.closed_forms) ----------------------------------
def plot_closed_form_examples(t_s, panels, t_mark_s=None):
    """Closed forms (dashed) against influence functions (solid), one panel per example, stacked.

    Parameters
    ----------
    t_s : array_like, shape (N,)
    panels : sequence of (title, ylabel, curves)
        ``curves`` a sequence of (label, values (N,), closed) with ``closed`` True for a
        closed form (drawn dashed).
    t_mark_s : float, optional
        A time to mark with a vertical line (the correction instant).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = subplots(len(panels), 1, figsize=(8.0, 2.6 * len(panels)), sharex=True, squeeze=False)
    for ax, (title, ylabel, curves) in zip(axes[:, 0], panels):
        for label, y, closed in curves:
            ax.plot(t_s, y, ls="--" if closed else "-", lw=1.6 if closed else 1.1, label=label)
        if t_mark_s is not None:
            ax.axvline(t_mark_s, color="0.5", lw=0.8, ls=":")
        ax.set_title(title, fontsize=11)
        ax.set_ylabel(ylabel, fontsize=10)
        ax.tick_params(labelsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=9, loc="upper left")
    axes[-1, 0].set_xlabel("time from lift-off, s", fontsize=10)
    return _finish(fig)

# --- page "The thesis's figures": the geometry of §2.1 ------------------------------------------
def misaligned_axes(delta1_rad, delta2_rad, delta3_rad):
    """Unit vectors of the accelerometers' sensitive axes in platform axes, thesis (2.1.8).

    Parameters
    ----------
    delta1_rad, delta2_rad, delta3_rad : float
        Misalignment angles δ₁, δ₂, δ₃, rad.

    Returns
    -------
    ndarray, shape (3, 3)
        Rows: the sensitive axes x, y, z as components along x_П, y_П, z_П
        (Ẇ_a = rows · Ẇ_П, as (2.1.8) writes it).
    """
    d1, d2, d3 = (float(x) for x in (delta1_rad, delta2_rad, delta3_rad))
    return np.array([[1.0, 0.0, 0.0],
                     [-np.sin(d2) * np.cos(d3), np.cos(d2) * np.cos(d3), np.sin(d3)],
                     [np.sin(d1), 0.0, np.cos(d1)]])


def plot_misaligned_axes(delta1_rad, delta2_rad, delta3_rad):
    """Thesis Fig. 2.1.1: the platform axes and the misaligned sensitive axes of the accelerometers.

    Three projections (x_П–y_П, y_П–z_П, x_П–z_П) of the platform axes (grey) and of the
    sensitive axes of :func:`misaligned_axes` (blue), with the angles marked.  Draw with angles of
    about ten degrees: real misalignments (arcseconds) would not be visible.
    """
    A = misaligned_axes(delta1_rad, delta2_rad, delta3_rad)
    views = (((0, 1), "$x_\\Pi$", "$y_\\Pi$", "seen along $z_\\Pi$"),
             ((2, 1), "$z_\\Pi$", "$y_\\Pi$", "seen along $x_\\Pi$"),
             ((0, 2), "$x_\\Pi$", "$z_\\Pi$", "seen along $y_\\Pi$"))
    fig, axes = subplots(1, 3, figsize=(9.0, 3.4))
    names = ("x", "y", "z")
    for ax, ((i, j), li, lj, title) in zip(axes, views):
        for k, lab in ((i, li), (j, lj)):
            e = np.zeros(2)
            e[0 if k == i else 1] = 1.0
            ax.annotate("", xy=e, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="0.55", lw=1.2))
            ax.text(*(1.08 * e), lab, color="0.35", fontsize=11, ha="center", va="center")
        for r, nm in enumerate(names):
            v = np.array([A[r, i], A[r, j]])
            if np.linalg.norm(v) < 0.3:
                continue                                   # the axis points out of this view
            ax.annotate("", xy=v, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color=PALETTE[0], lw=1.6))
            ax.text(*(0.8 * v + np.array([0.06, 0.06])), f"${nm}$", color=PALETTE[0], fontsize=11)
        ax.set_xlim(-0.35, 1.25)
        ax.set_ylim(-0.35, 1.25)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(title, fontsize=10)
    # the angles: δ2 between y and y_Π in the x–y view, δ3 in the z–y view, δ1 between z and z_Π in the x–z view
    for ax, (row, (i, j)), label in zip(axes, ((1, (0, 1)), (1, (2, 1)), (2, (0, 2))),
                                        (r"$\delta_2$", r"$\delta_3$", r"$\delta_1$")):
        _angle_arc(ax, np.pi / 2, np.arctan2(A[row, j], A[row, i]), label, r=0.6)
    fig.suptitle("Misaligned sensitive axes of the accelerometers (blue) in the platform axes (grey), "
                 "angles exaggerated", fontsize=10)
    return _finish_titled(fig)


def _angle_arc(ax, a0, a1, label, r=0.45):
    a = np.linspace(min(a0, a1), max(a0, a1), 30)
    ax.plot(r * np.cos(a), r * np.sin(a), color=PALETTE[3], lw=1.0)
    m = 0.5 * (a0 + a1)
    ax.text(1.22 * r * np.cos(m), 1.22 * r * np.sin(m), label, color=PALETTE[3], fontsize=11, ha="center",
            va="center")


def plot_rotation_sequence(alpha_rad, beta_rad, gamma_rad):
    """Thesis Fig. 2.1.2: the three successive rotations (α), (β), (γ) of (2.1.13).

    (α) turns the platform about z by α (x, y move), (β) about x by β (y, z move), (γ) about y by
    γ (z, x move), each positive by the right-hand rule, as the matrices of (2.1.13) read (the
    platform axes in launch axes are the columns of B).  One panel per rotation: launch axes grey,
    the rotated platform axes red.
    """
    rots = ((alpha_rad, ("x", "y"), "z", r"\alpha"), (beta_rad, ("y", "z"), "x", r"\beta"),
            (gamma_rad, ("z", "x"), "y", r"\gamma"))
    fig, axes = subplots(1, 3, figsize=(9.0, 3.4))
    for ax, (ang, (u, v), about, sym) in zip(axes, rots):
        c, s = np.cos(ang), np.sin(ang)
        for e, lab in (((1, 0), u), ((0, 1), v)):
            ax.annotate("", xy=e, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="0.55", lw=1.2))
            ax.text(1.1 * e[0], 1.1 * e[1], f"${lab}$", color="0.35", fontsize=11, ha="center", va="center")
        for e, lab in (((c, s), u), ((-s, c), v)):
            ax.annotate("", xy=e, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color=PALETTE[3], lw=1.6))
            ax.text(1.12 * e[0] + 0.04, 1.12 * e[1], f"${lab}_\\Pi$", color=PALETTE[3], fontsize=11, ha="center",
                    va="center")
        _angle_arc(ax, 0.0, ang, f"${sym}$", r=0.55)
        ax.plot([0], [0], "o", color="k", ms=4)
        ax.text(-0.08, -0.1, f"${about}$ (towards you)", fontsize=9, ha="left", va="top")
        ax.set_xlim(-0.45, 1.3)
        ax.set_ylim(-0.35, 1.3)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"rotation (${sym}$) about ${about}$", fontsize=10)
    fig.suptitle("Platform axes (red) against launch axes (grey): the rotations (α), (β), (γ) of (2.1.13), "
                 "angles exaggerated", fontsize=10)
    return _finish_titled(fig)
