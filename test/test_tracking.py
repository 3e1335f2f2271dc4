# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Disc obstacles tracked over time: the model and every rule of perception/tracking.py."""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from apf_planner.perception.tracking import MAX_OBSTACLE_SPEED, Tracker, TrackerConfig

PROPERTIES = settings(max_examples=60, deadline=None, derandomize=True,
                      suppress_health_check=[HealthCheck.too_slow])
RATE = 25.0            # Hz: the markers of the topic-level tests, a typical lidar
DT = 1.0 / RATE
SIGMA = 0.03           # m: the default measurement_sigma, used as the simulated noise
KEY = ('people', 7)


def walk(tracker, start, velocity, updates, seed=0, sigma=SIGMA, t0=0.0, radius=0.3,
         keyed=True, dt=DT):
    """Feed one obstacle moving at constant velocity with Gaussian noise; return the stamp."""
    rng = np.random.default_rng(seed)
    start, velocity = np.asarray(start, float), np.asarray(velocity, float)
    t = t0
    for k in range(updates):
        t = t0 + k * dt
        z = start + velocity * (t - t0) + rng.normal(0.0, sigma, 2)
        tracker.update(t, z[None], [radius], [KEY] if keyed else None)
    return t


def speeds(tracker):
    return np.hypot(*tracker.velocities.T)


# --- the model ----------------------------------------------------------------------------

def test_the_per_axis_block_is_the_exact_4_state_kalman_filter():
    """Against a textbook 4x4 constant-velocity filter, with uneven dt (no rule fires)."""
    config = TrackerConfig()
    tracker = Tracker(config)
    q, r2 = config.accel_psd, config.measurement_sigma ** 2
    x = np.zeros(4)
    covariance = np.diag([r2, r2, config.max_speed ** 2, config.max_speed ** 2])
    rng = np.random.default_rng(3)
    t, z = 0.0, np.array([1.0, 2.0])
    tracker.update(t, z[None], [0.2], [KEY])
    x[:2] = z
    for _ in range(40):
        dt = rng.uniform(0.01, 0.2)
        t += dt
        z = z + np.array([0.8, -0.5]) * dt + rng.normal(0.0, SIGMA, 2)
        tracker.update(t, z[None], [0.2], [KEY])
        eye = np.eye(2)
        f = np.block([[eye, dt * eye], [0 * eye, eye]])
        noise = q * np.block([[dt ** 3 / 3 * eye, dt ** 2 / 2 * eye],
                              [dt ** 2 / 2 * eye, dt * eye]])
        h = np.hstack([eye, 0 * eye])
        x, covariance = f @ x, f @ covariance @ f.T + noise
        gain = covariance @ h.T @ np.linalg.inv(h @ covariance @ h.T + r2 * eye)
        x = x + gain @ (z - h @ x)
        covariance = (np.eye(4) - gain @ h) @ covariance
    snapshot = tracker.tracks()
    np.testing.assert_allclose(snapshot.filtered_positions[0], x[:2], atol=1e-9)
    np.testing.assert_allclose(snapshot.velocity_estimates[0], x[2:], atol=1e-9)
    np.testing.assert_allclose(snapshot.covariances[0], covariance, atol=1e-12)


@pytest.mark.parametrize('keyed', [True, False])
@pytest.mark.parametrize('seed', range(8))
def test_a_crossing_obstacle_gets_its_velocity(keyed, seed):
    """1.5 m/s across the robot's way at 25 Hz: within 0.4 m/s after 2 s (scan noise)."""
    tracker = Tracker()
    velocity = np.array([1.5 * math.cos(seed), 1.5 * math.sin(seed)])
    t = walk(tracker, (-2.0, 1.0), velocity, 50, seed=seed, keyed=keyed)
    assert len(tracker) == 1 and tracker.confirmed[0]
    assert np.hypot(*(tracker.velocities[0] - velocity)) < 0.4
    expected = (-2.0, 1.0) + velocity * (t + 1.0)
    assert np.hypot(*(tracker.predict(1.0)[0] - expected)) < 0.5


