# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The parameter table and the ROS 2 params files, read as rclpy would."""

from array import array
import dataclasses
import math

import pytest

from apf_planner.config.checks import check_value
from apf_planner.config.planner_config import check_parameters, PlannerConfig
from apf_planner.config.table import (default_values, ParameterError, ROS_OWN_PARAMETERS,
                                      SPEC_BY_NAME, SPECS)
from apf_planner.config.params_file import load_params_file, override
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


# ----------------------------------------------------------------- check_parameters


def test_check_parameters_returns_the_config_and_every_node_only_value():
    config, node_values = check_parameters({'max_speed': 0.5, 'max_obstacles': 10})
    assert config.max_speed == 0.5
    assert set(node_values) == {spec.name for spec in SPECS if spec.node_only}
    assert node_values['max_obstacles'] == 10 and node_values['autostart'] is True


def test_check_parameters_checks_the_node_only_values():
    with pytest.raises(ParameterError, match=r'^max_obstacles: -5 is out of range'):
        check_parameters({'max_obstacles': -5})
    with pytest.raises(ParameterError, match=r'^visualization_rate: 0.0 is out of range'):
        check_parameters({'visualization_rate': 0.0})


def test_check_parameters_refuses_an_unknown_key_with_the_shared_message():
    with pytest.raises(ParameterError, match=r'^influence: unknown parameter$'):
        check_parameters({'influence': 2.0})


def test_rclpys_own_parameters_are_known_and_checked():
    assert set(ROS_OWN_PARAMETERS) == {'use_sim_time', 'start_type_description_service'}
    assert not set(ROS_OWN_PARAMETERS) & set(SPEC_BY_NAME)
    check_parameters({'use_sim_time': True, 'start_type_description_service': False})
    with pytest.raises(ParameterError, match=r'^use_sim_time: expected a bool'):
        check_parameters({'use_sim_time': 1})


@pytest.mark.parametrize('name, value', [
    ('qos_overrides./obstacles.subscription.durability', 'volatile'),
    ('qos_overrides./obstacles.subscription.durability', 'transient_local'),
    ('qos_overrides./obstacles.subscription.reliability', 'best_effort'),
    ('qos_overrides./obstacles.subscription.reliability', 'RELIABLE'),
    ('qos_overrides./obstacles.subscription.history', 'keep_all'),
    ('qos_overrides./obstacles.subscription.depth', 5),
    ('qos_overrides./robot1/cmd_vel.publisher.lifespan', 1000000),
    ('qos_overrides./obstacles.subscription_lidar.deadline', 0),
    ('qos_overrides./path.publisher.avoid_ros_namespace_conventions', False),
])
def test_qos_overrides_are_accepted(name, value):
    check_parameters({name: value})


@pytest.mark.parametrize('name, value, message', [
    ('qos_overrides./obstacles.subscription.durabilty', 'volatile', 'unknown QoS policy'),
    ('qos_overrides./obstacles.subscription.durability', 'sometimes', "unknown value"),
    ('qos_overrides./obstacles.subscription.durability', 'unknown', "unknown value"),
    ('qos_overrides./obstacles.subscription.durability', 1, 'expected a string'),
    ('qos_overrides./obstacles.subscription.depth', 5.0, 'expected an integer'),
    ('qos_overrides./obstacles.subscription.depth', True, 'expected an integer'),
    ('qos_overrides./obstacles.subscription.depth', -1, 'out of range'),
    ('qos_overrides./obstacles.subscription.avoid_ros_namespace_conventions', 1,
     'expected a bool'),
    ('qos_overrides./obstacles.subscription.lifespan', 10, 'publishers only'),
    ('qos_overrides./obstacles.subscriber.depth', 5, 'expected qos_overrides'),
    ('qos_overrides./obstacles.depth', 5, 'expected qos_overrides'),
    ('qos_overrides.obstacles.subscription.depth', 5, 'expected qos_overrides'),
])
def test_a_wrong_qos_override_is_refused_naming_the_key(name, value, message):
    with pytest.raises(ParameterError, match=rf'^{name}: .*{message}'):
        check_parameters({name: value})


