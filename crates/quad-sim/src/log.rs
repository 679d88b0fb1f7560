//! The log of a run: one row of every channel of its [`Layout`] per logged
//! step, stored in chunks of [`CHUNK_ROWS`] rows.

use std::ops::Range;
use std::sync::Mutex;

use crate::channels::Layout;
use crate::record::Recorder;

/// Rows per chunk of a [`Log`] (a power of two; 4096 rows of the
/// sliding-mode controller's ~60 channels are about 2 MB).
pub const CHUNK_ROWS: usize = 4096;

/// Rows of a run, in time order, `layout.width()` values each (row indices
/// of [`crate::channels`]).
///
/// Memory: the log grows a chunk of [`CHUNK_ROWS`] rows at a time as rows
/// arrive ([`Log::new`]), so a run never reserves its whole length up front
/// and its memory is that of the rows logged so far; recording allocates
/// once per chunk. [`Log::with_capacity`] reserves the chunks for a number
/// of rows at once, for a caller that wants no allocation while recording
/// (the allocation test, benchmarks). A chunk that cannot be allocated (the
/// memory is exhausted, `ulimit -v`) is not an abort: the log stops
/// keeping rows and says so ([`Log::out_of_memory`]), for its front end to
/// report.
#[derive(Clone, Debug)]
pub struct Log {
    layout: Layout,
    /// Full chunks of `CHUNK_ROWS` rows, then the last one, partly filled;
    /// chunks reserved beyond it are empty.
    chunks: Vec<Vec<f64>>,
    len: usize,
    /// Rows that arrived after a chunk could not be allocated.
    dropped: usize,
}

/// Chunks of dropped logs, kept for the next log of the process (at most
/// [`SPARE_BYTES`]): a process that flies run after run (Python, the
/// benchmarks) reuses its memory instead of faulting in fresh pages for
/// every log.
// NOTE: without it, glibc gave every finished log's chunks back to the
// system (the freed heap top exceeds its trim threshold, twice the largest
// freed block, when a log has more than two chunks) and the next run
// touched them again: 35,000 page faults and 1.7x the wall time over 30
// runs of `examples/profile fly`, where the log reserved in one block (the
// threshold adapting to it) was reused whole.
static SPARE: Mutex<Vec<Vec<f64>>> = Mutex::new(Vec::new());

/// Most bytes of spare chunks the log keeps for the next log of the
/// process.
pub const SPARE_BYTES: usize = 64 << 20;

/// A spare chunk that holds `len` values, if one is kept.
fn spare_chunk(len: usize) -> Option<Vec<f64>> {
    let mut spare = SPARE.lock().ok()?;
    let i = spare.iter().rposition(|c| c.capacity() >= len)?;
    Some(spare.swap_remove(i))
}

impl Drop for Log {
    fn drop(&mut self) {
        let Ok(mut spare) = SPARE.lock() else {
            return;
        };
        let bytes = |c: &Vec<f64>| c.capacity() * std::mem::size_of::<f64>();
        let mut kept: usize = spare.iter().map(bytes).sum();
        for mut chunk in self.chunks.drain(..) {
            if kept + bytes(&chunk) > SPARE_BYTES || spare.try_reserve(1).is_err() {
                break;
            }
            kept += bytes(&chunk);
            chunk.clear();
            spare.push(chunk);
        }
    }
}

/// Two logs are equal when they hold the same rows of the same layout,
/// however their memory was reserved.
impl PartialEq for Log {
    fn eq(&self, other: &Self) -> bool {
        self.layout == other.layout
            && self.len == other.len
            && self.dropped == other.dropped
            && self.chunks().eq(other.chunks())
    }
}

/// The log could not keep every row: a chunk of [`CHUNK_ROWS`] rows could
/// not be allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutOfMemory {
    /// Rows kept (the first ones of the run).
    pub kept: usize,
    /// Rows that came after and were not kept.
    pub dropped: usize,
    /// Bytes of the chunk that could not be allocated.
    pub chunk_bytes: usize,
}

impl Log {
    /// An empty log of rows laid out as `layout`, growing a chunk at a time.
    pub fn new(layout: Layout) -> Self {
        Self {
            layout,
            chunks: Vec::new(),
            len: 0,
            dropped: 0,
        }
    }

    /// An empty log of rows laid out as `layout`, with the chunks for `rows`
    /// rows reserved now, so that recording that many allocates nothing.
    pub fn with_capacity(layout: Layout, rows: usize) -> Self {
        let mut log = Self::new(layout);
        let chunks = rows.div_ceil(CHUNK_ROWS);
        log.chunks.reserve_exact(chunks);
        let len = CHUNK_ROWS * layout.width();
        for _ in 0..chunks {
            let chunk = spare_chunk(len).unwrap_or_else(|| Vec::with_capacity(len));
            log.chunks.push(chunk);
        }
        log
    }

