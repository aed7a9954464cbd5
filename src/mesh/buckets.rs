//! Grouping by a vertex index without hashing: a counting sort puts items into one bucket per
//! vertex (linear: the index is bounded by the vertex count), and each bucket is then sorted by
//! the rest of its key. Keys built from a file cannot make a bucket sort slow the way colliding
//! keys make a hash table slow; a bucket holding everything (a fan around one vertex) is one
//! O(n log n) sort. Each key carries an index, so the order is fully determined.
//!
//! Keys with no small bound (a position's bits) are bucketed by a hash instead
//! ([`first_copies`]). The hash only picks the bucket and each bucket is still sorted, so keys
//! made to collide put everything in one bucket: one O(n log n) sort, never a quadratic probe.

use std::sync::atomic::{AtomicU32, Ordering};

use rayon::prelude::*;

use super::buffer::{buffer, filled};
use super::MeshError;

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
    // Small inputs on this thread: handing them out costs more than sorting them.
    if total < 1 << 15 {
        (0..buckets).for_each(|b| keys[start[b]..start[b + 1]].sort_unstable());
        return;
    }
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

/// For each of the `n` keys `key(i)`, the smallest `j` with `key(j) == key(i)`.
///
/// Each parallel piece of `0..n` is counting-sorted into `2^k` buckets by the top bits of
/// `hash(key)` (about 64 keys a bucket, at most 2^16 buckets), and each bucket, gathered from the
/// pieces, is sorted on its own: sorts that fit in cache, where one sort of all `n` keys moves
/// every key through memory some twenty times. The answer does not depend on the hash or on the
/// number of threads.
pub(crate) fn first_copies<K>(
    n: usize,
    key: impl Fn(usize) -> K + Sync,
    hash: impl Fn(&K) -> u64 + Sync,
) -> Result<Vec<u32>, MeshError>
where
    K: Ord + Copy + Default + Send + Sync,
{
    const KEYS_PER_BUCKET: usize = 64;
    let bits = (n / KEYS_PER_BUCKET).max(1).ilog2().min(16);
    let buckets = 1usize << bits;
    let bucket = |k: &K| if bits == 0 { 0 } else { (hash(k) >> (64 - bits)) as usize };
    let piece = n.div_ceil(4 * rayon::current_num_threads()).max(1);
    let pieces: Vec<Piece<K>> = (0..n.div_ceil(piece))
        .into_par_iter()
        .map(|p| {
            let indices = p * piece..((p + 1) * piece).min(n);
            let mut start = vec![0u32; buckets + 2];
            for i in indices.clone() {
                start[bucket(&key(i)) + 2] += 1;
            }
            for b in 2..start.len() {
                start[b] += start[b - 1];
            }
            let mut sorted = filled(indices.len(), (K::default(), 0u32), "vertex keys")?;
            for i in indices {
                let k = key(i);
                let slot = &mut start[bucket(&k) + 1];
                sorted[*slot as usize] = (k, i as u32);
                *slot += 1;
            }
            start.truncate(buckets + 1);
            Ok(Piece { start, sorted })
        })
        .collect::<Result<_, MeshError>>()?;
    // Every index is in exactly one bucket, so each slot is written once: the atomics only let
    // the buckets be settled in parallel.
    let mut first: Vec<AtomicU32> = buffer(n, "vertex map")?;
    first.par_extend((0..n).into_par_iter().map(|_| AtomicU32::new(0)));
    let ranges = 16 * rayon::current_num_threads();
    (0..ranges).into_par_iter().for_each(|r| {
        let mut keys = Vec::new();
        for b in buckets * r / ranges..buckets * (r + 1) / ranges {
            keys.clear();
            for Piece { start, sorted } in &pieces {
                keys.extend_from_slice(&sorted[start[b] as usize..start[b + 1] as usize]);
            }
            keys.sort_unstable();
            for group in keys.chunk_by(|x, y| x.0 == y.0) {
                for &(_, i) in group {
                    first[i as usize].store(group[0].1, Ordering::Relaxed);
                }
            }
        }
    });
    Ok(first.into_iter().map(AtomicU32::into_inner).collect())
}

/// One parallel piece of the keys of [`first_copies`], counting-sorted by bucket: bucket `b` is
/// `sorted[start[b]..start[b + 1]]`, each entry a key and its index.
struct Piece<K> {
    start: Vec<u32>,
    sorted: Vec<(K, u32)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smallest index of each key's group, by comparing every pair.
    fn first_copies_by_pairs(keys: &[u32]) -> Vec<u32> {
        keys.iter().map(|k| keys.iter().position(|j| j == k).unwrap() as u32).collect()
    }

    #[test]
    fn first_copies_are_the_smallest_equal_index_whatever_the_hash() {
        let mut rng = crate::rng::SplitMix64::new(11);
        // Enough keys for many buckets and pieces; few distinct values, so groups span pieces.
        let keys: Vec<u32> = (0..5000).map(|_| (rng.next_f64() * 700.0) as u32).collect();
        let expected = first_copies_by_pairs(&keys);
        let good = |k: &u32| u64::from(*k).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        assert_eq!(first_copies(keys.len(), |i| keys[i], good).unwrap(), expected);
        // Keys whose hashes all collide land in one bucket: slower, never wrong.
        assert_eq!(first_copies(keys.len(), |i| keys[i], |_| 7).unwrap(), expected);
        // The same on one thread as on many.
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        assert_eq!(one.install(|| first_copies(keys.len(), |i| keys[i], good)).unwrap(), expected);
        assert_eq!(first_copies(0, |i| keys[i], good).unwrap(), Vec::<u32>::new());
        assert_eq!(first_copies(1, |i| keys[i], good).unwrap(), vec![0]);
    }
}
