# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node's background worker (ros/background.py), rule by rule (no ROS graph).

The process rule's jobs are module-level functions (a spawned worker imports them by name);
they meet the test through files (the worker's pid, a release), never through timing.
"""

import multiprocessing
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from apf_planner.navigation.planning_builds import build_planning_world, grid_planning_world
from apf_planner.ros import background as background_module
from apf_planner.ros.background import (Background, Isolated, Lane, WORKER_NICENESS,
                                        WorkerLost)
from apf_planner.ros.inputs import world_job
from apf_planner.sim.map_worlds import rooms_and_doorways
from test_navigator_map import centre, give_map, map_navigator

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


def pid_of_worker():
    return os.getpid()


def niceness():
    return os.nice(0)


def hold(folder: str, value):
    """Write this process's pid to folder/started, wait for folder/release, return value."""
    folder = Path(folder)
    (folder / 'started.tmp').write_text(str(os.getpid()))
    (folder / 'started.tmp').rename(folder / 'started')
    for _ in range(int(WAIT / 0.01)):
        if (folder / 'release').exists():
            (folder / 'done').write_text('done')
            return value
        time.sleep(0.01)
    return 'never released'


def die_once(folder: str):
    """Kill this worker the first time (a worker lost under a job), else return the pid."""
    mark = Path(folder) / 'died'
    if not mark.exists():
        mark.write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return os.getpid()


def ended(pid: int) -> bool:
    """Return whether process ``pid`` is gone or a zombie (ended, not yet reaped)."""
    try:
        return Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0] in 'ZX'
    except FileNotFoundError:
        return True


def wait_for(path: Path) -> str:
    for _ in range(int(WAIT / 0.01)):
        if path.exists():
            return path.read_text()
        time.sleep(0.01)
    raise AssertionError(f'{path} never came')


def test_an_isolated_job_runs_in_another_process_and_a_thread_job_may_hand_it_its_rest():
    background = Background(('map', 'world'))
    background.submit('map', Isolated(pid_of_worker))
    worker = wait_result(background, 'map')
    assert isinstance(worker, int) and worker != os.getpid()
    background.submit('world', lambda: Isolated(pid_of_worker, then=lambda pid: ('then', pid)))
    assert wait_result(background, 'world') == ('then', worker)  # the same worker, kept
    background.submit('map', Isolated(niceness))  # the loop's process is scheduled first
    assert wait_result(background, 'map') == min(os.nice(0) + WORKER_NICENESS, 19)
    background.stop()


def test_thread_jobs_go_on_while_an_isolated_job_runs(tmp_path):
    background = Background(('scan', 'map'))
    background.submit('map', Isolated(hold, str(tmp_path), 'held'))
    wait_for(tmp_path / 'started')
    background.submit('scan', lambda: 'converted')
    assert wait_result(background, 'scan') == 'converted'
    assert background.busy('map') and background.take('map') is None
    (tmp_path / 'release').write_text('')
    assert wait_result(background, 'map') == 'held'
    background.stop()


def test_a_worker_killed_under_a_job_is_reported_and_replaced_and_the_next_job_succeeds(
        tmp_path):
    background = Background(('map',))
    background.submit('map', Isolated(hold, str(tmp_path), 'never', retries=0))
    killed = int(wait_for(tmp_path / 'started'))
    os.kill(killed, signal.SIGKILL)
    assert isinstance(wait_result(background, 'map'), WorkerLost)
    background.submit('map', Isolated(pid_of_worker))
    worker = wait_result(background, 'map')
    assert isinstance(worker, int) and worker not in (killed, os.getpid())
    background.stop()


def test_a_job_whose_worker_died_runs_once_more_after_the_failure_is_reported(tmp_path):
    background = Background(('map',))
    background.submit('map', Isolated(die_once, str(tmp_path)))
    assert isinstance(wait_result(background, 'map'), WorkerLost)
    worker = wait_result(background, 'map')  # the retry, on a new worker
    assert isinstance(worker, int) and worker != int((tmp_path / 'died').read_text())
    background.stop()


