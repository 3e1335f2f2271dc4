# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The robot: poses and kinematics, the drives, and the one rollout loop.

The rollout joins the planner, the drive (holonomic or differential) and the safety check on
the real shapes; plan_path and the node both run it.  Imports ``planner``, ``fields``,
``config`` and ``world``.
"""
