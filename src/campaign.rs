//! The campaign runner: N samples of a Monte Carlo study (capture windows, quad-trap shot
//! series, AHP judgement perturbations), each keyed by its index.
//!
//! - Every sample draws its random numbers from its own stream, [`Rng::for_sample`]`(seed,
//!   index)`, so its result is a pure function of `(seed, index)`: the bits do not depend
//!   on the thread count, the scheduling or the sharding.
//! - Samples run in parallel on rayon's pool; results are collected **in index order**, and
//!   every reduction over them is done serially in that order by the caller (rayon's float
//!   `reduce` splits adaptively and is not deterministic).
//! - A failed sample is kept with its reason ([`Sample::outcome`] = `Err`), a panicking one
//!   too; neither sinks the campaign.
//! - Progress goes to the [`Monitor`]; cancelling stops new samples from starting and keeps
//!   every finished one ([`Campaign::complete`] = false). A sample whose error says it was
//!   cancelled ([`SampleError::is_cancelled`]) is unfinished, not failed: it is left out.
//! - [`Shard`] `i/N` runs a contiguous block of indices; [`merge`] checks that shards of
//!   one campaign (same [`Campaign::hash`], seed and size) cover every index exactly once
//!   and gives the unsharded result bit for bit.

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::monitor::Monitor;
use crate::rng::Rng;

/// Shard `index` of `count` (0-based index; written `i/N` on the command line, with
/// `0 <= i < N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole campaign as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parse `i/N`. The error says what is accepted.
    pub fn parse(text: &str) -> Result<Shard, ShardParseError> {
        let bad = || ShardParseError {
            text: text.to_string(),
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The contiguous block of `0..total` this shard runs: the first `total % count`
    /// shards get one sample more than the rest.
    pub fn range(&self, total: usize) -> Range<usize> {
        let base = total / self.count;
        let extra = total % self.count;
        let start = self.index * base + self.index.min(extra);
        let len = base + usize::from(self.index < extra);
        start..start + len
    }
}

/// A shard that is not `i/N` with `0 <= i < N`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("shard `{text}` is not of the form i/N with 0 <= i < N (e.g. 0/4 .. 3/4 for four shards)")]
pub struct ShardParseError {
    /// What was given.
    pub text: String,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Why a sample has no result: its engine's error or its panic, kept as the message (text,
/// so that a shard file carries it and a merge gives it back unchanged; serialised as a
/// plain string).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[serde(transparent)]
#[error("{message}")]
pub struct SampleFailure {
    pub message: String,
}

/// The error type a campaign's samples return: shown as text in [`SampleFailure`], and a
/// cancel is told apart from a failure.
pub trait SampleError: std::fmt::Display {
    /// The sample stopped because the campaign was cancelled (unfinished, not failed).
    fn is_cancelled(&self) -> bool;
}

/// Samples that cannot fail.
impl SampleError for std::convert::Infallible {
    fn is_cancelled(&self) -> bool {
        match *self {}
    }
}

/// One sample's outcome, keyed by its index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sample<T> {
    pub index: usize,
    /// The sample's result, or why it failed (an engine error, or a panic's message).
    pub outcome: Result<T, SampleFailure>,
}

/// A campaign's samples (or one shard's), in index order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Campaign<T> {
    /// Identifies the campaign's inputs (see [`hash_of`]); shards merge only when equal.
    pub hash: u64,
    pub seed: u64,
    /// Samples in the whole campaign.
    pub total: usize,
    /// The indices this run was asked for (all of `0..total` when unsharded).
    pub range: Range<usize>,
    /// Finished samples, in index order (all of `range` unless cancelled).
    pub samples: Vec<Sample<T>>,
    /// Every index of `range` finished (false after a cancel).
    pub complete: bool,
}

impl<T> Campaign<T> {
    /// Results of the samples that succeeded, in index order.
    pub fn ok(&self) -> impl Iterator<Item = (usize, &T)> {
        self.samples
            .iter()
            .filter_map(|s| s.outcome.as_ref().ok().map(|v| (s.index, v)))
    }
    /// The samples that failed, with their reasons.
    pub fn failed(&self) -> impl Iterator<Item = (usize, &str)> {
        self.samples.iter().filter_map(|s| {
            s.outcome
                .as_ref()
                .err()
                .map(|e| (s.index, e.message.as_str()))
        })
    }
}

/// A value with no JSON form (a map with non-string keys, a failing `Serialize`), so no
/// campaign hash.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct HashError(#[from] serde_json::Error);

