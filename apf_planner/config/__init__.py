# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The configuration: the package's vocabulary and its one parameter table.

Enums, the table of parameters (name, type, default, range, description) that feeds the
node's descriptors, the CLI and the README, their checks, PlannerConfig, and params files read
as rcl reads them.  Imports ``world`` only.
"""
