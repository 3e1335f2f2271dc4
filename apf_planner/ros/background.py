# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node's background worker: the costly input jobs run beside the control loop.

The background rule (navigation/navigator.py): converting a scan (navigation/
scan_placement.convert_scan) and building a planning world with a scan in it
(navigation/planning_builds.build_planning_world) cost tens of milliseconds for a dense, noisy
scan; on the control tick they would stretch the gap between commands, which a real base
keeps driving.  The tick hands each job here as a function of a snapshot and takes the
result on a later tick; it never waits.

One daemon thread, one slot per kind of job: a new job replaces the one of its kind not yet
started (the newest data wins), kinds run in the order given, and each kind's newest result
waits for ``take``.  A job that raises gives the exception as its result (the caller says
so; a scan that fails goes stale like a lidar that stops).  ``stop`` never waits: a job
under way finishes in its daemon thread and its result is dropped.

The process rule.  The thread shares the interpreter with the control loop, and numpy's and
scipy's C code (a dense scan's conversion, a map's distance transform, its field's Dijkstra:
milliseconds to seconds) holds the interpreter lock while it runs: the tick would wait
behind it.  So a heavy job is an ``Isolated`` (a function and its arguments, picklable:
arrays, bytes and small dataclasses), run in a worker process of its own interpreter
(ProcessPoolExecutor, max_workers 1, started with ``spawn``: a fresh interpreter, never a
fork of a process with DDS threads; niced, so that a busy machine runs the control loop
first); a thread job may also end by returning an Isolated, its heavy rest (it then runs as
that kind's job).  The thread only dispatches it and goes on with the other kinds.

The lane rule.  Every Isolated names its *lane*, one worker process each (``Lane``: its
niceness and the modules it imports): a lane has one isolated job in flight at a time (the
others wait in their slots, the newest of each kind), so at most one job's inputs and one
result per lane are in transit, and its result (``then`` of it, if given, in this process) is
the kind's result.  Lanes never wait for each other: the scans' lane (ros/inputs.py) converts
the newest scan while the map lane builds a field for seconds, so that the real free space is
always the newest scan's.  A lane given modules to preload starts its worker at once (its
first job does not wait for a fresh interpreter).  A worker that dies under a job (killed,
out of memory: BrokenProcessPool) is replaced by a new one at its lane's next isolated job
(at once if the lane preloads); the job's result is a WorkerLost error (the caller reports
it) and the job runs once more (``retries``), unless a newer one of its kind waits.  The other
lanes' workers go on.  ``stop`` cancels the waiting jobs and ends every worker process
(terminate), without waiting for any; and the exit rule: the process's exit never waits for
a stopped pool's thread (a worker terminated while it sent a result, a scan's at 10 Hz,
leaves that thread reading the rest for ever).

The transfer rule.  A result comes back through the pipe as a pickle, and unpickling copies
each array out of the message in one piece while holding the interpreter lock: a warehouse
field (49 MB) held the control loop for 13-20 ms, 3-4 periods at 200 Hz.  So the worker
pickles its result with protocol 5 and sends every buffer of SHARED_MIN_BYTES or more (numpy
arrays) out of band, through one shared memory block (multiprocessing.shared_memory); this
process copies them out of the block in pieces of COPY_CHUNK_BYTES (the lock is free between
pieces: the tick waits at most one piece), then unlinks the block.  The pipe carries the
rest.  A block whose result is never taken (a stopped worker) is unlinked by
multiprocessing's resource tracker when the node exits.

