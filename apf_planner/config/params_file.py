# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
ROS 2 params files and ``-p name:=value`` read as rcl reads them (no rclpy needed).

``load_params_file`` gives plan_path, the tests and the benchmarks the same flattened values
that rcl hands the node for the same file: the node's section (by name, namespaced, nested or
``/**``), dotted names for nested mappings, and scalars typed by rcl's rules (not YAML 1.1's).
``override`` applies ``name:=value`` assignments the same way.  Errors are ParameterError,
one line naming the file or the key.
"""

from __future__ import annotations

import math
import re
import sys
from typing import Any, Mapping, Sequence

import yaml

from .table import NODE_NAME, ParameterError


_UNTAGGED = '!untagged'
_STR_TAG = 'tag:yaml.org,2002:str'


class _ParamsLoader(yaml.SafeLoader):
    """A YAML composer as rcl's params file parser reads: no aliases, scalars left untyped."""

    def resolve(self, kind, value, implicit):
        """Leave a scalar without an explicit tag untyped (rcl types it, see _rcl_scalar)."""
        if kind is yaml.ScalarNode:
            return _UNTAGGED
        return super().resolve(kind, value, implicit)

    def compose_node(self, parent, index):
        """Compose a node; refuse an alias (``*name``)."""
        if self.check_event(yaml.AliasEvent):
            raise yaml.composer.ComposerError(
                None, None, 'aliases (*name) are not supported in ROS 2 params files',
                self.peek_event().start_mark)
        return super().compose_node(parent, index)


_BOOLS = {**dict.fromkeys('y Y yes Yes YES true True TRUE on On ON'.split(), True),
          **dict.fromkeys('n N no No NO false False FALSE off Off OFF'.split(), False)}
_INTEGER = re.compile(r'[+-]?(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)')
_DOUBLE = re.compile(r'[+-]?(([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?'
                     r'|inf|infinity|nan)', re.IGNORECASE)
_YAML_SPECIAL = {f'{sign}.{word}': float(f'{sign}{word}') for sign in ('', '+', '-')
                 for word in ('inf', 'Inf', 'INF')}
_YAML_SPECIAL.update({f'.{word}': math.nan for word in ('nan', 'NaN', 'NAN')})


def _rcl_scalar(text: str) -> Any:
    """
    Type an unquoted YAML scalar as rcl_yaml_param_parser does (tags other than !!str aside).

    In order: its bool words (y, yes, true, on, ... in three cases), an integer as C's
    strtol(base 0) reads it whole (0x10 = 16, 010 = 8; beyond 64 bits a double), a double as
    strtod reads it whole without a range error (1e5, .5, inf, not 1e999) or YAML's
    .inf/.nan, else the string itself (1_000, ~, null, 1e999).
    """
    if text in _BOOLS:
        return _BOOLS[text]
    if _INTEGER.fullmatch(text):
        octal = re.fullmatch(r'[+-]?0[0-7]+', text)
        number = int(text, 8) if octal else int(text, 0)
        if -2 ** 63 <= number < 2 ** 63:
            return number
        if not octal:
            return float(number)
    if text in _YAML_SPECIAL:
        return _YAML_SPECIAL[text]
    if _DOUBLE.fullmatch(text):
        number = float(text)
        if text.lstrip('+-')[:1].isalpha():
            return number  # inf, infinity, nan
        mantissa = re.split('[eE]', text)[0]
        underflow = abs(number) < sys.float_info.min and re.search('[1-9]', mantissa)
        if math.isfinite(number) and not underflow:
            return number
    return text  # strtod sets ERANGE (1e999, 1e-400): rcl keeps the string


def _value(node: yaml.Node, name: str) -> Any:
    """Return the parameter value of a YAML node: a scalar or a list of scalars."""
    def scalar(item: yaml.Node) -> Any:
        if not isinstance(item, yaml.ScalarNode):
            raise ParameterError(f'{name}: a list of lists or of mappings is not a parameter '
                                 f'value (line {item.start_mark.line + 1})')
        if item.style in ("'", '"') or item.tag == _STR_TAG:
            return item.value
        if item.value == '':
            raise ParameterError(f'{name}: no value (line {item.start_mark.line + 1})')
        return _rcl_scalar(item.value)

    if isinstance(node, yaml.SequenceNode):
        return [scalar(item) for item in node.value]
    if isinstance(node, yaml.MappingNode):
        raise ParameterError(f'{name}: a mapping is not a parameter value')
    return scalar(node)


def _flatten(node: yaml.MappingNode, prefix: str = '') -> dict:
    """Flatten nested mappings into dotted parameter names (keys stay strings)."""
    flat: dict = {}
    for key_node, value_node in node.value:
        name = f'{prefix}{key_node.value}'
        if isinstance(value_node, yaml.MappingNode):
            flat.update(_flatten(value_node, name + '.'))
        else:
            flat[name] = _value(value_node, name)
    return flat


def _node_sections(node: yaml.MappingNode, path: str, namespace: str = ''):
    """Yield (node name, ros__parameters node) of every node in a params file document."""
    for key_node, section in node.value:
        key = f'{namespace}/{str(key_node.value).strip("/")}' if namespace else \
            str(key_node.value)
        if not isinstance(section, yaml.MappingNode):
            raise ParameterError(f'{path}: {key}: expected a ros__parameters mapping')
        parameters = [value for name, value in section.value if name.value == 'ros__parameters']
        if parameters:
            yield key, parameters[-1]
        else:
            yield from _node_sections(section, path, key)


def _yaml_error_text(error: yaml.YAMLError) -> str:
    """Return a YAML error on one line: where and what."""
    if isinstance(error, yaml.reader.ReaderError):
        code = error.character if isinstance(error.character, int) else ord(error.character)
        if error.encoding != 'unicode':
            return (f'not UTF-8 text: byte {code:#04x} at position {error.position} '
                    f'({error.reason})')
        return (f'unacceptable character #x{code:04x} at position {error.position}: '
                f'{error.reason}')
    if isinstance(error, yaml.MarkedYAMLError) and error.problem_mark is not None:
        mark = error.problem_mark
        return (f'line {mark.line + 1}, column {mark.column + 1}: {error.problem}'
                + (f' ({error.context})' if error.context else ''))
    return ' '.join(str(error).split())


def load_params_file(path: str, node_name: str = NODE_NAME) -> dict:
    """
    Read a ROS 2 params file and return the flattened parameters of ``node_name``.

    Accepts the node's name (with or without a leading '/' or a namespace, also as nested
    namespace mappings) and the '/**' wildcard, as rcl does; nested mappings become dotted
    names (workspace.radius).  Scalars are typed as rcl types them (see _rcl_scalar), not as
    YAML 1.1 does: 1e5 is a double, y a bool, 1_000 a string.  Raises ParameterError, one
    line starting with ``path``, for a file that cannot be read, is not UTF-8 YAML, or is not
    a params file.
    """
    try:
        with open(path, 'rb') as stream:
            document = yaml.compose(stream, Loader=_ParamsLoader)
    except OSError as error:
        raise ParameterError(f'{path}: cannot read the params file: '
                             f'{error.strerror or error}') from None
    except yaml.YAMLError as error:
        raise ParameterError(f'{path}: {_yaml_error_text(error)}') from None
    if document is None:
        document = yaml.MappingNode('tag:yaml.org,2002:map', [])
    if not isinstance(document, yaml.MappingNode):
        raise ParameterError(f'{path}: not a ROS 2 params file (top level is not a mapping)')
    values: dict = {}
    found = False
    for key, parameters in _node_sections(document, path):
        if isinstance(parameters, yaml.ScalarNode) and parameters.value == '':
            continue  # "ros__parameters:" without any
        if not isinstance(parameters, yaml.MappingNode):
            raise ParameterError(f'{path}: {key}: ros__parameters is not a mapping')
        try:
            flat = _flatten(parameters)
        except ParameterError as error:
            raise ParameterError(f'{path}: {error}') from None
        short = key.rstrip('/').split('/')[-1]
        if key in ('/**', '**') or short == node_name:
            values.update(flat)
            found = True
    if not found or not values:
        raise ParameterError(f'{path}: no parameters for node {node_name!r} (expected '
                             f'"{node_name}:" or "/**:" with ros__parameters)')
    return values


def override(values: Mapping[str, Any], assignments: Sequence[str]) -> dict:
    """Apply ``name:=value`` assignments, typed as ``ros2 run ... -p name:=value`` (rcl)."""
    result = dict(values)
    for assignment in assignments:
        name, sep, text = assignment.partition(':=')
        if not sep:
            raise ParameterError(f'{assignment}: expected name:=value')
        try:
            node = yaml.compose(text, Loader=_ParamsLoader)
        except yaml.YAMLError as error:
            raise ParameterError(f'{name}: {_yaml_error_text(error)}') from None
        if node is None:
            raise ParameterError(f'{name}: no value')
        result[name] = _value(node, name)
    return result
