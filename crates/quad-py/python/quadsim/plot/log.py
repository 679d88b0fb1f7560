"""A run's channels read back from its files: :class:`Log`, :func:`load`."""

from __future__ import annotations

import csv as _csv
import json
import os
from typing import Any, Dict, List, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]


class Log:
    """A run's channels read back from a CSV or MCAP file."""

    def __init__(self, columns: Dict[str, np.ndarray], name: str = "run") -> None:
        self.columns = list(columns)
        self._data = columns
        self.name = name

    @property
    def t(self) -> np.ndarray:
        return self._data["t"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self._data[name]

    def __contains__(self, name: str) -> bool:
        return name in self._data

    def __len__(self) -> int:
        return len(self.t)


def _state_decoder(schema: Any) -> Any:
    """The decoder of the protobuf ``quadsim.State`` of ``schema`` (its
    FileDescriptorSet): message bytes to ``{channel: value}`` in field order."""
    try:
        from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "reading a protobuf run.mcap needs the protobuf package (pip install protobuf), "
            "or write it with output.mcap_encoding = \"json\""
        ) from e
    pool = descriptor_pool.DescriptorPool()
    for file in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
        pool.Add(file)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
    names = [field.name for field in cls.DESCRIPTOR.fields]

    def decode(data: bytes) -> Dict[str, Any]:
        m = cls.FromString(data)
        return {name: getattr(m, name) for name in names}

    return decode


def load(path: PathLike) -> Log:
    """Reads a ``run.csv`` (header = channel names) or a ``run.mcap`` (its
    ``/quadsim/state`` messages, protobuf or JSON (``output.mcap_encoding``);
    needs the ``mcap`` package, and ``protobuf`` for a protobuf file)."""
    path = os.fspath(path)
    name = os.path.basename(os.path.dirname(os.path.abspath(path))) or "run"
    if path.endswith(".mcap"):
        try:
            from mcap.reader import make_reader
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("reading .mcap files needs the mcap package (pip install mcap)") from e
        rows: List[Dict[str, Any]] = []
        decode = None
        with open(path, "rb") as f:
            for schema, channel, message in make_reader(f).iter_messages(topics=["/quadsim/state"]):
                if channel.message_encoding == "json":
                    rows.append(json.loads(message.data))
                    continue
                if decode is None:
                    decode = _state_decoder(schema)
                rows.append(decode(message.data))
        if not rows:
            raise ValueError(f"{path}: no /quadsim/state messages")
        keys = list(rows[0])
        cols = {k: np.array([np.nan if r[k] is None else r[k] for r in rows], dtype=float) for k in keys}
        return Log(cols, name)
    with open(path, newline="") as f:
        header = next(_csv.reader(f))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return Log({k: data[:, i] for i, k in enumerate(header)}, name)
