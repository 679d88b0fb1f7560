"""The Gymnasium environments: Gymnasium's own checker for every registered
id and action mode, the vector env against Gymnasium's vector contract and
against single envs (bit for bit, autoreset included), and physics."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import quadsim  # noqa: E402  (registers the ids)
from quadsim.gym import ENV_IDS, QuadEnv, QuadVectorEnv  # noqa: E402

MODES = ("rotor", "rates", "attitude")


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_gymnasium_check_env_passes_for_every_id_and_action_mode(env_id, mode):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id, action_mode=mode, render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # The checker warns about anything it dislikes (infinite bounds,
    # unnormalised actions, observations outside their box): none here.
    assert not [str(w.message) for w in caught], [str(w.message) for w in caught]
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.close()


def test_make_vec_returns_the_rust_vector_env_with_gymnasiums_contract():
    from gymnasium.vector import AutoresetMode

    envs = gym.make_vec("quadsim/Hover-v0", num_envs=16)
    assert isinstance(envs.unwrapped, QuadVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert envs.observation_space.shape == (16, 22) and envs.action_space.shape == (16, 4)
    assert envs.single_observation_space == QuadEnv().observation_space
    obs, info = envs.reset(seed=3)
    assert obs in envs.observation_space and isinstance(info, dict)
    envs.action_space.seed(0)
    for _ in range(5):
        obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
        assert obs in envs.observation_space
        assert rew.shape == (16,) and rew.dtype == np.float64
        assert term.dtype == np.bool_ and trunc.dtype == np.bool_
    # Copies by default: the next step does not overwrite what was returned.
    before = obs.copy()
    envs.step(envs.action_space.sample())
    np.testing.assert_array_equal(obs, before)
    envs.close()


def test_bad_arguments_are_refused_by_name():
    with pytest.raises(quadsim.ScenarioError, match="action_mode"):
        QuadEnv(action_mode="thrust")
    with pytest.raises(quadsim.ScenarioError, match="max_episode_step"):
        QuadEnv(max_episode_step=10)
    with pytest.raises(quadsim.ScenarioError, match="randomize.mass"):
        QuadEnv(randomize={"mass": ("normal", 1.0, 0.5)})
    with pytest.raises(quadsim.ScenarioError, match="vehicle.mass"):
        QuadEnv(vehicle={"mass": -1.0})
    with pytest.raises(quadsim.ScenarioError, match="num_envs"):
        QuadVectorEnv(num_envs=0)


RANDOMIZED = dict(
    max_episode_steps=60,
    randomize={
        "mass": ("uniform", 0.8, 1.2),
        "inertia": ("uniform", 0.8, 1.2),
        "thrust_coefficient": ("normal", 1.0, 0.03),
        "torque_coefficient": ("uniform", 0.9, 1.1),
        "drag_coefficient": ("log_uniform", 0.5, 2.0),
        "motor_time_constant": ("uniform", 0.0, 0.03),
        "wind_speed": ("uniform", 0.0, 3.0),
        "sensor_noise": ("uniform", 0.5, 1.5),
    },
    noise={"position": {"sigma": [0.01] * 3}, "velocity": {"sigma": [0.02] * 3}},
)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("task", ["hover", "track", "recover"])
def test_the_vector_env_equals_single_envs_bit_for_bit_with_autoreset(task, mode):
    n, steps, seed = 6, 300, 11
    vec = QuadVectorEnv(num_envs=n, task=task, action_mode=mode, **RANDOMIZED)
    # Gymnasium's own SyncVectorEnv over single envs: the reference
    # semantics of next-step autoreset and of seed + i.
    sync = gym.vector.SyncVectorEnv([lambda: QuadEnv(task, mode, **RANDOMIZED) for _ in range(n)])
    o1, _ = vec.reset(seed=seed)
    o2, _ = sync.reset(seed=seed)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, size=(n, 4)).astype(np.float32)
        r1 = vec.step(a)
        r2 = sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        ends += int(r1[2].sum() + r1[3].sum())
    assert ends >= n, "episodes ended and were reset"
    # Unseeded resets continue each stream the same way.
    np.testing.assert_array_equal(vec.reset()[0], sync.reset()[0])


@pytest.mark.parametrize("mode", ["rotor", "attitude"])
def test_the_same_step_autoreset_equals_sync_vector_env_bit_for_bit(mode):
    from gymnasium.vector import AutoresetMode

    n, steps, seed = 6, 400, 5
    kwargs = dict(RANDOMIZED, task="recover", action_mode=mode, max_episode_steps=150)
    vec = QuadVectorEnv(num_envs=n, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    sync = gym.vector.SyncVectorEnv(
        [lambda: QuadEnv(**kwargs) for _ in range(n)], autoreset_mode=AutoresetMode.SAME_STEP
    )
    np.testing.assert_array_equal(vec.reset(seed=seed)[0], sync.reset(seed=seed)[0])
    rng = np.random.default_rng(1)
    ends = crashes = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, size=(n, 4)).astype(np.float32)
        a[::2] = -1.0  # the even envs with the least thrust fall (terminated)
        r1, r2 = vec.step(a), sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        i1, i2 = r1[4], r2[4]
        assert i1.keys() == i2.keys()
        if i1:
            np.testing.assert_array_equal(i1["_final_obs"], i2["_final_obs"])
            for k in np.flatnonzero(i2["_final_obs"]):
                np.testing.assert_array_equal(i1["final_obs"][k], i2["final_obs"][k])
        ends += int(r1[2].sum() + r1[3].sum())
        crashes += int(r1[2].sum())
    assert ends >= n and crashes > 0, "episodes ended both ways and were reset"


def test_a_bad_autoreset_mode_is_refused_by_name():
    with pytest.raises(ValueError, match="autoreset_mode"):
        QuadVectorEnv(num_envs=2, autoreset_mode="partial")


def test_seeding_the_same_gives_the_same_and_another_seed_another():
    env = QuadEnv("recover", randomize=RANDOMIZED["randomize"])
    a, _ = env.reset(seed=5)
    p_a = env.native.params["mass"]
    b, _ = env.reset(seed=5)
    c, _ = env.reset(seed=6)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert env.native.params["mass"] != p_a


def test_free_fall_with_stopped_rotors_matches_the_closed_form():
    # Drag off: z = z0 - g t^2 / 2 until the ground (RK4 is exact here).
    env = QuadEnv(
        vehicle={"drag_area": 0.0}, target=[0.0, 0.0, 5.0], max_distance=50.0,
        init_position=0.0, init_velocity=0.0, init_tilt=0.0, init_yaw=0.0, init_body_rate=0.0,
    )
    env.reset(seed=0)
    g, dt = env.native.params["gravity"], env.dt
    for k in range(1, 200):
        obs, reward, terminated, truncated, _ = env.step(np.full(4, -1.0, dtype=np.float32))
        t = k * dt
        if terminated:
            assert 5.0 - 0.5 * g * t * t <= 0.0
            assert env.native.pose()[0][2] == 0.0
            break
        assert env.native.pose()[0][2] == pytest.approx(5.0 - 0.5 * g * t * t, abs=1e-9)
        assert obs[5] == pytest.approx(-g * t, abs=1e-4)
    else:
        pytest.fail("never reached the ground")


@pytest.mark.parametrize("mode", MODES)
def test_the_hover_action_holds_altitude(mode):
    # Out of ground effect (disabled): thrust = weight at level attitude.
    # The float32 action is off by at most half an ulp, a relative thrust
    # error of about 1e-7: |z - z0| <= (1e-7 g) t^2 / 2 = 1.3e-5 m at 5 s.
    env = QuadEnv(
        action_mode=mode, vehicle={"ground_effect": False},
        init_position=0.0, init_velocity=0.0, init_tilt=0.0, init_yaw=0.0, init_body_rate=0.0,
    )
    env.reset(seed=0)
    hover = env.hover_action
    for _ in range(500):
        obs, reward, terminated, truncated, _ = env.step(hover)
        assert not terminated
    assert truncated
    t = 500 * env.dt
    bound = 0.5 * 2e-7 * 9.8 * t * t
    assert np.all(np.abs(obs[:3]) <= bound), obs[:3]
    # At the target, level and still: the alive bonus (default 3) alone.
    assert reward == pytest.approx(3.0, abs=1e-3)


def test_the_vehicle_diverging_never_gives_nan():
    env = QuadEnv("recover", init_body_rate=0.0)
    env.reset(seed=1)
    for _ in range(100):
        obs, reward, terminated, truncated, _ = env.step(np.array([np.nan, 1e30, -1e30, np.inf], dtype=np.float32))
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        if terminated or truncated:
            break


def test_an_env_flies_a_scenarios_world_and_refuses_a_bad_one_by_key(tmp_path):
    """`world=FILE` and `wind=` / `disturbance=` give an env the closed loop's
    wind models: the Dryden wind of the full mission moves from step to step,
    seeded by the reset (the bit-for-bit match with a `quad run` is the Rust
    test tests/closed_loop/env_world.rs)."""
    from conftest import ROOT

    def winds(env, seed, steps=50):
        env.reset(seed=seed)
        out = []
        for _ in range(steps):
            env.step(env.unwrapped.hover_action)
            out.append(np.array(env.unwrapped.native.wind))
        return np.array(out)

    env = gym.make("quadsim/Hover-v0", world=str(ROOT / "scenarios" / "full-mission.toml"))
    a, b, c = winds(env, 3), winds(env, 3), winds(env, 4)
    assert np.array_equal(a, b), "a seed repeats its turbulence"
    assert not np.array_equal(a, c), "another seed draws another turbulence"
    assert np.ptp(a[:, 0]) > 0.01, "the turbulence moves the wind"
    assert abs(a[:, 0].mean() - 2.0) < 1.0, "around the file's 2 m/s mean"
    assert env.unwrapped.native.params["mass"] == quadsim.Plant().params["mass"]

    # A gust and a push in episode time.
    env = gym.make(
        "quadsim/Hover-v0",
        dt=0.01,
        wind={"gust": [{"start": 0.1, "duration": 0.2, "peak": [0.0, 3.0, 0.0]}]},
        disturbance=[{"start": 0.0, "end": 1.0, "force": [0.0, 0.0, 0.0], "torque": [0.0, 0.0, 0.0]}],
    )
    w = winds(env, 0, steps=40)
    assert w[:5, 1].max() == 0.0 and 2.9 < w[:, 1].max() <= 3.0 and w[-1, 1] == 0.0

    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\n[wind]\nmean = [1.0, 0.0]\n')
    with pytest.raises(quadsim.ScenarioError, match=r"bad.toml:3:\d+"):
        gym.make("quadsim/Hover-v0", world=str(bad))
    with pytest.raises(quadsim.ScenarioError, match="wind.dryden"):
        gym.make("quadsim/Hover-v0", wind={"dryden": {"speed": 3.0}})
    with pytest.raises(quadsim.ScenarioError, match=r"disturbance\[0\]"):
        gym.make("quadsim/Hover-v0", disturbance=[{"start": 2.0, "end": 1.0}])
    with pytest.raises(quadsim.ScenarioError, match="list of dicts"):
        gym.make("quadsim/Hover-v0", disturbance={"start": 2.0})
    with pytest.raises(quadsim.ScenarioError, match="world and noise"):
        gym.make("quadsim/Hover-v0", world=str(bad), noise={})
    with pytest.raises(quadsim.ScenarioError, match="world"):
        gym.make("quadsim/Hover-v0", world=3)


def test_gym_make_finds_the_ids_in_a_fresh_interpreter_without_importing_quadsim():
    # Issue 32, item 7: the wheel's .pth hook registers the ids when
    # gymnasium is imported; quadsim itself is imported only by the make.
    import subprocess
    import sys

    code = (
        "import sys, gymnasium as gym\n"
        "assert 'quadsim' not in sys.modules, 'imported before any make'\n"
        "env = gym.make('quadsim/Hover-v0')\n"
        "print(env.spec.max_episode_steps, type(env.unwrapped).__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["500", "QuadEnv"], out.stdout


def test_spec_max_episode_steps_is_the_rust_default_and_time_limit_alone_cuts_episodes():
    # gym.make cuts at spec.max_episode_steps, or at its own argument even
    # past the Rust default; gym.make_vec hands it to the Rust vector env.
    from quadsim.gym import MAX_EPISODE_STEPS

    assert QuadEnv().native.max_episode_steps == MAX_EPISODE_STEPS == 500
    for env_id in ENV_IDS:
        assert gym.spec(env_id).max_episode_steps == MAX_EPISODE_STEPS

    def length(env):
        env.reset(seed=4)
        for n in range(1, 10_000):
            _, _, terminated, truncated, _ = env.step(env.unwrapped.hover_action)
            assert not terminated
            if truncated:
                return n
        raise AssertionError("never truncated")

    calm = dict(init_position=0.0, init_velocity=0.0, init_tilt=0.0, init_body_rate=0.0)
    assert length(gym.make("quadsim/Hover-v0", **calm)) == 500
    assert length(gym.make("quadsim/Hover-v0", max_episode_steps=720, **calm)) == 720
    assert length(gym.make("quadsim/Hover-v0", max_episode_steps=7, **calm)) == 7
    assert length(QuadEnv(**calm)) == 500
    envs = gym.make_vec("quadsim/Hover-v0", num_envs=2, max_episode_steps=9)
    assert envs.unwrapped._native.max_episode_steps == 9
    assert gym.make_vec("quadsim/Hover-v0", num_envs=2).unwrapped._native.max_episode_steps == 500


def test_gym_make_flies_the_same_episodes_as_the_env_it_wraps():
    made, direct = gym.make("quadsim/Recover-v0"), QuadEnv("recover")
    a, _ = made.reset(seed=11)
    b, _ = direct.reset(seed=11)
    np.testing.assert_array_equal(a, b)
    made.action_space.seed(1)
    for _ in range(600):
        action = made.action_space.sample()
        x, y = made.step(action), direct.step(action)
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1:4] == y[1:4]
        if x[2] or x[3]:
            break


def test_the_vector_env_takes_a_list_of_seeds_as_gymnasium_allows():
    envs = QuadVectorEnv(num_envs=3, task="recover")
    obs, _ = envs.reset(seed=[40, None, np.int64(2)])
    for i, seed in [(0, 40), (2, 2)]:
        single, _ = QuadEnv("recover").reset(seed=seed)
        np.testing.assert_array_equal(obs[i], single)
    again, _ = envs.reset(seed=[40, 5, 2])
    np.testing.assert_array_equal(again[0], obs[0])
    np.testing.assert_array_equal(again[1], QuadEnv("recover").reset(seed=5)[0])
    with pytest.raises(quadsim.ArgumentError, match="a list of 2 seeds for 3"):
        envs.reset(seed=[1, 2])
    with pytest.raises(quadsim.ArgumentError, match=r"seed\[1\]"):
        envs.reset(seed=[1, -2, 3])
    with pytest.raises(quadsim.ArgumentError, match="seed = 'abc'"):
        envs.reset(seed="abc")


def test_max_episode_steps_goes_where_docs_rl_md_says_for_the_other_entry_points():
    # docs/rl.md, "Termination and truncation" (the test above covers
    # gym.make and gym.make_vec's vector entry point): the classes take it
    # as the Rust env's own limit, with no wrapper; make_vec's "sync" mode
    # is a SyncVectorEnv of gym.make envs, each cut by its TimeLimit.
    calm = dict(init_position=0.0, init_velocity=0.0, init_tilt=0.0, init_body_rate=0.0)

    def length(env, action):
        env.reset(seed=4)
        for n in range(1, 10_000):
            _, _, terminated, truncated, _ = env.step(action)
            assert not np.any(terminated)
            if np.any(truncated):
                return n
        raise AssertionError("never truncated")

    direct = QuadEnv(task="hover", max_episode_steps=7, **calm)
    assert length(direct, direct.hover_action) == 7
    sync = gym.make_vec("quadsim/Hover-v0", num_envs=2, vectorization_mode="sync", max_episode_steps=7, **calm)
    assert type(sync.envs[0]).__name__ == "TimeLimit" and sync.envs[0].spec.max_episode_steps == 7
    assert length(sync, np.tile(direct.hover_action, (2, 1))) == 7
