//! The rayon layer (behind the default `rayon` feature): output rows split for a parallel fill
//! ([`OutRows`], [`fill_rows`]) and parallel maps ([`map`], [`map_chunked`]). Every batch form of
//! [`crate::batch`] and the analyses of [`crate::analysis`] run through it; it knows nothing of
//! the device.

/// Smallest number of items handed to one rayon task (a multiple of the lane width, [`crate::kernel::LANES`]).
pub const MIN_CHUNK: usize = 256;

/// Output rows that can be split in two at a row, for the parallel fill: a mutable slice with
/// one item per pose, or a struct or tuple of such slices of equal length.
pub trait OutRows: Send + Sized {
    /// Number of rows.
    fn rows(&self) -> usize;
    /// Rows `..mid` and `mid..`.
    fn split_rows(self, mid: usize) -> (Self, Self);
}

impl<T: Send> OutRows for &mut [T] {
    fn rows(&self) -> usize {
        self.len()
    }
    fn split_rows(self, mid: usize) -> (Self, Self) {
        self.split_at_mut(mid)
    }
}

impl<A: OutRows, B: OutRows> OutRows for (A, B) {
    fn rows(&self) -> usize {
        self.0.rows()
    }
    fn split_rows(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_rows(mid);
        let (b0, b1) = self.1.split_rows(mid);
        ((a0, b0), (a1, b1))
    }
}

/// [`OutRows`] for a struct whose fields are all `&mut [T]` of one row per pose.
macro_rules! out_rows {
    ($name:ident { $first:ident $(, $field:ident)* }) => {
        impl $crate::par::OutRows for $name<'_> {
            fn rows(&self) -> usize {
                self.$first.len()
            }
            fn split_rows(self, mid: usize) -> (Self, Self) {
                let ($first, rest) = self.$first.split_at_mut(mid);
                let mut a = $name { $first, $($field: &mut [],)* };
                let mut b = $name { $first: rest, $($field: &mut [],)* };
                $(
                    let (x, y) = self.$field.split_at_mut(mid);
                    a.$field = x;
                    b.$field = y;
                )*
                (a, b)
            }
        }
        impl $name<'_> {
            /// Panics unless every field has `n` rows.
            fn check(&self, n: usize) {
                assert_eq!(self.$first.len(), n, concat!(stringify!($first), ": one row per input"));
                $(assert_eq!(self.$field.len(), n, concat!(stringify!($field), ": one row per input"));)*
            }
        }
    };
}
pub(crate) use out_rows;

/// Run `fill(start, rows)` over the rows of `out` (row k of `out` is input `start + k`), in
/// parallel chunks of at least [`MIN_CHUNK`] rows when the `rayon` feature is on.
pub fn fill_rows<O, F>(out: O, fill: F)
where
    O: OutRows,
    F: Fn(usize, O) + Sync,
{
    fill_rows_at(0, out, &fill)
}

fn fill_rows_at<O, F>(start: usize, out: O, fill: &F)
where
    O: OutRows,
    F: Fn(usize, O) + Sync,
{
    let n = out.rows();
    #[cfg(feature = "rayon")]
    if n >= 2 * MIN_CHUNK {
        // Split on a chunk boundary, so that lane groups stay whole.
        let mid = (n / 2 / MIN_CHUNK) * MIN_CHUNK;
        let (a, b) = out.split_rows(mid);
        rayon::join(
            || fill_rows_at(start, a, fill),
            || fill_rows_at(start + mid, b, fill),
        );
        return;
    }
    if n > 0 {
        fill(start, out)
    }
}

/// Map `f` over `items`, in parallel when the `rayon` feature is on.
pub fn map<T, U, F>(items: &[T], f: F) -> Vec<U>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> U + Sync + Send,
{
    map_chunked(items, MIN_CHUNK, f)
}

/// Like [`map`], with a caller-chosen minimum chunk (for items that are each expensive).
pub fn map_chunked<T, U, F>(items: &[T], min_len: usize, f: F) -> Vec<U>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> U + Sync + Send,
{
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        items
            .par_iter()
            .with_min_len(min_len.max(1))
            .map(f)
            .collect()
    }
    #[cfg(not(feature = "rayon"))]
    {
        let _ = min_len;
        items.iter().map(f).collect()
    }
}
