"""Unit constants and conversions (SI inside, engineering units at the edges).

Multiply a value in the named unit by the constant to get SI; divide an SI value
by it to get the named unit, e.g. ``0.055 * ARCSEC_PER_S`` is a drift rate in
rad/s, ``omega_radps / DEG_PER_H`` the same drift in deg/h.

Two values of g appear in this workbook and are kept apart on purpose:

* :data:`G_LISTING_MPS2` = 9.81518 m/s^2, the constant ``g`` of the thesis's
  MATLAB listing (Appendix Г), used wherever the listing converts "per g";
* :data:`G0_MPS2` = 9.80665 m/s^2, standard gravity, used for load factors
  (g-load) and micro-g.
"""

import math

#: Standard gravity (CGPM 1901), m/s^2.
G0_MPS2 = 9.80665
#: The listing's ``g=9.81518`` (Appendix Г, blocks Г.1 and Г.3), m/s^2.
G_LISTING_MPS2 = 9.81518

DEG = math.pi / 180.0            #: one degree in rad
ARCMIN = DEG / 60.0              #: one arc-minute in rad
ARCSEC = DEG / 3600.0            #: one arc-second in rad (the listing's ``d2r``/``m1``)
HOUR_S = 3600.0                  #: one hour in s

DEG_PER_S = DEG                  #: 1 deg/s in rad/s
DEG_PER_H = DEG / HOUR_S         #: 1 deg/h in rad/s
ARCSEC_PER_S = ARCSEC            #: 1 arcsec/s in rad/s

PPM = 1e-6                       #: one part per million (dimensionless)
PERCENT = 1e-2                   #: one per cent (dimensionless)
MICRO_G_MPS2 = 1e-6 * G0_MPS2    #: one micro-g in m/s^2
MILLI_G_MPS2 = 1e-3 * G0_MPS2    #: one milli-g in m/s^2

# --- "per g" drift units (added with gspnav.model.errors).  "Per g" uses the listing's g
# (G_LISTING_MPS2), as the listing's m2 = m1/g and d2r/g do.  Note that
# 1 arcsec/s = 1 deg/h exactly (3600 arcsec per degree, 3600 s per hour).
DEG_PER_H_PER_G = DEG_PER_H / G_LISTING_MPS2          #: 1 deg/h per g in rad/s per m/s^2
DEG_PER_H_PER_G2 = DEG_PER_H / G_LISTING_MPS2 ** 2    #: 1 deg/h per g^2 in rad/s per (m/s^2)^2
ARCSEC_PER_S_PER_G = ARCSEC / G_LISTING_MPS2          #: listing's m2 = d2r/g
ARCSEC_PER_S_PER_G2 = ARCSEC / G_LISTING_MPS2 ** 2    #: listing's m5 = d2r/g^2
PERCENT_G_LISTING_MPS2 = PERCENT * G_LISTING_MPS2     #: listing's m4 = 0.01*g (bias unit "% of g")
