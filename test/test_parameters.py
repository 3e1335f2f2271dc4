# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The parameter table and the ROS 2 params files, read as rclpy would."""

import pytest

from apf_planner.parameters import (default_values, load_params_file, override,
                                    ParameterError, PlannerConfig, SPECS)
from scenarios import CONFIG_DIR, DEFAULTS


def write(tmp_path, body):
    path = tmp_path / 'params.yaml'
    path.write_text(body)
    return str(path)


def test_defaults_are_the_papers_values():
    config = PlannerConfig.from_parameters({})
    assert (config.attractive_gain, config.goal_switch_distance, config.repulsive_gain,
            config.influence_distance, config.navigation_k) == (0.5, 15.0, 1.0, 2.0, 3.0)
    assert config.step_length == pytest.approx(0.05)
    assert config.start == [2.0, 8.0] and config.goal == []


def test_planner_yaml_holds_every_default():
    values = load_params_file(str(DEFAULTS))
    defaults = default_values(include_node=True)
    assert {name: values[name] for name in defaults} == defaults


@pytest.mark.parametrize('path', sorted(CONFIG_DIR.glob('*.yaml')))
def test_every_shipped_params_file_is_valid(path):
    PlannerConfig.from_parameters(load_params_file(str(path))).world()


def test_nested_mappings_become_dotted_names(tmp_path):
    values = load_params_file(write(tmp_path, 'apf_planner:\n  ros__parameters:\n'
                                              '    workspace:\n      radius: 12.0\n'))
    assert values == {'workspace.radius': 12.0}


def test_the_wildcard_node_name_is_accepted(tmp_path):
    values = load_params_file(write(tmp_path, '/**:\n  ros__parameters:\n    max_speed: 0.5\n'))
    assert values == {'max_speed': 0.5}


def test_a_namespaced_node_name_is_accepted(tmp_path):
    body = '/robot1/apf_planner:\n  ros__parameters:\n    max_speed: 0.5\n'
    assert load_params_file(write(tmp_path, body)) == {'max_speed': 0.5}


def test_an_integer_for_a_double_is_refused_naming_the_key():
    with pytest.raises(ParameterError, match=r'^attractive_gain: expected a double.*write 1.0'):
        PlannerConfig.from_parameters({'attractive_gain': 1})


def test_integers_in_a_double_array_are_refused():
    with pytest.raises(ParameterError, match='^start: expected a list of doubles'):
        PlannerConfig.from_parameters({'start': [2, 8]})


def test_an_unknown_method_is_refused():
    with pytest.raises(ParameterError, match="^method: unknown value 'apf'"):
        PlannerConfig.from_parameters({'method': 'apf'})


def test_an_out_of_range_value_is_refused():
    with pytest.raises(ParameterError, match=r'^influence_distance: -1.0 is out of range'):
        PlannerConfig.from_parameters({'influence_distance': -1.0})


def test_an_open_lower_bound_refuses_zero():
    with pytest.raises(ParameterError, match='^control_rate'):
        PlannerConfig.from_parameters({'control_rate': 0.0})


def test_an_unknown_parameter_is_refused():
    with pytest.raises(ParameterError, match='^influence: unknown parameter'):
        PlannerConfig.from_parameters({'influence': 2.0})


def test_obstacle_lists_of_different_lengths_are_refused():
    with pytest.raises(ParameterError, match='^obstacles.x: .*same length'):
        PlannerConfig.from_parameters({'obstacles.x': [1.0]})


def test_k_max_below_k_is_refused():
    with pytest.raises(ParameterError, match='^navigation.k_max'):
        PlannerConfig.from_parameters({'navigation_k': 10.0, 'navigation.k_max': 5.0})


def test_a_file_without_the_node_is_refused(tmp_path):
    with pytest.raises(ParameterError, match="no parameters for node 'apf_planner'"):
        load_params_file(write(tmp_path, 'other_node:\n  ros__parameters:\n    a: 1\n'))


def test_assignments_are_yaml_typed_like_ros2_run_p():
    values = override({}, ['goal:=[6.5, 2.0]', 'method:=improved', 'max_steps:=10'])
    assert values == {'goal': [6.5, 2.0], 'method': 'improved', 'max_steps': 10}


def test_every_parameter_has_a_description_and_floats_have_a_range():
    for spec in SPECS:
        assert spec.description
        if spec.kind in ('double', 'integer'):
            assert spec.low is not None and spec.high is not None, spec.name


def test_the_readme_documents_every_parameter():
    readme = (CONFIG_DIR.parent / 'README.md').read_text()
    missing = [spec.name for spec in SPECS if f'| `{spec.name}` |' not in readme]
    assert not missing
