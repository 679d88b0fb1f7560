"""A Python controller named as ``module:Class`` (``--controller``, a
scenario's ``controller.entry``) with keyword arguments: the factory that
builds it (docs/your-controller.md)."""

from __future__ import annotations

import functools
import importlib
import os
import sys
from typing import Any, Callable, Mapping, Optional

from ._quadsim import ArgumentError


def factory(entry: str, kwargs: Optional[Mapping[str, Any]] = None) -> Callable[[], Any]:
    """The class (or function) ``entry`` names, with ``kwargs``: a picklable
    factory (``functools.partial`` of a module-level class) that a process
    pool or a Dask worker can call. The current directory is importable, as
    with ``python -m``. A name that cannot be imported is an
    ``ArgumentError`` naming it."""
    module, _, name = entry.partition(":")
    if not module or not name:
        raise ArgumentError(f"controller {entry!r}: expected module:Class (e.g. pd:PD)")
    if "" not in sys.path and os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        obj: Any = importlib.import_module(module)
    except ImportError as e:
        raise ArgumentError(f"controller {entry!r}: cannot import {module!r}: {e}") from e
    for part in name.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise ArgumentError(f"controller {entry!r}: module {module!r} has no {name!r}") from None
    if not callable(obj):
        raise ArgumentError(f"controller {entry!r}: {name} is not a class or a function")
    return functools.partial(obj, **kwargs) if kwargs else obj


def build(entry: str, kwargs: Optional[Mapping[str, Any]] = None) -> Any:
    """The controller ``entry`` names, built with ``kwargs``; a class that
    refuses them is an ``ArgumentError`` naming the entry."""
    make = factory(entry, kwargs)
    try:
        return make()
    except TypeError as e:
        raise ArgumentError(f"controller {entry!r}: {e}") from e
