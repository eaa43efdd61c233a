//! The MVFF's term sets as data: a term as the launch file writes it ([`TermConfig`]), its
//! checked form ([`Membership`]), the checks of a whole set ([`check_input_set`],
//! [`check_output_set`]) and why a set is refused ([`FuzzyError`]). The fuzzy engine compiles
//! its variables from these; inference itself is the planner's.

mod error;

use serde::{Deserialize, Serialize};

pub use error::FuzzyError;

/// The most terms one linguistic variable may have (the paper's largest set, theta_obs, has 7).
pub const MAX_TERMS: usize = 8;
/// The most premises one rule may have (the paper's gamma rules have 4).
pub const MAX_INPUTS: usize = 4;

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
    a: f64,
    b: f64,
    c: f64,
    d: f64,
}

impl Membership {
    /// A membership function that is never used (fills the unused slots of a fixed-size set).
    pub const EMPTY: Membership = Membership {
        a: 0.0,
        b: 0.0,
        c: 0.0,
        d: 0.0,
    };

    /// The foot where the rising edge starts (`-inf` for a left shoulder).
    pub fn a(&self) -> f64 {
        self.a
    }

    /// Where the rising edge reaches 1.
    pub fn b(&self) -> f64 {
        self.b
    }

    /// Where the falling edge leaves 1.
    pub fn c(&self) -> f64 {
        self.c
    }

    /// The foot where the falling edge ends (`+inf` for a right shoulder).
    pub fn d(&self) -> f64 {
        self.d
    }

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
    pub fn finite_points(&self) -> impl Iterator<Item = f64> {
        [self.a, self.b, self.c, self.d]
            .into_iter()
            .filter(|p| p.is_finite())
    }
}

/// The checked terms of an input variable over the universe `[lo, hi]`; `key` names the set
/// in errors (e.g. `algorithm.terms.d_alpha`). Checks every term, the set's size, that no name
/// is used twice and that the terms cover the universe.
pub fn check_input_set(
    key: &str,
    terms: &[TermConfig],
    lo: f64,
    hi: f64,
) -> Result<Vec<Membership>, FuzzyError> {
    let members = check_set(key, terms)?;
    check_coverage(key, &members, lo, hi)?;
    Ok(members)
}

/// The checked terms of an output variable: as for an input, and every term bounded (a
/// shoulder has no centroid).
pub fn check_output_set(key: &str, terms: &[TermConfig]) -> Result<Vec<Membership>, FuzzyError> {
    let members = check_set(key, terms)?;
    for (index, (term, config)) in members.iter().zip(terms).enumerate() {
        if !term.is_bounded() {
            return Err(FuzzyError::UnboundedOutput {
                key: format!("{key}[{index}]"),
                shape: config.shape.name(),
            });
        }
    }
    Ok(members)
}

/// Every term checked, at least one and at most [`MAX_TERMS`], no name twice.
fn check_set(key: &str, terms: &[TermConfig]) -> Result<Vec<Membership>, FuzzyError> {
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
    let mut members = Vec::with_capacity(terms.len());
    for (index, term) in terms.iter().enumerate() {
        if terms[..index].iter().any(|t| t.name == term.name) {
            return Err(FuzzyError::DuplicateTerm {
                key: key.to_string(),
                name: term.name.clone(),
            });
        }
        members.push(term.membership(&format!("{key}[{index}]"))?);
    }
    Ok(members)
}

/// Every point of `[lo, hi]` must have a term with a degree above zero. Each degree is
/// linear between consecutive breakpoints, so if their maximum vanished inside such a
/// piece it would vanish at the piece's midpoint: checking the breakpoints and the
/// midpoints is exact.
fn check_coverage(key: &str, members: &[Membership], lo: f64, hi: f64) -> Result<(), FuzzyError> {
    let mut points: Vec<f64> = vec![lo, hi];
    points.extend(
        members
            .iter()
            .flat_map(|m| m.finite_points())
            .filter(|p| *p > lo && *p < hi),
    );
    points.sort_by(f64::total_cmp);
    let midpoints: Vec<f64> = points.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    for &x in points.iter().chain(&midpoints) {
        if members.iter().all(|m| m.degree(x) <= 0.0) {
            return Err(FuzzyError::Uncovered {
                key: key.to_string(),
                lo,
                hi,
                at: x,
            });
        }
    }
    Ok(())
}

/// The term names `rules` (premises and conclusion, by name) use at `position` of their
/// premises (`None`: in their conclusions), in first-use order.
pub fn used_names<'a>(rules: &[(&'a [&'a str], &'a str)], position: Option<usize>) -> Vec<&'a str> {
    let mut names: Vec<&str> = Vec::new();
    for (premise, conclusion) in rules {
        let name = match position {
            Some(i) => premise.get(i).copied(),
            None => Some(*conclusion),
        };
        if let Some(name) = name {
            if !names.contains(&name) {
                names.push(name);
            }
        }
    }
    names
}

/// Every term the rules use (`used`) must be one of the set's term `names` (the set named
/// `key`), and every term of the set must be used.
pub fn check_names(key: &str, names: &[&str], used: &[&str]) -> Result<(), FuzzyError> {
    let expected = used.join(", ");
    if let Some(name) = used.iter().find(|n| !names.contains(n)) {
        return Err(FuzzyError::MissingTerm {
            key: key.to_string(),
            name: (*name).to_string(),
            expected,
        });
    }
    if let Some(name) = names.iter().find(|n| !used.contains(n)) {
        return Err(FuzzyError::UnusedTerm {
            key: key.to_string(),
            name: (*name).to_string(),
            expected,
        });
    }
    Ok(())
}
