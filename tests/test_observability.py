"""Tests of gspnav.observability: the information form against the filter, directions, linear theory."""

import numpy as np
import pytest

from gspnav import errors, kalman, observability as ob, scenarios, trajectory


@pytest.fixture(scope="module")
def flight():
    return trajectory.load_reference()


@pytest.fixture(scope="module")
def obs(flight):
    return ob.analyze(flight)


def test_information_form_equals_the_kalman_recursion_random():
    rng = np.random.default_rng(3)
    H = rng.standard_normal((25, 3, 5))
    R = np.diag([0.5, 1.0, 2.0])
    P0 = np.diag(rng.uniform(0.5, 2.0, 5))
    Y = ob.information_sequence(H, R)
    P = ob.posterior_covariance(Y, P0)
    ref = kalman.covariance_sequence(H, R, P0).P
    np.testing.assert_allclose(P, ref, rtol=1e-10, atol=1e-12)
    direct = np.linalg.inv(np.linalg.inv(P0) + Y[-1])
    np.testing.assert_allclose(P[-1], direct, rtol=1e-10, atol=1e-13)


def test_information_form_equals_the_filter_on_the_flight(obs):
    np.testing.assert_allclose(obs.P, obs.setup.covariance.P, rtol=0, atol=1e-6)


def test_information_is_symmetric_and_grows(obs):
    Y = obs.Y
    np.testing.assert_array_equal(Y, np.swapaxes(Y, 1, 2))
    inc = np.linalg.eigvalsh(np.diff(Y, axis=0))
    assert inc.min() > -1e-6 * np.abs(Y[-1]).max()
    assert np.all(np.diff(obs.eigenvalues, axis=1) <= 0)                      # descending


def test_degree_of_observability_in_unit_interval_and_non_increasing(obs):
    r = obs.ratio
    assert r.min() >= 0 and r.max() <= 1 + 1e-9
    np.testing.assert_allclose(r[0], 1.0)
    assert np.all(np.diff(r, axis=0) <= 1e-7)


def test_poor_direction_of_two_identical_columns_is_their_difference():
    rng = np.random.default_rng(4)
    H = rng.standard_normal((40, 2, 4))
    H[..., 3] = H[..., 2]                                                        # columns 2 and 3 alike
    names = ("a", "b", "c", "d")
    P = ob.posterior_covariance(ob.information_sequence(H, np.eye(2)), np.eye(4))[-1]
    found = ob.poor_directions(P, np.eye(4), names=names)
    w, V = np.linalg.eigh(ob.normalized_posterior(P, np.eye(4)))
    v = V[:, np.argmax(w)]
    assert w.max() == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(np.abs(v), [0, 0, 2 ** -0.5, 2 ** -0.5], atol=1e-10)
    assert len(found) == 1 and found[0]["ratio"] == pytest.approx(1.0, abs=1e-9)
    assert ob.describe(v, names) in ("+0.71 c -0.71 d", "+0.71 d -0.71 c")


def test_poor_directions_on_the_flight(obs):
    dirs = ob.poor_directions(obs.P[-1], obs.P0)
    ratios = [d["ratio"] for d in dirs]
    assert ratios == sorted(ratios, reverse=True) and min(ratios) > ob.POOR_RATIO
    for d in dirs:
        assert np.linalg.norm(d["vector"]) == pytest.approx(1.0)
        assert ob.column_cancellation(obs.setup, d["vector"]) < 1e-3
    # the in-plane ascent hides delta1 and delta3 (they act through W_z)
    names = {n for d in dirs for n in ("delta1", "delta3") if n in d["combination"]}
    assert names == {"delta1", "delta3"}


def test_group_rows_cover_every_group(obs):
    rows = ob.group_observability(obs.P[-1], obs.P0)
    assert [r["group"] for r in rows] == list(errors.GROUPS)
    for r in rows:
        assert 0 <= r["best_ratio"] <= r["rms_ratio"] + 1e-12 <= r["worst_ratio"] + 2e-12 <= 1 + 1e-9


def test_families_partition_the_parameters(obs):
    fam = ob.family_similarity(obs.setup)
    assert sorted(fam["out_of_plane"] + fam["in_plane"]) == sorted(errors.PARAMETER_NAMES)
    assert "beta0" in fam["out_of_plane"] and "alpha0" in fam["in_plane"]
    assert fam["max_between"] < 1e-2 < fam["median_out"]


def test_tail_sensitivity_is_the_correction_only_error(flight):
    T = ob.tail_sensitivity(flight)
    np.testing.assert_allclose(T[:, 27:], 0.0, atol=1e-9 * np.abs(T).max())      # a reset removes dv0
    p = 0.01 * errors.LISTING_3SIGMA_VECTOR                                       # small: linear regime
    res = scenarios.run_scenario(flight, dict(zip(errors.PARAMETER_NAMES, p)), "consistent")
    np.testing.assert_allclose(-res.dr[1, -1], T[:3] @ p, rtol=1e-3)


def test_linear_prediction_matches_the_experiment(flight, obs):
    _, p = scenarios.scenario_errors("all")
    lp = ob.linear_prediction(flight, p, obs)
    ends = [r["end_dr_m"] for r in scenarios.run_scenario(flight, "all", "consistent").table]
    assert lp["inertial_m"] == pytest.approx(ends[0], rel=1e-3)
    assert lp["correction_m"] == pytest.approx(ends[1], rel=1e-3)
    assert abs(lp["compensated_m"] - ends[2]) < 0.2
    parts = [c["end_m"] for c in lp["contributions"]]
    assert parts == sorted(parts, reverse=True)


def test_linear_prediction_needs_the_consistent_variant(flight):
    with pytest.raises(ValueError, match="consistent"):
        ob.linear_prediction(flight, np.zeros(30), ob.analyze(flight, "listing"))


def test_posterior_rejects_indefinite_prior():
    with pytest.raises(ValueError, match="P0"):
        ob.posterior_covariance(np.zeros((1, 2, 2)), np.diag([1.0, -1.0]))
