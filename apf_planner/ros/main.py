# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner_node executable: run the node until Ctrl-C, SIGTERM or the lifecycle shutdown.

The stop rule of the process: a signal only sets a flag (StopRequest) that the spin loop
polls, so no signal interrupts a callback half-way; then one zero cmd_vel is published,
given EXIT_DELIVERY to be acknowledged, and the node and the context go (the Jazzy pattern:
try / except (KeyboardInterrupt, ExternalShutdownException) / finally rclpy.try_shutdown()).
"""

from __future__ import annotations

import signal
import sys
from typing import Optional

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions

from .background import SWITCH_INTERVAL
from .node_parameters import StartupError
from .planner_node import PlannerNode
from ..config.table import NODE_NAME


class StopRequest:
    """
    Ctrl-C and SIGTERM: a flag that the spin loop polls.

    The handler never raises, so a signal cannot interrupt a callback half-way (a tick, a
    parameter change, a lifecycle transition) nor the stop itself: a second signal while the
    node is stopping only sets the flag again.
    """

    def __init__(self) -> None:
        """Install the handler for SIGINT and SIGTERM."""
        self.signal: Optional[int] = None
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, self._handle)

    def _handle(self, signum, frame) -> None:
        if self.signal is None:
            self.signal = signum

    @property
    def requested(self) -> bool:
        """Return True once a stop signal arrived."""
        return self.signal is not None


#: The executor wakes at least this often (s), so that a signal is seen within it even when no
#: timer runs (with SignalHandlerOptions.NO, Python handles a signal only when rclpy returns).
WAKE_PERIOD = 0.1
#: At exit, the longest wait (s) for the zero cmd_vel to be acknowledged.
EXIT_DELIVERY = 0.3


def spin(node: PlannerNode, stop: Optional[StopRequest] = None) -> None:
    """
    Spin until the lifecycle shutdown transition completes ``node.finished`` or a stop signal.

    A plain spin_once loop: rclpy 7.1.6's spin_until_future_complete adds a done-callback to
    the future on every iteration, an unbounded leak for a future that completes only at exit.
    """
    executor = rclpy.get_global_executor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not node.finished.done() and not (stop and stop.requested):
            executor.spin_once(timeout_sec=WAKE_PERIOD)
    finally:
        executor.remove_node(node)


def main(args=None) -> int:
    """Run the node until Ctrl-C, SIGTERM or the lifecycle shutdown transition."""
    # rclpy's own SIGINT handler would shut the context down before a zero cmd_vel can be
    # sent; with these handlers the node stops the robot first, then shuts down.
    stop = StopRequest()
    sys.setswitchinterval(SWITCH_INTERVAL)  # the tick gets the interpreter from the worker
    logger = rclpy.logging.get_logger(NODE_NAME)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as error:  # noqa: B902 - rcl's argument and params-file errors
        logger.fatal(f'refusing to start: {str(error).splitlines()[0]}')
        return 1
    node = None
    status = 0
    try:
        node = PlannerNode()
        if node.get_parameter('autostart').value and not stop.requested:
            node.trigger_configure()
            node.trigger_activate()
        spin(node, stop)
    except StartupError as error:
        logger.fatal(f'refusing to start: {error}')
        status = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        # Never blocks: one zero cmd_vel, then the node and the context go (no waiting for
        # acknowledgements, so a subscriber that stopped reading cannot hold the exit).
        if node is not None:
            node.stop_robot(deliver_within=EXIT_DELIVERY)
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    raise SystemExit(main())
