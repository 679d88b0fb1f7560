//! The environment against physics (free fall, hover), its low-level loops,
//! its seeding, and the vector env against single envs.

use std::sync::Arc;

use super::*;
use crate::{ActionMode, EnvConfig, InitialSpread, OBS_DIM, Outcome, Seeds, Task, VecEnv};
use quad_sim::sampling::Stream;

const STILL: InitialSpread = InitialSpread {
    position: 0.0,
    velocity: 0.0,
    tilt: 0.0,
    yaw: 0.0,
    body_rate: 0.0,
};

fn still(task: Task, action: ActionMode) -> EnvConfig {
    let mut c = EnvConfig::new(task, action);
    c.spread = STILL;
    c.vehicle.ground_effect = false;
    c
}

#[test]
fn free_fall_with_stopped_rotors_follows_z0_minus_g_t2_over_2() {
    let mut c = still(Task::Hover, ActionMode::RotorSpeeds);
    c.vehicle.drag_area = 0.0;
    c.target = [0.0, 0.0, 5.0];
    c.max_distance = 100.0;
    let g = c.vehicle.gravity;
    let dt = c.dt;
    let mut env = Env::new(Arc::new(c), 1).unwrap();
    let mut obs = [0.0f32; OBS_DIM];
    let mut k = 0;
    loop {
        let s = env.step(&[-1.0; 4], &mut obs);
        k += 1;
        let t = k as f64 * dt;
        let want = 5.0 - 0.5 * g * t * t;
        if s.terminated {
            assert_eq!(s.outcome, Outcome::Crashed);
            assert!(want <= 0.0, "landed at t = {t} s, z should be {want}");
            assert_eq!(env.state().position.z, 0.0);
            // alive - position error - velocity error - crash, at least 10 below.
            assert!(s.reward < -10.0, "{}", s.reward);
            break;
        }
        // RK4 is exact for a constant acceleration.
        let z = env.state().position.z;
        assert!(
            (z - want).abs() < 1e-9,
            "t = {t}: z = {z}, closed form {want}"
        );
        assert!((obs[2] as f64 - (want - 5.0)).abs() < 1e-5);
        assert!((obs[5] as f64 + g * t).abs() < 1e-4);
    }
    // √(2 · 5 / 9.8) = 1.0102 s.
    assert_eq!(k, 102);
}

#[test]
fn the_hover_action_holds_altitude_in_every_mode() {
    for mode in [
        ActionMode::RotorSpeeds,
        ActionMode::ThrustRates,
        ActionMode::AttitudeThrust,
    ] {
        let mut env = Env::new(Arc::new(still(Task::Hover, mode)), 3).unwrap();
        let hover = env.hover_action();
        let mut obs = [0.0f32; OBS_DIM];
        for _ in 0..500 {
            let s = env.step(&hover, &mut obs);
            assert!(!s.terminated, "{mode:?}");
        }
        let s = env.state();
        // Thrust equals weight exactly at level attitude: no motion beyond
        // rounding (the loops see zero errors).
        let drift = (s.position - nalgebra::Vector3::new(0.0, 0.0, 2.0)).norm();
        assert!(drift < 1e-6, "{mode:?}: drift {drift} m");
        assert!(s.velocity.norm() < 1e-6, "{mode:?}");
    }
}

#[test]
fn the_attitude_mode_reaches_the_commanded_roll_through_the_smc() {
    let mut c = still(Task::Hover, ActionMode::AttitudeThrust);
    c.max_distance = 100.0;
    let tilt = c.max_tilt;
    let mut env = Env::new(Arc::new(c), 3).unwrap();
    let mut a = env.hover_action();
    a[1] = 0.4;
    let mut obs = [0.0f32; OBS_DIM];
    for _ in 0..100 {
        env.step(&a, &mut obs);
    }
    let roll = env.state().euler().roll;
    assert!(
        (roll - 0.4 * tilt).abs() < 0.01,
        "roll {roll} rad, commanded {}",
        0.4 * tilt
    );
    // Positive roll tilts the thrust towards -y.
    assert!(env.state().velocity.y < -0.1);
}

