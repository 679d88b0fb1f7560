//! Many environments stepped at once on every core, with Gymnasium 1.x's
//! default autoreset (next step, [`VecEnv::step`]) or its same-step
//! autoreset ([`VecEnv::step_same_step`], the semantics of
//! Stable-Baselines3's vector envs).

use std::sync::Arc;

use rayon::prelude::*;

use super::ACTION_DIM;
use super::config::{EnvConfig, EnvError};
use super::observation::OBS_DIM;
use super::pool;
use super::single::Env;

/// Sub-environments per rayon task: enough work to amortise the task.
const MIN_ENVS_PER_TASK: usize = 64;

/// `n` environments of one configuration. Sub-environment `i` is seeded
/// with `seed + i` (wrapping), as Gymnasium's vector envs seed theirs, so
/// it is the same env as a single [`Env`] seeded so.
pub struct VecEnv {
    envs: Vec<Env>,
    /// The env ended an episode on the last step and resets on the next.
    pending: Vec<bool>,
}

/// The seeds of a [`VecEnv::reset_masked`], as Gymnasium's vector envs
/// take them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Seeds<'a> {
    /// Every sub-environment continues its own stream (`seed=None`).
    Continue,
    /// Sub-environment `i` is reseeded with `seed + i`, wrapping (an int
    /// `seed`).
    From(u64),
    /// Sub-environment `i` with `seeds[i]`, `None` continuing its stream (a
    /// list `seed`, one per sub-environment).
    Each(&'a [Option<u64>]),
}

impl Seeds<'_> {
    /// The seed of sub-environment `i` (`None`: it continues).
    fn of(&self, i: usize) -> Option<u64> {
        match self {
            Seeds::Continue => None,
            Seeds::From(seed) => Some(seed.wrapping_add(i as u64)),
            Seeds::Each(seeds) => seeds[i],
        }
    }
}

impl From<Option<u64>> for Seeds<'_> {
    fn from(seed: Option<u64>) -> Self {
        seed.map_or(Seeds::Continue, Seeds::From)
    }
}

/// A buffer of the wrong length.
fn check_len(what: &str, got: usize, want: usize) -> Result<(), EnvError> {
    if got == want {
        Ok(())
    } else {
        Err(EnvError::new(
            what,
            format!("length {got}"),
            format!("must have length {want}"),
        ))
    }
}

impl VecEnv {
    /// `num_envs` (≥ 1) environments of `config`, sub-environment `i`
    /// seeded with `seed + i`.
    pub fn new(config: EnvConfig, num_envs: usize, seed: u64) -> Result<Self, EnvError> {
        if num_envs == 0 {
            return Err(EnvError::new("num_envs", 0, "must be at least 1"));
        }
        config.validate()?;
        let config = Arc::new(config);
        let envs = (0..num_envs)
            .map(|i| Env::new(Arc::clone(&config), seed.wrapping_add(i as u64)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            pending: vec![false; num_envs],
            envs,
        })
    }

