"""Estimation from GNSS differences: the Kalman filter and its batch check, the correction, the prepared set-up."""
