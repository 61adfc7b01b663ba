"""PZ-90 Earth constants, the launch site, the launch-inertial frame and the initial state.

Everything here follows block Г.3 "НУ решения НЗ" (initial conditions of the navigation
problem) of the thesis listing (Appendix Г):

.. code-block:: matlab

    Om_z=7.292115e-05; az=6378136; alpha=1/298.257839303; e2=2*alpha-alpha^2;
    Cij=[-sin(phi)*cos(Pb) cos(phi)*cos(Pb) -sin(Pb);
          cos(phi)          sin(phi)          0;
          sin(phi)*sin(Pb) -cos(phi)*sin(Pb) -cos(Pb)];
    C2=Cij(:,2); C3=Cij(:,3);
    Sm=az/sqrt(1-e2*Cij(2,2)^2); Nm=Sm+H0;
    xi0m=Nm*Cij(2,1); eta0m=(Nm-Sm*e2)*Cij(2,2); dzeta0m=0;
    Rp(1,:)=(Cij*[xi0m;eta0m;dzeta0m])';
    Vp(1,:)=-C3'.*(Om_z*xi0m)+dV0;

Frames
------
* Meridian frame ``(xi, eta, zeta)`` of the launch point, frozen at lift-off: ``xi`` in the
  equatorial plane towards the launch meridian, ``eta`` along the Earth's spin axis (north),
  ``zeta = xi x eta`` (pointing **west**).  ``[xi0m, eta0m, 0]`` is the launch point in it.
* Launch-inertial frame ``Oxyz`` (CONTRIBUTING.md): ``x`` horizontal along the launch
  azimuth, ``y`` up along the geodetic normal, ``z = x x y``.  Row *i* of ``Cij`` is the
  launch axis *i* written in the meridian frame, so ``r_launch = Cij @ r_meridian``.
  Positions are geocentric (relative to Earth's centre) expressed in launch axes.

The frame is inertial: it is frozen at lift-off and does not rotate with the Earth; the Earth's
rotation enters only through the initial velocity ``omega x r0`` and through the air velocity
used for drag.
"""

from dataclasses import dataclass

import numpy as np

from gspnav.base import checks as _checks
from gspnav.base.readonly import freeze as _freeze_constant

# --- PZ-90 constants -------------------------------------------------------------------------
#: Geocentric gravitational constant including the atmosphere, m^3/s^2 (PZ-90; EPSG:7054
#: remarks, gnss-sdr ``GLONASS_L1_L2_CA.h``).  Not in the listing (``grav311`` is undefined).
GM_M3PS2 = 3.986004418e14
#: Semi-major axis (equatorial radius), m (PZ-90; listing Г.3 ``az=6378136``; EPSG:7054).
A_M = 6378136.0
#: Flattening (PZ-90; listing Г.3 ``alpha=1/298.257839303``; EPSG:7054).
FLATTENING = 1.0 / 298.257839303
#: First eccentricity squared (listing Г.3 ``e2=2*alpha-alpha^2``).
E2 = 2.0 * FLATTENING - FLATTENING**2
#: Second zonal harmonic J2 = -C20 (PZ-90, 1082625.75e-9; gnss-sdr ``GLONASS_J2``).
J2 = 1.08262575e-3
#: Earth rotation rate, rad/s (PZ-90; listing Г.3 ``Om_z=7.292115e-05``; EPSG:7054).
OMEGA_RADPS = 7.292115e-5

#: Source of every constant above (stored with the reference flight's metadata).
CONSTANT_SOURCES = _freeze_constant({
    "GM_M3PS2": "PZ-90: EPSG:7054 remarks; gnss-sdr GLONASS_L1_L2_CA.h (3986004.418e8)",
    "A_M": "PZ-90: listing Г.3 az=6378136; EPSG:7054",
    "FLATTENING": "PZ-90: listing Г.3 alpha=1/298.257839303; EPSG:7054",
    "J2": "PZ-90: gnss-sdr GLONASS_J2 = 1082625.75e-9 (RTKLIB rounds to 1.0826257e-3)",
    "OMEGA_RADPS": "PZ-90: listing Г.3 Om_z=7.292115e-05; EPSG:7054",
})