def test_a_marker_feed_with_little_noise_gets_a_precise_velocity():
    """1 cm noise (markers): within 0.25 m/s after 2 s."""
    tracker = Tracker(TrackerConfig(measurement_sigma=0.01))
    walk(tracker, (0.0, 0.0), (1.2, -0.4), 50, sigma=0.01)
    assert np.hypot(*(tracker.velocities[0] - (1.2, -0.4))) < 0.25


def test_the_radius_is_the_largest_recent_one():
    tracker = Tracker()
    for k, radius in enumerate([0.30, 0.34, 0.30, 0.30, 0.30, 0.30, 0.30, 0.30]):
        tracker.update(k * DT, [[0.0, 0.0]], [radius], [KEY])
        assert tracker.radii[0] == pytest.approx(0.34 if 1 <= k <= 5 else 0.30)


# --- rule 1: a full set replaces the set ---------------------------------------------------

def test_a_key_absent_from_a_newer_message_is_gone():
    tracker = Tracker()
    tracker.update(0.0, [[0, 0], [1, 1]], [0.2, 0.2], ['a', 'b'])
    tracker.update(0.1, [[0, 0]], [0.2], ['a'])
    assert tracker.tracks().keys == ['a']
    tracker.update(0.2, np.zeros((0, 2)), [], [])
    assert len(tracker) == 0


def test_keyed_and_unkeyed_updates_touch_only_their_own_tracks():
    tracker = Tracker()
    tracker.update(0.0, [[0, 0]], [0.2], ['a'])
    tracker.update(0.0, [[5, 5]], [0.2])
    tracker.update(0.1, [[0, 0]], [0.2], ['a'])
    tracker.update(0.1, [[0, 0], [5, 5]], [0.2, 0.2])   # no keyed track is taken
    assert sorted(map(str, tracker.tracks().keys)) == ['None', 'None', 'a']
    tracker.update(0.2, np.zeros((0, 2)), [], [])
    assert tracker.tracks().keys == [None, None]


# --- rule 2: time only goes forward -------------------------------------------------------

@pytest.mark.parametrize('keyed', [True, False])
@pytest.mark.parametrize('late', [0.0, -0.5, 1e-4])
def test_a_repeated_or_backward_stamp_is_dropped(keyed, late):
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (1.5, 0.0), 20, keyed=keyed)
    before = tracker.tracks()
    tracker.update(t + late, [[0.1 + 1.5 * t, 0.05]], [0.3], [KEY] if keyed else None)
    after = tracker.tracks()
    assert tracker.dropped_updates == 1
    np.testing.assert_array_equal(after.ids, before.ids)
    np.testing.assert_array_equal(after.positions, before.positions)
    np.testing.assert_array_equal(after.velocity_estimates, before.velocity_estimates)


def test_a_keyed_track_not_updated_for_max_gap_is_reset():
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (2.0, 0.0), 20)
    old = tracker.ids[0]
    tracker.update(t + 1.5, [[2.0 * t + 1.0, 0.0]], [0.3], [KEY])
    assert tracker.ids[0] != old and not tracker.confirmed[0]
    assert np.all(tracker.tracks().velocity_estimates == 0.0)


def test_an_unkeyed_track_without_hits_for_max_gap_is_deleted():
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (0.0, 0.0), 10, keyed=False)
    tracker.update(t + 0.9, [[9.0, 9.0]], [0.3])
    assert len(tracker) == 2
    tracker.update(t + 1.1, [[9.0, 9.0]], [0.3])
    np.testing.assert_allclose(tracker.positions, [[9.0, 9.0]])


# --- rule 3: no teleports -----------------------------------------------------------------

def test_a_keyed_teleport_resets_the_track():
    """A reused id 2 m away (more than 3 m/s * 0.04 s + 0.25 m): a new obstacle."""
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (2.0, 0.0), 30)
    old = tracker.ids[0]
    assert speeds(tracker)[0] > 1.5
    tracker.update(t + DT, [[2.0 * t, 2.0]], [0.3], [KEY])
    assert tracker.ids[0] != old and not tracker.confirmed[0]
    assert speeds(tracker)[0] == 0.0
    assert np.all(tracker.tracks().velocity_estimates == 0.0)
    np.testing.assert_allclose(tracker.predict(2.0), [[2.0 * t, 2.0]])
    for k in range(1, 4):   # standing at its new place: it never becomes fast
        tracker.update(t + (k + 1) * DT, [[2.0 * t, 2.0]], [0.3], [KEY])
        assert speeds(tracker)[0] == 0.0


