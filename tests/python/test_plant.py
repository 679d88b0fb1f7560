"""The plant against an independent transcription of docs/model.md,
integrated by scipy's DOP853 at tight tolerances, and the step-wise API."""

from __future__ import annotations

import numpy as np
import pytest

import quadsim

scipy_integrate = pytest.importorskip("scipy.integrate")


def rhs(p: dict, cmd: np.ndarray):
    m, g, l = p["mass"], p["gravity"], p["arm_length"]
    ixx, iyy, izz = p["inertia"]
    jr, b, d = p["rotor_inertia"], p["thrust_coefficient"], p["torque_coefficient"]
    k = 0.5 * np.asarray(p["drag_coefficient"]) * p["drag_area"] * p["air_density"]
    tau = p["motor_time_constant"]

    def f(_t, y):
        v = y[3:6]
        qw, qx, qy, qz = y[6:10]
        pp, qq, rr = y[10:13]
        w = y[13:17]
        w2 = w * w
        # Body z axis in the world: third column of R(q).
        zb = np.array([2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx * qx + qy * qy)])
        acc = zb * b * w2.sum() / m - k * v * np.abs(v) / m - np.array([0.0, 0.0, g])
        omega_r = -w[0] + w[1] - w[2] + w[3]
        dp = ((iyy - izz) * qq * rr + jr * qq * omega_r + l * b * (w2[3] - w2[1])) / ixx
        dq = ((izz - ixx) * pp * rr - jr * pp * omega_r + l * b * (w2[0] - w2[2])) / iyy
        dr = ((ixx - iyy) * pp * qq + d * (-w2[0] + w2[1] - w2[2] + w2[3])) / izz
        # q' = 1/2 q (x) (0, omega)
        dqw = 0.5 * (-qx * pp - qy * qq - qz * rr)
        dqx = 0.5 * (qw * pp + qy * rr - qz * qq)
        dqy = 0.5 * (qw * qq + qz * pp - qx * rr)
        dqz = 0.5 * (qw * rr + qx * qq - qy * pp)
        dw = (cmd - w) / tau
        return np.concatenate([v, acc, [dqw, dqx, dqy, dqz], [dp, dq, dr], dw])

    return f


def test_plant_matches_scipy_dop853():
    params = {"preset": "paper", "motor_time_constant": 0.02, "ground_effect": False}
    plant = quadsim.Plant(params=params, state={"position": [0.0, 0.0, 100.0], "rotors": "hover"})
    p = plant.params
    assert p["ground_effect"] is False and p["motor_time_constant"] == 0.02
    rng = np.random.default_rng(7)
    dt, hold, duration = 1e-3, 10, 2.0
    hover = np.sqrt(p["mass"] * p["gravity"] / (4 * p["thrust_coefficient"]))
    y = np.concatenate([[0, 0, 100.0], [0, 0, 0], [1.0, 0, 0, 0], [0, 0, 0], np.full(4, hover)])
    np.testing.assert_allclose(plant.rotor_speeds, y[13:], rtol=0, atol=1e-12)
    worst = 0.0
    for segment in range(int(round(duration / (dt * hold)))):
        # Aggressive piecewise-constant commands, held over 10 plant steps.
        cmd = np.clip(hover + rng.uniform(-80.0, 80.0, 4), 0.0, 400.0)
        for _ in range(hold):
            plant.step(cmd, dt)
        t0 = segment * hold * dt
        sol = scipy_integrate.solve_ivp(rhs(p, cmd), (t0, t0 + hold * dt), y, method="DOP853", rtol=1e-12, atol=1e-12)
        y = sol.y[:, -1]
        s = plant.state
        for got, want in [(s[0:3], y[0:3]), (s[3:6], y[3:6]), (plant.quaternion, y[6:10]), (s[9:12], y[10:13])]:
            err = np.max(np.abs(got - want))
            worst = max(worst, err)
            assert err < 1e-6, f"t = {t0 + hold * dt:.3f} s: {got} vs {want}"
        # RK4 truncation of the lag (dt / tau = 0.05) on ~250 rad/s: relative 1e-7.
        np.testing.assert_allclose(plant.rotor_speeds, y[13:17], rtol=1e-7, atol=0)
    # The commands did excite the vehicle.
    assert np.max(np.abs(plant.state[9:12])) > 1.0
    assert worst < 1e-6


def test_plant_step_wise_api():
    plant = quadsim.Plant(state={"position": [0, 0, 2], "rotors": "hover"})
    assert plant.state.shape == (12,) and plant.quaternion.shape == (4,)
    hover = plant.rotor_speeds.copy()
    for _ in range(100):
        plant.step(hover, 0.001, wind=[1.0, 0, 0], force=(0, 0, 0), torque=np.zeros(3))
    assert plant.time == pytest.approx(0.1)
    assert plant.state[3] > 0  # pushed along +x by the wind
    np.testing.assert_array_equal(plant.measure(), plant.state)  # no noise configured
    plant.reset()
    assert plant.time == 0.0 and plant.state[2] == 2.0
    noisy = quadsim.Plant(state={"position": [0, 0, 2]}, noise={"position": {"sigma": [0.01, 0.01, 0.01]}}, seed=3)
    assert not np.array_equal(noisy.measure()[:3], noisy.state[:3])