main.py sets the interpreter's switch interval (SWITCH_INTERVAL) so that the timer's thread
gets the interpreter from this thread within a millisecond.
"""

from __future__ import annotations

import contextlib
from concurrent.futures import CancelledError, process as futures_process, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
import functools
import importlib
import multiprocessing
from multiprocessing import shared_memory
import os
import pickle
import signal
import threading
from typing import Callable, Dict, Optional, Sequence, Tuple

#: The interpreter hands the GIL to a waiting thread after this long (s): the control tick
#: waits at most this for a job's Python code (the default, 5 ms, is a whole period at 200 Hz).
SWITCH_INTERVAL = 0.0005
#: How the worker process starts: a fresh interpreter (fork would copy the DDS threads' locks).
START_METHOD = 'spawn'
#: The worker process's niceness (added to the node's): on a machine whose cores are all
#: busy the scheduler runs the control loop's process before the heavy builds.
WORKER_NICENESS = 5
#: The lane of an Isolated that names none: the heavy builds (maps, fields, beliefs).
HEAVY_LANE = 'heavy'
#: The transfer rule: a result's buffers of at least this many bytes come back through
#: shared memory (smaller ones in the pipe's message: a scan's circles, a sphere world).
SHARED_MIN_BYTES = 1 << 20
#: The transfer rule's piece (bytes) copied out of shared memory at a time: about 0.1 ms, so
#: the control tick gets the interpreter between two pieces.
COPY_CHUNK_BYTES = 1 << 20
#: An isolated job whose worker died runs this many times more (a worker killed once by the
#: system); a job that kills every worker it runs on fails for good after that.
RETRIES = 1


class WorkerLost(RuntimeError):
    """The worker process died under a job (killed, out of memory): the job failed."""


class Isolated:
    """A job for a worker process: ``function(*args)`` there, ``then(result)`` here."""

    def __init__(self, function: Callable, *args, then: Optional[Callable] = None,
                 retries: int = RETRIES, lane: str = HEAVY_LANE) -> None:
        """Keep the job; ``function`` and ``args`` must be picklable (module-level)."""
        self.function, self.args, self.then, self.retries = function, args, then, retries
        self.lane = lane


@dataclass(frozen=True)
class Lane:
    """One worker process (the lane rule): its niceness, and what it imports at once."""

    niceness: int = WORKER_NICENESS
    #: The modules imported when the worker starts; None: no preload, the worker starts at
    #: the lane's first job (else at once, and again at once after a worker died).
    preload: Optional[Tuple[str, ...]] = None


def _prepare_worker(modules: Tuple[str, ...], niceness: int = WORKER_NICENESS) -> None:
    """Start a worker: niced, Ctrl-C the node's (which ends the worker), the job modules in."""
    os.nice(niceness)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for name in modules:
        importlib.import_module(name)


def _ready() -> None:
    """Nothing (a job that makes a preloading lane's pool start its worker now)."""


@dataclass(frozen=True)
class Shared:
    """A worker's result by the transfer rule: its pickle, its large buffers in a block."""

    data: bytes                 # the result, pickled (protocol 5), large buffers out of band
    block: Optional[str]        # the shared memory block holding them end to end, or None
    sizes: Tuple[int, ...] = ()  # their lengths (bytes), in the pickle's order


def _shared_call(function: Callable, *args) -> Shared:
    """Run ``function(*args)`` (in the worker) and return its result as a Shared."""
    result = function(*args)
    buffers = []

    def out_of_band(buffer: pickle.PickleBuffer) -> bool:
        if buffer.raw().nbytes < SHARED_MIN_BYTES:
            return True                 # in band: in the pickle itself
        buffers.append(buffer.raw())
        return False

    data = pickle.dumps(result, protocol=5, buffer_callback=out_of_band)
    if not buffers:
        return Shared(data, None)
    sizes = tuple(buffer.nbytes for buffer in buffers)
    block = shared_memory.SharedMemory(create=True, size=sum(sizes))
    try:
        offset = 0
        for buffer, size in zip(buffers, sizes):
            block.buf[offset:offset + size] = buffer
            offset += size
    finally:
        block.close()                   # this process's mapping; the block stays
    return Shared(data, block.name, sizes)


def _pieces(size: int) -> list:
    """Return the (start, stop) byte ranges of at most COPY_CHUNK_BYTES that tile ``size``."""
    return [(start, min(start + COPY_CHUNK_BYTES, size))
            for start in range(0, size, COPY_CHUNK_BYTES)]


