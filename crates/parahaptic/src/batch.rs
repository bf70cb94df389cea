//! Batch evaluation over all cores (rayon, behind the default `rayon` feature).
//!
//! Each function maps a slice of inputs to a `Vec` of per-item results in input order. Work is
//! split in chunks of at least [`MIN_CHUNK`] items so that tiny batches stay on one thread.

use crate::design::Device;
use crate::error::Result;
use crate::fk::FkSolution;
use crate::ik::{IkSolution, Reach};
use crate::indices::{LocalIndices, PoseEvaluation};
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

/// Local indices of every pose.
pub fn indices(dev: &Device, poses: &[Pose], nominal_length: f64) -> Vec<Result<LocalIndices>> {
    map(poses, |p| dev.indices(p, nominal_length))
}

/// IK, [G_u^A] and indices of every pose in one pass.
pub fn evaluate(dev: &Device, poses: &[Pose], nominal_length: f64) -> Vec<Result<PoseEvaluation>> {
    map(poses, |p| dev.evaluate(p, nominal_length))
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
