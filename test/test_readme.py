# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The README's parameter table is the parameter table (one source for every default)."""

from pathlib import Path

from apf_planner.ros.node_parameters import markdown_table

README = Path(__file__).resolve().parent.parent / 'README.md'


def test_the_readme_parameter_table_is_generated_from_the_table():
    # Regenerate with: python -c "from apf_planner.ros.node_parameters import markdown_table;
    # print(markdown_table())" and paste it over the README's table.
    assert markdown_table() in README.read_text()
