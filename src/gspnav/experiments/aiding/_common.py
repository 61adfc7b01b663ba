"""Constants shared by the aiding modules."""

from gspnav.model.errors import SLICES as _SLICES

#: The filter choices under correlated GNSS errors.
FILTERS = ("white", "inflated", "augmented")
#: The two curves of an aided run (reference − telemetry).
CURVES = ("inertial", "aided")
#: Largest correlation time accepted, s.
TAU_MAX_S = 1e6

#: Misalignment, drifts, scale factor, bias: compensated additively (entries 3–26).
_INSTR = slice(_SLICES["accel_misalignment"].start, _SLICES["bias"].stop)
