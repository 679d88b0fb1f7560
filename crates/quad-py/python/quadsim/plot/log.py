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


def load(path: PathLike) -> Log:
    """Reads a ``run.csv`` (header = channel names) or a ``run.mcap`` (its
    ``/quadsim/state`` JSON messages; needs the ``mcap`` package)."""
    path = os.fspath(path)
    name = os.path.basename(os.path.dirname(os.path.abspath(path))) or "run"
    if path.endswith(".mcap"):
        try:
            from mcap.reader import make_reader
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("reading .mcap files needs the mcap package (pip install mcap)") from e
        rows: List[Dict[str, Any]] = []
        with open(path, "rb") as f:
            for _schema, _channel, message in make_reader(f).iter_messages(topics=["/quadsim/state"]):
                rows.append(json.loads(message.data))
        if not rows:
            raise ValueError(f"{path}: no /quadsim/state messages")
        keys = list(rows[0])
        cols = {k: np.array([np.nan if r[k] is None else r[k] for r in rows], dtype=float) for k in keys}
        return Log(cols, name)
    with open(path, newline="") as f:
        header = next(_csv.reader(f))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return Log({k: data[:, i] for i, k in enumerate(header)}, name)
