//! The log of a run: one row of every channel per logged step.

use crate::channels::{self, COUNT};

/// One logged step: every channel of [`channels::CHANNELS`], in column order.
pub type Row = [f64; COUNT];

/// Rows of a run, in time order. Memory is reserved before the run starts so
/// that pushing rows in the per-step loop never allocates.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    rows: Vec<Row>,
}

impl Log {
    /// An empty log with room for `capacity` rows.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            rows: Vec::with_capacity(capacity),
        }
    }

    /// Appends a row. Does not allocate while `len() < capacity`.
    #[inline]
    pub fn push(&mut self, row: Row) {
        self.rows.push(row);
    }

    /// The rows, in time order.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when no row was logged.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The rows as one row-major `len() x COUNT` slice of f64.
    pub fn as_flat(&self) -> &[f64] {
        self.rows.as_flattened()
    }

    /// One channel over time, by column index (see the constants in
    /// [`channels`]).
    pub fn column(&self, index: usize) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.rows.iter().map(move |r| r[index])
    }

    /// One channel over time, by name; `None` for an unknown name.
    pub fn column_by_name(&self, name: &str) -> Option<Vec<f64>> {
        channels::index_of(name).map(|i| self.column(i).collect())
    }
}