def test_an_unkeyed_jump_beyond_the_reach_starts_a_new_track():
    """A loose gate (chi2 huge) still cannot link detections farther than 3 m/s allows."""
    tracker = Tracker(TrackerConfig(gate_chi2=1e9))
    t = walk(tracker, (0.0, 0.0), (0.0, 0.0), 10, keyed=False, sigma=0.0)
    tracker.update(t + DT, [[0.6, 0.0]], [0.3])
    snapshot = tracker.tracks()
    assert len(tracker) == 2 and snapshot.misses.tolist() == [1, 0]
    assert np.all(snapshot.velocity_estimates == 0.0)


def test_a_new_obstacle_next_to_a_lost_one_is_not_its_motion():
    """Within the physical reach (0.3 m <= 0.37 m) but outside the Mahalanobis gate: born."""
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (0.0, 0.0), 20, keyed=False, sigma=0.0)
    tracker.update(t + DT, [[0.3, 0.0]], [0.3])
    snapshot = tracker.tracks()
    assert len(tracker) == 2 and snapshot.misses.tolist() == [1, 0]
    assert np.all(snapshot.velocity_estimates == 0.0)


# --- rule 4: splits and merges ------------------------------------------------------------

def test_a_split_cluster_gives_new_tracks():
    """One r = 0.24 cluster seen as two r = 0.12 halves (centres 0.1 m off, inside the gate)."""
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (0.0, 0.0), 10, keyed=False, sigma=0.0, radius=0.24)
    old = tracker.ids[0]
    tracker.update(t + DT, [[-0.1, 0.0], [0.1, 0.0]], [0.12, 0.12])
    assert len(tracker) == 2 and old not in tracker.ids
    assert not tracker.confirmed.any() and np.all(tracker.tracks().velocity_estimates == 0.0)


def test_merged_clusters_give_a_new_track():
    tracker = Tracker()
    for k in range(10):
        tracker.update(k * DT, [[-0.1, 0.0], [0.1, 0.0]], [0.12, 0.12])
    old = set(tracker.ids)
    tracker.update(10 * DT, [[0.0, 0.0]], [0.24])
    snapshot = tracker.tracks()
    merged = snapshot.misses == 0
    assert merged.sum() == 1 and snapshot.ids[merged][0] not in old
    assert np.all(snapshot.velocity_estimates == 0.0)


def test_a_resized_marker_is_a_new_obstacle():
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (2.0, 0.0), 20)
    old = tracker.ids[0]
    tracker.update(t + DT, [[2.0 * (t + DT), 0.0]], [0.6], [KEY])
    assert tracker.ids[0] != old and speeds(tracker)[0] == 0.0


# --- rule 5: the physical speed limit ------------------------------------------------------

def test_a_too_fast_obstacle_is_reported_at_the_limit():
    """5 m/s steps are within the jump reach (0.2 m <= 0.37 m), so they are filtered."""
    tracker = Tracker()
    for k in range(60):
        tracker.update(k * DT, [[5.0 * k * DT, 0.0]], [0.3], [KEY])
        assert speeds(tracker)[0] <= MAX_OBSTACLE_SPEED * (1 + 1e-12)
    assert speeds(tracker)[0] == pytest.approx(MAX_OBSTACLE_SPEED)


def test_the_limit_is_a_parameter():
    tracker = Tracker(TrackerConfig(max_speed=1.0, measurement_sigma=0.01))
    walk(tracker, (0.0, 0.0), (1.5, 0.0), 60, sigma=0.01)
    assert speeds(tracker)[0] == pytest.approx(1.0)


# --- rule 6: only significant, certain motion ----------------------------------------------

