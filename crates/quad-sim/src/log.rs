//! The log of a run: one row of every channel of its [`Layout`] per logged
//! step, stored flat.

use crate::channels::Layout;
use crate::record::Recorder;

/// Rows of a run, in time order, `layout.width()` values each (row indices
/// of [`crate::channels`]). Memory is reserved before the run starts so
/// that recording rows in the per-step loop never allocates.
#[derive(Clone, Debug, PartialEq)]
pub struct Log {
    layout: Layout,
    data: Vec<f64>,
}

impl Log {
    /// An empty log of rows laid out as `layout`, with room for `rows` rows.
    pub fn with_capacity(layout: Layout, rows: usize) -> Self {
        Self {
            layout,
            data: Vec::with_capacity(rows.saturating_mul(layout.width())),
        }
    }

    /// The channels of each row.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Appends a row. Does not allocate while `len() < capacity`.
    ///
    /// # Panics
    ///
    /// When `row` is not `layout().width()` values long.
    #[inline]
    pub fn push(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.layout.width(), "a row of the wrong width");
        self.data.extend_from_slice(row);
    }

    /// The rows, in time order.
    pub fn rows(&self) -> std::slice::ChunksExact<'_, f64> {
        self.data.chunks_exact(self.layout.width())
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        self.rows().nth(i)
    }

    /// The last row.
    pub fn last(&self) -> Option<&[f64]> {
        let w = self.layout.width();
        self.data
            .len()
            .checked_sub(w)
            .map(|start| &self.data[start..])
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.len() / self.layout.width()
    }

    /// True when no row was logged.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The rows as one row-major `len() x width` slice, in row-index order
    /// (not file order: see [`Layout::file_order`]).
    pub fn as_flat(&self) -> &[f64] {
        &self.data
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

impl Recorder for Log {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        self.push(row);
    }
}