/// A stable 64-bit FNV-1a hash of a value's JSON form: the campaign hash of a scenario (the
/// same inputs give the same hash in every build and on every machine; field order is the
/// struct's declaration order). A value that does not serialise is an error, not the hash of
/// the empty string (which every such value would share).
pub fn hash_of<T: Serialize>(value: &T) -> Result<u64, HashError> {
    Ok(fnv1a(serde_json::to_string(value)?.as_bytes()))
}

/// The hash of a campaign that is never sharded or merged (a quad-trap series, an AHP
/// perturbation study): it identifies nothing, so it is not computed.
pub const UNSHARDED: u64 = 0;

/// 64-bit FNV-1a (Fowler, Noll, Vo; offset basis 0xcbf29ce484222325, prime 0x100000001b3).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// Run samples `range` of a campaign of `total`: `f(index, rng)` for each, `rng` being
/// that index's own stream. `on_done` sees every finished sample as it finishes (from a
/// worker thread, in completion order: for live views); the returned campaign holds them in
/// index order. Runs on the current rayon pool (`ThreadPool::install` picks the threads).
/// A sample whose error [`SampleError::is_cancelled`] is dropped (unfinished: the campaign
/// is then not complete); any other error, or a panic, is kept as its [`SampleFailure`].
pub fn run<T, E, F>(
    hash: u64,
    seed: u64,
    total: usize,
    range: Range<usize>,
    monitor: &dyn Monitor,
    on_done: &(dyn Fn(&Sample<T>) + Sync),
    f: F,
) -> Campaign<T>
where
    T: Send,
    E: SampleError,
    F: Fn(usize, &mut Rng) -> Result<T, E> + Sync,
{
    let range = range.start.min(total)..range.end.min(total);
    let n = range.len();
    let done = AtomicUsize::new(0);
    let report_every = (n / 200).max(1);
    let results: Vec<Option<Sample<T>>> = range
        .clone()
        .into_par_iter()
        .with_max_len(1)
        .map(|index| {
            if monitor.is_cancelled() {
                return None;
            }
            let mut rng = Rng::for_sample(seed, index as u64);
            let outcome =
                match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(index, &mut rng)))
                {
                    Ok(Ok(v)) => Ok(v),
                    Ok(Err(e)) if e.is_cancelled() => return None,
                    Ok(Err(e)) => Err(SampleFailure {
                        message: e.to_string(),
                    }),
                    Err(p) => Err(SampleFailure {
                        message: format!("sample {index} panicked: {}", panic_text(&p)),
                    }),
                };
            let s = Sample { index, outcome };
            on_done(&s);
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            if k.is_multiple_of(report_every) || k == n {
                monitor.report(k as f64 / n.max(1) as f64, &format!("{k} of {n} samples"));
            }
            Some(s)
        })
        .collect();
    let samples: Vec<Sample<T>> = results.into_iter().flatten().collect();
    let complete = samples.len() == n;
    Campaign {
        hash,
        seed,
        total,
        range,
        samples,
        complete,
    }
}