def _received(result):
    """Return the result of a Shared (in this process; the transfer rule), or ``result``."""
    if not isinstance(result, Shared):
        return result
    if result.block is None:
        return pickle.loads(result.data)
    block = shared_memory.SharedMemory(name=result.block)
    try:
        buffers, offset = [], 0
        for size in result.sizes:
            own = bytearray(size)
            for start, stop in _pieces(size):  # the interpreter is free between pieces
                own[start:stop] = block.buf[offset + start:offset + stop]
            buffers.append(own)
            offset += size
    finally:
        block.close()
        block.unlink()
    return pickle.loads(result.data, buffers=buffers)


class Background:
    """One worker thread (and a worker process per lane) running the newest job of each kind."""

    def __init__(self, kinds: Sequence[str], name: str = 'apf_planner_background',
                 preload: Optional[Sequence[str]] = None,
                 lanes: Optional[Dict[str, Lane]] = None) -> None:
        """
        Start the thread; ``kinds``: the kinds of job, the first served first.

        ``lanes``: the worker processes by name (the lane rule; default: HEAVY_LANE alone);
        ``preload``: the modules of HEAVY_LANE's worker if ``lanes`` does not give it (its
        worker then starts now, so that the first isolated job does not wait for them).
        """
        self._kinds = tuple(kinds)
        self._wake = threading.Condition(threading.RLock())
        self._jobs: Dict[str, tuple] = {}  # kind -> (job, attempts so far)
        self._results: Dict[str, object] = {}
        self._running = None     # the kind of the thread job under way
        self._flight: Dict[str, str] = {}  # lane -> the kind of its isolated job under way
        self._lanes = {HEAVY_LANE: Lane(preload=None if preload is None else tuple(preload))}
        self._lanes.update(lanes or {})
        self._pools: Dict[str, ProcessPoolExecutor] = {}
        self._stopped = False
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, kind: str, job) -> None:
        """Run ``job()`` (or an Isolated) beside the loop; it replaces a waiting ``kind`` job."""
        if kind not in self._kinds:
            raise ValueError(f'unknown kind of job {kind!r} (known: {self._kinds})')
        self._check_lane(job)
        with self._wake:
            if not self._stopped:
                self._jobs[kind] = (job, 0)
                self._wake.notify()

    def busy(self, kind: str) -> bool:
        """Return whether a ``kind`` job waits or runs (its result not yet taken counts not)."""
        with self._wake:
            return (kind in self._jobs or kind == self._running
                    or kind in self._flight.values())

    def take(self, kind: str, default=None):
        """Return the newest finished ``kind`` result (once), or ``default``; never waits."""
        with self._wake:
            return self._results.pop(kind, default)

    def stop(self) -> None:
        """Drop the waiting jobs, end the worker process and the thread; never waits."""
        with self._wake:
            self._stopped = True
            self._jobs.clear()
            self._results.clear()
            pools = list(self._pools.values())
            self._pools.clear()
            self._wake.notify()
        for pool in pools:
            processes = list((getattr(pool, '_processes', None) or {}).values())
            manager = getattr(pool, '_executor_manager_thread', None)  # shutdown drops it
            pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:  # a job under way is not waited for
                process.terminate()
            # The exit rule: a worker terminated while it sent a result leaves the pool's
            # (daemon) thread reading the rest for ever (this process holds the pipe's
            # other end); the interpreter's exit must not join it.
            if manager is not None:
                futures_process._threads_wakeups.pop(manager, None)

    @property
    def alive(self) -> bool:
        """Return whether the worker thread runs."""
        return self._thread.is_alive()

    def _check_lane(self, job) -> None:
        """Refuse an Isolated of a lane this worker has not (ValueError)."""
        if isinstance(job, Isolated) and job.lane not in self._lanes:
            raise ValueError(f'unknown lane {job.lane!r} (known: {tuple(self._lanes)})')

    def _worker(self, lane: str) -> ProcessPoolExecutor:
        """
        Return the lane's pool, a new one if there is none (or it broke).

        Called only from this worker's daemon threads (its own, or a pool's when a worker
        died), so that every pool's thread, which its first job starts, is a daemon too
        (the exit rule of ``stop``).
        """
        with self._wake:
            pool = self._pools.get(lane)
            if pool is None and not self._stopped:
                spec = self._lanes[lane]
                pool = self._pools[lane] = ProcessPoolExecutor(
                    max_workers=1, mp_context=multiprocessing.get_context(START_METHOD),
                    initializer=_prepare_worker, initargs=(spec.preload or (), spec.niceness))
                if spec.preload is not None:
                    pool.submit(_ready)  # the pool starts its worker at its first job
            if pool is None:
                raise RuntimeError('the background worker is stopped')
            return pool

    def _next(self) -> Optional[str]:
        """Return the first kind whose job can start (an Isolated waits for its lane)."""
        for kind in self._kinds:
            job = self._jobs.get(kind, (None,))[0]
            if job is not None and (not isinstance(job, Isolated)
                                    or job.lane not in self._flight):
                return kind
        return None

    def _run(self) -> None:
        for lane, spec in self._lanes.items():  # from this daemon thread: see _worker
            if spec.preload is not None:
                with self._wake, contextlib.suppress(Exception):  # else: at the first job
                    if not self._stopped:
                        self._worker(lane)
        while True:
            with self._wake:
                while not self._stopped and self._next() is None:
                    self._wake.wait()
                if self._stopped:
                    return
                kind = self._next()
                job, attempts = self._jobs.pop(kind)
                if isinstance(job, Isolated):
                    self._flight[job.lane] = kind
                else:
                    self._running = kind
            if isinstance(job, Isolated):
                self._dispatch(kind, job, attempts)
                continue
            try:
                result = job()
                self._check_lane(result)
            except Exception as error:  # noqa: B902 - handed to the tick, which reports it
                result = error
            with self._wake:
                self._running = None
                if not self._stopped and isinstance(result, Isolated):
                    self._jobs.setdefault(kind, (result, 0))  # a newer job replaces its rest
                elif not self._stopped:
                    self._results[kind] = result

    def _dispatch(self, kind: str, job: Isolated, attempts: int) -> None:
        """Hand an isolated job to the worker process; its result comes to _landed."""
        pool = None
        try:
            pool = self._worker(job.lane)
            future = pool.submit(_shared_call, job.function, *job.args)
        except Exception as error:  # noqa: B902 - a pool shut down or broken meanwhile
            return self._finish(kind, job, attempts, pool, error)
        future.add_done_callback(functools.partial(self._landed, kind, job, attempts, pool))

    def _landed(self, kind: str, job: Isolated, attempts: int, pool, future) -> None:
        """Take an isolated job's result (in the pool's thread): the kind's result."""
        try:
            result = _received(future.result())
            if job.then is not None:
                result = job.then(result)
        except CancelledError:
            result = None
        except Exception as error:  # noqa: B902 - handed to the tick, which reports it
            result = error
        self._finish(kind, job, attempts, pool, result)

    def _finish(self, kind: str, job: Isolated, attempts: int, pool, result) -> None:
        """Store an isolated job's result; a lost worker's pool is dropped, the job retried."""
        broken = None
        with self._wake:
            self._flight.pop(job.lane, None)
            if isinstance(result, BrokenProcessPool):
                if pool is not None and self._pools.get(job.lane) is pool:
                    broken = self._pools.pop(job.lane)  # the lane's next job starts a new one
                    if self._lanes[job.lane].preload is not None and not self._stopped:
                        self._worker(job.lane)          # a preloading lane's: now
                result = WorkerLost(f'the worker process died under the job ({result})')
                if attempts < job.retries and not self._stopped:
                    self._jobs.setdefault(kind, (job, attempts + 1))
            if not self._stopped and result is not None:
                self._results[kind] = result
            self._wake.notify()
        if broken is not None:
            broken.shutdown(wait=False)