def test_qos_overrides_nested_as_mappings_are_dotted_names(tmp_path):
    values = load_params_file(write(tmp_path, 'apf_planner:\n  ros__parameters:\n'
                                              '    qos_overrides:\n      /obstacles:\n'
                                              '        subscription:\n'
                                              '          durability: volatile\n'))
    assert values == {'qos_overrides./obstacles.subscription.durability': 'volatile'}
    check_parameters(values)


def test_the_qos_policies_are_rclpys():
    qos = pytest.importorskip('rclpy.qos')
    from apf_planner.config.table import QOS_POLICIES
    kinds = {kind.name.lower() for kind in qos.QoSPolicyKind} - {'invalid'}
    assert set(QOS_POLICIES) == kinds
    for policy, enum in (('history', qos.HistoryPolicy), ('reliability', qos.ReliabilityPolicy),
                         ('durability', qos.DurabilityPolicy),
                         ('liveliness', qos.LivelinessPolicy)):
        assert set(QOS_POLICIES[policy]) == {m.name.lower() for m in enum} - {'unknown'}


# ----------------------------------------------------------------- goal: [] (no goal)


@pytest.mark.parametrize('empty', [[], (), array('d'), array('q'), array('b')],
                         ids=['list', 'tuple', 'double-array', 'integer-array', 'byte-array'])
def test_an_empty_goal_of_any_element_type_clears_the_goal(empty):
    assert check_value(SPEC_BY_NAME['goal'], empty) == []


def test_a_typed_double_array_is_a_double_array():
    assert check_value(SPEC_BY_NAME['goal'], array('d', [6.5, 2.0])) == [6.5, 2.0]
    with pytest.raises(ParameterError, match='^goal: expected a list of doubles'):
        check_value(SPEC_BY_NAME['goal'], array('q', [6, 2]))


def test_other_double_arrays_keep_their_empty_value_rules():
    assert check_value(SPEC_BY_NAME['obstacles.x'], []) == []
    with pytest.raises(ParameterError, match='^obstacles.x: expected a list of doubles'):
        check_value(SPEC_BY_NAME['obstacles.x'], array('q'))
    config = PlannerConfig.from_parameters({'obstacles.x': [], 'obstacles.y': [],
                                            'obstacles.radius': []})
    assert config.world().num_obstacles == 0
    for name in ('start', 'workspace.center'):
        with pytest.raises(ParameterError, match=rf'^{name}: expected \[x, y\]'):
            PlannerConfig.from_parameters({name: []})


# ----------------------------------------------------------------- rcl's YAML rules


@pytest.mark.parametrize('text, value', [
    ('5', 5), ('-2.5', -2.5), ('1e5', 100000.0), ('1.0e5', 100000.0), ('1.5E-3', 0.0015),
    ('.5', 0.5), ('0x10', 16), ('010', 8), ('08', 8.0), ('y', True), ('N', False),
    ('on', True), ('Off', False), ('true', True), ('1_000', '1_000'), ('~', '~'),
    ('null', 'null'), ('"5"', '5'), ("'true'", 'true'), ('1e999', '1e999'), ('map', 'map'),
])
def test_scalars_are_typed_as_rcl_types_them(tmp_path, text, value):
    values = load_params_file(write(tmp_path, f'apf_planner:\n  ros__parameters:\n'
                                              f'    a: {text}\n    b: [{text}]\n'))
    assert values == {'a': value, 'b': [value]}
    assert type(values['a']) is type(value)


@pytest.mark.parametrize('text', ['.inf', '-.Inf', '.nan'])
def test_yaml_infinities_and_nan_are_doubles(tmp_path, text):
    values = load_params_file(write(tmp_path, f'/**:\n  ros__parameters:\n    a: {text}\n'))
    assert isinstance(values['a'], float) and not math.isfinite(values['a'])


