# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The world: the geometry the robot lives in, and nothing else.

The sphere world (the planner's belief: disjoint disks in a disk), its builder from any set of
circles (builder.py, with pockets.py and enclosing.py), the broad-phase disk geometry
(disks.py), plane geometry shared by the layers (geometry.py), occupancy grids, and the real
free space that every step is checked against.  Imports no other layer.
"""