#[test]
fn the_rates_mode_tracks_the_commanded_roll_rate() {
    let mut c = still(Task::Hover, ActionMode::ThrustRates);
    c.max_distance = 100.0;
    let w = c.max_body_rate;
    let mut env = Env::new(Arc::new(c), 3).unwrap();
    let mut a = env.hover_action();
    a[1] = 0.25;
    let mut obs = [0.0f32; OBS_DIM];
    for _ in 0..30 {
        env.step(&a, &mut obs);
    }
    let p = env.state().body_rate.x;
    assert!(
        (p - 0.25 * w).abs() < 0.05 * w,
        "p = {p} rad/s, commanded {}",
        0.25 * w
    );
    assert!((obs[15] as f64 - p).abs() < 1e-5);
}

#[test]
fn the_same_seed_gives_the_same_episode_and_another_seed_another() {
    for task in [Task::Hover, Task::Track, Task::Recover] {
        let c = Arc::new(EnvConfig::new(task, ActionMode::RotorSpeeds));
        let run = |seed| {
            let mut env = Env::new(Arc::clone(&c), seed).unwrap();
            let mut obs = [0.0f32; OBS_DIM];
            env.reset(Some(seed), &mut obs);
            let mut out = obs.to_vec();
            for _ in 0..20 {
                env.step(&[0.1, 0.12, 0.1, 0.12], &mut obs);
                out.extend_from_slice(&obs);
            }
            out
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }
}

#[test]
fn the_observation_is_relative_to_the_moving_reference_when_tracking() {
    let c = still(Task::Track, ActionMode::RotorSpeeds);
    let mut env = Env::new(Arc::new(c), 9).unwrap();
    let mut obs = [0.0f32; OBS_DIM];
    env.reset(Some(9), &mut obs);
    // Started on the reference with its velocity.
    assert!(obs[..6].iter().all(|v| v.abs() < 1e-6), "{obs:?}");
    let (p, v) = env.reference();
    assert!((p.xy().norm() - 1.0).abs() < 1e-12, "on the 1 m circle");
    assert!((v.norm() - std::f64::consts::TAU / 8.0).abs() < 1e-12);
    let hover = env.hover_action();
    env.step(&hover, &mut obs);
    let (p, _) = env.reference();
    let e = env.state().position - p;
    assert!((obs[0] as f64 - e.x).abs() < 1e-6);
}

#[test]
fn bad_settings_are_refused_by_keyword() {
    let mut c = EnvConfig::new(Task::Hover, ActionMode::RotorSpeeds);
    c.dt = 0.0;
    assert_eq!(Env::new(Arc::new(c), 0).err().unwrap().key, "dt");
    let mut c = EnvConfig::new(Task::Hover, ActionMode::RotorSpeeds);
    c.substeps = 0;
    assert_eq!(Env::new(Arc::new(c), 0).err().unwrap().key, "substeps");
    let mut c = EnvConfig::new(Task::Hover, ActionMode::RotorSpeeds);
    c.reward.position = f64::NAN;
    assert_eq!(
        Env::new(Arc::new(c), 0).err().unwrap().key,
        "reward.position"
    );
    let c = EnvConfig::new(Task::Hover, ActionMode::RotorSpeeds);
    assert_eq!(VecEnv::new(c, 0, 0).err().unwrap().key, "num_envs");
}

/// One vector step: observations, rewards, terminated, truncated.
type Batch = (Vec<f32>, Vec<f64>, Vec<bool>, Vec<bool>);

/// `n` single envs of `c`, env `i` seeded `seed + i`, as a `VecEnv` seeds
/// its sub-environments.
fn sub_envs(c: &EnvConfig, n: usize, seed: u64) -> Vec<Env> {
    let c = Arc::new(c.clone());
    (0..n)
        .map(|i| Env::new(Arc::clone(&c), seed + i as u64).unwrap())
        .collect()
}

/// N single envs with Gymnasium's next-step autoreset by hand.
fn singles(c: &EnvConfig, n: usize, seed: u64, actions: &[Vec<f32>]) -> Vec<Batch> {
    let mut envs = sub_envs(c, n, seed);
    let mut pending = vec![false; n];
    let mut out = Vec::new();
    for a in actions {
        let (mut o, mut r, mut te, mut tr) = (
            vec![0.0f32; n * OBS_DIM],
            vec![0.0; n],
            vec![false; n],
            vec![false; n],
        );
        for i in 0..n {
            let obs = &mut o[i * OBS_DIM..(i + 1) * OBS_DIM];
            if pending[i] {
                envs[i].reset(None, obs);
                pending[i] = false;
            } else {
                let ai = [0, 1, 2, 3].map(|k| a[4 * i + k] as f64);
                let s = envs[i].step(&ai, obs);
                (r[i], te[i], tr[i]) = (s.reward, s.terminated, s.truncated);
                pending[i] = s.terminated || s.truncated;
            }
        }
        out.push((o, r, te, tr));
    }
    out
}

#[test]
fn the_vector_env_steps_exactly_like_single_envs_with_autoreset() {
    for mode in [ActionMode::RotorSpeeds, ActionMode::AttitudeThrust] {
        let mut c = EnvConfig::new(Task::Recover, mode);
        c.max_episode_steps = 40;
        c.randomization.mass = Some(quad_sim::sampling::Law::Uniform {
            low: 0.8,
            high: 1.2,
        });
        c.noise = quad_model::sensors::SensorConfig {
            velocity: quad_model::sensors::Noise::isotropic(0.05),
            ..quad_model::sensors::SensorConfig::PERFECT
        };
        let n = 150;
        let mut stream = Stream::for_run(1, 2);
        let actions: Vec<Vec<f32>> = (0..200)
            .map(|_| {
                (0..4 * n)
                    .map(|_| (2.0 * stream.unit() - 1.0) as f32)
                    .collect()
            })
            .collect();
        let want = singles(&c, n, 100, &actions);
        let stepped = || {
            let mut v = VecEnv::new(c.clone(), n, 100).unwrap();
            let (mut o, mut r, mut te, mut tr) = (
                vec![0.0f32; n * OBS_DIM],
                vec![0.0; n],
                vec![false; n],
                vec![false; n],
            );
            let mut ends = 0;
            for (a, w) in actions.iter().zip(&want) {
                v.step(a, &mut o, &mut r, &mut te, &mut tr).unwrap();
                assert_eq!(&o, &w.0);
                assert_eq!(&r, &w.1);
                assert_eq!(&te, &w.2);
                assert_eq!(&tr, &w.3);
                ends += te.iter().chain(&tr).filter(|&&b| b).count();
            }
            assert!(ends > n, "{mode:?}: episodes ended and autoreset ({ends})");
        };
        // On the calling thread's own pool, and from inside a rayon pool of
        // one thread (its sub-environments then run in sequence).
        stepped();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        one.install(stepped);
    }
}

/// N single envs with Gymnasium's same-step autoreset by hand: the step,
/// and on an end the last observation kept and a reset at once.
fn singles_same_step(
    c: &EnvConfig,
    n: usize,
    seed: u64,
    actions: &[Vec<f32>],
) -> Vec<(Batch, Vec<Option<Vec<f32>>>)> {
    let mut envs = sub_envs(c, n, seed);
    let mut out = Vec::new();
    for a in actions {
        let (mut o, mut r, mut te, mut tr) = (
            vec![0.0f32; n * OBS_DIM],
            vec![0.0; n],
            vec![false; n],
            vec![false; n],
        );
        let mut finals = vec![None; n];
        for i in 0..n {
            let obs = &mut o[i * OBS_DIM..(i + 1) * OBS_DIM];
            let ai = [0, 1, 2, 3].map(|k| a[4 * i + k] as f64);
            let s = envs[i].step(&ai, obs);
            (r[i], te[i], tr[i]) = (s.reward, s.terminated, s.truncated);
            if s.terminated || s.truncated {
                finals[i] = Some(obs.to_vec());
                envs[i].reset(None, obs);
            }
        }
        out.push(((o, r, te, tr), finals));
    }
    out
}

#[test]
fn the_same_step_autoreset_steps_exactly_like_single_envs_reset_at_once() {
    let mut c = EnvConfig::new(Task::Recover, ActionMode::RotorSpeeds);
    // Long enough for the even envs, rotors at their minimum, to fall to
    // the ground (terminated); the odd ones, random, mostly truncate.
    c.max_episode_steps = 120;
    c.randomization.mass = Some(quad_sim::sampling::Law::Uniform {
        low: 0.8,
        high: 1.2,
    });
    let n = 150;
    let mut stream = Stream::for_run(3, 4);
    let actions: Vec<Vec<f32>> = (0..400)
        .map(|_| {
            (0..4 * n)
                .map(|k| {
                    let random = (2.0 * stream.unit() - 1.0) as f32;
                    if (k / 4) % 2 == 0 { -1.0 } else { random }
                })
                .collect()
        })
        .collect();
    let want = singles_same_step(&c, n, 100, &actions);
    let mut v = VecEnv::new(c, n, 100).unwrap();
    let (mut o, mut f, mut r, mut te, mut tr) = (
        vec![0.0f32; n * OBS_DIM],
        vec![f32::NAN; n * OBS_DIM],
        vec![0.0; n],
        vec![false; n],
        vec![false; n],
    );
    let (mut ends, mut crashes) = (0, 0);
    for (a, (w, finals)) in actions.iter().zip(&want) {
        v.step_same_step(a, &mut o, &mut f, &mut r, &mut te, &mut tr)
            .unwrap();
        assert_eq!(&o, &w.0);
        assert_eq!(&r, &w.1);
        assert_eq!(&te, &w.2);
        assert_eq!(&tr, &w.3);
        for (i, last) in finals.iter().enumerate() {
            if let Some(last) = last {
                assert_eq!(&f[i * OBS_DIM..(i + 1) * OBS_DIM], &last[..]);
            }
        }
        ends += te.iter().chain(&tr).filter(|&&b| b).count();
        crashes += te.iter().filter(|&&b| b).count();
    }
    assert!(
        ends > n && crashes > 0,
        "episodes ended ({ends}, {crashes} terminated)"
    );
}

#[test]
fn a_reset_mask_resets_only_its_sub_environments_and_its_length_is_checked() {
    // Gymnasium's `reset_mask` (issue 28, item 17): the masked envs start
    // a new episode as a fresh reset would; the others keep theirs.
    let c = EnvConfig::new(Task::Recover, ActionMode::RotorSpeeds);
    let mut envs = VecEnv::new(c.clone(), 3, 7).unwrap();
    let mut first = vec![0.0; 3 * OBS_DIM];
    envs.reset(Some(7), &mut first).unwrap();
    let (mut obs, mut r, mut te, mut tr) =
        (vec![0.0; 3 * OBS_DIM], [0.0; 3], [false; 3], [false; 3]);
    let actions = [0.2f32; 3 * 4];
    for _ in 0..10 {
        envs.step(&actions, &mut obs, &mut r, &mut te, &mut tr)
            .unwrap();
    }
    let moved = obs.clone();
    envs.reset_masked(Seeds::From(7), Some(&[false, true, false]), &mut obs)
        .unwrap();
    assert_eq!(obs[..OBS_DIM], moved[..OBS_DIM]);
    assert_eq!(obs[OBS_DIM..2 * OBS_DIM], first[OBS_DIM..2 * OBS_DIM]);
    assert_eq!(obs[2 * OBS_DIM..], moved[2 * OBS_DIM..]);
    let e = envs
        .reset_masked(Seeds::Continue, Some(&[true, false]), &mut obs)
        .unwrap_err()
        .to_string();
    assert!(e.contains("reset_mask") && e.contains("length 3"), "{e}");
}

#[test]
fn a_list_of_seeds_seeds_each_sub_environment_as_a_single_env_is_seeded() {
    // Gymnasium's `reset(seed=[...])` (issue 32, item 7): sub-environment
    // `i` is the single env reset with `seeds[i]`; `None` continues its
    // stream, as an unseeded reset of that env does.
    let c = EnvConfig::new(Task::Recover, ActionMode::RotorSpeeds);
    let mut envs = VecEnv::new(c.clone(), 3, 7).unwrap();
    let mut obs = vec![0.0; 3 * OBS_DIM];
    envs.reset_masked(Seeds::Each(&[Some(40), None, Some(2)]), None, &mut obs)
        .unwrap();
    let single = |seed| {
        let mut env = Env::new(Arc::new(c.clone()), 0).unwrap();
        let mut o = vec![0.0; OBS_DIM];
        env.reset(Some(seed), &mut o);
        o
    };
    assert_eq!(obs[..OBS_DIM], single(40)[..]);
    assert_eq!(obs[2 * OBS_DIM..], single(2)[..]);
    let mut fresh = VecEnv::new(c.clone(), 3, 7).unwrap();
    let mut continued = vec![0.0; 3 * OBS_DIM];
    fresh.reset(None, &mut continued).unwrap();
    assert_eq!(obs[OBS_DIM..2 * OBS_DIM], continued[OBS_DIM..2 * OBS_DIM]);
    let e = envs
        .reset_masked(Seeds::Each(&[Some(1)]), None, &mut obs)
        .unwrap_err()
        .to_string();
    assert!(e.contains("seed") && e.contains("length 3"), "{e}");
}
