# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The node's background worker (ros/background.py), rule by rule (no ROS graph)."""

import threading

import pytest

from apf_planner.ros.background import Background

#: Long enough for a thread to reach a blocking point on any machine (an upper bound only).
WAIT = 30.0


def blocking_job(started: threading.Event, release: threading.Event, value):
    def job():
        started.set()
        assert release.wait(WAIT)
        return value
    return job


def wait_result(background, kind):
    done = threading.Event()
    for _ in range(3000):
        result = background.take(kind)
        if result is not None:
            return result
        done.wait(0.01)
    raise AssertionError(f'no {kind} result')


def test_a_new_job_replaces_the_waiting_one_of_its_kind_and_the_newest_result_is_taken_once():
    background = Background(('scan',))
    started, release, ran = threading.Event(), threading.Event(), []
    background.submit('scan', blocking_job(started, release, 'first'))
    assert started.wait(WAIT)
    assert background.busy('scan')
    background.submit('scan', lambda: ran.append('second') or 'second')
    background.submit('scan', lambda: ran.append('third') or 'third')
    release.set()
    results = {wait_result(background, 'scan')}
    if results == {'first'}:
        results.add(wait_result(background, 'scan'))
    assert 'third' in results and ran == ['third']  # the second never ran
    assert background.take('scan') is None  # taken once
    background.stop()


def test_kinds_are_served_in_their_order():
    background = Background(('scan', 'world'))
    started, release, order = threading.Event(), threading.Event(), []
    background.submit('world', blocking_job(started, release, 'hold'))
    assert started.wait(WAIT)
    background.submit('world', lambda: order.append('world') or 'world')
    background.submit('scan', lambda: order.append('scan') or 'scan')
    release.set()
    assert wait_result(background, 'scan') == 'scan'
    wait_result(background, 'world')
    assert order[0] == 'scan'
    background.stop()


def test_a_job_that_raises_gives_its_exception_as_the_result_and_the_worker_goes_on():
    background = Background(('scan',))
    background.submit('scan', lambda: 1 / 0)
    assert isinstance(wait_result(background, 'scan'), ZeroDivisionError)
    background.submit('scan', lambda: 'next')
    assert wait_result(background, 'scan') == 'next'
    background.stop()


def test_stop_never_waits_for_a_job_under_way_and_its_result_is_dropped():
    background = Background(('scan',))
    started, release = threading.Event(), threading.Event()
    background.submit('scan', blocking_job(started, release, 'late'))
    assert started.wait(WAIT)
    background.stop()  # returns although the job is blocked
    assert not release.is_set() and background.alive
    release.set()
    background._thread.join(WAIT)
    assert not background.alive and background.take('scan') is None
    background.submit('scan', lambda: 'after stop')  # ignored
    assert not background.busy('scan')


def test_an_unknown_kind_is_refused():
    background = Background(('scan',))
    with pytest.raises(ValueError, match='unknown kind'):
        background.submit('map', lambda: None)
    background.stop()
