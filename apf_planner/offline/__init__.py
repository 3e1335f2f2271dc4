# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Offline planning: the CLI plan_path, its loop on the simulated plant, and pictures.

Imports the core layers (``robot`` and below); never ``ros``.
"""
