//! [`Distribution`]: the summary of a latency distribution (percentiles, maximum, mean), exact
//! from every value or read off a [`LatencyHistogram`](crate::histogram::LatencyHistogram).

use serde::{Deserialize, Serialize};

/// A latency distribution, microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Distribution {
    pub samples: usize,
    pub p50_us: f64,
    pub p99_us: f64,
    pub p999_us: f64,
    pub max_us: f64,
    pub mean_us: f64,
}

impl Distribution {
    /// The exact distribution of `values`, ns (sorted in place).
    pub fn of(values: &mut [u64]) -> Distribution {
        if values.is_empty() {
            return Distribution::default();
        }
        values.sort_unstable();
        let at = |q: f64| {
            let i = ((values.len() as f64 * q).ceil() as usize).clamp(1, values.len()) - 1;
            values[i] as f64 / 1e3
        };
        Distribution {
            samples: values.len(),
            p50_us: at(0.5),
            p99_us: at(0.99),
            p999_us: at(0.999),
            max_us: values[values.len() - 1] as f64 / 1e3,
            mean_us: values.iter().map(|v| *v as f64).sum::<f64>() / values.len() as f64 / 1e3,
        }
    }
}
