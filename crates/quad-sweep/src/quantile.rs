//! Exact percentiles of many values in bounded memory.
//!
//! `sweep.json` gives each metric's 5th, 50th and 95th percentiles (linear
//! interpolation between two order statistics, [`percentile`]) and its
//! largest value over the runs where it is defined. A sweep of a billion
//! runs cannot keep its values, so [`spreads`] finds the order statistics
//! by reading the runs again: each pass narrows every wanted rank to the
//! values whose order key starts with a known prefix (a histogram of the
//! next [`DIGIT`] bits), until at most [`GATHER`] remain, which the next
//! pass collects and sorts. The memory is a few megabytes whatever the
//! number of runs; a sweep of up to [`GATHER`] runs takes two passes (count,
//! then gather), a larger one a pass more per 12 bits of key it must fix
//! (at most six more). The values found are the ones a full sort would
//! give, bit for bit, so the percentiles are those of [`percentile`].

/// The percentiles of a [`Spread`], in %.
pub const PERCENTILES: [f64; 3] = [5.0, 50.0, 95.0];

/// Bits of the order key fixed per histogram pass.
const DIGIT: u32 = 12;

/// A rank's candidates are collected and sorted once at most this many
/// remain.
pub const GATHER: u64 = 1 << 14;

/// Percentiles of one metric over the runs where it is defined.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Spread {
    /// Runs where the metric is defined (not NaN).
    pub count: usize,
    /// 5th percentile (linear interpolation), null without values.
    pub p5: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
}

/// The fractional rank of the `p`-th percentile (0–100) of `n` values and
/// the two order statistics (from 0) it lies between.
fn rank(n: usize, p: f64) -> (f64, usize, usize) {
    let rank = p / 100.0 * (n - 1) as f64;
    (rank, rank.floor() as usize, rank.ceil() as usize)
}

/// The `p`-th percentile (0–100) of sorted values, linear interpolation:
/// the definition `spreads` computes without sorting.
pub fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let (r, lo, hi) = rank(sorted.len(), p);
    Some(interpolate(sorted[lo], sorted[hi], r, lo))
}

fn interpolate(lo_value: f64, hi_value: f64, rank: f64, lo: usize) -> f64 {
    lo_value + (hi_value - lo_value) * (rank - lo as f64)
}

/// A key whose unsigned order is `f64::total_cmp`'s order.
fn key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 { !b } else { b | 1 << 63 }
}

fn value(key: u64) -> f64 {
    f64::from_bits(if key >> 63 == 1 {
        key & !(1 << 63)
    } else {
        !key
    })
}

/// One wanted order statistic of one metric, narrowed pass by pass.
#[derive(Debug)]
struct Target {
    metric: usize,
    /// The order statistic wanted, from 0, among all the metric's values.
    order: usize,
    /// Its rank among the values that share `prefix`.
    rank: u64,
    /// The high `bits` bits of every candidate's key.
    prefix: u64,
    bits: u32,
    /// How many values share the prefix.
    size: u64,
    found: Option<f64>,
}

impl Target {
    fn holds(&self, key: u64) -> bool {
        self.bits == 0 || key >> (64 - self.bits) == self.prefix
    }

    fn digit_bits(&self) -> u32 {
        DIGIT.min(64 - self.bits)
    }

    fn digit(&self, key: u64) -> usize {
        let d = self.digit_bits();
        ((key >> (64 - self.bits - d)) & ((1 << d) - 1)) as usize
    }
}

/// What a pass does for one target.
enum Work {
    Count(Vec<u64>),
    Gather(Vec<u64>),
}

/// The [`Spread`] of each of `metrics` metrics over runs that `scan` visits.
///
/// `scan(f)` calls `f` with every run's metric values (a slice of length
/// `metrics`, NaN where undefined), in the same order each time it is
/// called; it is called two to eight times.
///
/// # Errors
///
/// The first error of `scan`.
pub fn spreads<E>(
    metrics: usize,
    scan: impl FnMut(&mut dyn FnMut(&[f64])) -> Result<(), E>,
) -> Result<Vec<Spread>, E> {
    spreads_gathering(metrics, GATHER, scan)
}

