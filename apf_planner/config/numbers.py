# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Numbers for people: how every state reason and log line prints a coordinate or a distance.

The readable-number rule: a value below NUMBER_BOUND in magnitude is printed with three
decimals (millimetres, the resolution a reason needs: '6.500'); a larger one (an odometry at
x = 1e300, a goal far outside the workspace) with three significant digits ('1e+300'), so
that no reason ever carries a 300-digit number.  inf and nan print as themselves.
"""

from __future__ import annotations

import math

#: Below this magnitude (m) a number is printed to the millimetre ('%.3f'); from it on, with
#: three significant digits ('%.3g'): a value this large is off any map, its digits mean nothing.
NUMBER_BOUND = 1e6


def number(value: float) -> str:
    """Return ``value`` as the readable-number rule prints it."""
    value = float(value)
    if math.isfinite(value) and abs(value) >= NUMBER_BOUND:
        return f'{value:.3g}'
    return f'{value:.3f}'


def point(xy) -> str:
    """Return a point as '(x, y)', each coordinate by the readable-number rule."""
    return f'({number(xy[0])}, {number(xy[1])})'
