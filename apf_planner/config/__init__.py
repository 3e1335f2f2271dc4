# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The configuration: the package's vocabulary and its one parameter table.

enums.py (methods, kinematics, sources, states); table.py (the one table of parameters: name,
type, default, range, description, which feeds the node's descriptors, the checks, plan_path
and the README); checks.py (the one validation path: types, ranges, the rules across
parameters); planner_config.py (PlannerConfig and FieldGains, built from checked values);
params_file.py (params files read as rcl reads them).  Imports ``world`` only.
"""
