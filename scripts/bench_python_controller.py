#!/usr/bin/env python3
"""Speed of a Python controller in quadsim's loop, side by side in one run
(CPU time of this process, ``time.process_time``; issue 26's figures):

1. RotorPy's SE3Control flown by quadsim's loop, per controller call,
   against SE3Control.update alone on the same states (target <= 1.25x:
   the controller, not the loop, is what costs);
2. RotorPy's own Environment.run with the same controller, vehicle and
   duration, against quadsim's loop (target >= 6x faster);
3. the loop's own cost per Python controller call: a controller that
   returns a constant, flown at 1 kHz, minus the same run with the built-in
   SE(3) (the plant, guidance and evaluation), per call (target <= 3 us).

    python scripts/bench_python_controller.py [--duration S] [--repeat N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import quadsim
import quadsim.rotorpy as qr


def scenario(duration: float, plant_dt: float, rate: float) -> str:
    return f"""
name = "bench-python-controller"
[sim]
duration = {duration}
plant_dt = {plant_dt}
inner_rate = {rate}
outer_rate = {rate}
[vehicle]
preset = "paper"
gravity = 9.81
rotor_inertia = 0.0
drag_coefficient = [0.0, 0.0, 0.0]
ground_effect = false
motor_time_constant = 0.02
rotor_speed_max = 1000.0
[initial]
position = [0.0, 0.0, 2.0]
rotors = "hover"
[[mission]]
type = "position_step"
position = [1.0, -0.5, 2.5]
yaw = 0.4
duration = {duration}
[output]
summary = true
"""


def cpu(f, repeat: int) -> float:
    """The least CPU time of `repeat` calls of f(), s."""
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        f()
        best = min(best, time.process_time() - start)
    return best


class Counting:
    """Counts the calls of a quadsim-interface controller."""

    def __init__(self, inner):
        self.inner, self.calls = inner, 0

    def update(self, t, m, sp):
        self.calls += 1
        return self.inner.update(t, m, sp)


class Constant:
    """Four rotor speeds, always the same: the hover of the vehicle above
    (sqrt(m g / 4 b)), so that the run holds its altitude to the end."""

    speeds = (225.6778925418009,) * 4

    def update(self, t, m, sp):
        return self.speeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run (default 10)")
    parser.add_argument("--repeat", type=int, default=3, help="best of N (default 3)")
    args = parser.parse_args()
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.world import World

    d = args.duration
    text = scenario(d, 0.001, 100.0)
    params = qr.quad_params(text)

    # 1. quadsim's loop flying SE3Control (100 Hz, plant at 1 kHz).
    counted = []

    def fly():
        c = Counting(qr.adapt(SE3Control(params), text))
        quadsim.run(text, controller=c)
        counted.append(c.calls)

    loop = cpu(fly, args.repeat)
    calls = counted[-1]
    # SE3Control.update alone, on the states and flat outputs of that run.
    run = quadsim.run(text, controller=SE3Control(params))
    rows = np.linspace(0, len(run) - 1, calls).astype(int)
    states = []
    for i in rows:
        s = run.state[i]
        states.append({"x": s[0:3].copy(), "v": s[3:6].copy(), "q": qr.quaternion(s[6], s[7], s[8]),
                       "w": s[9:12].copy(), "wind": np.zeros(3), "rotor_speeds": run.rotor_speeds[i].copy()})
    z = np.zeros(3)
    flat = {"x": np.array([1.0, -0.5, 2.5]), "x_dot": z, "x_ddot": z, "x_dddot": z, "x_ddddot": z,
            "yaw": 0.4, "yaw_dot": 0.0, "yaw_ddot": 0.0}
    se3 = SE3Control(params)

    def alone():
        for i, s in enumerate(states):
            se3.update(i * 0.01, s, flat)

    update = cpu(alone, args.repeat)

    # 2. RotorPy's own Environment.run, same controller, vehicle, duration.
    hover = np.sqrt(params["mass"] * 9.81 / (4 * params["k_eta"]))
    initial = {"x": np.array([0.0, 0.0, 2.0]), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
               "w": np.zeros(3), "wind": np.zeros(3), "rotor_speeds": np.full(4, hover)}

    class Step:
        def update(self, t):
            return flat

    def rotorpy_run():
        env = Environment(vehicle=Multirotor(params, initial_state=initial, aero=False), controller=SE3Control(params),
                          trajectory=Step(), sim_rate=100, world=World.empty((-10, 10, -10, 10, -10, 10)))
        env.run(t_final=d, terminate=False)

    rotorpy = cpu(rotorpy_run, 1)

    # 3. The loop's own cost per Python call: a constant controller at 1 kHz
    # against the built-in SE(3) on the same scenario.
    fast = scenario(5 * d, 0.001, 1000.0)
    ends = []
    constant = cpu(lambda: ends.append(quadsim.run(fast, controller=Constant()).termination), args.repeat)
    built_in = cpu(lambda: ends.append(quadsim.run(fast, {"controller.kind": "se3"}).termination), args.repeat)
    assert set(ends) == {"completed"}, ends
    fast_calls = int(round(5 * d * 1000)) + 1

    print(f"quadsim {quadsim.__version__}, {d:g} s simulated ({5 * d:g} s at 1 kHz), CPU time, best of {args.repeat} (RotorPy: 1)")
    print(f"{'':52} {'CPU s':>9} {'per call':>11} {'ratio':>8}  target")
    per_loop = loop / calls
    per_update = update / calls
    print(f"{'quadsim loop flying SE3Control (100 Hz)':52} {loop:9.3f} {per_loop * 1e6:9.1f} us {per_loop / per_update:7.2f}x  <= 1.25x of update alone")
    print(f"{'SE3Control.update alone (same states)':52} {update:9.3f} {per_update * 1e6:9.1f} us {'1.00x':>8}")
    print(f"{'RotorPy Environment.run, same controller':52} {rotorpy:9.3f} {rotorpy / calls * 1e6:9.1f} us {rotorpy / loop:7.1f}x  >= 6x slower than quadsim")
    net = (constant - built_in) / fast_calls
    print(f"{'quadsim loop, constant Python controller (1 kHz)':52} {constant:9.3f} {constant / fast_calls * 1e6:9.2f} us")
    print(f"{'quadsim loop, built-in SE(3) (1 kHz)':52} {built_in:9.3f} {built_in / fast_calls * 1e6:9.2f} us")
    print(f"{'loop cost per Python call (constant - built-in)':52} {'':9} {net * 1e6:9.2f} us {'':8}  <= 3 us")


if __name__ == "__main__":
    main()
