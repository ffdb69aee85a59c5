"""
ROS 2 parameter schemas shared by the nodes and the ROS-free runners.

A node's parameters are declared once, as a tuple of :class:`ParamSpec`. The rclpy node
declares them from the schema (with descriptors and ranges), and the ROS-free code loads the
same ROS 2 parameter YAML files (``<node>: ros__parameters: ...``) and validates them against
the same schema, with the rules rclpy applies: a ``double`` parameter does not accept an
integer (write ``1.0``, not ``1``), and arrays must be homogeneous. Problems found in a file
raise :class:`ParameterError` with the file, the parameter and the fix, so a typo in
``config/`` is caught on a laptop instead of on the vehicle.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
import math
from pathlib import Path
import re
from typing import Any, Union

from larc_common.errors import UserError
import yaml

ParamValue = Union[bool, int, float, str, tuple[float, ...], tuple[int, ...], tuple[str, ...]]


class ParameterError(UserError, ValueError):
    """A parameter file or value is invalid; the message says which and how to fix it."""


KINDS = ('bool', 'integer', 'double', 'string', 'bool_array', 'integer_array', 'double_array',
         'string_array')
"""The ROS 2 parameter types a schema uses."""


class MissingParametersError(ParameterError):
    """
    Parameters without a default were not set.

    ``missing`` maps where they were looked for (a file and node, a node) to their names;
    errors of several files merge with :meth:`merged`, so one message names every one.
    """

    def __init__(self, missing: Mapping[str, Iterable[str]]) -> None:
        self.missing = {source: sorted(names) for source, names in missing.items()}
        parts = []
        for source, names in self.missing.items():
            what = 'parameter' if len(names) == 1 else f'{len(names)} parameters'
            listed = ', '.join(names)  # not inside the braces: Python 3.12's flake8-quotes
            parts.append(f'{source} lacks {what} without a default: {listed}')
        super().__init__('; '.join(parts) + "; these set the vehicle's route, time step, "
                         'actuator limits or coefficients, so nothing fills them in: set them '
                         "under the node's ros__parameters (config/ holds the seed vehicle's "
                         'values)')

    @classmethod
    def merged(cls, errors: Iterable[MissingParametersError]) -> MissingParametersError:
        """Return one error naming what every one of ``errors`` names."""
        missing: dict[str, list[str]] = {}
        for error in errors:
            for source, names in error.missing.items():
                missing.setdefault(source, []).extend(names)
        return cls({source: sorted(set(names)) for source, names in missing.items()})


@dataclass(frozen=True)
class ParamSpec:
    """
    One declared parameter.

    Parameters
    ----------
    name
        Dotted parameter name, e.g. ``'vehicle.m11'``.
    default
        Default value; its Python type fixes the ROS parameter type (``float`` is ``double``,
        a tuple of floats is ``double_array``, and so on). None: the parameter has no default
        and must be set (see :func:`required`).
    description
        One line, with the unit in brackets, e.g. ``'surge inertia m11 incl. added mass [kg]'``.
    minimum, maximum
        Inclusive bounds for numeric scalars and for every element of numeric arrays.
    value_type
        ROS type name (one of :data:`KINDS`) of a parameter without a default.
    needed_when
        For a parameter without a default: ``(other, value)`` makes it needed only while the
        parameter ``other`` has ``value`` (the spiral's geometry only for the spiral route).

    """

    name: str
    default: ParamValue | None
    description: str
    minimum: float | None = None
    maximum: float | None = None
    value_type: str | None = None
    needed_when: tuple[str, ParamValue] | None = None

    def __post_init__(self) -> None:
        if self.default is None:
            if self.value_type not in KINDS:
                raise TypeError(f'{self.name}: a parameter without a default needs a '
                                f'value_type, one of {KINDS}')
            return
        if self.value_type is not None or self.needed_when is not None:
            raise TypeError(f'{self.name}: value_type and needed_when are for parameters '
                            'without a default')
        if isinstance(self.default, list):
            raise TypeError(f'{self.name}: give array defaults as tuples')
        if isinstance(self.default, tuple) and not self.default:
            raise TypeError(f'{self.name}: an empty array default has no ROS type')
        self.check(self.default, source='the schema default')

    @property
    def kind(self) -> str:
        """ROS parameter type name: bool, integer, double, string or ``<type>_array``."""
        if self.default is None:
            return str(self.value_type)
        return _kind_of(self.default)

    @property
    def required(self) -> bool:
        """Whether the parameter has no default (it must be set where it is needed)."""
        return self.default is None

    def needed(self, values: Mapping[str, Any]) -> bool:
        """Return whether a parameter without a default must be set, given the others."""
        if self.needed_when is None:
            return True
        other, value = self.needed_when
        return values.get(other) == value

    def check(self, value: Any, *, source: str) -> ParamValue:
        """Return ``value`` converted to the spec's Python type, or raise ParameterError."""
        if isinstance(value, list):
            value = tuple(value)
        kind = _kind_of(value) if _is_supported(value) else 'unsupported'
        if kind != self.kind:
            hint = ''
            if self.kind in ('double', 'double_array') and kind in ('integer', 'integer_array'):
                hint = ' (ROS 2 rejects an integer for a double: write 1.0, not 1)'
            raise ParameterError(
                f'{self.name} in {source}: expected {self.kind}, got {kind} {value!r}{hint}')
        numbers: Iterable[Any] = ()
        if kind in ('integer', 'double'):
            numbers = (value,)
        elif kind in ('integer_array', 'double_array'):
            numbers = value
        for number in numbers:
            if isinstance(number, float) and not math.isfinite(number):
                raise ParameterError(f'{self.name} in {source}: {number!r} is not finite')
            if self.minimum is not None and number < self.minimum:
                raise ParameterError(
                    f'{self.name} in {source}: {number!r} is below the minimum {self.minimum!r}'
                    f' ({self.description})')
            if self.maximum is not None and number > self.maximum:
                raise ParameterError(
                    f'{self.name} in {source}: {number!r} is above the maximum {self.maximum!r}'
                    f' ({self.description})')
        return value  # type: ignore[no-any-return]


def required(name: str, value_type: str, description: str, minimum: float | None = None,
             maximum: float | None = None, *,
             when: tuple[str, ParamValue] | None = None) -> ParamSpec:
    """
    Declare a parameter without a default: one the vehicle's safety depends on.

    Route geometry, time step, actuator limits and vehicle coefficients are of this kind: a
    file that leaves one out must not fly the seed's value on another vehicle or cage.
    """
    return ParamSpec(name, None, description, minimum, maximum, value_type=value_type,
                     needed_when=when)


def _is_supported(value: Any) -> bool:
    if isinstance(value, (bool, int, float, str)):
        return True
    if isinstance(value, tuple) and value:
        first = type(value[0])
        return first in (bool, int, float, str) and all(type(v) is first for v in value)
    return False


def _kind_of(value: Any) -> str:
    names = {bool: 'bool', int: 'integer', float: 'double', str: 'string'}
    if isinstance(value, tuple):
        return names[type(value[0])] + '_array'
    return names[type(value)]


class _RosYamlLoader(yaml.SafeLoader):
    """
    PyYAML's safe loader with the floats ROS 2 reads as doubles.

    PyYAML follows YAML 1.1, where ``1e-4``, ``5E3``, ``-.5`` and ``inf`` are strings; rcl's
    parameter parser (``rcl_yaml_param_parser``) reads them with ``strtod`` as doubles, so a
    file that runs on the ROS graph must load the same here. Left as PyYAML has them: numbers
    with ``_`` separators and sexagesimal ``1:30`` (numbers here, strings in rcl), and the
    booleans ``y`` / ``n`` (strings here, booleans in rcl); no shipped file uses them.
    """


_RosYamlLoader.add_implicit_resolver(  # type: ignore[no-untyped-call]
    'tag:yaml.org,2002:float',
    re.compile(r"""^(?:[-+]?[0-9]+\.[0-9]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?[0-9]+[eE][-+]?[0-9]+
                  |[-+]?\.[0-9]+(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.?(?:inf|Inf|INF|nan|NaN|NAN))$""", re.X),
    list('-+0123456789.iInN'))


def read_ros_parameter_file(path: str | Path, node_name: str) -> dict[str, Any]:
    """
    Read the parameters of one node from a ROS 2 parameter YAML file.

    Both ``<node_name>:`` and the wildcard ``/**:`` sections are read (the node's own section
    wins), and nested mappings are flattened to dotted names as rclpy does.

    Raises
    ------
    ParameterError
        If the file is missing, is not YAML, or has no section for the node.

    """
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise ParameterError(f'cannot read parameter file {path}: {exc.strerror}; give a ROS 2 '
                             'parameter YAML file') from exc
    try:
        document = yaml.load(text, Loader=_RosYamlLoader)  # a SafeLoader: no object tags
    except yaml.YAMLError as exc:
        raise ParameterError(f'{path} is not valid YAML: {exc}') from exc
    if not isinstance(document, Mapping):
        raise ParameterError(f'{path}: expected a mapping of node names at the top level')
    merged: dict[str, Any] = {}
    found = False
    for key in ('/**', node_name, '/' + node_name):
        section = document.get(key)
        if section is None:
            continue
        if not isinstance(section, Mapping) or not isinstance(
                section.get('ros__parameters'), Mapping):
            raise ParameterError(f'{path}: section {key!r} needs a ros__parameters mapping')
        found = True
        merged.update(_flatten(section['ros__parameters'], prefix=''))
    if not found:
        raise ParameterError(
            f'{path} has no section for node {node_name!r} (expected "{node_name}:" or "/**:"'
            ' with ros__parameters under it)')
    return merged


def _flatten(tree: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            flat.update(_flatten(value, prefix=name + '.'))
        else:
            flat[name] = value
    return flat


def resolve_parameters(schema: Iterable[ParamSpec], overrides: Mapping[str, Any], *,
                       source: str) -> dict[str, ParamValue]:
    """
    Validate ``overrides`` against ``schema`` and fill in defaults.

    A parameter without a default that is not needed (see :attr:`ParamSpec.needed_when`) and
    not set is absent from the result.

    Raises
    ------
    ParameterError
        On an unknown name (likely a typo), a wrong type or a value out of range; a
        :class:`MissingParametersError` naming every parameter without a default that
        ``overrides`` lacks.

    """
    specs = {spec.name: spec for spec in schema}
    unknown = sorted(set(overrides) - set(specs))
    if unknown:
        raise ParameterError(
            'unknown parameter(s) ' + ', '.join(unknown) + f' in {source}; known parameters: '
            + ', '.join(sorted(specs)))
    values: dict[str, ParamValue] = {}
    for name, spec in specs.items():
        if name in overrides:
            values[name] = spec.check(overrides[name], source=source)
        elif spec.default is not None:
            values[name] = spec.default
    missing = [name for name, spec in specs.items()
               if name not in values and spec.needed(values)]
    if missing:
        raise MissingParametersError({source: missing})
    return values


def load_parameters(schema: Iterable[ParamSpec], path: str | Path,
                    node_name: str) -> dict[str, ParamValue]:
    """Load and validate a node's parameters from a ROS 2 parameter file."""
    return resolve_parameters(schema, read_ros_parameter_file(path, node_name),
                              source=str(path))
