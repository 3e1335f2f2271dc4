# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node's background worker: the costly input jobs run beside the control loop.

The background rule (navigation/navigator.py): converting a scan (navigation/
scan_placement.convert_scan) and building a planning world with a scan in it
(navigation/world_model.build_planning_world) cost tens of milliseconds for a dense, noisy
scan; on the control tick they would stretch the gap between commands, which a real base
keeps driving.  The tick hands each job here as a function of a snapshot and takes the
result on a later tick; it never waits.

One daemon thread, one slot per kind of job: a new job replaces the one of its kind not yet
started (the newest data wins), kinds run in the order given, and each kind's newest result
waits for ``take``.  A job that raises gives the exception as its result (the caller says
so; a scan that fails goes stale like a lidar that stops).  ``stop`` never waits: a job
under way finishes in its daemon thread and its result is dropped.

The thread shares the interpreter with the control loop: main.py sets the interpreter's
switch interval (SWITCH_INTERVAL) so that the timer's thread gets it within a millisecond.
"""

from __future__ import annotations

import threading
from typing import Callable, Dict, Sequence

#: The interpreter hands the GIL to a waiting thread after this long (s): the control tick
#: waits at most this for a job's Python code (the default, 5 ms, is a whole period at 200 Hz).
SWITCH_INTERVAL = 0.0005


class Background:
    """One worker thread running the newest job of each kind (the module's rules)."""

    def __init__(self, kinds: Sequence[str], name: str = 'apf_planner_background') -> None:
        """Start the thread; ``kinds``: the kinds of job, the first served first."""
        self._kinds = tuple(kinds)
        self._wake = threading.Condition()
        self._jobs: Dict[str, Callable] = {}
        self._results: Dict[str, object] = {}
        self._running = None
        self._stopped = False
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, kind: str, job: Callable[[], object]) -> None:
        """Run ``job()`` in the background (it replaces a ``kind`` job not yet started)."""
        if kind not in self._kinds:
            raise ValueError(f'unknown kind of job {kind!r} (known: {self._kinds})')
        with self._wake:
            if not self._stopped:
                self._jobs[kind] = job
                self._wake.notify()

    def busy(self, kind: str) -> bool:
        """Return whether a ``kind`` job waits or runs (its result not yet taken counts not)."""
        with self._wake:
            return kind in self._jobs or self._running == kind

    def take(self, kind: str, default=None):
        """Return the newest finished ``kind`` result (once), or ``default``; never waits."""
        with self._wake:
            return self._results.pop(kind, default)

    def stop(self) -> None:
        """Drop the waiting jobs and end the thread after its job; never waits."""
        with self._wake:
            self._stopped = True
            self._jobs.clear()
            self._results.clear()
            self._wake.notify()

    @property
    def alive(self) -> bool:
        """Return whether the worker thread runs."""
        return self._thread.is_alive()

    def _run(self) -> None:
        while True:
            with self._wake:
                while not self._jobs and not self._stopped:
                    self._wake.wait()
                if self._stopped:
                    return
                kind = next(k for k in self._kinds if k in self._jobs)
                job = self._jobs.pop(kind)
                self._running = kind
            try:
                result = job()
            except Exception as error:  # noqa: B902 - handed to the tick, which reports it
                result = error
            with self._wake:
                self._running = None
                if not self._stopped:
                    self._results[kind] = result