@dataclass(frozen=True)
class Site:
    """A launch site and firing azimuth.

    Parameters
    ----------
    name : str
        Human-readable name.
    latitude_deg : float
        Geodetic latitude on the PZ-90 ellipsoid, deg, in [-90, 90] (listing ``Tst(1)``).
    longitude_deg : float
        East longitude, deg, in [-180, 360) (listing ``Tst(2)``, unused by the navigation).
    height_m : float
        Height above the ellipsoid, m (listing ``Tst(4)``, ``H0``).
    azimuth_deg : float
        Launch (firing) azimuth of the x axis, deg clockwise from north, in [0, 360)
        (listing ``Tst(3)``, ``Pb``).
    """

    name: str
    latitude_deg: float
    longitude_deg: float
    height_m: float
    azimuth_deg: float

    def __post_init__(self):
        checks = [("latitude_deg", self.latitude_deg, -90.0, 90.0),
                  ("longitude_deg", self.longitude_deg, -180.0, 360.0),
                  ("height_m", self.height_m, -500.0, 10000.0),
                  ("azimuth_deg", self.azimuth_deg, 0.0, 360.0)]
        if not isinstance(self.name, str):
            raise ValueError(f"Site.name: must be a str, got {self.name!r}")
        for name, value, lo, hi in checks:
            _checks.real(value, f"Site.{name}", lo, hi, hi_open=name in ("longitude_deg", "azimuth_deg"))

    @property
    def latitude_rad(self):
        """Geodetic latitude, rad."""
        return np.deg2rad(self.latitude_deg)

    @property
    def azimuth_rad(self):
        """Launch azimuth, rad."""
        return np.deg2rad(self.azimuth_deg)

    def with_azimuth(self, azimuth_deg):
        """Return a copy of the site with another azimuth (deg)."""
        return Site(self.name, self.latitude_deg, self.longitude_deg, self.height_m, azimuth_deg)


#: Reference launch azimuth, deg.  Found once by the shooting in
#: :func:`gspnav.regen.reference_flight.tune_parameters` so that the orbit at third-stage cut-off has
#: i = 51.6 deg with the programme flown in the launch x-y plane (zero yaw).  It is ~2 deg
#: below the 63.3-63.4 deg inertial heading of the 51.6 deg plane at Site 31/6 (soyuz-facts
#: §1.9): the pad's eastward velocity has a 150.6 m/s component across the launch plane, and
#: the plane through the geodetic vertical misses the Earth's centre by 18.9 km; both tilt
#: the orbit plane with respect to the launch plane.
REFERENCE_AZIMUTH_DEG = 61.118349316230805

#: Baikonur Site 31/6: 45°59′46″ N, 63°33′50″ E, ~104 m (SpaceBallistics GeoLocations.hpp).
BAIKONUR_31 = Site(
    name="Baikonur Site 31/6",
    latitude_deg=45.0 + 59.0 / 60.0 + 46.0 / 3600.0,
    longitude_deg=63.0 + 33.0 / 60.0 + 50.0 / 3600.0,
    height_m=104.0,
    azimuth_deg=REFERENCE_AZIMUTH_DEG,
)
#: The site of the reference flight.
REFERENCE_SITE = BAIKONUR_31


def launch_frame_matrix(latitude_rad, azimuth_rad):
    """Rotation from the meridian frame (xi, eta, zeta) to the launch-inertial axes (listing ``Cij``).

    Parameters
    ----------
    latitude_rad : float
        Geodetic latitude phi, rad (listing ``phi``).
    azimuth_rad : float
        Launch azimuth, rad (listing ``Pb``).

    Returns
    -------
    ndarray, shape (3, 3)
        ``Cij``; ``r_launch = Cij @ r_meridian``.  Orthogonal, det = +1.  Column 2 (index 1) is
        the spin axis in launch axes (listing ``C2``), column 3 (index 2) the west direction
        (listing ``C3``).
    """
    sp, cp = np.sin(latitude_rad), np.cos(latitude_rad)
    sa, ca = np.sin(azimuth_rad), np.cos(azimuth_rad)
    return np.array([[-sp * ca, cp * ca, -sa],
                     [cp, sp, 0.0],
                     [sp * sa, -cp * sa, -ca]])


def site_matrix(site):
    """``Cij`` for a :class:`Site` (see :func:`launch_frame_matrix`); shape (3, 3)."""
    return launch_frame_matrix(site.latitude_rad, site.azimuth_rad)


def spin_axis(site):
    """Unit vector of the Earth's spin axis (north) in launch axes, listing ``C2 = Cij(:,2)``.

    Returns
    -------
    ndarray, shape (3,)
        ``(cos phi cos A, sin phi, -cos phi sin A)``.
    """
    return site_matrix(site)[:, 1].copy()


def earth_rate_vector(site):
    """Earth's angular-velocity vector in launch axes, rad/s; shape (3,) (= ``Om_z * C2``)."""
    return OMEGA_RADPS * spin_axis(site)


