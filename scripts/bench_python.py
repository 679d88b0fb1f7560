#!/usr/bin/env python3
"""Speed of the Python bindings: quadsim.run against the Rust simulation it
wraps, and against RotorPy on the same task (10 s of flight at 1 kHz).

    pip install ./crates/quad-py rotorpy      # release build (pip's default)
    python scripts/bench_python.py [--repeat 20] [--rotorpy-seconds 10]

Not part of the test suite (RotorPy takes seconds to tens of seconds).

- quadsim: scenarios/fig5-outer-loop.toml (x, y step from hover through the
  whole cascade; plant, inner loop and log at 1 kHz, outer loop at 200 Hz),
  sim.duration = 10 s. `Result.sim_seconds` is the wall time of the Rust
  simulation measured inside Rust (build + run, GIL released);
  `Result.rust_seconds` adds parsing, validation, metrics and pass criteria.
  Overheads: the Python call's wall time minus each.
- RotorPy, two ways, both with its Multirotor (default crazyflie
  parameters), its SE3Control and a HoverTraj at a set-point 2 m, -1.5 m
  away (a position step), at 1 kHz for the same 10 s:
  - `Environment.run`, RotorPy's own way to run a scenario (what
    `quadsim.run` is to quadsim): the step loop plus its default IMU and
    motion-capture sensors, state estimate, termination checks and the
    per-step log it returns as arrays. The like-for-like comparison.
  - the bare loop (trajectory -> controller -> vehicle.step, nothing
    logged), RotorPy's floor: the strictest comparison, reported too.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "fig5-outer-loop.toml"
DT = 1e-3


def bench_quadsim(repeat: int):
    import quadsim

    quadsim.run(SCENARIO, **{"sim.duration": 10.0})  # warm up (page faults, imports)
    walls, sims, rusts = [], [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = quadsim.run(SCENARIO, **{"sim.duration": 10.0})
        walls.append(time.perf_counter() - t0)
        sims.append(r.sim_seconds)
        rusts.append(r.rust_seconds)
    steps = round(10.0 / DT)
    assert r.termination == "completed" and len(r) == steps + 1
    return steps, walls, sims, rusts, r


def rotorpy_task():
    """RotorPy's vehicle (crazyflie, hovering at 2 m), SE3 controller and a
    hover trajectory at the step's target: the parts both RotorPy runs use."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.trajectories.hover_traj import HoverTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor

    hover = np.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"]))
    state = {
        "x": np.array([0.0, 0.0, 2.0]),
        "v": np.zeros(3),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, hover),
    }
    vehicle = Multirotor(quad_params, initial_state=state)
    return state, vehicle, SE3Control(quad_params), HoverTraj(x0=np.array([2.0, -1.5, 2.0]))


def bench_rotorpy(seconds: float):
    state, vehicle, controller, trajectory = rotorpy_task()
    steps = round(seconds / DT)
    t = 0.0
    t0 = time.perf_counter()
    for _ in range(steps):
        flat = trajectory.update(t)
        control = controller.update(t, state, flat)
        state = vehicle.step(state, control, DT)
        t += DT
    wall = time.perf_counter() - t0
    return steps, wall, state


def bench_rotorpy_environment(seconds: float):
    from rotorpy.environments import Environment

    _, vehicle, controller, trajectory = rotorpy_task()
    env = Environment(vehicle=vehicle, controller=controller, trajectory=trajectory, sim_rate=round(1.0 / DT))
    t0 = time.perf_counter()
    result = env.run(t_final=seconds, terminate=False, plot=False, animate_bool=False, verbose=False)
    wall = time.perf_counter() - t0
    steps = len(result["time"]) - 1
    return steps, wall, result["state"]["x"][-1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=20, help="quadsim runs (median reported)")
    parser.add_argument("--rotorpy-seconds", type=float, default=10.0, help="simulated seconds for RotorPy")
    args = parser.parse_args()

    steps, walls, sims, rusts, r = bench_quadsim(args.repeat)
    wall, sim, rust = statistics.median(walls), statistics.median(sims), statistics.median(rusts)
    q_rate = steps / wall
    print(f"quadsim {r.scenario.name}, 10 s at 1 kHz ({steps} plant steps), median of {args.repeat}:")
    print(f"  Python quadsim.run wall   {wall * 1e3:8.3f} ms   ({q_rate:,.0f} steps/s)")
    print(f"  Rust simulation           {sim * 1e3:8.3f} ms   ({steps / sim:,.0f} steps/s)")
    print(f"  Rust total (parse+sim+metrics) {rust * 1e3:6.3f} ms")
    print(f"  overhead vs simulation    {(wall - sim) * 1e3:8.3f} ms")
    print(f"  overhead vs Rust total    {(wall - rust) * 1e3:8.3f} ms   (the binding itself)")
    try:
        import rotorpy  # noqa: F401
    except ImportError as e:
        print(f"rotorpy not installed ({e}); pip install rotorpy to compare")
        return 0
    e_steps, e_wall, e_x = bench_rotorpy_environment(args.rotorpy_seconds)
    e_rate = e_steps / e_wall
    r_steps, r_wall, r_state = bench_rotorpy(args.rotorpy_seconds)
    r_rate = r_steps / r_wall
    print(f"rotorpy Multirotor (crazyflie) + SE3Control + HoverTraj step, {args.rotorpy_seconds:g} s at 1 kHz:")
    print(f"  Environment.run  wall {e_wall:8.3f} s   ({e_rate:,.0f} steps/s); final position {np.round(e_x, 3)}")
    print(f"  bare step loop   wall {r_wall:8.3f} s   ({r_rate:,.0f} steps/s); final position {np.round(r_state['x'], 3)}")
    print(f"ratio quadsim.run / rotorpy Environment.run (steps/s): {q_rate / e_rate:,.0f}x")
    print(f"ratio quadsim.run / rotorpy bare step loop (steps/s):  {q_rate / r_rate:,.0f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
