# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Central finite differences for the gradient tests."""

import numpy as np


def central_gradient(function, q, h=1e-6):
    """Return the central finite-difference gradient of a scalar function of q in R^2."""
    q = np.asarray(q, dtype=float)
    grad = np.zeros(2)
    for axis in range(2):
        step = np.zeros(2)
        step[axis] = h
        grad[axis] = (function(q + step) - function(q - step)) / (2.0 * h)
    return grad
