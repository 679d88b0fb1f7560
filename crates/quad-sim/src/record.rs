//! Where the closed loop's rows go: a [`Recorder`] takes each logged row as
//! the run produces it. The [`Log`](crate::Log) keeps them (for the files
//! and the Python arrays); the [`Evaluator`](crate::evaluation::Evaluator)
//! folds them into metrics and pass criteria without keeping them (a sweep
//! needs no log); a pair does both.

/// Takes the rows of a run, in time order. Called from the per-step loop:
/// implementations must not allocate once warmed up, do I/O or format
/// strings.
pub trait Recorder {
    /// One logged row, `layout.width()` values in row-index order (see
    /// [`crate::channels`]).
    fn record(&mut self, row: &[f64]);
}

/// No recorder: a run without a watcher.
impl Recorder for () {
    #[inline(always)]
    fn record(&mut self, _row: &[f64]) {}
}

impl<A: Recorder, B: Recorder> Recorder for (A, B) {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        self.0.record(row);
        self.1.record(row);
    }
}

impl<R: Recorder + ?Sized> Recorder for &mut R {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        (**self).record(row);
    }
}
