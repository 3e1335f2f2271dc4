# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The paper's equations: attractive and repulsive potentials and their gradients.

Traditional (Khatib) and improved (conic-quadratic attraction, Ge-Cui repulsion) fields, the
Rimon-Koditschek navigation function as the vectorised reference, and the one-point kernels
the control loop uses (tested equal).  Imports ``config`` and ``world``.
"""
