//! The vector env's threads: a rayon pool per calling thread, with that
//! thread as one of its workers.
//!
//! A parallel iterator started from a thread outside every rayon pool hands
//! its work to the global pool's threads and sleeps until they are done:
//! the caller's core idles through the step, and each step pays for waking
//! a pool thread and then the caller (about 20–40 µs each on this project's
//! 2-core virtual machine, milliseconds at worst). So the first
//! [`VecEnv`](super::VecEnv) call on a thread builds a pool whose worker 0
//! is that thread (`use_current_thread`), sized as rayon sizes its global
//! pool (`RAYON_NUM_THREADS`, else one thread per CPU): a step runs on the
//! caller's core as well, the other workers steal from it, and only they
//! may need waking. A thread that already is a rayon worker (a sweep's, a
//! user's `ThreadPool::install`) steps on its own pool instead.
//!
//! Every rayon call that thread makes afterwards runs on its pool, as it
//! would inside `ThreadPool::install`. The pool's other threads end with
//! the thread; rayon keeps its registry (a few hundred bytes).

use rayon::{ThreadPool, ThreadPoolBuilder};

thread_local! {
    static POOL: Option<ThreadPool> = build();
}

/// The calling thread's pool, or `None` when it already is a rayon worker
/// (or the pool cannot be built: then rayon's global pool serves, as
/// before).
fn build() -> Option<ThreadPool> {
    if rayon::current_thread_index().is_some() {
        return None;
    }
    ThreadPoolBuilder::new()
        .use_current_thread()
        .thread_name(|i| format!("quadsim-env-{i}"))
        .build()
        .ok()
}

/// Runs `op` with the calling thread as a worker of its pool: `op`'s
/// parallel iterators run on this thread and the pool's others.
pub(crate) fn run<R: Send>(op: impl FnOnce() -> R + Send) -> R {
    POOL.with(|pool| match pool {
        Some(pool) => pool.install(op),
        None => op(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh thread becomes worker 0 of its own pool, which has every
    /// thread rayon would give its global pool; a rayon worker keeps its
    /// pool.
    #[test]
    fn the_caller_is_worker_zero_of_its_pool_and_a_worker_keeps_its_own() {
        let want = ThreadPoolBuilder::new()
            .build()
            .unwrap()
            .current_num_threads();
        let (index, threads) = std::thread::spawn(|| {
            run(|| (rayon::current_thread_index(), rayon::current_num_threads()))
        })
        .join()
        .unwrap();
        assert_eq!((index, threads), (Some(0), want));
        let three = ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let inside = three.install(|| run(rayon::current_num_threads));
        assert_eq!(inside, 3, "stepped on the caller's own pool");
    }
}