def test_stop_ends_the_worker_without_waiting_for_its_job(tmp_path):
    background = Background(('map',))
    background.submit('map', Isolated(hold, str(tmp_path), 'late'))
    worker = int(wait_for(tmp_path / 'started'))
    background.stop()  # returns although the job waits for its release
    assert not (tmp_path / 'done').exists()
    (tmp_path / 'release').write_text('')
    background._thread.join(WAIT)
    assert not background.alive and background.take('map') is None
    for _ in range(int(WAIT / 0.01)):  # the worker was terminated: it never finishes the job
        if ended(worker):
            break
        time.sleep(0.01)
    else:
        raise AssertionError('the worker still runs')
    assert not (tmp_path / 'done').exists()


def lanes_background(preload=None) -> Background:
    """A worker with the heavy lane and a 'fast' lane niced 1 (as the node's scan lane)."""
    return Background(('scan', 'map'), lanes={'fast': Lane(1, preload)})


def test_a_lane_never_waits_for_another_lanes_job_and_has_its_own_worker(tmp_path):
    """The lane rule: a scan is converted while a map's build holds the heavy lane."""
    background = lanes_background()
    background.submit('map', Isolated(hold, str(tmp_path), 'held'))
    heavy = int(wait_for(tmp_path / 'started'))
    background.submit('scan', Isolated(pid_of_worker, lane='fast'))
    fast = wait_result(background, 'scan')
    assert fast not in (heavy, os.getpid())
    background.submit('scan', Isolated(niceness, lane='fast'))
    assert wait_result(background, 'scan') == min(os.nice(0) + 1, 19)  # the lane's own
    assert background.busy('map') and background.take('map') is None  # still held
    (tmp_path / 'release').write_text('')
    assert wait_result(background, 'map') == 'held'
    background.stop()


def test_an_isolated_job_of_an_unknown_lane_is_refused():
    background = lanes_background()
    with pytest.raises(ValueError, match='unknown lane'):
        background.submit('scan', Isolated(pid_of_worker, lane='slow'))
    background.submit('map', lambda: Isolated(pid_of_worker, lane='slow'))  # a thread's rest
    assert isinstance(wait_result(background, 'map'), ValueError)
    background.stop()


def new_children(before: set) -> set:
    """Return the pids of this process's children started since ``before``, within WAIT."""
    for _ in range(int(WAIT / 0.01)):
        children = {child.pid for child in multiprocessing.active_children()} - before
        if children:
            return children
        time.sleep(0.01)
    return set()


def test_a_preloading_lane_starts_its_worker_at_once_and_again_when_it_died(tmp_path):
    before = {child.pid for child in multiprocessing.active_children()}
    background = lanes_background(preload=('json',))
    started = new_children(before)
    assert len(started) == 1  # before any job: the first scan need not wait for it
    background.submit('scan', Isolated(hold, str(tmp_path), 'never', retries=0, lane='fast'))
    killed = int(wait_for(tmp_path / 'started'))
    assert {killed} == started
    os.kill(killed, signal.SIGKILL)
    assert isinstance(wait_result(background, 'scan'), WorkerLost)
    assert len(new_children(before | started)) == 1  # replaced before the next job
    background.stop()


def test_a_lane_whose_worker_died_gets_a_new_one_and_the_other_lanes_worker_goes_on(tmp_path):
    background = lanes_background()
    background.submit('map', Isolated(pid_of_worker))
    heavy = wait_result(background, 'map')
    background.submit('scan', Isolated(hold, str(tmp_path), 'never', retries=0, lane='fast'))
    killed = int(wait_for(tmp_path / 'started'))
    os.kill(killed, signal.SIGKILL)
    assert isinstance(wait_result(background, 'scan'), WorkerLost)
    background.submit('scan', Isolated(pid_of_worker, lane='fast'))
    fast = wait_result(background, 'scan')
    assert isinstance(fast, int) and fast not in (killed, heavy, os.getpid())
    background.submit('map', Isolated(pid_of_worker))
    assert wait_result(background, 'map') == heavy
    background.stop()


