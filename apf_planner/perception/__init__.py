# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Perception: what the sensors say about obstacles, as circles the world can take.

A LaserScan's ranges to conservative circles and segments (scan_obstacles.py, the
pipeline, composed of scan_points.py, pieces.py, fitting.py, conflicts.py and
round_pairs.py), and the scan groups remembered for the current goal (scan_memory.py).
Imports ``config`` and ``world``.
"""
