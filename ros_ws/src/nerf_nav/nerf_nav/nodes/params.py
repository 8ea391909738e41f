"""Declare ROS parameters from a core's config dataclass.

YAML -> ROS parameters (declared from the dataclass fields, so each default lives
in one place: the dataclass) -> config object -> core. The field's doc line becomes
the parameter description, so `ros2 param describe` shows the unit.
"""
from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

T = TypeVar("T")


def _ros_value(value: Any) -> Any:
    # ROS parameters have no tuples; numpy scalars must be plain Python.
    if isinstance(value, tuple):
        return list(value)
    if hasattr(value, "item"):
        return value.item()
    return value


def declare_config(node: Node, cls: type[T], prefix: str = "", **overrides: Any) -> T:
    """Declare one parameter per field of dataclass `cls` and build it from their values.

    Args:
        node: the node owning the parameters.
        cls: a (frozen) config dataclass; field defaults are the parameter defaults.
        prefix: optional namespace, e.g. "astar." gives "astar.connectivity".
        overrides: defaults to use instead of the dataclass's (still overridable by YAML).
    Returns:
        The config built from the effective parameter values (its __post_init__
        validates them and raises ConfigError naming a bad field).
    """
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if f.name in overrides:
            default = overrides[f.name]
        elif f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            default = f.default_factory()  # type: ignore[misc]
        else:
            raise TypeError(f"{cls.__name__}.{f.name} has no default; cannot declare it as a parameter")
        if dataclasses.is_dataclass(default):
            # A nested config (e.g. SimulationConfig.stereo): its fields become "<prefix><name>.<field>".
            values[f.name] = declare_config(node, type(default), f"{prefix}{f.name}.",
                                            **{g.name: getattr(default, g.name) for g in dataclasses.fields(default)})
            continue
        descriptor = ParameterDescriptor(description=f.metadata.get("doc", ""), dynamic_typing=default is None)
        value = node.declare_parameter(prefix + f.name, _ros_value(default), descriptor).value
        if isinstance(default, tuple) and isinstance(value, (list, tuple)):
            value = tuple(value)
        if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        values[f.name] = value
    return cls(**values)  # type: ignore[call-arg]


def describe_config(config: Any) -> str:
    """One line of effective settings for the INFO log at configuration."""
    fields = dataclasses.fields(config)
    return ", ".join(f"{f.name}={getattr(config, f.name)!r}" for f in fields)
