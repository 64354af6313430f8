//! The cases of a study: a full grid, a given list, or a Latin-hypercube / Monte Carlo sample
//! drawn up front from a seeded generator.

use super::Column;
use crate::Error;

/// The most cases one design may hold: a bound on the memory of the design and of its result
/// rows (10⁸ cases of a few parameters are a few GiB), so that a typo in a grid's counts is an
/// error up front rather than an allocation failure.
pub const MAX_CASES: usize = 100_000_000;

/// One axis of a grid: a parameter and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameter.
    pub column: Column,
    /// Its values, in the order the grid visits them.
    pub values: Vec<f64>,
}

impl Axis {
    /// An axis with the given values.
    pub fn new(column: Column, values: Vec<f64>) -> Self {
        Self { column, values }
    }

    /// `count` equally spaced values from `from` to `to` inclusive (`count = 1` gives `from`).
    /// The values are `from + (to − from)·i/(count − 1)`, each computed from `i` alone, so that
    /// the last one is `to` exactly and no rounding accumulates along the axis.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for a non-finite bound, `count = 0` or `count` above
    /// [`MAX_CASES`] (checked before anything is allocated).
    pub fn linspace(column: Column, from: f64, to: f64, count: usize) -> Result<Self, Error> {
        if !from.is_finite() || !to.is_finite() {
            let bad = if from.is_finite() { to } else { from };
            return Err(Error::invalid_option(
                format!("{}: from/to", column.name),
                bad,
                "finite bounds",
            ));
        }
        if count == 0 || count > MAX_CASES {
            return Err(Error::invalid_option(
                format!("{}: count", column.name),
                count as f64,
                format!("1 to {MAX_CASES} values (MAX_CASES, the most cases of one design)"),
            ));
        }
        let values = (0..count)
            .map(|i| {
                if count == 1 {
                    from
                } else if i + 1 == count {
                    to
                } else {
                    from + (to - from) * (i as f64 / (count - 1) as f64)
                }
            })
            .collect();
        Ok(Self { column, values })
    }
}

/// The range `[low, high)` of a sampled parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Range {
    /// The parameter.
    pub column: Column,
    /// Lower bound (included).
    pub low: f64,
    /// Upper bound (excluded).
    pub high: f64,
}

impl Range {
    /// A range; checked when a design is built from it.
    pub fn new(column: Column, low: f64, high: f64) -> Self {
        Self { column, low, high }
    }
}

/// How a design's cases were made (kept for the result files' schema).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// Every combination of the axes' values, the last axis varying fastest.
    Grid,
    /// Cases given one by one.
    List,
    /// A Latin hypercube drawn with this seed.
    LatinHypercube {
        /// The generator's seed.
        seed: u64,
    },
    /// Independent uniform samples drawn with this seed.
    MonteCarlo {
        /// The generator's seed.
        seed: u64,
    },
}

impl std::fmt::Display for Sampling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Sampling::Grid => write!(f, "grid"),
            Sampling::List => write!(f, "list"),
            Sampling::LatinHypercube { seed } => write!(f, "latin_hypercube (seed {seed})"),
            Sampling::MonteCarlo { seed } => write!(f, "monte_carlo (seed {seed})"),
        }
    }
}

/// The cases of a study: every case is a value for each parameter, and its index in the design
/// is its identity in the result rows, the shards and the merge.
///
/// ```
/// use lagrangian::study::{Axis, Column, Design};
/// let d = Design::grid(vec![
///     Axis::linspace(Column::new("a", "s"), 0.0, 1.0, 3)?,
///     Axis::new(Column::new("b", "N"), vec![10.0, 20.0]),
/// ])?;
/// assert_eq!(d.len(), 6);
/// assert_eq!(d.case(1), &[0.0, 20.0]); // the last axis varies fastest
/// assert_eq!(d.case(5), &[1.0, 20.0]);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    params: Vec<Column>,
    /// Row-major: case `i` is `values[i·p .. (i+1)·p]`.
    values: Vec<f64>,
    sampling: Sampling,
}

