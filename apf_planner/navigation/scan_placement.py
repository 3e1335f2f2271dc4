# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A scan placed in the world: the sensor's pose at the scan's time, and the scan's obstacles.

Placing (the tick's job, cheap): the robot's pose at the scan's stamp (the stamp rule of
pose_history.py) composed with ``scan.offset`` [x, y, yaw], the mounting in the base frame:
s = q + R(yaw) o_xy, yaw_s = yaw + o_yaw.  That pose and the values the conversion reads go
into a ScanJob, a snapshot.

Converting (convert_scan, the costly part): a pure function of the job and the beams, so
that the node can run it beside the control loop (the background rule of navigator.py)
while the tick goes on with the last scan.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Sequence, Tuple

import numpy as np

from .scan_belief import ScanBeams
from ..perception.scan_obstacles import scan_to_obstacles, ScanObstacles
from ..robot.plant import Pose2D
from ..world.beams import beam_hits


@dataclass(frozen=True)
class ScanJob:
    """What converting one scan needs besides its beams (a snapshot: any thread may use it)."""

    sensor: Tuple[float, float, float]  # the sensor's x, y (m) and yaw (rad) at the scan
    robot_position: Tuple[float, float]  # where the robot is: kept free of scan circles
    workspace_center: Tuple[float, float]
    workspace_radius: float
    robot_radius: float
    cluster_tolerance: float
    time: float = 0.0  # s: the scan's time (its stamp, or its receipt: scan.time_source)


def sensor_pose(pose: Pose2D, offset: Sequence[float]) -> Tuple[float, float, float]:
    """Return the sensor's pose: s = q + R(yaw) o_xy, yaw_s = yaw + o_yaw (scan.offset)."""
    ox, oy, oyaw = (float(v) for v in offset)
    cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
    return (pose.x + cos_yaw * ox - sin_yaw * oy, pose.y + sin_yaw * ox + cos_yaw * oy,
            pose.yaw + oyaw)


def convert_scan(job: ScanJob, ranges, angle_min: float, angle_increment: float,
                 range_min: float, range_max: float) -> Tuple[ScanObstacles, tuple]:
    """
    Return the scan's obstacles (scan_obstacles.py) and its beams.

    The beams (sensor position, world beam angles, ranges with inf for no return) let the
    scan memory forget the groups the scan sees through (ScanMemory.forget_unseen).
    """
    values = np.asarray(ranges, dtype=float)
    angles = job.sensor[2] + angle_min + angle_increment * np.arange(values.size)
    hit = beam_hits(values, range_min, range_max)
    beams = (np.array(job.sensor[:2]), angles, np.where(hit, values, np.inf))
    obstacles = scan_to_obstacles(
        values, angle_min, angle_increment, range_min, range_max, job.sensor,
        job.workspace_center, job.workspace_radius, job.robot_radius,
        job.cluster_tolerance, robot_position=job.robot_position)
    return obstacles, beams


def scan_beams(job: ScanJob, ranges, angle_min: float, angle_increment: float,
               range_min: float, range_max: float) -> ScanBeams:
    """Return the scan's beams as the lidar belief takes them (scan_belief.py rule 2)."""
    values = np.asarray(ranges, dtype=float).copy()
    angles = angle_min + angle_increment * np.arange(values.size)
    return ScanBeams(tuple(map(float, job.sensor)), angles, values, float(range_min),
                     float(range_max))
