//! Grouping by a vertex index without hashing: a counting sort puts items into one bucket per
//! vertex (linear: the index is bounded by the vertex count), and each bucket is then sorted by
//! the rest of its key. Keys built from a file cannot make a bucket sort slow the way colliding
//! keys make a hash table slow; a bucket holding everything (a fan around one vertex) is one
//! O(n log n) sort. Each key carries an index, so the order is fully determined.

use rayon::prelude::*;

/// The items of `items()` (each a bucket in `0..buckets` and a key) grouped by bucket: bucket `b`
/// is `keys[start[b]..start[b + 1]]`, sorted. `items` is called twice, to count and to fill.
pub(crate) fn bucket_sort<T, I>(buckets: usize, items: impl Fn() -> I) -> (Vec<usize>, Vec<T>)
where
    T: Ord + Send + Copy + Default,
    I: Iterator<Item = (usize, T)>,
{
    // Counts at `b + 2`, so that after the prefix sum `start[b + 1]` is bucket `b`'s first slot,
    // and after filling (each bucket's cursor moved to its end) `start[b]` is.
    let mut start = vec![0usize; buckets + 2];
    for (b, _) in items() {
        start[b + 2] += 1;
    }
    for v in 2..start.len() {
        start[v] += start[v - 1];
    }
    let mut keys = vec![T::default(); start[buckets + 1]];
    for (b, key) in items() {
        let slot = &mut start[b + 1];
        keys[*slot] = key;
        *slot += 1;
    }
    start.truncate(buckets + 1);
    sort_buckets(&start, &mut keys);
    (start, keys)
}

/// Sorts each bucket `keys[start[v]..start[v + 1]]`, in parallel: the keys are cut at bucket
/// boundaries into pieces of about equal size (the result does not depend on the cut).
fn sort_buckets<T: Ord + Send>(start: &[usize], keys: &mut [T]) {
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
