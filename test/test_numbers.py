# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The readable-number rule (numbers.py): millimetres up to a bound, three digits beyond."""

import math

from hypothesis import given, strategies as st
import pytest

from apf_planner.config.numbers import number, NUMBER_BOUND, point


def test_a_coordinate_prints_to_the_millimetre_and_a_huge_one_with_three_digits():
    assert point((6.5, -2.0)) == '(6.500, -2.000)'
    assert number(1e300) == '1e+300' and number(-2.5e7) == '-2.5e+07'
    assert number(float('inf')) == 'inf' and number(float('nan')) == 'nan'


@given(st.floats(-1e307, 1e307))  # a text of the largest floats could read back as inf
def test_any_number_is_short_and_says_its_value(value):
    text = number(value)
    assert len(text) <= 11  # '-999999.999' or '-1.23e+300'
    if abs(value) < NUMBER_BOUND:
        assert float(text) == pytest.approx(value, abs=5e-4)
    else:
        assert math.isclose(float(text), value, rel_tol=5e-3)