/// As [`run`], with the samples in groups: `range` split into consecutive blocks of
/// `group` indices (the last one shorter), each block run by one call `f(block)` that
/// returns one outcome per index of the block, in order (the ensemble lanes of a capture
/// campaign). For outcomes that do not depend on the grouping (each sample a pure function
/// of its index) the campaign is [`run`]'s bit for bit. A panic fails every sample of its
/// block.
#[allow(clippy::too_many_arguments)]
pub fn run_grouped<T, E, F>(
    hash: u64,
    seed: u64,
    total: usize,
    range: Range<usize>,
    group: usize,
    monitor: &dyn Monitor,
    on_done: &(dyn Fn(&Sample<T>) + Sync),
    f: F,
) -> Campaign<T>
where
    T: Send,
    E: SampleError,
    F: Fn(Range<usize>) -> Vec<Result<T, E>> + Sync,
{
    let range = range.start.min(total)..range.end.min(total);
    let n = range.len();
    let group = group.max(1);
    let done = AtomicUsize::new(0);
    let report_every = (n / 200).max(1);
    let blocks: Vec<Range<usize>> = range
        .clone()
        .step_by(group)
        .map(|s| s..(s + group).min(range.end))
        .collect();
    let results: Vec<Vec<Sample<T>>> = blocks
        .into_par_iter()
        .with_max_len(1)
        .map(|block| {
            if monitor.is_cancelled() {
                return Vec::new();
            }
            let outcomes =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(block.clone())));
            let outcomes: Vec<Option<Result<T, SampleFailure>>> = match outcomes {
                Ok(v) => v
                    .into_iter()
                    .map(|r| match r {
                        Ok(v) => Some(Ok(v)),
                        Err(e) if e.is_cancelled() => None,
                        Err(e) => Some(Err(SampleFailure {
                            message: e.to_string(),
                        })),
                    })
                    .collect(),
                Err(p) => block
                    .clone()
                    .map(|index| {
                        Some(Err(SampleFailure {
                            message: format!("sample {index} panicked: {}", panic_text(&p)),
                        }))
                    })
                    .collect(),
            };
            assert_eq!(outcomes.len(), block.len(), "one outcome per index");
            block
                .zip(outcomes)
                .filter_map(|(index, o)| {
                    let s = Sample { index, outcome: o? };
                    on_done(&s);
                    let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if k.is_multiple_of(report_every) || k == n {
                        monitor.report(k as f64 / n.max(1) as f64, &format!("{k} of {n} samples"));
                    }
                    Some(s)
                })
                .collect()
        })
        .collect();
    let samples: Vec<Sample<T>> = results.into_iter().flatten().collect();
    let complete = samples.len() == n;
    Campaign {
        hash,
        seed,
        total,
        range,
        samples,
        complete,
    }
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Why shard results do not merge. Parts are numbered from 1 in the messages.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("no shard results to merge")]
    Empty,
    /// Part `part` comes from another campaign (hash, seed or size differ).
    #[error(
        "shard result {} belongs to a different campaign ({what}); merge only the shards of \
         one scenario run with the same file",
        part + 1
    )]
    Mismatch { part: usize, what: String },
    /// An index appears in two parts (`first` and `second`; equal when one part lists it
    /// twice).
    #[error(
        "sample {index} appears in shard results {} and {}; pass each shard once",
        first + 1,
        second + 1
    )]
    Duplicate {
        index: usize,
        first: usize,
        second: usize,
    },
    /// An index that is not a sample of the campaign at all.
    #[error(
        "shard result {} holds sample {index}, outside the campaign (samples 0..{total})",
        part + 1
    )]
    Outside {
        part: usize,
        index: usize,
        total: usize,
    },
    /// Indices no part holds (the first few, and how many).
    #[error(
        "{count} sample(s) are in no shard result (first: {first:?}); run the missing shards \
         and merge again"
    )]
    Missing { first: Vec<usize>, count: usize },
    /// A part was cancelled before it finished.
    #[error("shard result {} was cancelled before it finished; run that shard again", part + 1)]
    Incomplete { part: usize },
}

/// A rayon pool of `threads` threads: the bit-identity tests and the benchmarks run the same
/// campaign on different thread counts with it.
pub fn thread_pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon thread pool")
}

/// `f` on a pool of `threads` threads ([`thread_pool`]).
pub fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    thread_pool(threads).install(f)
}

/// Merge shard results into the campaign they are parts of: same hash, seed and total,
/// every index of `0..total` exactly once. Parts may come in any order.
pub fn merge<T>(parts: Vec<Campaign<T>>) -> Result<Campaign<T>, MergeError> {
    merge_parts(parts.into_iter().map(|p| (p, false)).collect())
}

