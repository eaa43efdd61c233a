//! Terms and variables: a term as the launch file writes it ([`TermConfig`]), its checked
//! form ([`Membership`]), the degrees of a variable's terms ([`Degrees`]) and the variable
//! itself ([`LinguisticVariable`]).

use serde::{Deserialize, Serialize};

use super::capacity::MAX_TERMS;
use super::error::FuzzyError;

/// The shape of a membership function, and how many breakpoints (`points`) it takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// `points = [a, b, c]`: 0 at `a`, 1 at `b`, 0 at `c`.
    Triangle,
    /// `points = [a, b, c, d]`: 0 at `a`, 1 on `[b, c]`, 0 at `d`.
    Trapezoid,
    /// `points = [c, d]`: 1 at and below `c`, falling to 0 at `d` (the left end of a set).
    LeftShoulder,
    /// `points = [a, b]`: 0 at `a`, rising to 1 at `b` and 1 above (the right end of a set).
    RightShoulder,
}

impl Shape {
    /// How many breakpoints the shape takes.
    pub fn point_count(self) -> usize {
        match self {
            Shape::Triangle => 3,
            Shape::Trapezoid => 4,
            Shape::LeftShoulder | Shape::RightShoulder => 2,
        }
    }

    /// The name used in the launch file.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Triangle => "triangle",
            Shape::Trapezoid => "trapezoid",
            Shape::LeftShoulder => "left_shoulder",
            Shape::RightShoulder => "right_shoulder",
        }
    }
}

/// One linguistic term as data: `{ name = "S", shape = "triangle", points = [0.0, 0.5, 1.0] }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TermConfig {
    /// The term's name, as the rule tables spell it (e.g. `"Near"`, `"LF"`).
    pub name: String,
    /// The membership function's shape.
    pub shape: Shape,
    /// The breakpoints, non-decreasing, in the variable's normalised units; as many as the
    /// shape takes.
    pub points: Vec<f64>,
}

impl TermConfig {
    /// A term from its parts.
    pub fn new(name: &str, shape: Shape, points: &[f64]) -> TermConfig {
        TermConfig {
            name: name.to_string(),
            shape,
            points: points.to_vec(),
        }
    }

    /// The checked membership function; `key` names the term in errors
    /// (e.g. `algorithm.terms.d_alpha[1]`).
    pub fn membership(&self, key: &str) -> Result<Membership, FuzzyError> {
        let expected = self.shape.point_count();
        if self.points.len() != expected {
            return Err(FuzzyError::WrongPointCount {
                key: format!("{key}.points"),
                shape: self.shape.name(),
                expected,
                got: self.points.len(),
            });
        }
        if let Some((index, value)) = self.points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(FuzzyError::NonFinitePoint {
                key: format!("{key}.points[{index}]"),
                value: *value,
            });
        }
        if self.points.windows(2).any(|w| w[1] < w[0]) {
            return Err(FuzzyError::UnorderedPoints {
                key: format!("{key}.points"),
                points: self.points.clone(),
            });
        }
        let p = &self.points;
        let (a, b, c, d) = match self.shape {
            Shape::Triangle => (p[0], p[1], p[1], p[2]),
            Shape::Trapezoid => (p[0], p[1], p[2], p[3]),
            Shape::LeftShoulder => (f64::NEG_INFINITY, f64::NEG_INFINITY, p[0], p[1]),
            Shape::RightShoulder => (p[0], p[1], f64::INFINITY, f64::INFINITY),
        };
        if self.shape != Shape::LeftShoulder && self.shape != Shape::RightShoulder && a >= d {
            return Err(FuzzyError::ZeroWidth {
                key: format!("{key}.points"),
                points: self.points.clone(),
            });
        }
        Ok(Membership { a, b, c, d })
    }
}

/// A checked membership function: the trapezoid `a <= b <= c <= d` (see the module docs;
/// shoulders have infinite ends).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Membership {
    pub(super) a: f64,
    pub(super) b: f64,
    pub(super) c: f64,
    pub(super) d: f64,
}

impl Membership {
    /// The degree of membership of `x`, in [0, 1] (0 for NaN).
    #[inline]
    pub fn degree(&self, x: f64) -> f64 {
        if x < self.b {
            if x <= self.a {
                0.0
            } else {
                (x - self.a) / (self.b - self.a)
            }
        } else if x <= self.c {
            1.0
        } else if x < self.d {
            (self.d - x) / (self.d - self.c)
        } else {
            // At or past d, and NaN (every comparison above is false).
            0.0
        }
    }

    /// True when both ends are finite (not a shoulder).
    pub fn is_bounded(&self) -> bool {
        self.a.is_finite() && self.d.is_finite()
    }

    /// The finite breakpoints.
    fn finite_points(&self) -> impl Iterator<Item = f64> {
        [self.a, self.b, self.c, self.d]
            .into_iter()
            .filter(|p| p.is_finite())
    }
}

/// Degrees of membership (or clip levels) of the terms of one variable, in term order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Degrees {
    pub(super) values: [f64; MAX_TERMS],
    pub(super) len: usize,
}

impl Degrees {
    /// `len` zeros (at most [`MAX_TERMS`]).
    pub fn zeros(len: usize) -> Degrees {
        Degrees {
            values: [0.0; MAX_TERMS],
            len: len.min(MAX_TERMS),
        }
    }