@given(seed=st.integers(0, 2 ** 32 - 1), keyed=st.booleans())
@settings(PROPERTIES, max_examples=6)
def test_a_static_obstacle_never_moves(seed, keyed):
    """Twenty noisy static obstacles, 500 updates each: the reported speed is exactly 0."""
    tracker = Tracker()
    rng = np.random.default_rng(seed)
    truth = np.stack(np.meshgrid(np.arange(5.0), np.arange(4.0)), -1).reshape(-1, 2)
    keys = list(range(20)) if keyed else None
    for k in range(500):
        tracker.update(k * DT, truth + rng.normal(0.0, SIGMA, truth.shape), np.full(20, 0.2),
                       keys)
        assert np.all(tracker.velocities == 0.0)
        np.testing.assert_array_equal(tracker.predict(2.0), tracker.positions)
    confirmed = tracker.positions[tracker.confirmed]
    assert np.all(np.hypot(*(truth[:, None] - confirmed[None]).T).min(axis=0) < 0.15)


def test_an_unconfirmed_track_is_predicted_static():
    """A walker lost for 3 scans (3 misses of the last 5): static where it was last seen."""
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (2.0, 0.0), 30, keyed=False, sigma=0.0)
    assert speeds(tracker)[0] > 1.9
    for k in range(1, 4):
        tracker.update(t + k * DT, np.zeros((0, 2)), [])
    snapshot = tracker.tracks()
    assert not snapshot.confirmed[0] and np.hypot(*snapshot.velocity_estimates[0]) > 1.9
    assert speeds(tracker)[0] == 0.0
    np.testing.assert_allclose(tracker.predict(1.0), [[2.0 * t, 0.0]])


def test_a_track_with_an_uncertain_velocity_is_predicted_static():
    """3 m/s, third update: confirmed and significant, but its velocity std is over 0.5 m/s."""
    config = TrackerConfig()
    tracker = Tracker(config)
    for k in range(3):
        tracker.update(k * DT, [[3.0 * k * DT, 0.0]], [0.3], [KEY])
    snapshot = tracker.tracks()
    v, variance = snapshot.velocity_estimates[0], snapshot.covariances[0, 2, 2]
    assert snapshot.confirmed[0] and v @ v >= config.velocity_chi2 * variance
    assert math.sqrt(variance) > config.max_velocity_std
    assert speeds(tracker)[0] == 0.0
    np.testing.assert_allclose(tracker.predict(1.0), [[6.0 * DT, 0.0]])
    tracker.update(3 * DT, [[9.0 * DT, 0.0]], [0.3], [KEY])   # one more: certain enough
    assert speeds(tracker)[0] > 2.5


def test_a_track_not_seen_for_max_gap_is_predicted_static():
    """Markers stopped 1.5 s ago: the last velocity is not extrapolated (a moving one is)."""
    tracker = Tracker()
    t = walk(tracker, (0.0, 0.0), (2.0, 0.0), 30, sigma=0.0)
    assert speeds(tracker)[0] > 1.9
    assert tracker.predict(0.5, now=t + 0.5)[0, 0] > 2.0 * t + 1.8
    np.testing.assert_allclose(tracker.predict(0.5, now=t + 1.5), [[2.0 * t, 0.0]])


def test_confirmation_needs_3_hits_of_the_last_5():
    tracker = Tracker()
    pattern = [1, 1, 0, 1, 0, 0, 1, 1, 0]
    confirmed = []
    for k, seen in enumerate(pattern):
        tracker.update(k * DT, [[0.0, 0.0]] if seen else np.zeros((0, 2)), [0.2] * seen)
        confirmed.append(bool(tracker.confirmed[0]))
    assert confirmed == [False, False, False, True, True, False, False, True, False]


# --- association --------------------------------------------------------------------------

def test_unkeyed_association_follows_each_obstacle_in_any_order():
    """Two walkers 0.5 m apart, detections shuffled: each track keeps its walker."""
    tracker = Tracker()
    rng = np.random.default_rng(5)
    starts = np.array([[0.0, 0.0], [0.0, 0.5]])
    velocity = np.array([[1.5, 0.0], [1.5, 0.1]])
    for k in range(60):
        order = rng.permutation(2) if k else np.arange(2)
        z = (starts + velocity * k * DT + rng.normal(0.0, 0.01, (2, 2)))[order]
        tracker.update(k * DT, z, [0.2, 0.2])
        np.testing.assert_array_equal(tracker.ids, [0, 1])
    assert tracker.confirmed.all()
    np.testing.assert_allclose(tracker.positions, starts + velocity * 59 * DT, atol=0.05)


