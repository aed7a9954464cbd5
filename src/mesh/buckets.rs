//! Grouping by a vertex index without hashing: a counting sort puts items into one bucket per
//! vertex (linear: the index is bounded by the vertex count), and each bucket is then sorted by
//! the rest of its key. Keys built from a file cannot make a bucket sort slow the way colliding
//! keys make a hash table slow; a bucket holding everything (a fan around one vertex) is one
//! O(n log n) sort. Each key carries an index, so the order is fully determined.

use rayon::prelude::*;

/// Sorts each bucket `keys[start[v]..start[v + 1]]`, in parallel: the keys are cut at bucket
/// boundaries into pieces of about equal size (the result does not depend on the cut).
pub(crate) fn sort_buckets<T: Ord + Send>(start: &[usize], keys: &mut [T]) {
    let (buckets, total) = (start.len() - 1, keys.len());
    let pieces = 4 * rayon::current_num_threads();
    let mut work = Vec::with_capacity(pieces + 1);
    let (mut rest, mut taken, mut v) = (keys, 0, 0);
    for k in 1..=pieces {
        let first = v;
        let goal = total * k / pieces;
        while v < buckets && start[v + 1] <= goal {
            v += 1;
        }
        let (piece, tail) = std::mem::take(&mut rest).split_at_mut(start[v] - taken);
        (rest, taken) = (tail, start[v]);
        work.push((piece, first..v));
    }
    work.push((rest, v..buckets));
    work.into_par_iter().for_each(|(piece, range)| {
        let offset = start[range.start];
        for b in range {
            piece[start[b] - offset..start[b + 1] - offset].sort_unstable();
        }
    });
}
