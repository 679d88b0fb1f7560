"""quadsim: a quadrotor simulator and the paper's sliding-mode controller.

The simulation runs in Rust (the same code as the ``quad`` CLI); this package
converts scenarios and results::

    import quadsim
    result = quadsim.run("scenarios/fig5-outer-loop.toml", **{"vehicle.mass": 0.8})
    result.state          # (N, 12) numpy array: x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r
    result.metrics        # the metrics of summary.json
    quadsim.plot.position(result)

Monte Carlo sweeps (``quad sweep``): ``quadsim.sweep("scenarios/sweeps/robustness.toml")``
returns a ``SweepResult`` (runs.csv's columns as numpy arrays, sweep.json as
``summary``), on every core or on any ``concurrent.futures.Executor``;
``quadsim.boundary`` searches a failure boundary.

Step-wise use: ``quadsim.Plant`` and the controllers ``quadsim.Smc``,
``quadsim.Pid`` and ``quadsim.Se3``, each a ``quadsim.Controller`` of its kind
(``quadsim.Controller(kind)`` for any); ``quadsim.CHANNELS`` are the columns of
a run of the default controller (the SMC), ``quadsim.channel_info(kind)``
describes those of any kind; a Gymnasium-style
environment: ``quadsim.gym.HoverEnv``; plots: ``quadsim.plot`` (matplotlib).

Reinforcement learning (docs/rl.md): with gymnasium installed, ``import
quadsim`` registers ``quadsim/Hover-v0``, ``quadsim/Track-v0`` and
``quadsim/Recover-v0``; ``gymnasium.make_vec(id, num_envs=N)`` gives the Rust
vector env ``quadsim.gym.QuadVectorEnv``.
"""

from ._quadsim import (
    CHANNELS,
    ArgumentError,
    BusyError,
    Controller,
    ControllerError,
    OutputError,
    Pid,
    Plant,
    QuadsimError,
    Result,
    Scenario,
    ScenarioError,
    Se3,
    Setpoint,
    SimulationError,
    Smc,
    Sweep,
    SweepResult,
    __version__,
    boundary,
    channel_info,
    run,
)
from ._sweep import sweep

try:  # gymnasium is optional: the environments register when it is installed
    import gymnasium as _gymnasium  # noqa: F401
except ImportError:
    pass
else:
    from ._registry import register as _register_envs

    _register_envs()

__all__ = [
    "ArgumentError",
    "BusyError",
    "CHANNELS",
    "Controller",
    "ControllerError",
    "OutputError",
    "Pid",
    "Plant",
    "QuadsimError",
    "Result",
    "Scenario",
    "ScenarioError",
    "Se3",
    "Setpoint",
    "SimulationError",
    "Smc",
    "Sweep",
    "SweepResult",
    "__version__",
    "boundary",
    "channel_info",
    "run",
    "sweep",
]


def __getattr__(name: str) -> object:
    # The plotting and environment helpers import matplotlib lazily.
    if name in ("plot", "gym", "rotorpy"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'quadsim' has no attribute {name!r}")
