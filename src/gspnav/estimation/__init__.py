"""Estimation from GNSS differences: the Kalman filter, the correction and the prepared filter set-up."""
