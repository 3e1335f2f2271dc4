# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A dense, noisy lidar must not stall the control loop: the node's tick rate with 10^4 beams.

The test plays the worst lidar of benchmarks/scan_bench.py: 10^4 beams a scan, every range
uniform in [0, 1.2 range_max) (about one object per beam before the bin rule), published at
10 Hz, best effort, stamped with the newest odom.  The node (``obstacle_sources: [scan]``)
must keep its control rate: the largest gap between the stamps of consecutive odom
messages (one per tick) over a few seconds of such scans stays below RATE_MARGIN periods.
This is a rate property, not a timing of code: a tick that waits for one scan's conversion
(tens of milliseconds on a loaded machine) shows up as a gap of several periods at 200 Hz.
"""

import math
import time

import numpy as np
import pytest
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan

from ros_harness import NodeProcess, Probe, StampRecorder, write_params

BEAMS, RANGE_MIN, RANGE_MAX = 10 ** 4, 0.1, 12.0
#: Scans per second (a common lidar rate) and distinct noisy scans cycled through.
SCAN_RATE, SCANS = 10.0, 8
#: How long the gaps are recorded (s): 30 noisy scans.
WINDOW = 3.0
#: The property: no gap between consecutive ticks reaches this many control periods.
RATE_MARGIN = 2.0


pytestmark = pytest.mark.usefixtures('ros_context')


class NoisyLidar:
    """Publish 10^4-beam scans of uniform random ranges at SCAN_RATE, from the newest odom."""

    def __init__(self, probe: Probe):
        """Publish best effort on scan, in base_scan; pre-draw SCANS scans."""
        self.probe, self.sent = probe, 0
        rng = np.random.default_rng(14)
        self.scans = [rng.uniform(0.0, 1.2 * RANGE_MAX, BEAMS).astype(np.float32)
                      for _ in range(SCANS)]
        self.publisher = probe.node.create_publisher(LaserScan, probe.prefix + 'scan',
                                                     qos_profile_sensor_data)
        probe.node.create_timer(1.0 / SCAN_RATE, self._tick)

    def _tick(self) -> None:
        if not self.probe.odom:
            return
        message = LaserScan(angle_min=-math.pi, angle_max=math.pi - 2.0 * math.pi / BEAMS,
                            angle_increment=2.0 * math.pi / BEAMS, range_min=RANGE_MIN,
                            range_max=RANGE_MAX)
        message.header.frame_id = 'base_scan'
        message.header.stamp = self.probe.odom[-1].header.stamp
        message.ranges = self.scans[self.sent % SCANS]
        self.publisher.publish(message)
        self.sent += 1


#: Why the property does not hold yet (measured on 2 cores at load 3-5): the node converts the
#: newest scan on the control tick (planner_node._take_pending -> Navigator.take_scan): a
#: 10^4-beam noisy scan costs about 50 ms there (scan_to_obstacles ~25 ms, the world build of
#: its ~1500 circles ~20 ms, the scan memory ~5 ms), 1-10 periods.  Scans must be converted
#: off the tick for it to hold; not strict, so that the fix shows as XPASS.
NOT_YET = pytest.mark.xfail(strict=False, reason='scans are converted on the control tick')


@NOT_YET
@pytest.mark.parametrize('rate', [20.0, 200.0])
def test_the_control_rate_holds_with_dense_noisy_scans_at_10_hz(tmp_path, rate):
    params = write_params(tmp_path, 'dense.yaml', obstacle_sources='[scan]',
                          robot_radius='0.2', workspace__radius='6.0', obstacles__x='[]',
                          obstacles__y='[]', obstacles__radius='[]', start='[0.0, 0.0]',
                          goal='[4.0, 3.0]', control_rate=str(rate), max_speed='0.5',
                          obstacle_timeout='0.5', visualization_rate='2.0')
    node = NodeProcess(['--params-file', params])
    # the probe does not decode the node's markers (a thousand circles at 2 Hz): its own
    # load must not delay the odom stamps it records
    probe = Probe(topics={'markers': 'dense_scans_test_markers_unread'})
    recorder = StampRecorder(probe)
    lidar = NoisyLidar(probe)
    try:
        probe.spin_until(lambda: lidar.sent >= 5, what='five dense scans sent')
        since = time.time()
        probe.spin_until(lambda: time.time() > since + WINDOW, timeout=WINDOW + 10.0,
                         what=f'{WINDOW} s of dense scans')
        stamps = [s for s in recorder.stamps if s >= since]
        gap = recorder.largest_gap(since=since)
        print(f'control_rate {rate:g} Hz, {lidar.sent} scans of {BEAMS} noisy beams: '
              f'{len(stamps)} ticks in {WINDOW:g} s, largest gap {gap * 1e3:.1f} ms '
              f'= {gap * rate:.2f} periods')
        assert probe.states and probe.states[-1] != 'obstacles_stale'   # the scans are used
        assert len(stamps) >= 0.5 * rate * WINDOW
        assert gap < RATE_MARGIN / rate
    finally:
        node.stop()
        probe.destroy()
