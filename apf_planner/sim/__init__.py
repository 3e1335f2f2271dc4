# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Simulation for tests and benchmarks: random worlds, a simulated lidar, shortest paths.

Imports the core layers; the node never imports it.
"""
