//! Batch evaluation over all cores (rayon, behind the default `rayon` feature).
//!
//! Each function maps a slice of inputs to a `Vec` of per-item results in input order. Work is
//! split in chunks of at least [`MIN_CHUNK`] items so that tiny batches stay on one thread.

use crate::design::Device;
use crate::error::Result;
use crate::fk::FkSolution;
use crate::ik::{IkSolution, Reach};
use crate::indices::{LocalIndices, PoseEvaluation, PoseSummary};
use crate::lanes;
use crate::pose::Pose;
use nalgebra::Matrix6;

/// Smallest number of items handed to one rayon task.
pub const MIN_CHUNK: usize = 256;

/// Map `f` over `items`, in parallel when the `rayon` feature is on.
pub fn map<T, U, F>(items: &[T], f: F) -> Vec<U>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> U + Sync + Send,
{
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        items.par_iter().with_min_len(MIN_CHUNK).map(f).collect()
    }
    #[cfg(not(feature = "rayon"))]
    {
        items.iter().map(f).collect()
    }
}

/// Inverse kinematics and per-chain reachability of every pose.
pub fn ik(dev: &Device, poses: &[Pose]) -> Vec<(Result<IkSolution>, Reach)> {
    map(poses, |p| match dev.ik(p) {
        Ok(s) => (Ok(s), [[true; 2]; 3]),
        Err(e) => (Err(e), dev.reach(p)),
    })
}

/// [G_u^A] of every pose.
pub fn g_u_a(dev: &Device, poses: &[Pose]) -> Vec<Result<Matrix6<f64>>> {
    map(poses, |p| dev.ik(p).and_then(|s| dev.g_u_a(p, &s)))
}

/// Local indices of every pose (four poses per SIMD lane group, [`crate::lanes`]).
pub fn indices(dev: &Device, poses: &[Pose], nominal_length: f64) -> Vec<Result<LocalIndices>> {
    let mut out = vec![Ok(LocalIndices::default()); poses.len()];
    summarize_into(dev, poses, nominal_length, &mut out, 1, |r, slot| {
        slot[0] = r.map(|e| e.indices)
    });
    out
}

/// IK, [G_u^A] and indices of every pose in one pass (four poses per SIMD lane group,
/// [`crate::lanes`]; the same results as [`Device::evaluate`] to rounding).
pub fn evaluate(dev: &Device, poses: &[Pose], nominal_length: f64) -> Vec<Result<PoseEvaluation>> {
    // Every slot is overwritten; the placeholder only sizes the Vec once.
    let mut out = vec![Err(crate::Error::Singular { det: f64::NAN }); poses.len()];
    in_chunks(poses, &mut out, 1, |p, o| {
        lanes::evaluate_each(dev, p, nominal_length, |k, r| o[k] = r);
    });
    out
}

/// Summarise every pose ([`PoseSummary`]: q_A, [G_u^A], det, indices; four poses per SIMD lane
/// group) in parallel and let `f(result, slot)` fill pose k's `width` consecutive items
/// `out[k·width..(k+1)·width]` (a row of a table, or one item): for callers that keep only
/// part of each.
///
/// # Panics
/// If `out.len() != poses.len() * width` (a caller's bug, not an input error).
pub fn summarize_into<T, F>(
    dev: &Device,
    poses: &[Pose],
    nominal_length: f64,
    out: &mut [T],
    width: usize,
    f: F,
) where
    T: Send,
    F: Fn(Result<PoseSummary>, &mut [T]) + Sync,
{
    in_chunks(poses, out, width, |p, o| {
        lanes::summarize_each(dev, p, nominal_length, |k, r| {
            f(r, &mut o[k * width..(k + 1) * width])
        });
    });
}

/// Run `fill(poses chunk, its output slots)` over chunks of [`MIN_CHUNK`] poses and their
/// `width`-item output slots, in parallel when the `rayon` feature is on.
fn in_chunks<T, F>(poses: &[Pose], out: &mut [T], width: usize, fill: F)
where
    T: Send,
    F: Fn(&[Pose], &mut [T]) + Sync,
{
    assert_eq!(
        out.len(),
        poses.len() * width,
        "width output slots per pose"
    );
    if width == 0 || poses.is_empty() {
        return;
    }
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        out.par_chunks_mut(MIN_CHUNK * width)
            .zip(poses.par_chunks(MIN_CHUNK))
            .for_each(|(o, p)| fill(p, o));
    }
    #[cfg(not(feature = "rayon"))]
    {
        fill(poses, out);
    }
}

/// Forward kinematics with sensors of every (q_A, θ5) pair.
pub fn fk(dev: &Device, inputs: &[([f64; 6], [f64; 3])]) -> Vec<Result<FkSolution>> {
    map(inputs, |(q, t5)| dev.fk(q, t5))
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