impl Design {
    /// The full grid of the axes, the last axis varying fastest (case `i` of axes with counts
    /// `n₀, n₁, …` has the mixed-radix digits of `i`), as `numpy.meshgrid(indexing="ij")`.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for no axis, an empty axis, a non-finite value, two parameters of
    /// the same name, or more than [`MAX_CASES`] cases.
    pub fn grid(axes: Vec<Axis>) -> Result<Self, Error> {
        if axes.is_empty() {
            return Err(Error::invalid_option("axes", 0.0, "at least one axis"));
        }
        let mut n: usize = 1;
        for a in &axes {
            if a.values.is_empty() {
                return Err(Error::invalid_option(
                    format!("{}: values", a.column.name),
                    0.0,
                    "at least one value",
                ));
            }
            if let Some(v) = a.values.iter().find(|v| !v.is_finite()) {
                return Err(Error::invalid_option(
                    format!("{}: values", a.column.name),
                    *v,
                    "finite values",
                ));
            }
            n = n
                .checked_mul(a.values.len())
                .filter(|&n| n <= MAX_CASES)
                .ok_or_else(|| too_many(a.values.len() as f64))?;
        }
        let params: Vec<Column> = axes.iter().map(|a| a.column.clone()).collect();
        check_names(&params)?;
        let p = axes.len();
        let mut values = value_table(n, p)?;
        for i in 0..n {
            let row_start = values.len();
            values.resize(row_start + p, 0.0);
            let mut rest = i;
            for (j, a) in axes.iter().enumerate().rev() {
                values[row_start + j] = a.values[rest % a.values.len()];
                rest /= a.values.len();
            }
        }
        Ok(Self {
            params,
            values,
            sampling: Sampling::Grid,
        })
    }

    /// The given cases, one row of values (in the order of `params`) each.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for no parameter or no case, a row of the wrong length, a
    /// non-finite value, two parameters of the same name, or more than [`MAX_CASES`] cases.
    pub fn list(params: Vec<Column>, rows: &[Vec<f64>]) -> Result<Self, Error> {
        if params.is_empty() || rows.is_empty() {
            return Err(Error::invalid_option(
                "cases",
                rows.len() as f64,
                "at least one parameter and one case",
            ));
        }
        if rows.len() > MAX_CASES {
            return Err(too_many(rows.len() as f64));
        }
        check_names(&params)?;
        let mut values = value_table(rows.len(), params.len())?;
        for (i, r) in rows.iter().enumerate() {
            if r.len() != params.len() {
                return Err(Error::invalid_option(
                    format!("case {i}: number of values"),
                    r.len() as f64,
                    format!("one value per parameter ({})", params.len()),
                ));
            }
            if let Some(v) = r.iter().find(|v| !v.is_finite()) {
                return Err(Error::invalid_option(
                    format!("case {i}: value"),
                    *v,
                    "finite values",
                ));
            }
            values.extend_from_slice(r);
        }
        Ok(Self {
            params,
            values,
            sampling: Sampling::List,
        })
    }

    /// A Latin hypercube of `n` cases over the ranges: each range cut into `n` equal strata,
    /// every stratum of every parameter used once, the strata paired at random and each value
    /// uniform within its stratum. Every number is drawn up front from [`SplitMix64`] seeded
    /// with `seed`, in a fixed order (for each parameter: its permutation by Fisher–Yates, then
    /// the offsets within the strata), so the design depends on `(ranges, n, seed)` alone.
    ///
    /// ```
    /// use lagrangian::study::{Column, Design, Range};
    /// let r = vec![Range::new(Column::new("x", "m"), 0.0, 1.0)];
    /// let d = Design::latin_hypercube(r.clone(), 10, 7)?;
    /// // One value in each tenth of the range.
    /// let mut strata: Vec<usize> = (0..10).map(|i| (d.case(i)[0] * 10.0) as usize).collect();
    /// strata.sort();
    /// assert_eq!(strata, (0..10).collect::<Vec<_>>());
    /// assert_eq!(d, Design::latin_hypercube(r, 10, 7)?); // the same seed, the same design
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// As [`monte_carlo`](Self::monte_carlo).
    pub fn latin_hypercube(ranges: Vec<Range>, n: usize, seed: u64) -> Result<Self, Error> {
        check_ranges(&ranges, n)?;
        let p = ranges.len();
        let mut rng = SplitMix64::new(seed);
        let mut values = value_table(n, p)?;
        values.resize(n * p, 0.0);
        let mut perm: Vec<usize> = Vec::with_capacity(n);
        for (j, r) in ranges.iter().enumerate() {
            perm.clear();
            perm.extend(0..n);
            for i in (1..n).rev() {
                let k = rng.below(i as u64 + 1) as usize;
                perm.swap(i, k);
            }
            for (i, &stratum) in perm.iter().enumerate() {
                let u = (stratum as f64 + rng.next_f64()) / n as f64;
                values[i * p + j] = lerp(r, u);
            }
        }
        Ok(Self {
            params: ranges.into_iter().map(|r| r.column).collect(),
            values,
            sampling: Sampling::LatinHypercube { seed },
        })
    }

