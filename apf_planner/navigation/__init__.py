# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Navigation: the node's core without ROS.

The newest goal, pose, scan and obstacles; the world they make; the stop rules; one tick of
the rollout.  The clock is an argument, so every rule is tested without ROS.  Imports every
layer below it (``robot``, ``planner``, ``perception``, ``fields``, ``config``, ``world``).
"""