def test_stop_ends_every_lanes_worker_without_waiting_for_their_jobs(tmp_path):
    background = lanes_background()
    (tmp_path / 'heavy').mkdir()
    (tmp_path / 'fast').mkdir()
    background.submit('map', Isolated(hold, str(tmp_path / 'heavy'), 'late'))
    background.submit('scan', Isolated(hold, str(tmp_path / 'fast'), 'late', lane='fast'))
    workers = [int(wait_for(tmp_path / lane / 'started')) for lane in ('heavy', 'fast')]
    background.stop()  # returns although both jobs wait for their release
    for worker in workers:
        for _ in range(int(WAIT / 0.01)):
            if ended(worker):
                break
            time.sleep(0.01)
        else:
            raise AssertionError(f'worker {worker} still runs')
    assert not any((tmp_path / lane / 'done').exists() for lane in ('heavy', 'fast'))


def big_result() -> bytes:
    """A result that takes a while to come through the pipe (64 MB)."""
    return bytes(64 << 20)


#: A process that stops a Background while a lane's result is half-way through the pipe,
#: then exits; it prints what it saw.  Once this process has read 8 MB more than before the
#: job (the pool's thread reading the result: a pipe gives at most its 64 kB a read), the
#: workers are frozen (SIGSTOP), so that the thread waits in the middle of the message
#: whatever the machine's speed; they are let go (SIGCONT: the stop's SIGTERM then ends
#: them) after the stop.
EXIT_SCRIPT = """
import glob, os, signal, sys, time
from apf_planner.ros.background import Background, Isolated, Lane
from test_background import big_result, WAIT

def read():  # bytes this process has read so far
    for line in open('/proc/self/io'):
        if line.startswith('rchar:'):
            return int(line.split()[1])

def children():
    return [int(pid) for path in glob.glob('/proc/self/task/*/children')
            for pid in open(path).read().split()]

background = Background(('scan',), lanes={'fast': Lane(1, ('test_background',))})
background.submit('scan', Isolated(big_result, lane='fast'))
start, end, frozen = read(), time.monotonic() + WAIT, []
while background.take('scan') is None and time.monotonic() < end:
    if read() - start > (8 << 20):
        frozen = children()
        for pid in frozen:
            os.kill(pid, signal.SIGSTOP)
        break
time.sleep(0.2)  # the pool's thread reads what the pipe holds and waits for the rest
print('stopped while reading' if frozen and background.take('scan') is None
      else 'missed the reading', flush=True)
background.stop()
for pid in frozen:
    os.kill(pid, signal.SIGCONT)
"""


