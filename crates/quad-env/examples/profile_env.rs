//! RL env steps run N times, for instruction counts (callgrind's counts do
//! not move with the host's load, criterion's wall times do):
//!
//! ```sh
//! cargo build --release -p quad-env --example profile_env
//! valgrind --tool=callgrind target/release/examples/profile_env env 100000
//! valgrind --tool=callgrind target/release/examples/profile_env vec 1000
//! ```
//!
//! `env`: N steps of one hover env with rotor-speed actions (the hover
//! action), resetting at the end of each episode; `vec`: N steps of a
//! 64-env `VecEnv` (next-step autoreset) on one thread. Subtract a run of
//! a small N from a run of a large one for the steps without the set-up.

use std::hint::black_box;
use std::sync::Arc;

use quad_env::{ActionMode, Env, EnvConfig, OBS_DIM, Task, VecEnv};

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "env".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let config = EnvConfig::new(Task::Hover, ActionMode::RotorSpeeds);
    match mode.as_str() {
        "env" => {
            let mut env = Env::new(Arc::new(config), 7).expect("the default config is valid");
            let action = env.hover_action();
            let mut obs = [0f32; OBS_DIM];
            for _ in 0..n {
                let s = env.step(black_box(&action), &mut obs);
                if s.terminated || s.truncated {
                    env.reset(None, &mut obs);
                }
            }
            black_box(obs);
        }
        "vec" => {
            let envs = 64;
            let mut v = VecEnv::new(config, envs, 7).expect("the default config is valid");
            let actions = vec![0.1f32; envs * 4];
            let mut obs = vec![0f32; envs * OBS_DIM];
            let (mut r, mut te, mut tr) = (vec![0.0; envs], vec![false; envs], vec![false; envs]);
            for _ in 0..n {
                v.step(black_box(&actions), &mut obs, &mut r, &mut te, &mut tr)
                    .expect("the buffers have the env's sizes");
            }
            black_box(obs);
        }
        other => {
            eprintln!("profile: unknown mode `{other}`; the modes are env, vec");
            std::process::exit(2);
        }
    }
}