def test_plant_step_refuses_bad_arguments_and_keeps_its_state():
    # Issue "Reliability", item 6: every argument is checked, by name.
    plant = quadsim.Plant(state={"position": [0, 0, 2], "rotors": "hover"})
    hover = plant.rotor_speeds.copy()
    before = plant.state.copy()
    for dt in (float("nan"), 0.0, -0.001, float("inf"), 10.0):
        with pytest.raises(quadsim.ScenarioError, match=r"dt = .*must be in \(0, 0.05\] s"):
            plant.step(hover, dt)
    for name in ("wind", "force", "torque"):
        for bad in ([float("nan"), 0, 0], [0, float("inf"), 0]):
            with pytest.raises(quadsim.ScenarioError, match=f"{name} = .*must be finite"):
                plant.step(hover, 0.001, **{name: bad})
    # Finite but absurd: the step would leave a non-finite state.
    with pytest.raises(quadsim.SimulationError, match="diverged"):
        plant.step(hover, 0.001, wind=[1e300, 0, 0])
    np.testing.assert_array_equal(plant.state, before)
    assert plant.time == 0.0
    plant.step(hover, 0.001)  # and it still steps
    assert plant.time == pytest.approx(0.001)


def test_plant_and_smc_hover_in_closed_loop():
    plant = quadsim.Plant(state={"position": [0, 0, 2], "rotors": "hover"})
    smc = quadsim.Smc("tuned")
    for k in range(3000):
        out = smc.update(plant.measure(), {"position": [0.5, 0.0, 2.5], "yaw": 0.0}, 0.001)
        plant.step(out["rotor_speeds"], 0.001)
    assert set(out) == {"rotor_speeds", "u", "attitude_reference", "telemetry", "sliding", "status",
                        "status_bits"}
    assert out["sliding"].shape == (6,)
    assert list(out["sliding"]) == [out["telemetry"][n] for n, _, _ in smc.telemetry_channels]
    np.testing.assert_allclose(plant.state[:3], [0.5, 0.0, 2.5], atol=0.05)


def test_every_kind_is_a_controller_class_and_its_channels_name_it():
    """One class per kind of the controller list, each a `Controller`;
    the channel listings say which controller's columns they are."""
    classes = {"smc": quadsim.Smc, "pid": quadsim.Pid, "se3": quadsim.Se3}
    for kind, cls in classes.items():
        c = cls()
        assert isinstance(c, quadsim.Controller) and c.kind == kind
        generic = quadsim.Controller(kind)
        meas = [0.0, 0.0, 2.0] + [0.0] * 9
        a = c.update(meas, (0.5, 0.0, 2.0), 0.001)
        b = generic.update(meas, (0.5, 0.0, 2.0), 0.001)
        np.testing.assert_array_equal(a["rotor_speeds"], b["rotor_speeds"])
        info = quadsim.channel_info(kind)
        assert [n for n, _, _ in info] == c.channels
        telemetry = [n for n, _, _ in c.telemetry_channels]
        after_wind = c.channels.index("wind_z") + 1
        assert c.channels[after_wind : after_wind + len(telemetry)] == telemetry
        core = [n for n in c.channels if n not in telemetry]
        smc = [n for n, _, _ in quadsim.Smc().telemetry_channels]
        assert core == [n for n in quadsim.CHANNELS if n not in smc]  # the core columns
        from conftest import ROOT

        r = quadsim.run(str(ROOT / "scenarios" / "fig5-outer-loop.toml"), overrides={"controller.kind": kind,
                                                                    "sim.duration": 0.05})
        assert r.columns == c.channels
    assert quadsim.channel_info() == quadsim.channel_info("smc")
    assert [n for n, _, _ in quadsim.channel_info()] == quadsim.CHANNELS
    with pytest.raises(quadsim.ScenarioError, match="kind"):
        quadsim.channel_info("mpc")


def test_smc_outer_inner_and_attitude_reference():
    smc = quadsim.Smc({"preset": "paper"})
    meas = np.array([0, 0, 2.0, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    smc.update_outer(meas, {"attitude": [0.1, 0.0, 0.0], "z": 2.0}, 0.005)
    out = smc.update_inner(meas, 0.001)
    np.testing.assert_allclose(out["attitude_reference"], [0.1, 0.0, 0.0])
    assert out["u"][1] > 0  # positive roll torque towards the positive roll reference
    off = smc.update(meas, None, 0.001)
    assert off["status"]["motors_off"]


def test_hover_env_is_a_gymnasium_env():
    gymnasium = pytest.importorskip("gymnasium")
    from quadsim.gym import HoverEnv

    env = HoverEnv(max_episode_steps=50, init_position=0.0, init_velocity=0.0, init_tilt=0.0,
                   init_yaw=0.0, init_body_rate=0.0)
    assert isinstance(env, gymnasium.Env)
    obs, info = env.reset(seed=1)
    assert obs.shape == (22,) and obs in env.observation_space
    total = 0.0
    for _ in range(50):
        obs, reward, terminated, truncated, info = env.step(env.hover_action)
        total += reward
        assert not terminated
    assert truncated
    # Alive bonus 3 per step (the default), costs near zero at the target.
    assert 147.0 < total <= 150.0
