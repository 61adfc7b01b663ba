"""The listing's navigation integrator (Appendix Г, block Г.3, the ``else`` branch).

.. code-block:: matlab

    % apparent velocity, velocity, position, gravity
    Wp(n,:) = [t(n), Wp(n-1,2:end) + 0.5*(dDWp(n-1,:) + dDWp(n,:))*dt];
    Vp(n,:) = Vp(n-1,:) + (Wp(n,2:4) - Wp(n-1,2:4)) + gp(n-1,:)*dt;
    Rp(n,:) = Rp(n-1,:) + 0.5*(Vp(n,:) + Vp(n-1,:))*dt;
    gp(n,:) = grav311(Rp(n,:), C2);

i.e. with the apparent-velocity increment ``dW_n = (wdot_{n-1} + wdot_n) dt / 2`` (trapezoid),

    V_n = V_{n-1} + dW_n + g(R_{n-1}) dt,    R_n = R_{n-1} + (V_n + V_{n-1}) dt / 2.

Gravity enters to first order (Euler, at the previous point), the apparent velocity and the
position by the trapezoidal rule.  Two details differ from the printed code only in rounding:
the increment ``dW_n`` is used directly instead of the difference ``Wp(n) - Wp(n-1)`` of the
accumulated apparent velocity, and the step is the constant ``flight.dt`` instead of
``Wp(n,1) - Wp(n-1,1)`` (the grid is uniform: :func:`gspnav.model.flight.read_flight` checks it).  The scheme is
the on-board algorithm, not an accurate ODE solver: it differs from the continuous trajectory by its own truncation
error (see :func:`gspnav.model.trajectory.generate`), which cancels in the listing's ETM − TMS differences
because both are produced by this same integrator.
"""

import numpy as np

from gspnav.base import checks
from gspnav.model import earth
from gspnav.model import gravity as _gravity


def check_acceleration(a, n, name):
    """``a`` as a float array of shape (..., n, 3) with finite values, or one ValueError naming it."""
    a = np.asarray(a, dtype=float)
    if a.ndim < 2 or a.shape[-2:] != (n, 3):
        raise ValueError(f"{name} must have shape (..., {n}, 3) for this flight, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values (NaN or inf)")
    return a


def integrate(flight, wdot, r0=None, v0=None):
    """Integrate apparent acceleration into geocentric position and inertial velocity.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
        Supplies the time step ``flight.dt`` (s), the number of samples ``N`` and the site
        (whose spin axis enters gravity), and the default initial state ``flight.r[0]``,
        ``flight.v[0]``.
    wdot : array_like, shape (..., N, 3)
        Apparent acceleration (specific force) in launch-inertial axes on the grid
        ``flight.t``, m/s^2.  Leading axes are a batch (e.g. a set of instrument-error
        realisations) and are integrated independently, vectorized.
    r0 : array_like, shape (..., 3), optional
        Initial geocentric position, m; broadcast against the batch shape.  Default
        ``flight.r[0]``.
    v0 : array_like, shape (..., 3), optional
        Initial inertial velocity, m/s (listing ``Vp(1,:)``, includes ``dV0``).  Default
        ``flight.v[0]``.

    Returns
    -------
    r : ndarray, shape (..., N, 3)
        Geocentric position in launch axes, m (listing ``Rp``).
    v : ndarray, shape (..., N, 3)
        Inertial velocity in launch axes, m/s (listing ``Vp``).

    Raises
    ------
    ValueError
        If ``wdot`` does not have shape (..., N, 3) or contains non-finite values, or if
        ``r0``/``v0`` do not broadcast to (..., 3).
    """
    if not all(hasattr(flight, a) for a in ("t", "r", "v", "dt", "site")):
        raise ValueError(f"flight: must be a gspnav.model.flight.Flight, got {type(flight).__name__}")
    w = check_acceleration(wdot, len(flight.t), "wdot")
    batch = w.shape[:-2]
    r0 = flight.r[0] if r0 is None else checks.array(r0, "r0")
    v0 = flight.v[0] if v0 is None else checks.array(v0, "v0")
    try:
        r_init = np.broadcast_to(r0, batch + (3,))
        v_init = np.broadcast_to(v0, batch + (3,))
    except ValueError as exc:
        raise ValueError(f"r0 and v0 must broadcast to shape {batch + (3,)}: {exc}") from None
    return integrate_arrays(float(flight.dt), w, r_init, v_init, earth.spin_axis(flight.site))


def integrate_arrays(dt, wdot, r0, v0, spin_axis):
    """The scheme of :func:`integrate` on plain arrays (no flight object, no validation).

    Parameters
    ----------
    dt : float
        Time step, s.
    wdot : ndarray, shape (..., N, 3)
        Apparent acceleration, m/s^2.
    r0, v0 : ndarray, shape (..., 3)
        Initial position (m) and velocity (m/s), already broadcast to the batch shape.
    spin_axis : ndarray, shape (3,)
        Earth's spin axis in launch axes (listing ``C2``), for the J2 term of gravity.

    Returns
    -------
    r, v : ndarray, shape (..., N, 3)

    Used by :func:`gspnav.regen.reference_flight.build_files` to write the reference flight, so that the
    stored reference is exactly what this integrator produces.
    """
    n = wdot.shape[-2]
    batch = wdot.shape[:-2]
    half_dt = 0.5 * dt
    # Move time to the front so that each step works on contiguous (batch..., 3) slices.
    wt = np.moveaxis(wdot, -2, 0)
    r = np.empty((n,) + batch + (3,))
    v = np.empty((n,) + batch + (3,))
    r[0] = r0
    v[0] = v0
    g_prev = _gravity.gravity(r[0], spin_axis=spin_axis)
    for k in range(1, n):
        dw = (wt[k - 1] + wt[k]) * half_dt
        v[k] = v[k - 1] + dw + g_prev * dt
        r[k] = r[k - 1] + (v[k] + v[k - 1]) * half_dt
        g_prev = _gravity.gravity(r[k], spin_axis=spin_axis)
    return np.moveaxis(r, 0, -2), np.moveaxis(v, 0, -2)
