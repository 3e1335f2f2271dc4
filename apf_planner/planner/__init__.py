# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner: the hybrid state machine of the paper, its progress monitor and its grid rules.

Improved APF descent normally, the navigation function to escape a local minimum, one planner
step at a time.  Imports ``fields``, ``config`` and ``world``.
"""