    /// `n` independent cases, each value uniform in its range, drawn up front from
    /// [`SplitMix64`] seeded with `seed` (case by case, parameter by parameter).
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for no range, `n = 0` or above [`MAX_CASES`], a range that is
    /// not finite with `low < high`, or two parameters of the same name.
    pub fn monte_carlo(ranges: Vec<Range>, n: usize, seed: u64) -> Result<Self, Error> {
        check_ranges(&ranges, n)?;
        let mut rng = SplitMix64::new(seed);
        let mut values = value_table(n, ranges.len())?;
        for _ in 0..n {
            for r in &ranges {
                values.push(lerp(r, rng.next_f64()));
            }
        }
        Ok(Self {
            params: ranges.into_iter().map(|r| r.column).collect(),
            values,
            sampling: Sampling::MonteCarlo { seed },
        })
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        self.values.len() / self.params.len()
    }

    /// Whether the design has no case (never true for a design that was built successfully).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The parameters, in column order.
    pub fn params(&self) -> &[Column] {
        &self.params
    }

    /// The values of case `i`, in the order of [`params`](Self::params).
    ///
    /// # Panics
    /// If `i ≥ len()` (an index the caller made up, not user input).
    pub fn case(&self, i: usize) -> &[f64] {
        let p = self.params.len();
        &self.values[i * p..(i + 1) * p]
    }

    /// How the cases were made.
    pub fn sampling(&self) -> Sampling {
        self.sampling
    }
}

fn lerp(r: &Range, u: f64) -> f64 {
    // u ∈ [0, 1): the value stays below `high` unless rounding lands on it.
    (r.low + (r.high - r.low) * u).min(r.high)
}

/// An empty table with room for `cases × params` values, or an error naming the sizes if that
/// overflows or the memory cannot be had (`try_reserve_exact`: an error, not the process's
/// abort on an allocation failure).
fn value_table(cases: usize, params: usize) -> Result<Vec<f64>, Error> {
    let refuse = || {
        Error::invalid_option(
            "number of cases × parameters",
            cases as f64 * params as f64,
            format!(
                "a design whose {cases} cases of {params} parameters fit in memory (8 bytes a \
                 value)"
            ),
        )
    };
    let n = cases.checked_mul(params).ok_or_else(refuse)?;
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| refuse())?;
    Ok(v)
}

fn too_many(v: f64) -> Error {
    Error::invalid_option(
        "number of cases",
        v,
        format!("at most {MAX_CASES} cases in one design"),
    )
}

fn check_ranges(ranges: &[Range], n: usize) -> Result<(), Error> {
    if ranges.is_empty() {
        return Err(Error::invalid_option("ranges", 0.0, "at least one range"));
    }
    if n == 0 || n > MAX_CASES {
        return Err(Error::invalid_option(
            "number of cases",
            n as f64,
            format!("1 to {MAX_CASES} cases"),
        ));
    }
    for r in ranges {
        if !(r.low.is_finite() && r.high.is_finite() && r.low < r.high) {
            return Err(Error::invalid_option(
                format!("{}: range", r.column.name),
                if r.low.is_finite() { r.high } else { r.low },
                format!(
                    "finite bounds with low < high (got [{}, {}])",
                    r.low, r.high
                ),
            ));
        }
    }
    let params: Vec<Column> = ranges.iter().map(|r| r.column.clone()).collect();
    check_names(&params)
}

fn check_names(params: &[Column]) -> Result<(), Error> {
    for (i, c) in params.iter().enumerate() {
        c.check()?;
        if params[..i].iter().any(|d| d.name == c.name) {
            return Err(Error::Study {
                location: "parameters".into(),
                message: format!("the parameter `{}` is given twice", c.name),
            });
        }
    }
    Ok(())
}

/// SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number generators", OOPSLA
/// 2014; Vigna's reference C code `splitmix64.c`): a 64-bit counter advanced by the golden-ratio
/// increment and passed through a bijective mixer.
///
/// Written here rather than taken from a crate so that a design drawn from a seed is the same
/// design forever: the algorithm is fixed by its published constants (the unit tests check the
/// reference code's outputs), it cannot change with a crate's version or default generator, and
/// a study needs only a few numbers per case, not a cryptographic or long-period generator.
/// [`next_f64`](Self::next_f64) takes the top 53 bits (uniform on `[0, 1)` in steps of 2⁻⁵³).
///
/// ```
/// use lagrangian::study::SplitMix64;
/// let mut g = SplitMix64::new(0);
/// assert_eq!(g.next_u64(), 0xe220_a839_7b1d_cdaf); // splitmix64.c from state 0
/// ```
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose state is `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform on `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform on `0..bound` (`bound > 0`) by Lemire's multiply-shift, without rejection: the
    /// bias is below `bound / 2⁶⁴`, far beneath anything a study of ≤ 10⁸ cases could show.
    pub fn below(&mut self, bound: u64) -> u64 {
        ((self.next_u64() as u128 * bound as u128) >> 64) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_code() {
        // Outputs of Vigna's splitmix64.c from state 0 (also the seeding sequence of
        // xoshiro256** in its reference implementation).
        let mut g = SplitMix64::new(0);
        let want = [
            0xe220_a839_7b1d_cdaf_u64,
            0x6e78_9e6a_a1b9_65f4,
            0x06c4_5d18_8009_454f,
            0xf88b_b8a8_724c_81ec,
        ];
        for w in want {
            assert_eq!(g.next_u64(), w);
        }
    }

    #[test]
    fn uniform_mean_and_below_range() {
        let mut g = SplitMix64::new(42);
        let n = 100_000;
        let mean = (0..n).map(|_| g.next_f64()).sum::<f64>() / n as f64;
        // Standard error of the mean of U(0,1) over 1e5 draws: 0.29/316 ≈ 9e-4.
        assert!((mean - 0.5).abs() < 5e-3, "{mean}");
        let mut counts = [0usize; 7];
        for _ in 0..70_000 {
            counts[g.below(7) as usize] += 1;
        }
        for c in counts {
            assert!((c as f64 - 10_000.0).abs() < 500.0, "{counts:?}");
        }
    }

    #[test]
    fn grid_order_and_errors() {
        let d = Design::grid(vec![
            Axis::new(Column::new("a", "-"), vec![1.0, 2.0]),
            Axis::new(Column::new("b", "-"), vec![10.0, 20.0, 30.0]),
        ])
        .unwrap();
        let rows: Vec<&[f64]> = (0..d.len()).map(|i| d.case(i)).collect();
        assert_eq!(
            rows,
            vec![
                &[1.0, 10.0][..],
                &[1.0, 20.0],
                &[1.0, 30.0],
                &[2.0, 10.0],
                &[2.0, 20.0],
                &[2.0, 30.0]
            ]
        );
        assert!(Design::grid(vec![]).is_err());
        assert!(Design::grid(vec![Axis::new(Column::new("a", "-"), vec![f64::NAN])]).is_err());
        let dup = Design::grid(vec![
            Axis::new(Column::new("a", "-"), vec![1.0]),
            Axis::new(Column::new("a", "-"), vec![1.0]),
        ]);
        assert!(dup.unwrap_err().to_string().contains("twice"));
        let big = Axis::linspace(Column::new("x", "-"), 0.0, 1.0, 100_000).unwrap();
        let mut big2 = big.clone();
        big2.column.name = "y".into();
        assert!(Design::grid(vec![big, big2]).is_err());
    }

    #[test]
    fn linspace_ends_exactly() {
        let a = Axis::linspace(Column::new("x", "-"), 0.1, 0.7, 7).unwrap();
        assert_eq!(a.values[0], 0.1);
        assert_eq!(a.values[6], 0.7);
        for w in a.values.windows(2) {
            assert!((w[1] - w[0] - 0.1).abs() < 1e-15);
        }
        assert!(Axis::linspace(Column::new("x", "-"), 0.0, f64::INFINITY, 3).is_err());
        assert!(Axis::linspace(Column::new("x", "-"), 0.0, 1.0, 0).is_err());
    }

    #[test]
    fn latin_hypercube_strata_and_monte_carlo_range() {
        let r = vec![
            Range::new(Column::new("x", "m"), -2.0, 2.0),
            Range::new(Column::new("y", "s"), 10.0, 11.0),
        ];
        let n = 50;
        let d = Design::latin_hypercube(r.clone(), n, 3).unwrap();
        for (j, rj) in r.iter().enumerate() {
            let mut s: Vec<usize> = (0..n)
                .map(|i| ((d.case(i)[j] - rj.low) / (rj.high - rj.low) * n as f64) as usize)
                .collect();
            s.sort_unstable();
            assert_eq!(s, (0..n).collect::<Vec<_>>());
        }
        assert_ne!(d, Design::latin_hypercube(r.clone(), n, 4).unwrap());
        let m = Design::monte_carlo(r.clone(), 1000, 3).unwrap();
        for i in 0..m.len() {
            let c = m.case(i);
            assert!((-2.0..2.0).contains(&c[0]) && (10.0..11.0).contains(&c[1]));
        }
        assert!(Design::monte_carlo(r.clone(), 0, 1).is_err());
        let bad = vec![Range::new(Column::new("x", "m"), 1.0, 1.0)];
        assert!(Design::latin_hypercube(bad, 5, 1).is_err());
    }
}