def test_the_process_exit_never_waits_for_a_worker_stopped_while_it_sent_a_result():
    """The exit rule: the node's exit is not held by a pool's thread reading for ever."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(Path(__file__).parent)] + os.environ.get('PYTHONPATH', '').split(os.pathsep)))
    for _ in range(8):  # until the stop came while the result was half-way (a busy
        # machine may read it whole before the script looks)
        process = subprocess.Popen([sys.executable, '-c', EXIT_SCRIPT], env=env,
                                   stdout=subprocess.PIPE, text=True)
        try:
            out, _ = process.communicate(timeout=2 * WAIT)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()
            raise AssertionError('the process never exited after stop') from None
        assert process.returncode == 0
        if 'stopped while reading' in out:
            return
    raise AssertionError(f'the stop never came while a result was read: {out!r}')


def test_a_grid_world_built_in_the_worker_process_equals_the_one_built_here():
    building = rooms_and_doorways(7)
    nav, config = map_navigator(building, background=True)
    give_map(nav, config, building.grid)
    goal = centre(building.goal_region)
    nav.set_goal(goal)
    nav.set_markers([centre(building.start_region)], [0.1], 0.0)  # left out: on the robot
    request = nav.build_request()
    job = world_job(request)
    assert isinstance(job, Isolated) and job.function is grid_planning_world  # not here
    background = Background(('world',))
    background.submit('world', lambda: job)
    there, here = wait_result(background, 'world'), build_planning_world(request)
    background.stop()
    assert (there.number, there.epoch, there.memory) == (here.number, here.epoch, request.memory)
    for name in ('mask', 'clearance_field', 'free'):
        assert np.array_equal(getattr(there.world, name), getattr(here.world, name))
    fields = [next(v for k, v in w.cache.items() if k[0] == 'navigation')
              for w in (there.world, here.world)]
    assert np.array_equal(fields[0].cost_to_go, fields[1].cost_to_go)
    points = building.grid.center_of(np.argwhere(here.world.free)[::50])
    assert np.array_equal(there.world.free_space.clearances(points),
                          here.world.free_space.clearances(points))
    assert nav.install_build(there)


def big_array() -> np.ndarray:
    """A result whose buffer goes through shared memory (8 MB of float64)."""
    return np.arange(1 << 20, dtype=float)


def shared_blocks() -> set:
    """Return the names of this machine's shared memory blocks (POSIX: /dev/shm)."""
    return set(os.listdir('/dev/shm')) if os.path.isdir('/dev/shm') else set()


def test_a_large_result_comes_back_through_shared_memory_which_is_then_unlinked(monkeypatch):
    """The transfer rule: the pipe carries the small rest, the block is gone once taken."""
    seen = []
    received = background_module._received

    def spy(result):
        seen.append(result)
        return received(result)

    monkeypatch.setattr(background_module, '_received', spy)
    before = shared_blocks()
    background = Background(('map',))
    try:
        background.submit('map', Isolated(big_array))
        result = wait_result(background, 'map')
    finally:
        background.stop()
    np.testing.assert_array_equal(result, big_array())
    assert result.flags.writeable
    (shared,) = seen
    assert isinstance(shared, background_module.Shared) and shared.block is not None
    assert len(shared.data) < background_module.SHARED_MIN_BYTES
    assert shared.sizes == (big_array().nbytes,)
    assert shared_blocks() <= before                 # unlinked: nothing left behind


def test_small_buffers_stay_in_the_pickle_and_need_no_block():
    shared = background_module._shared_call(np.arange, 10.0)
    assert shared.block is None
    np.testing.assert_array_equal(background_module._received(shared), np.arange(10.0))


def test_a_result_of_several_large_arrays_is_copied_out_in_pieces(monkeypatch):
    monkeypatch.setattr(background_module, 'COPY_CHUNK_BYTES', 1000)  # many pieces each
    value = {'a': np.arange(200_000.0).reshape(400, 500), 'b': np.ones((3, 1 << 17), int),
             'c': 'text', 'f': np.asfortranarray(np.arange(200_000.0).reshape(500, 400))}
    shared = background_module._shared_call(dict, value)
    assert len(shared.sizes) == 3
    out = background_module._received(shared)
    assert out.keys() == value.keys() and out['c'] == 'text'
    for key in 'abf':
        np.testing.assert_array_equal(out[key], value[key])


def test_a_large_buffer_is_copied_in_pieces_that_tile_it(monkeypatch):
    """The transfer rule's pieces: each at most COPY_CHUNK_BYTES, end to end, for each buffer."""
    monkeypatch.setattr(background_module, 'COPY_CHUNK_BYTES', 4096)
    assert background_module._pieces(10_000) == [(0, 4096), (4096, 8192), (8192, 10_000)]
    assert background_module._pieces(0) == []
    asked = []
    pieces = background_module._pieces
    monkeypatch.setattr(background_module, '_pieces', lambda size: asked.append(size) or
                        pieces(size))
    value = np.arange(1 << 18, dtype=float)
    np.testing.assert_array_equal(
        background_module._received(background_module._shared_call(np.copy, value)), value)
    assert asked == [value.nbytes]