def test_keys_stay_strings(tmp_path):
    values = load_params_file(write(tmp_path, 'apf_planner:\n  ros__parameters:\n'
                                              '    obstacles:\n      y: [1.0]\n      on: 2\n'))
    assert values == {'obstacles.y': [1.0], 'obstacles.on': 2}


def test_assignments_follow_rcls_rules_too():
    assert override({}, ['navigation.k_max:=1e5', 'autostart:=n']) == {
        'navigation.k_max': 100000.0, 'autostart': False}


def test_a_parameter_without_a_value_is_refused(tmp_path):
    with pytest.raises(ParameterError, match=r'max_speed: no value \(line 3\)'):
        load_params_file(write(tmp_path, 'apf_planner:\n  ros__parameters:\n    max_speed:\n'))


def test_yaml_aliases_are_refused_as_rcl_does(tmp_path):
    with pytest.raises(ParameterError, match='alias'):
        load_params_file(write(tmp_path, 'apf_planner:\n  ros__parameters:\n'
                                         '    start: &s [2.0, 8.0]\n'
                                         '    workspace.center: *s\n'))


def test_a_namespace_mapping_above_the_node_is_read(tmp_path):
    body = 'robot1:\n  apf_planner:\n    ros__parameters:\n      max_speed: 0.5\n'
    assert load_params_file(write(tmp_path, body)) == {'max_speed': 0.5}


# ----------------------------------------------------------------- unreadable files


@pytest.mark.parametrize('content, message', [
    (b'apf_planner:\n  ros__parameters:\n    frame_id: caf\xe9\n', 'not UTF-8'),
    (bytes(range(256)), 'not UTF-8|unacceptable character'),
    (b'apf_planner:\n  ros__parameters: 5\n', 'ros__parameters is not a mapping'),
    (b'apf_planner:\n  ros__parameters:\n    max_speed: [1.0\n', 'line 4'),
    (b'apf_planner:\n  ros__parameters:\n    start: [[1.0, 2.0]]\n', 'start: '),
    (b'- 1\n- 2\n', 'top level is not a mapping'),
], ids=['latin-1', 'binary', 'ros__parameters-5', 'yaml-syntax', 'nested-list', 'list'])
def test_an_unreadable_file_is_one_parameter_error(tmp_path, content, message):
    path = tmp_path / 'bad.yaml'
    path.write_bytes(content)
    with pytest.raises(ParameterError, match=message) as error:
        load_params_file(str(path))
    assert '\n' not in str(error.value) and str(error.value).startswith(str(path))


@pytest.mark.parametrize('which', ['missing', 'directory'])
def test_a_missing_file_or_a_directory_is_one_parameter_error(tmp_path, which):
    path = tmp_path / 'missing.yaml' if which == 'missing' else tmp_path
    with pytest.raises(ParameterError, match=f'^{path}: cannot read') as error:
        load_params_file(str(path))
    assert '\n' not in str(error.value)


# ----------------------------------------------------------------- the one validation path


def test_a_goal_that_is_not_a_point_is_refused():
    with pytest.raises(ParameterError, match=r'^goal: expected \[x, y\] or \[\] \(none\)'):
        PlannerConfig.from_parameters({'goal': [1.0]})


def test_a_scan_offset_that_is_not_a_pose_is_refused():
    with pytest.raises(ParameterError, match=r'^scan.offset: expected \[x, y, yaw\]'):
        check_parameters({'scan.offset': [0.0, 0.0]})


def test_types_and_ranges_are_checked_before_the_rules_across_parameters():
    with pytest.raises(ParameterError, match='^visualization_rate: '):
        check_parameters({'start': [1.0], 'visualization_rate': 0.0})


def test_planner_config_has_one_attribute_per_core_parameter():
    attributes = [field.name for field in dataclasses.fields(PlannerConfig)]
    assert sorted(attributes) == sorted(spec.attribute for spec in SPECS if not spec.node_only)