    /// The number of sub-environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Never: a `VecEnv` has at least one sub-environment.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The sub-environments.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Resets every sub-environment, writing the observations into `obs`
    /// (`len × OBS_DIM`, row-major). `Some(seed)` reseeds sub-environment `i`
    /// with `seed + i`; `None` continues each one's stream.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), EnvError> {
        self.reset_masked(Seeds::from(seed), None, obs)
    }

    /// [`VecEnv::reset`] of the sub-environments where `mask` (`len`
    /// flags; `None`: all) is true, Gymnasium's `reset_mask`: the others
    /// keep their episodes and their rows of `obs` are untouched; `seeds`
    /// as [`Seeds`] says.
    pub fn reset_masked(
        &mut self,
        seeds: Seeds<'_>,
        mask: Option<&[bool]>,
        obs: &mut [f32],
    ) -> Result<(), EnvError> {
        check_len("observations", obs.len(), self.len() * OBS_DIM)?;
        if let Some(mask) = mask {
            check_len("reset_mask", mask.len(), self.len())?;
        }
        if let Seeds::Each(each) = seeds {
            check_len("seed", each.len(), self.len())?;
        }
        let (envs, pending) = (&mut self.envs, &mut self.pending);
        pool::run(|| {
            envs.par_iter_mut()
                .zip(pending.par_iter_mut())
                .zip(obs.par_chunks_mut(OBS_DIM))
                .enumerate()
                .with_min_len(MIN_ENVS_PER_TASK)
                .for_each(|(i, ((env, pending), o))| {
                    if mask.is_none_or(|m| m[i]) {
                        env.reset(seeds.of(i), o);
                        *pending = false;
                    }
                })
        });
        Ok(())
    }

    /// The lengths of a step's buffers for [`VecEnv::len`] sub-environments.
    fn check_step(
        &self,
        actions: &[f32],
        obs: &[f32],
        rewards: &[f64],
        terminated: &[bool],
        truncated: &[bool],
    ) -> Result<(), EnvError> {
        let n = self.len();
        check_len("actions", actions.len(), n * ACTION_DIM)?;
        check_len("observations", obs.len(), n * OBS_DIM)?;
        check_len("rewards", rewards.len(), n)?;
        check_len("terminations", terminated.len(), n)?;
        check_len("truncations", truncated.len(), n)
    }

    /// One step of every sub-environment with `actions` (`len × 4`,
    /// row-major), writing observations (`len × OBS_DIM`), rewards and the
    /// terminated and truncated flags (`len` each). A sub-environment whose
    /// episode ended on the previous step ignores its action and resets
    /// instead (observation of the new episode, reward 0, both flags
    /// false): Gymnasium's `AutoresetMode.NEXT_STEP`.
    pub fn step(
        &mut self,
        actions: &[f32],
        obs: &mut [f32],
        rewards: &mut [f64],
        terminated: &mut [bool],
        truncated: &mut [bool],
    ) -> Result<(), EnvError> {
        self.check_step(actions, obs, rewards, terminated, truncated)?;
        let (envs, pending) = (&mut self.envs, &mut self.pending);
        pool::run(|| {
            envs.par_iter_mut()
                .zip(pending.par_iter_mut())
                .zip(actions.par_chunks(ACTION_DIM))
                .zip(obs.par_chunks_mut(OBS_DIM))
                .zip(rewards.par_iter_mut())
                .zip(terminated.par_iter_mut())
                .zip(truncated.par_iter_mut())
                .with_min_len(MIN_ENVS_PER_TASK)
                .for_each(|((((((env, pending), a), o), r), term), trunc)| {
                    if *pending {
                        env.reset(None, o);
                        *pending = false;
                        *r = 0.0;
                        *term = false;
                        *trunc = false;
                    } else {
                        let a = [a[0] as f64, a[1] as f64, a[2] as f64, a[3] as f64];
                        let s = env.step(&a, o);
                        *r = s.reward;
                        *term = s.terminated;
                        *trunc = s.truncated;
                        *pending = s.terminated || s.truncated;
                    }
                })
        });
        Ok(())
    }

    /// One step of every sub-environment with Gymnasium's
    /// `AutoresetMode.SAME_STEP` (and Stable-Baselines3's `VecEnv`): a
    /// sub-environment whose episode ends on this step writes its last
    /// observation into its row of `final_obs` (`len × OBS_DIM`), resets at
    /// once and writes the first observation of its next episode into `obs`;
    /// its reward and flags are those of the step that ended. Rows of
    /// `final_obs` of sub-environments that did not end are left as they
    /// were. The episodes are those of [`VecEnv::step`] without its reset
    /// steps (the same streams). Do not mix the two on one `VecEnv` without
    /// a [`VecEnv::reset`] between: a pending next-step reset is done here
    /// first, before the step.
    pub fn step_same_step(
        &mut self,
        actions: &[f32],
        obs: &mut [f32],
        final_obs: &mut [f32],
        rewards: &mut [f64],
        terminated: &mut [bool],
        truncated: &mut [bool],
    ) -> Result<(), EnvError> {
        self.check_step(actions, obs, rewards, terminated, truncated)?;
        check_len("final observations", final_obs.len(), self.len() * OBS_DIM)?;
        let (envs, pending) = (&mut self.envs, &mut self.pending);
        pool::run(|| {
            envs.par_iter_mut()
                .zip(pending.par_iter_mut())
                .zip(actions.par_chunks(ACTION_DIM))
                .zip(obs.par_chunks_mut(OBS_DIM))
                .zip(final_obs.par_chunks_mut(OBS_DIM))
                .zip(rewards.par_iter_mut())
                .zip(terminated.par_iter_mut())
                .zip(truncated.par_iter_mut())
                .with_min_len(MIN_ENVS_PER_TASK)
                .for_each(|(((((((env, pending), a), o), f), r), term), trunc)| {
                    if *pending {
                        env.reset(None, o);
                        *pending = false;
                    }
                    let a = [a[0] as f64, a[1] as f64, a[2] as f64, a[3] as f64];
                    let s = env.step(&a, o);
                    *r = s.reward;
                    *term = s.terminated;
                    *trunc = s.truncated;
                    if s.terminated || s.truncated {
                        f.copy_from_slice(o);
                        env.reset(None, o);
                    }
                })
        });
        Ok(())
    }
}
