//! [`LatencyHistogram`]: latencies counted in log-linear buckets, so that a run of any length
//! is summarised in the same, fixed memory.
//!
//! Values below `2^SUB_BITS` ns have a bucket each; above, every octave `[2^e, 2^(e+1))` is cut
//! into `2^SUB_BITS` equal buckets, so a bucket is never wider than `2^-SUB_BITS` of the values
//! in it. A percentile is reported as the largest value its bucket can hold (never below the
//! true value, at most 0.8 % above it); the count, the maximum and the mean are exact.

use crate::distribution::Distribution;

/// Buckets per octave: `2^SUB_BITS`.
const SUB_BITS: u32 = 7;
/// The largest value with a bucket of its own, ns (about 69 s); larger ones are counted in the
/// last bucket (the maximum and the mean still see them exactly).
const TOP_NS: u64 = (1 << 36) - 1;

/// The bucket of `ns`.
const fn bucket(ns: u64) -> usize {
    let ns = if ns > TOP_NS { TOP_NS } else { ns };
    if ns < 1 << SUB_BITS {
        return ns as usize;
    }
    let octave = u64::BITS - 1 - ns.leading_zeros();
    let shift = octave - SUB_BITS;
    (((octave - SUB_BITS + 1) as u64) << SUB_BITS | ((ns >> shift) - (1 << SUB_BITS))) as usize
}

/// The largest value bucket `i` holds, ns.
fn bucket_top(i: usize) -> u64 {
    let i = i as u64;
    let per_octave = 1u64 << SUB_BITS;
    if i < per_octave {
        return i;
    }
    let shift = (i >> SUB_BITS) - 1;
    let mantissa = per_octave + (i & (per_octave - 1));
    ((mantissa + 1) << shift) - 1
}

/// How many buckets there are.
const BUCKETS: usize = bucket(TOP_NS) + 1;

/// Latencies in ns, in fixed memory: [`LatencyHistogram::BYTES`] whatever the count.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LatencyHistogram {
    counts: Box<[u64]>,
    samples: u64,
    sum_ns: u128,
    max_ns: u64,
}

impl Default for LatencyHistogram {
    fn default() -> Self {
        LatencyHistogram {
            counts: vec![0; BUCKETS].into_boxed_slice(),
            samples: 0,
            sum_ns: 0,
            max_ns: 0,
        }
    }
}

impl LatencyHistogram {
    /// The memory of one histogram's buckets, bytes.
    pub const BYTES: usize = BUCKETS * std::mem::size_of::<u64>();

    /// Counts one value.
    pub fn record(&mut self, ns: u64) {
        self.counts[bucket(ns)] += 1;
        self.samples += 1;
        self.sum_ns += u128::from(ns);
        self.max_ns = self.max_ns.max(ns);
    }

    /// How many values were counted.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The value at quantile `q` (0 to 1), ns: the top of the bucket that holds the
    /// `ceil(q * samples)`-th smallest value, at most the maximum.
    pub fn quantile_ns(&self, q: f64) -> u64 {
        if self.samples == 0 {
            return 0;
        }
        let rank = ((self.samples as f64 * q).ceil() as u64).clamp(1, self.samples);
        let mut seen = 0;
        for (i, count) in self.counts.iter().enumerate() {
            seen += count;
            if seen >= rank {
                // The last bucket has no top of its own: it holds everything above.
                return if i == BUCKETS - 1 {
                    self.max_ns
                } else {
                    bucket_top(i).min(self.max_ns)
                };
            }
        }
        self.max_ns
    }

    /// The summary the timing report prints, µs.
    pub fn distribution(&self) -> Distribution {
        if self.samples == 0 {
            return Distribution::default();
        }
        let us = |ns: u64| ns as f64 / 1e3;
        Distribution {
            samples: self.samples as usize,
            p50_us: us(self.quantile_ns(0.5)),
            p99_us: us(self.quantile_ns(0.99)),
            p999_us: us(self.quantile_ns(0.999)),
            max_us: us(self.max_ns),
            mean_us: self.sum_ns as f64 / self.samples as f64 / 1e3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every value lands in a bucket whose top is at least the value and at most 1/128 above
    /// it, and buckets follow each other without gaps.
    #[test]
    fn buckets_cover_every_value_tightly() {
        let mut values: Vec<u64> = (0..4096).collect();
        values.extend((8..36).flat_map(|e| {
            let o = 1u64 << e;
            [o - 1, o, o + 1, o + o / 3, 2 * o - 1]
        }));
        values.extend([TOP_NS - 1, TOP_NS]);
        for v in values {
            let top = bucket_top(bucket(v));
            assert!(top >= v, "{v} in a bucket up to {top}");
            assert!(
                (top - v) as f64 <= v as f64 / 128.0,
                "{v} in a bucket up to {top}"
            );
        }
        for i in 1..BUCKETS {
            assert_eq!(bucket(bucket_top(i - 1) + 1), i, "after bucket {}", i - 1);
        }
        assert_eq!(bucket(u64::MAX), BUCKETS - 1);
    }

    /// The histogram's percentiles against the exact ones of the same values.
    fn check(values: &[u64]) {
        let mut h = LatencyHistogram::default();
        for v in values {
            h.record(*v);
        }
        let got = h.distribution();
        let exact = Distribution::of(&mut values.to_vec());
        assert_eq!(got.samples, exact.samples);
        assert_eq!(got.max_us, exact.max_us);
        assert!((got.mean_us - exact.mean_us).abs() <= 1e-9 * exact.mean_us.max(1.0));
        for (g, e) in [
            (got.p50_us, exact.p50_us),
            (got.p99_us, exact.p99_us),
            (got.p999_us, exact.p999_us),
        ] {
            assert!(
                g >= e && g <= e * (1.0 + 1.0 / 128.0),
                "{g} for {e}: {values:?}"
            );
        }
    }

    #[test]
    fn percentiles_are_within_a_bucket_of_the_exact_ones() {
        check(&[]);
        check(&[5]);
        check(&[250_000; 3]);
        check(&(1..=1000).map(|v| v * 1000).collect::<Vec<_>>());
        // A long tail: most cycles fast, a few stalled by tens of milliseconds.
        let mut tail: Vec<u64> = (0..10_000).map(|i| 150_000 + (i * 7919) % 90_000).collect();
        tail.extend([5_000_000, 44_000_000, 95_000_000]);
        check(&tail);
        // Beyond the last bucket the maximum and mean stay exact.
        check(&[1, u64::MAX / 4]);
    }

    #[test]
    fn memory_does_not_grow_with_the_count() {
        let mut h = LatencyHistogram::default();
        let before = h.counts.len();
        for i in 0..200_000u64 {
            h.record(i * 997);
        }
        assert_eq!(h.counts.len(), before);
        assert_eq!(LatencyHistogram::BYTES, before * 8);
        assert_eq!(h.samples(), 200_000);
    }
}
