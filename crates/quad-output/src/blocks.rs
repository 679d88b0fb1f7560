//! Formatting rows on worker threads, consuming them in order.
//!
//! Printing shortest round-trip decimals is most of the cost of writing a
//! file, and each row prints independently, so blocks of rows are formatted
//! on `workers` threads while the calling thread hands the finished blocks,
//! in row order, to the file writer. The bytes written do not depend on the
//! number of threads.

use std::ops::Range;
use std::sync::mpsc;
use std::thread;

/// Rows per block.
pub(crate) const BLOCK_ROWS: usize = 512;

/// Number of formatting threads: the available parallelism, at most 4.
pub(crate) fn workers() -> usize {
    thread::available_parallelism().map_or(1, |n| n.get().min(4))
}

/// Calls `format(range, buffer)` for consecutive blocks of `0..n` (of
/// [`BLOCK_ROWS`] rows) and `consume(range, buffer)` for each finished
/// block, in order, stopping at the first error of `consume`. Buffers come
/// from `new_buffer` and are reused; `format` must fill a buffer from
/// scratch (clear it first).
///
/// With one worker, or a single block, everything runs on the calling
/// thread.
pub(crate) fn for_each_block<B, E>(
    n: usize,
    workers: usize,
    new_buffer: impl Fn() -> B + Sync,
    format: impl Fn(Range<usize>, &mut B) + Sync,
    mut consume: impl FnMut(Range<usize>, &B) -> Result<(), E>,
) -> Result<(), E>
where
    B: Send,
{
    let blocks = n.div_ceil(BLOCK_ROWS);
    let range = |k: usize| k * BLOCK_ROWS..((k + 1) * BLOCK_ROWS).min(n);
    if workers <= 1 || blocks <= 1 {
        let mut buffer = new_buffer();
        for k in 0..blocks {
            format(range(k), &mut buffer);
            consume(range(k), &buffer)?;
        }
        return Ok(());
    }
    let workers = workers.min(blocks);
    thread::scope(|scope| {
        let mut full = Vec::with_capacity(workers);
        let mut empty = Vec::with_capacity(workers);
        for w in 0..workers {
            // Worker w formats blocks w, w + workers, ... in order, at most
            // two ahead of the consumer; finished buffers come back to it.
            let (full_tx, full_rx) = mpsc::sync_channel::<B>(2);
            let (empty_tx, empty_rx) = mpsc::channel::<B>();
            full.push(full_rx);
            empty.push(empty_tx);
            let (new_buffer, format) = (&new_buffer, &format);
            scope.spawn(move || {
                for k in (w..blocks).step_by(workers) {
                    let mut buffer = empty_rx.try_recv().unwrap_or_else(|_| new_buffer());
                    format(range(k), &mut buffer);
                    if full_tx.send(buffer).is_err() {
                        return; // the consumer stopped
                    }
                }
            });
        }
        for k in 0..blocks {
            let w = k % workers;
            // NOTE: a worker that panicked drops its sender; the scope
            // re-raises its panic when it joins the threads.
            let Ok(buffer) = full[w].recv() else { break };
            consume(range(k), &buffer)?;
            let _ = empty[w].send(buffer);
        }
        Ok(())
        // Returning drops the receivers: workers still sending stop.
    })
}

#[cfg(test)]
mod tests {
    //! Blocks arrive complete and in order, for any number of workers, and
    //! an error stops the work.

    use super::*;

    #[test]
    fn blocks_arrive_in_order_for_any_worker_count() {
        for n in [0, 1, BLOCK_ROWS - 1, BLOCK_ROWS, 10 * BLOCK_ROWS + 3] {
            for workers in 1..=5 {
                let mut seen = Vec::new();
                for_each_block(
                    n,
                    workers,
                    Vec::new,
                    |range, buffer: &mut Vec<usize>| {
                        buffer.clear();
                        buffer.extend(range);
                    },
                    |range, buffer| {
                        assert_eq!(buffer.as_slice(), range.collect::<Vec<_>>().as_slice());
                        seen.extend_from_slice(buffer);
                        Ok::<(), ()>(())
                    },
                )
                .unwrap();
                assert_eq!(
                    seen,
                    (0..n).collect::<Vec<_>>(),
                    "n = {n}, workers = {workers}"
                );
            }
        }
    }

    #[test]
    fn an_error_stops_the_consumer() {
        let mut consumed = 0;
        let result = for_each_block(
            20 * BLOCK_ROWS,
            3,
            || 0usize,
            |range, buffer| *buffer = range.start,
            |_, _| {
                consumed += 1;
                if consumed == 4 {
                    Err("full disk")
                } else {
                    Ok(())
                }
            },
        );
        assert_eq!(result, Err("full disk"));
        assert_eq!(consumed, 4);
    }
}