def test_a_newborn_cannot_take_a_confirmed_tracks_detection():
    """B confirmed at 0; C born at 0.2 m; a detection at 0.1 m is B's (though nearer C in
    Mahalanobis terms), also in the update that deletes a stale track A before them."""
    tracker = Tracker()
    tracker.update(0.0, [[5.0, 5.0]], [0.2])                     # A: seen once
    for k in range(1, 25):
        tracker.update(k * DT, [[0.0, 0.0]], [0.2])              # B
    tracker.update(25 * DT, [[0.2, 0.0]], [0.2])                 # C is born, B misses
    b, c = tracker.ids[1:]
    tracker.update(26 * DT, [[0.1, 0.0]], [0.2])                 # A is deleted (1.04 s)
    snapshot = tracker.tracks()
    assert snapshot.ids.tolist() == [b, c] and snapshot.misses.tolist() == [0, 1]


def test_duplicate_and_invalid_keyed_detections():
    """The last of a repeated key wins; a non-finite or corrupt detection counts as absent."""
    tracker = Tracker()
    tracker.update(0.0, [[0, 0], [1, 0], [2, 0]], [0.2, 0.2, 0.2], ['a', 'b', 'a'])
    np.testing.assert_allclose(tracker.positions, [[2, 0], [1, 0]])
    tracker.update(0.1, [[np.nan, 0], [1, 0]], [0.2, 0.2], ['a', 'b'])
    assert tracker.tracks().keys == ['b']
    tracker.update(0.2, [[1, 0], [3, 0], [1e300, 0]], [0.2, -1.0, 0.2], ['b', 'c', 'd'])
    assert tracker.tracks().keys == ['b']


def test_mismatched_lengths_and_bad_parameters_are_refused():
    with pytest.raises(ValueError):
        Tracker().update(0.0, [[0, 0]], [0.1, 0.2])
    with pytest.raises(ValueError):
        Tracker().update(0.0, [[0, 0]], [0.1], ['a', 'b'])
    with pytest.raises(ValueError):
        Tracker().predict(-1.0)
    with pytest.raises(ValueError):
        TrackerConfig(max_speed=0.0)
    with pytest.raises(ValueError):
        TrackerConfig(confirm_hits=6)


# --- anything goes in, nothing bad comes out ----------------------------------------------

_COORDINATE = st.one_of(st.floats(-20.0, 20.0), st.sampled_from([np.nan, np.inf, 1e300]))
_DETECTION = st.tuples(_COORDINATE, st.floats(-20.0, 20.0),
                       st.one_of(st.floats(0.0, 2.0), st.sampled_from([-1.0, np.nan])),
                       st.integers(0, 4))
_STEP = st.tuples(st.one_of(st.sampled_from([-0.1, 0.0, 1e-4, DT, 0.5, 2.0]),
                            st.floats(-1.0, 3.0)),
                  st.booleans(), st.lists(_DETECTION, max_size=8))


@given(steps=st.lists(_STEP, min_size=1, max_size=40))
@settings(PROPERTIES, max_examples=200)
def test_random_sequences_never_give_bad_outputs(steps):
    """Random stamps, detections and keys: no exception, finite outputs, speeds <= limit."""
    tracker = Tracker()
    t = 0.0
    for dt, keyed, detections in steps:
        t += dt
        centers = np.array([d[:2] for d in detections], dtype=float).reshape(-1, 2)
        radii = np.array([d[2] for d in detections], dtype=float)
        keys = [d[3] for d in detections] if keyed else None
        tracker.update(t, centers, radii, keys)
        snapshot = tracker.tracks()
        for values in (snapshot.positions, snapshot.velocities, snapshot.radii,
                       snapshot.covariances, tracker.predict(1.0)):
            assert np.all(np.isfinite(values))
        assert np.all(np.hypot(*snapshot.velocity_estimates.T)
                      <= MAX_OBSTACLE_SPEED * (1 + 1e-12))
        assert np.all(snapshot.radii >= 0.0)
        assert len(set(snapshot.ids.tolist())) == len(tracker)
        keyed_keys = [key for key in snapshot.keys if key is not None]
        assert len(set(keyed_keys)) == len(keyed_keys)