    /// The degrees as a slice, one per term.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }

    /// Degrees from a slice (at most [`MAX_TERMS`] values are taken).
    pub fn from_slice(values: &[f64]) -> Degrees {
        let mut d = Degrees::zeros(values.len());
        d.values[..d.len].copy_from_slice(&values[..d.len]);
        d
    }
}

/// A linguistic variable: a named set of terms over a normalised universe.
#[derive(Debug, Clone, PartialEq)]
pub struct LinguisticVariable {
    pub(super) key: String,
    pub(super) names: Vec<String>,
    pub(super) terms: [Membership; MAX_TERMS],
    pub(super) len: usize,
    pub(super) lo: f64,
    pub(super) hi: f64,
}

/// A membership function that is never used (fills the unused slots).
const EMPTY: Membership = Membership {
    a: 0.0,
    b: 0.0,
    c: 0.0,
    d: 0.0,
};

impl LinguisticVariable {
    /// An input variable over the universe `[lo, hi]` (requires `lo < hi`, both finite);
    /// `key` names it in errors. Checks every term and that the terms cover the universe.
    pub fn input(
        key: &str,
        terms: &[TermConfig],
        lo: f64,
        hi: f64,
    ) -> Result<LinguisticVariable, FuzzyError> {
        let mut variable = Self::compile(key, terms)?;
        variable.lo = lo;
        variable.hi = hi;
        variable.check_coverage()?;
        Ok(variable)
    }

    /// An output variable: every term bounded; the universe is the hull of their supports.
    pub fn output(key: &str, terms: &[TermConfig]) -> Result<LinguisticVariable, FuzzyError> {
        let mut variable = Self::compile(key, terms)?;
        for (index, (term, config)) in variable.memberships().iter().zip(terms).enumerate() {
            if !term.is_bounded() {
                return Err(FuzzyError::UnboundedOutput {
                    key: format!("{key}[{index}]"),
                    shape: config.shape.name(),
                });
            }
        }
        let members = variable.memberships();
        let lo = members.iter().map(|m| m.a).fold(f64::INFINITY, f64::min);
        let hi = members
            .iter()
            .map(|m| m.d)
            .fold(f64::NEG_INFINITY, f64::max);
        variable.lo = lo;
        variable.hi = hi;
        Ok(variable)
    }

    fn compile(key: &str, terms: &[TermConfig]) -> Result<LinguisticVariable, FuzzyError> {
        if terms.is_empty() {
            return Err(FuzzyError::NoTerms {
                key: key.to_string(),
            });
        }
        if terms.len() > MAX_TERMS {
            return Err(FuzzyError::TooManyTerms {
                key: key.to_string(),
                count: terms.len(),
                max: MAX_TERMS,
            });
        }
        let mut compiled = [EMPTY; MAX_TERMS];
        let mut names = Vec::with_capacity(terms.len());
        for (index, term) in terms.iter().enumerate() {
            if names.contains(&term.name) {
                return Err(FuzzyError::DuplicateTerm {
                    key: key.to_string(),
                    name: term.name.clone(),
                });
            }
            compiled[index] = term.membership(&format!("{key}[{index}]"))?;
            names.push(term.name.clone());
        }
        Ok(LinguisticVariable {
            key: key.to_string(),
            names,
            terms: compiled,
            len: terms.len(),
            lo: 0.0,
            hi: 0.0,
        })
    }

    /// Every point of `[lo, hi]` must have a term with a degree above zero. Each degree is
    /// linear between consecutive breakpoints, so if their maximum vanished inside such a
    /// piece it would vanish at the piece's midpoint: checking the breakpoints and the
    /// midpoints is exact.
    fn check_coverage(&self) -> Result<(), FuzzyError> {
        let mut points: Vec<f64> = vec![self.lo, self.hi];
        points.extend(
            self.memberships()
                .iter()
                .flat_map(|m| m.finite_points())
                .filter(|p| *p > self.lo && *p < self.hi),
        );
        points.sort_by(f64::total_cmp);
        let midpoints: Vec<f64> = points.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        for &x in points.iter().chain(&midpoints) {
            if self.memberships().iter().all(|m| m.degree(x) <= 0.0) {
                return Err(FuzzyError::Uncovered {
                    key: self.key.clone(),
                    lo: self.lo,
                    hi: self.hi,
                    at: x,
                });
            }
        }
        Ok(())
    }

    /// The key that names the variable in errors.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The term names, in order.
    pub fn term_names(&self) -> &[String] {
        &self.names
    }

    /// The index of the term called `name`.
    pub fn term_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The compiled membership functions, in term order.
    pub fn memberships(&self) -> &[Membership] {
        &self.terms[..self.len]
    }

    /// The universe `[lo, hi]`.
    pub fn universe(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// The degree of every term for the crisp value `x`, clamped into the universe first
    /// (a NaN belongs to no term).
    pub fn fuzzify(&self, x: f64) -> Degrees {
        let mut degrees = Degrees::zeros(self.len);
        if x.is_nan() {
            return degrees;
        }
        let x = x.max(self.lo).min(self.hi);
        for (slot, term) in degrees.values.iter_mut().zip(self.memberships()) {
            *slot = term.degree(x);
        }
        degrees
    }
}
