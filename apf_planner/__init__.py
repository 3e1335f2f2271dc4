# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
apf_planner: a hybrid artificial potential field planner (APF + navigation function) for ROS 2.

One layer per subpackage.  A layer imports only the layers listed below it, and only ``ros``
imports rclpy or a message package (test/test_layers.py walks every import and fails
otherwise):

- ``ros``: the thin ROS 2 shell: the node, its parameters, messages <-> core, CDR, markers.
- ``offline``: plan_path (the CLI), its planning loop, pictures.
- ``sim``: simulated worlds, lidars and shortest paths, for tests and benchmarks.
- ``navigation``: the node's core without ROS: the newest inputs, the stop rules, one tick.
- ``robot``: poses and kinematics, the drives, the one rollout (planner + drive + safety).
- ``planner``: the hybrid state machine and its progress monitor.
- ``perception``: a lidar scan to obstacles; the scan memory of the current goal.
- ``fields``: the paper's equations: attraction, repulsion, the navigation function.
- ``config``: the vocabulary (enums), the one parameter table, PlannerConfig, params files.
- ``world``: geometry: the sphere world, its builder, disks, occupancy grids, the real free
  space of the safety check.
"""