def launch_point_meridian(site):
    """Launch point in the meridian frame, m (listing ``[xi0m; eta0m; dzeta0m]``); shape (3,).

    ``Sm = a / sqrt(1 - e2 sin^2 phi)`` is the prime-vertical radius of curvature,
    ``xi0m = (Sm + H0) cos phi``, ``eta0m = (Sm (1 - e2) + H0) sin phi``, ``dzeta0m = 0``.
    """
    phi = site.latitude_rad
    sm = A_M / np.sqrt(1.0 - E2 * np.sin(phi) ** 2)
    nm = sm + site.height_m
    return np.array([nm * np.cos(phi), (nm - sm * E2) * np.sin(phi), 0.0])


def initial_state(site, dv0_mps=(0.0, 0.0, 0.0)):
    """Initial geocentric position and inertial velocity in launch axes (listing block Г.3).

    Parameters
    ----------
    site : Site
    dv0_mps : array_like, shape (3,)
        Initial-velocity error added to the Earth-rotation velocity (listing ``dV0``), m/s.

    Returns
    -------
    r0_m : ndarray, shape (3,)
        ``Rp(1,:) = (Cij*[xi0m; eta0m; dzeta0m])'``.
    v0_mps : ndarray, shape (3,)
        ``Vp(1,:) = -C3'.*(Om_z*xi0m) + dV0`` (the velocity ``omega x r0`` of the pad; east
        is ``-C3``).
    """
    _check_site(site)
    dv0 = _checks.array(dv0_mps, "dv0_mps", shape=(3,))
    c = site_matrix(site)
    p = launch_point_meridian(site)
    r0 = c @ p
    v0 = -c[:, 2] * (OMEGA_RADPS * p[0]) + dv0
    return r0, v0


def geodetic_height(r_m, site=REFERENCE_SITE):
    """Height above the PZ-90 ellipsoid of geocentric positions in launch axes.

    Only the distance from the spin axis ``p`` and the polar coordinate ``z = r . C2`` are
    needed (a rotation about the spin axis leaves the height unchanged), so no time argument.
    Bowring's iteration (3 passes, converged to < 1 mm for |h| < 1000 km).

    Parameters
    ----------
    r_m : array_like, shape (..., 3)
        Geocentric position in launch axes, m.
    site : Site
        Defines the launch axes.

    Returns
    -------
    ndarray, shape (...)
        Geodetic height, m.
    """
    r = _vectors(r_m, "r_m")
    e = spin_axis(site)
    z = r[..., 0] * e[0] + r[..., 1] * e[1] + r[..., 2] * e[2]
    rr = r[..., 0] ** 2 + r[..., 1] ** 2 + r[..., 2] ** 2
    p = np.sqrt(np.maximum(rr - z * z, 0.0))
    b = A_M * (1.0 - FLATTENING)
    ep2 = E2 / (1.0 - E2)
    beta = np.arctan2(z * A_M, p * b)
    for _ in range(3):
        phi = np.arctan2(z + ep2 * b * np.sin(beta) ** 3, p - E2 * A_M * np.cos(beta) ** 3)
        beta = np.arctan2((1.0 - FLATTENING) * np.sin(phi), np.cos(phi))
    sphi, cphi = np.sin(phi), np.cos(phi)
    n = A_M / np.sqrt(1.0 - E2 * sphi**2)
    return p * cphi + z * sphi - A_M**2 / n


def earth_relative_velocity(r_m, v_mps, site=REFERENCE_SITE):
    """Velocity relative to the rotating Earth (and its atmosphere), ``v - omega x r``.

    Parameters
    ----------
    r_m, v_mps : array_like, shape (..., 3)
        Geocentric position (m) and inertial velocity (m/s) in launch axes.

    Returns
    -------
    ndarray, shape (..., 3)
        Earth-relative velocity in launch axes, m/s.
    """
    w = earth_rate_vector(site)
    return _vectors(v_mps, "v_mps") - np.cross(w, _vectors(r_m, "r_m"))


def _check_site(site):
    if not isinstance(site, Site):
        raise ValueError(f"site: must be a gspnav.model.earth.Site, got {type(site).__name__}")


def _vectors(a, name):
    """``a`` as a finite float array of shape (..., 3), or one ValueError naming it."""
    a = _checks.array(a, name)
    if a.ndim < 1 or a.shape[-1] != 3:
        raise ValueError(f"{name}: expected shape (..., 3), got {a.shape}")
    return a
