# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The ROS 2 shell: the only layer that imports rclpy or a message package.

The node (timers, parameters, publishers, subscriptions), message conversions, the CDR reader
and writer, and the visualization.  It converts and schedules; the decisions are the core's.
"""