    /// The channels of each row.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Appends a row. Allocates only when it starts a chunk that was not
    /// reserved; when that allocation fails the row (and every later one)
    /// is dropped and counted ([`Log::out_of_memory`]).
    ///
    /// # Panics
    ///
    /// When `row` is not `layout().width()` values long.
    #[inline]
    pub fn push(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.layout.width(), "a row of the wrong width");
        if self.dropped > 0 {
            self.dropped += 1;
            return;
        }
        let chunk = self.len / CHUNK_ROWS;
        if chunk == self.chunks.len() && !self.grow() {
            self.dropped = 1;
            return;
        }
        self.chunks[chunk].extend_from_slice(row);
        self.len += 1;
    }

    /// Adds a chunk, `false` when its memory cannot be had.
    #[cold]
    fn grow(&mut self) -> bool {
        let mut chunk = spare_chunk(self.chunk_len()).unwrap_or_default();
        if chunk.try_reserve_exact(self.chunk_len()).is_err() || self.chunks.try_reserve(1).is_err()
        {
            return false;
        }
        self.chunks.push(chunk);
        true
    }

    /// Values per chunk.
    fn chunk_len(&self) -> usize {
        CHUNK_ROWS * self.layout.width()
    }

    /// `Some` when rows were dropped because memory ran out: how many were
    /// kept and dropped.
    pub fn out_of_memory(&self) -> Option<OutOfMemory> {
        (self.dropped > 0).then(|| OutOfMemory {
            kept: self.len,
            dropped: self.dropped,
            chunk_bytes: self.chunk_len() * std::mem::size_of::<f64>(),
        })
    }

    /// The rows, in time order.
    pub fn rows(&self) -> Rows<'_> {
        self.rows_in(0..self.len)
    }

    /// Rows `range` (clamped to the log), in time order.
    pub fn rows_in(&self, range: Range<usize>) -> Rows<'_> {
        let end = range.end.min(self.len);
        Rows {
            log: self,
            next: range.start.min(end),
            end,
        }
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        (i < self.len).then(|| self.row_unchecked(i))
    }

    #[inline]
    fn row_unchecked(&self, i: usize) -> &[f64] {
        let w = self.layout.width();
        let start = (i % CHUNK_ROWS) * w;
        &self.chunks[i / CHUNK_ROWS][start..start + w]
    }

    /// The last row.
    pub fn last(&self) -> Option<&[f64]> {
        self.len.checked_sub(1).map(|i| self.row_unchecked(i))
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no row was logged.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The rows as consecutive row-major slices (each a whole number of
    /// rows, at most [`CHUNK_ROWS`]), in row-index order (not file order:
    /// see [`Layout::file_order`]).
    pub fn chunks(&self) -> impl Iterator<Item = &[f64]> + '_ {
        self.chunks
            .iter()
            .map(Vec::as_slice)
            .take_while(|c| !c.is_empty())
    }

    /// One channel over time, by row index (see the constants in
    /// [`crate::channels`]).
    pub fn column(&self, index: usize) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.rows().map(move |r| r[index])
    }

    /// One channel over time, by name; `None` for a name the layout does not
    /// have.
    pub fn column_by_name(&self, name: &str) -> Option<Vec<f64>> {
        self.layout.index_of(name).map(|i| self.column(i).collect())
    }
}

/// Rows of a [`Log`], in time order ([`Log::rows`], [`Log::rows_in`]).
#[derive(Clone, Debug)]
pub struct Rows<'a> {
    log: &'a Log,
    next: usize,
    end: usize,
}

impl<'a> Iterator for Rows<'a> {
    type Item = &'a [f64];

    #[inline]
    fn next(&mut self) -> Option<&'a [f64]> {
        if self.next < self.end {
            self.next += 1;
            Some(self.log.row_unchecked(self.next - 1))
        } else {
            None
        }
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.end - self.next;
        (n, Some(n))
    }

    fn nth(&mut self, n: usize) -> Option<&'a [f64]> {
        self.next = self.next.saturating_add(n).min(self.end);
        self.next()
    }
}

impl DoubleEndedIterator for Rows<'_> {
    fn next_back(&mut self) -> Option<Self::Item> {
        if self.next < self.end {
            self.end -= 1;
            Some(self.log.row_unchecked(self.end))
        } else {
            None
        }
    }
}

impl ExactSizeIterator for Rows<'_> {}

impl Recorder for Log {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        self.push(row);
    }
}

#[cfg(test)]
mod tests {
    //! The log grows a chunk at a time and reads back every row in order,
    //! whether reserved up front or not.

    use super::*;

    fn row(i: usize, width: usize) -> Vec<f64> {
        (0..width).map(|k| (i * 1000 + k) as f64).collect()
    }

    #[test]
    fn rows_read_back_in_order_across_chunks_however_reserved() {
        let layout = Layout::new(&[]);
        let w = layout.width();
        let n = 2 * CHUNK_ROWS + 7;
        let mut grown = Log::new(layout);
        let mut reserved = Log::with_capacity(layout, n);
        for i in 0..n {
            grown.push(&row(i, w));
            reserved.push(&row(i, w));
        }
        assert_eq!(grown, reserved);
        assert_eq!(grown.len(), n);
        assert_eq!(grown.chunks.len(), 3, "chunks added as rows came");
        for (i, r) in grown.rows().enumerate() {
            assert_eq!(r, row(i, w).as_slice());
        }
        assert_eq!(grown.rows().len(), n);
        assert_eq!(
            grown.row(CHUNK_ROWS).unwrap(),
            row(CHUNK_ROWS, w).as_slice()
        );
        assert_eq!(grown.last().unwrap(), row(n - 1, w).as_slice());
        assert_eq!(grown.rows().next_back(), grown.last());
        assert_eq!(grown.row(n), None);
        let middle: Vec<&[f64]> = grown.rows_in(CHUNK_ROWS - 1..CHUNK_ROWS + 1).collect();
        assert_eq!(middle, [row(CHUNK_ROWS - 1, w), row(CHUNK_ROWS, w)]);
        let flat: Vec<f64> = grown.chunks().flatten().copied().collect();
        assert_eq!(flat.len(), n * w);
        assert_eq!(grown.column(0).nth(5), Some(5000.0));
        assert_eq!(grown.out_of_memory(), None);
        let empty = Log::with_capacity(layout, 10);
        assert_eq!(empty.chunks().count(), 0);
        assert_eq!(empty, Log::new(layout));
    }
}
