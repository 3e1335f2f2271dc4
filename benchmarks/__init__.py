# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Benchmarks and figures of apf_planner (outside the package: never imported by it)."""