/// [`merge`], where a part marked `true` is a *partial* part: cancelled before it finished,
/// it holds only the samples it lists (its caller has checked that list), and the other
/// parts must hold the rest. Memory is what the parts hold: no slot is allocated per index
/// of `0..total` (a `total` read from a file is bounded by the caller, but an index list
/// is never sized by it).
pub fn merge_parts<T>(parts: Vec<(Campaign<T>, bool)>) -> Result<Campaign<T>, MergeError> {
    let (first, _) = parts.first().ok_or(MergeError::Empty)?;
    let (hash, seed, total) = (first.hash, first.seed, first.total);
    for (k, (p, partial)) in parts.iter().enumerate() {
        let what = if p.hash != hash {
            Some(format!("campaign hash {:016x} vs {:016x}", p.hash, hash))
        } else if p.seed != seed {
            Some(format!("seed {} vs {}", p.seed, seed))
        } else if p.total != total {
            Some(format!("{} samples vs {}", p.total, total))
        } else {
            None
        };
        if let Some(what) = what {
            return Err(MergeError::Mismatch { part: k, what });
        }
        if !p.complete && !partial {
            return Err(MergeError::Incomplete { part: k });
        }
    }
    let mut all: Vec<(usize, usize, Sample<T>)> = Vec::new();
    for (k, (p, _)) in parts.into_iter().enumerate() {
        for s in p.samples {
            if s.index >= total {
                return Err(MergeError::Outside {
                    part: k,
                    index: s.index,
                    total,
                });
            }
            all.push((s.index, k, s));
        }
    }
    all.sort_by_key(|(i, k, _)| (*i, *k));
    if let Some(w) = all.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(MergeError::Duplicate {
            index: w[0].0,
            first: w[0].1,
            second: w[1].1,
        });
    }
    if all.len() != total {
        // sorted and distinct, all below `total`: the gaps are where index != position
        let mut missing = Vec::new();
        let mut next = 0;
        for (i, _, _) in &all {
            missing.extend((next..*i).take(5 - missing.len().min(5)));
            next = i + 1;
        }
        missing.extend((next..total).take(5 - missing.len().min(5)));
        return Err(MergeError::Missing {
            count: total - all.len(),
            first: missing,
        });
    }
    Ok(Campaign {
        hash,
        seed,
        total,
        range: 0..total,
        samples: all.into_iter().map(|(_, _, s)| s).collect(),
        complete: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monitor::NoMonitor;

    #[test]
    fn shards_tile_the_index_range() {
        for total in [0usize, 1, 7, 10, 250, 10_001] {
            for count in 1..=9 {
                let mut next = 0;
                for index in 0..count {
                    let r = Shard { index, count }.range(total);
                    assert_eq!(r.start, next);
                    assert!(r.len() == total / count || r.len() == total / count + 1);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
    }

    #[test]
    fn shard_parse_refuses_what_does_not_exist() {
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "0/0", "-1/3", "a/b", "3", "1/"] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.to_string().contains("i/N"), "{e}");
            assert_eq!(e.text, bad);
        }
    }

    /// A test sample's error: a failure, or a cancel.
    #[derive(Debug)]
    enum WorkError {
        Bad,
        Cancelled,
    }
    impl std::fmt::Display for WorkError {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            match self {
                WorkError::Bad => write!(f, "sample 3 is bad on purpose"),
                WorkError::Cancelled => write!(f, "cancelled"),
            }
        }
    }
    impl SampleError for WorkError {
        fn is_cancelled(&self) -> bool {
            matches!(self, WorkError::Cancelled)
        }
    }

    fn work(i: usize, r: &mut Rng) -> Result<f64, WorkError> {
        if i == 3 {
            return Err(WorkError::Bad);
        }
        if i == 5 {
            panic!("sample 5 panics on purpose");
        }
        Ok((0..100).map(|_| r.normal()).sum::<f64>() + i as f64)
    }

    #[test]
    fn bits_do_not_depend_on_threads_or_shards() {
        let run_on = |threads: usize| {
            on_threads(threads, || run(9, 42, 40, 0..40, &NoMonitor, &|_| {}, work))
        };
        let one = run_on(1);
        let three = run_on(3);
        assert_eq!(one, three);
        assert_eq!(one.samples.len(), 40);
        assert!(one.complete);
        assert!(one.samples.iter().enumerate().all(|(k, s)| s.index == k));
        // Failures are kept with their reasons.
        let failed: Vec<usize> = one.failed().map(|(i, _)| i).collect();
        assert_eq!(failed, vec![3, 5]);
        assert!(one.samples[5]
            .outcome
            .as_ref()
            .unwrap_err()
            .message
            .contains("panics on purpose"));
        // Four shards, merged in scrambled order, give the same campaign bit for bit.
        let parts: Vec<Campaign<f64>> = [2, 0, 3, 1]
            .iter()
            .map(|&i| {
                let r = Shard { index: i, count: 4 }.range(40);
                run(9, 42, 40, r, &NoMonitor, &|_| {}, work)
            })
            .collect();
        let merged = merge(parts).unwrap();
        assert_eq!(merged, one);
        let bits = |c: &Campaign<f64>| -> Vec<u64> { c.ok().map(|(_, v)| v.to_bits()).collect() };
        assert_eq!(bits(&merged), bits(&three));
    }

    /// `run_grouped` gives `run`'s campaign for outcomes that do not depend on the
    /// grouping, whatever the group size, thread count or shard; a block's panic fails
    /// every sample of its block, a cancelled sample is left out.
    #[test]
    fn grouped_runs_give_the_ungrouped_campaign() {
        let seed = 42;
        let sample = |i: usize| -> Result<f64, WorkError> {
            match i {
                3 => Err(WorkError::Bad),
                7 => Err(WorkError::Cancelled),
                _ => Ok((0..100)
                    .map(|_| Rng::for_sample(seed, i as u64).normal())
                    .sum::<f64>()),
            }
        };
        let block = |b: Range<usize>| b.map(sample).collect::<Vec<_>>();
        let whole = run(9, seed, 40, 0..40, &NoMonitor, &|_| {}, |i, _| sample(i));
        assert_eq!(whole.samples.len(), 39);
        for (threads, group) in [(1, 1), (1, 4), (2, 5), (2, 8), (3, 40)] {
            let g = on_threads(threads, || {
                run_grouped(9, seed, 40, 0..40, group, &NoMonitor, &|_| {}, block)
            });
            assert_eq!(g, whole, "{threads} threads, groups of {group}");
        }
        let parts = [
            run_grouped(9, seed, 40, 0..13, 8, &NoMonitor, &|_| {}, block),
            run_grouped(9, seed, 40, 13..40, 4, &NoMonitor, &|_| {}, block),
        ];
        let joined: Vec<Sample<f64>> = parts.into_iter().flat_map(|p| p.samples).collect();
        assert_eq!(joined, whole.samples);
        let p = run_grouped(
            9,
            seed,
            10,
            0..10,
            4,
            &NoMonitor,
            &|_| {},
            |b: Range<usize>| {
                if b.contains(&5) {
                    panic!("block with sample 5 panics on purpose");
                }
                b.map(|_| Ok::<f64, WorkError>(1.0)).collect()
            },
        );
        let failed: Vec<usize> = p.failed().map(|(i, _)| i).collect();
        assert_eq!(failed, vec![4, 5, 6, 7]);
    }

    #[test]
    fn merge_refuses_foreign_missing_and_duplicate_parts() {
        let part = |hash, r: Range<usize>| run(hash, 1, 10, r, &NoMonitor, &|_| {}, work);
        assert!(matches!(
            merge(vec![part(1, 0..5), part(2, 5..10)]),
            Err(MergeError::Mismatch { part: 1, .. })
        ));
        assert!(matches!(
            merge(vec![part(1, 0..5), part(1, 4..10)]),
            Err(MergeError::Duplicate {
                index: 4,
                first: 0,
                second: 1
            })
        ));
        assert!(matches!(
            merge(vec![part(1, 0..5), part(1, 7..10)]),
            Err(MergeError::Missing { count: 2, .. })
        ));
        assert!(matches!(merge::<f64>(vec![]), Err(MergeError::Empty)));
    }

    struct CancelAfter(AtomicUsize, usize);
    impl Monitor for CancelAfter {
        fn report(&self, _f: f64, _m: &str) {}
        fn is_cancelled(&self) -> bool {
            self.0.fetch_add(1, Ordering::Relaxed) >= self.1
        }
    }

    #[test]
    fn cancel_keeps_the_finished_samples_in_order() {
        let m = CancelAfter(AtomicUsize::new(0), 12);
        let c = on_threads(1, || run(1, 7, 100, 0..100, &m, &|_| {}, work));
        assert!(!c.complete);
        assert_eq!(c.samples.len(), 12);
        assert!(c.samples.windows(2).all(|w| w[0].index < w[1].index));
        // A finished sample is the same as in an uncancelled run.
        let full = run(1, 7, 100, 0..100, &NoMonitor, &|_| {}, work);
        assert_eq!(c.samples[0], full.samples[0]);
        assert!(matches!(
            merge(vec![c]),
            Err(MergeError::Incomplete { part: 0 })
        ));
    }

    #[test]
    fn hash_is_stable() {
        // Test vectors of the FNV reference page (isthe.com/chongo/tech/comp/fnv).
        assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x85944171f73967e8);
        assert_eq!(hash_of(&vec![1, 2]).unwrap(), fnv1a(b"[1,2]"));
        assert_ne!(hash_of(&vec![1, 2]).unwrap(), hash_of(&vec![2, 1]).unwrap());
    }

    #[test]
    fn a_value_without_a_json_form_has_no_hash() {
        // JSON object keys must be strings: a map keyed by pairs does not serialise. Before,
        // such a value hashed as the empty string, shared by every other such value.
        let m: std::collections::BTreeMap<(u8, u8), u8> = [((1, 2), 3)].into_iter().collect();
        let e = hash_of(&m).unwrap_err();
        assert!(e.to_string().contains("key must be a string"), "{e}");
    }

    #[test]
    fn a_cancelled_sample_is_unfinished_not_failed() {
        let c = run(1, 7, 10, 0..10, &NoMonitor, &|_| {}, |i, _| {
            if i >= 6 {
                Err(WorkError::Cancelled)
            } else {
                Ok(i)
            }
        });
        assert!(!c.complete);
        assert_eq!(c.samples.len(), 6);
        assert_eq!(c.failed().count(), 0);
    }
}