/// [`spreads`], gathering a rank's candidates once at most `gather` remain.
fn spreads_gathering<E>(
    metrics: usize,
    gather: u64,
    mut scan: impl FnMut(&mut dyn FnMut(&[f64])) -> Result<(), E>,
) -> Result<Vec<Spread>, E> {
    let mut count = vec![0usize; metrics];
    let mut max: Vec<Option<f64>> = vec![None; metrics];
    scan(&mut |values| {
        for ((x, c), m) in values.iter().zip(&mut count).zip(&mut max) {
            if !x.is_nan() {
                *c += 1;
                if m.is_none_or(|m| x.total_cmp(&m).is_gt()) {
                    *m = Some(*x);
                }
            }
        }
    })?;
    let mut targets: Vec<Target> = Vec::new();
    for (metric, &n) in count.iter().enumerate().filter(|(_, n)| **n > 0) {
        for p in PERCENTILES {
            let (_, lo, hi) = rank(n, p);
            for order in [lo, hi] {
                if !targets
                    .iter()
                    .any(|t| t.metric == metric && t.order == order)
                {
                    targets.push(Target {
                        metric,
                        order,
                        rank: order as u64,
                        prefix: 0,
                        bits: 0,
                        size: n as u64,
                        found: None,
                    });
                }
            }
        }
    }
    loop {
        let open: Vec<usize> = (0..targets.len())
            .filter(|&i| targets[i].found.is_none())
            .collect();
        if open.is_empty() {
            break;
        }
        let mut work: Vec<Work> = open
            .iter()
            .map(|&i| {
                let t = &targets[i];
                if t.size <= gather {
                    Work::Gather(Vec::with_capacity(t.size as usize))
                } else {
                    Work::Count(vec![0; 1 << t.digit_bits()])
                }
            })
            .collect();
        {
            let targets = &targets;
            scan(&mut |values| {
                for (w, &i) in work.iter_mut().zip(&open) {
                    let t = &targets[i];
                    let x = values[t.metric];
                    if x.is_nan() {
                        continue;
                    }
                    let k = key(x);
                    if t.holds(k) {
                        match w {
                            Work::Count(h) => h[t.digit(k)] += 1,
                            Work::Gather(g) => g.push(k),
                        }
                    }
                }
            })?;
        }
        for (w, &i) in work.into_iter().zip(&open) {
            let t = &mut targets[i];
            match w {
                Work::Gather(mut g) => {
                    g.sort_unstable();
                    t.found = Some(value(g[t.rank as usize]));
                }
                Work::Count(h) => {
                    let mut below = 0;
                    for (digit, &c) in h.iter().enumerate() {
                        if t.rank < below + c {
                            t.rank -= below;
                            t.prefix = (t.prefix << t.digit_bits()) | digit as u64;
                            t.bits += t.digit_bits();
                            t.size = c;
                            break;
                        }
                        below += c;
                    }
                    if t.bits == 64 {
                        // Every candidate has this key: the value is known.
                        t.found = Some(value(t.prefix));
                    }
                }
            }
        }
    }
    let order = |metric: usize, order: usize| {
        targets
            .iter()
            .find(|t| t.metric == metric && t.order == order)
            .and_then(|t| t.found)
            .expect("every wanted order statistic is found")
    };
    Ok((0..metrics)
        .map(|metric| {
            let n = count[metric];
            let at = |p: f64| {
                (n > 0).then(|| {
                    let (r, lo, hi) = rank(n, p);
                    interpolate(order(metric, lo), order(metric, hi), r, lo)
                })
            };
            Spread {
                count: n,
                p5: at(PERCENTILES[0]),
                p50: at(PERCENTILES[1]),
                p95: at(PERCENTILES[2]),
                max: max[metric],
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::convert::Infallible;

    /// The definition: sort the defined values, interpolate.
    fn sorted_spread(values: &[f64]) -> Spread {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
        v.sort_by(f64::total_cmp);
        Spread {
            count: v.len(),
            p5: percentile(&v, 5.0),
            p50: percentile(&v, 50.0),
            p95: percentile(&v, 95.0),
            max: v.last().copied(),
        }
    }

    fn by_scanning(columns: &[Vec<f64>]) -> (Vec<Spread>, usize) {
        gathering(columns, GATHER)
    }

    fn gathering(columns: &[Vec<f64>], gather: u64) -> (Vec<Spread>, usize) {
        let rows = columns.first().map_or(0, Vec::len);
        let mut passes = 0;
        let spreads = spreads_gathering(columns.len(), gather, |f| {
            passes += 1;
            let mut row = vec![0.0; columns.len()];
            for i in 0..rows {
                for (r, c) in row.iter_mut().zip(columns) {
                    *r = c[i];
                }
                f(&row);
            }
            Ok::<_, Infallible>(())
        })
        .unwrap();
        (spreads, passes)
    }

    fn same_bits(a: &Spread, b: &Spread) -> bool {
        let bits = |x: Option<f64>| x.map(f64::to_bits);
        a.count == b.count
            && bits(a.p5) == bits(b.p5)
            && bits(a.p50) == bits(b.p50)
            && bits(a.p95) == bits(b.p95)
            && bits(a.max) == bits(b.max)
    }

    #[test]
    fn keys_keep_total_order() {
        let xs = [
            f64::NEG_INFINITY,
            -1e300,
            -1.0,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            5e-324,
            1.0,
            f64::MAX,
            f64::INFINITY,
        ];
        for w in xs.windows(2) {
            assert!(key(w[0]) < key(w[1]), "{w:?}");
        }
        for x in xs {
            assert_eq!(value(key(x)).to_bits(), x.to_bits());
        }
    }

    #[test]
    fn many_values_are_narrowed_by_histograms_to_the_sorted_answer() {
        // 200,000 values (more than GATHER), a heavy tail, repeated values,
        // NaN gaps and both zeros: the histogram passes must fix the bits.
        let n = 200_000;
        let spread_col: Vec<f64> = (0..n)
            .map(|i| {
                let u = ((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64
                    / (1u64 << 53) as f64;
                match i % 97 {
                    0 => f64::NAN,
                    1 => -0.0,
                    2 => 0.0,
                    _ => (u * 20.0).exp() - 3.0,
                }
            })
            .collect();
        let constant = vec![0.25; n];
        let all_nan = vec![f64::NAN; n];
        let cols = [spread_col, constant, all_nan];
        let (got, passes) = by_scanning(&cols);
        for (g, c) in got.iter().zip(&cols) {
            assert!(same_bits(g, &sorted_spread(c)), "{g:?}");
        }
        assert!(passes > 2, "needed histogram passes ({passes})");
        assert!(passes <= 8, "{passes} passes");
        assert_eq!(got[2].count, 0);
        assert_eq!(got[2].p50, None);
    }

    #[test]
    fn a_small_sweep_takes_two_passes() {
        let cols = vec![(0..1000).map(f64::from).collect::<Vec<_>>()];
        let (got, passes) = by_scanning(&cols);
        assert_eq!(passes, 2);
        assert_eq!(got[0].p50, Some(499.5));
        assert_eq!(got[0].p5, Some(49.95));
    }

    proptest! {
        #[test]
        fn equals_sorting(values in prop::collection::vec(
            prop_oneof![
                Just(f64::NAN), Just(-0.0), Just(0.0), Just(1.0),
                any::<f64>(), -1e3..1e3f64,
            ],
            0..300,
        ), gather in 1..8u64) {
            // A small gather limit sends even short lists through the
            // histogram passes.
            let (got, _) = gathering(std::slice::from_ref(&values), gather);
            prop_assert!(same_bits(&got[0], &sorted_spread(&values)), "{:?} vs {:?}", got[0], sorted_spread(&values));
        }
    }
}
