"""Helpers for the frozen config dataclasses of the cores.

Every core config is a frozen dataclass whose fields carry a one-line docstring
(in `field(metadata={"doc": ...})`) with the unit. Nodes declare one ROS
parameter per field from these, so each default lives in exactly one place.
"""
from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

from nerf_nav.errors import ConfigError

T = TypeVar("T")


def doc_field(default: Any, doc: str, **kwargs: Any) -> Any:
    """A dataclass field with a default and a documentation line (unit included)."""
    if isinstance(default, (list, dict, set)):
        return dataclasses.field(default_factory=lambda: type(default)(default), metadata={"doc": doc}, **kwargs)
    return dataclasses.field(default=default, metadata={"doc": doc}, **kwargs)


def require(condition: bool, cls_name: str, field_name: str, value: Any, why: str) -> None:
    """Raise ConfigError naming the field and its value unless `condition` holds."""
    if not condition:
        raise ConfigError(f"{cls_name}.{field_name}={value!r}: {why}")


def from_mapping(cls: type[T], values: dict[str, Any]) -> T:
    """Build config `cls` from a mapping, refusing unknown keys (typos)."""
    names = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(values) - names)
    if unknown:
        raise ConfigError(f"{cls.__name__}: unknown keys {unknown}; known: {sorted(names)}")
    return cls(**values)  # type: ignore[call-arg]
