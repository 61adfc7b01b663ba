"""Experiments built on the model and the estimators: scenarios, observability, manoeuvres, Monte Carlo, campaigns, \
repeated aiding."""
