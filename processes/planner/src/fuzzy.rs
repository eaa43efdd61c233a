//! A small Mamdani fuzzy inference engine: linguistic variables with piecewise-linear term
//! sets, complete rule tables, min–max inference and an exact centroid.
//!
//! # Pieces
//!
//! * [`TermConfig`]: one term as data (a name, a [`Shape`] and its breakpoints), the form the
//!   launch file uses. [`Membership`] is its checked, compiled form: a trapezoid
//!   `a <= b <= c <= d` (rising from `a` to `b`, 1 on `[b, c]`, falling to `d`); a triangle has
//!   `b = c`, a left shoulder `a = b = -inf` (1 at and below `c`), a right shoulder
//!   `c = d = +inf` (1 at and above `b`).
//! * [`LinguisticVariable`]: a named term set. An *input* variable has a universe of discourse
//!   `[lo, hi]` (its normalised range): crisp values are clamped into it, and every point of
//!   it must belong to some term with a degree above zero (checked when built). An *output*
//!   variable's terms must be bounded (no shoulders); its universe is the hull of their
//!   supports.
//! * [`RuleBase`]: a complete rule table over up to [`MAX_INPUTS`] input variables: exactly
//!   one rule per combination of input terms, `IF x1 is A and x2 is B ... THEN y is C`, every
//!   term of every variable used (checked when built, by name).
//! * [`FuzzySystem`]: input variables, a rule base and an output variable;
//!   [`FuzzySystem::evaluate`] maps crisp inputs to a crisp output.
//!
//! # Inference
//!
//! Mamdani min–max: the firing strength of a rule is the minimum of its premises' degrees
//! (fuzzy AND = min), each output term is clipped at the maximum strength of the rules that
//! conclude it (implication = min, aggregation = max), and the aggregated set is
//! `mu(y) = max_k min(h_k, mu_k(y))`. Rules whose strength is zero change no maximum, so
//! [`RuleBase::fire`] visits only the combinations of terms with a non-zero degree (with
//! overlapping neighbours, at most 2 per input: 16 of the 140 gamma rules); the result is
//! exactly that of evaluating every rule.
//!
//! # Defuzzification
//!
//! [`centroid`] is the **exact** centroid `int y mu(y) dy / int mu(y) dy` of the aggregated
//! set, not a sampled one. `mu` is piecewise linear: the engine cuts the universe at every
//! breakpoint of the clipped terms (their feet and the points where their edges reach the
//! clip level), so that inside each piece every clipped term is one line. Inside a piece it
//! adds, as further cuts, every crossing of two of those lines that lies strictly inside it
//! (at most one per pair of terms). Between consecutive cuts no two lines cross, so one line
//! is on top throughout and `mu` is linear there: the engine integrates the segment from
//! `(x0, max of the lines at x0)` to `(x1, max of the lines at x1)` in closed form (area and
//! first moment). Nothing depends on *which* line is on top, so two terms clipped at one
//! level, whose lines differ by an ulp or meet at a breakpoint, are handled like any other
//! (following the envelope from line to line instead loses pieces of it when rounding puts
//! the wrong one of two equal lines on top). The only error is floating-point rounding
//! (relative error of the order of 1e-15; the tests hold it to 1e-12 against hand-computed
//! values and against an independent exact integration on random clip sets).
//!
//! # Allocation
//!
//! Building a variable or a rule base allocates (names, the rule table); evaluating does not:
//! degrees, clip levels and the centroid's breakpoints and crossings live in fixed-size arrays
//! on the stack.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The most terms one linguistic variable may have (the paper's largest set, theta_obs, has 7).
pub const MAX_TERMS: usize = 8;
/// The most premises one rule may have (the paper's gamma rules have 4).
pub const MAX_INPUTS: usize = 4;
/// Breakpoints of the clipped output terms: each bounded term contributes its feet and the two
/// points where its edges reach the clip level.
const MAX_BREAKPOINTS: usize = 4 * MAX_TERMS;
/// Crossings of the lines of the clipped terms inside one piece between breakpoints: one per
/// pair of terms.
const MAX_CROSSINGS: usize = MAX_TERMS * (MAX_TERMS - 1) / 2;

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

/// Why a term set, a rule base or a fuzzy system was refused. Every variant names the
/// configuration key it is about.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FuzzyError {
    /// A term has the wrong number of breakpoints for its shape.
    #[error("`{key}` has {got} points; a {shape} takes {expected}")]
    WrongPointCount {
        /// The key.
        key: String,
        /// The shape's name.
        shape: &'static str,
        /// How many it takes.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A breakpoint is NaN or infinite.
    #[error("`{key}` = {value} is not finite")]
    NonFinitePoint {
        /// The key.
        key: String,
        /// The value.
        value: f64,
    },
    /// The breakpoints decrease somewhere.
    #[error("`{key}` = {points:?} must be non-decreasing")]
    UnorderedPoints {
        /// The key.
        key: String,
        /// The points given.
        points: Vec<f64>,
    },
    /// A triangle or trapezoid whose first and last points coincide (an empty support).
    #[error("`{key}` = {points:?} has no width: the first point must be below the last")]
    ZeroWidth {
        /// The key.
        key: String,
        /// The points given.
        points: Vec<f64>,
    },
    /// A term set with no terms.
    #[error("`{key}` has no terms")]
    NoTerms {
        /// The key.
        key: String,
    },
    /// A term set with more than [`MAX_TERMS`] terms.
    #[error("`{key}` has {count} terms; at most {max} are supported")]
    TooManyTerms {
        /// The key.
        key: String,
        /// How many were given.
        count: usize,
        /// [`MAX_TERMS`].
        max: usize,
    },
    /// Two terms of one set share a name.
    #[error("`{key}` names the term `{name}` twice")]
    DuplicateTerm {
        /// The key.
        key: String,
        /// The name.
        name: String,
    },
    /// A point of an input variable's universe belongs to no term.
    #[error(
        "`{key}` does not cover its universe [{lo}, {hi}]: no term has a degree above 0 at {at}"
    )]
    Uncovered {
        /// The key.
        key: String,
        /// Lower end of the universe.
        lo: f64,
        /// Upper end of the universe.
        hi: f64,
        /// A point no term covers.
        at: f64,
    },
    /// An output term with an infinite end: the centroid needs bounded output sets.
    #[error(
        "`{key}` is a {shape}: output terms must be bounded (a triangle or a trapezoid) for the \
         centroid"
    )]
    UnboundedOutput {
        /// The key of the term.
        key: String,
        /// Its shape's name.
        shape: &'static str,
    },
    /// The rules use a term the set does not have.
    #[error("`{key}` has no term `{name}`, which the rules use (they use {expected})")]
    MissingTerm {
        /// The key of the term set.
        key: String,
        /// The term the rules use.
        name: String,
        /// Every term the rules use for this variable, comma-separated.
        expected: String,
    },
    /// The set has a term no rule uses.
    #[error("`{key}` has the term `{name}`, which no rule uses (the rules use {expected})")]
    UnusedTerm {
        /// The key of the term set.
        key: String,
        /// The unused term.
        name: String,
        /// Every term the rules use for this variable, comma-separated.
        expected: String,
    },
    /// A rule with the wrong number of premises, or a system with too many inputs.
    #[error("rule base for `{key}`: {problem}")]
    RuleShape {
        /// The key of the output variable.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// Two rules with the same premises.
    #[error("rule base for `{key}`: two rules for {premise}")]
    DuplicateRule {
        /// The key of the output variable.
        key: String,
        /// The premise, as term names.
        premise: String,
    },
    /// A combination of input terms without a rule.
    #[error("rule base for `{key}`: no rule for {premise}")]
    MissingRule {
        /// The key of the output variable.
        key: String,
        /// The premise, as term names.
        premise: String,
    },
}

/// Degrees of membership (or clip levels) of the terms of one variable, in term order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Degrees {
    values: [f64; MAX_TERMS],
    len: usize,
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
    key: String,
    names: Vec<String>,
    terms: [Membership; MAX_TERMS],
    len: usize,
    lo: f64,
    hi: f64,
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

/// One rule: `IF input_1 is premise[0] and ... THEN output is conclusion`, by term names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rule<'a> {
    /// One term name per input variable, in the order of the inputs.
    pub premise: &'a [&'a str],
    /// The output term.
    pub conclusion: &'a str,
}

/// A complete rule table: one consequent (an output term index) per combination of input
/// terms, stored row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBase {
    inputs: usize,
    sizes: [usize; MAX_INPUTS],
    strides: [usize; MAX_INPUTS],
    output_terms: usize,
    consequents: Vec<u8>,
}

/// The term names a set of rules uses for one variable, in first-use order.
fn used_names<'a>(rules: &[Rule<'a>], position: Option<usize>) -> Vec<&'a str> {
    let mut names: Vec<&str> = Vec::new();
    for rule in rules {
        let name = match position {
            Some(i) => rule.premise.get(i).copied(),
            None => Some(rule.conclusion),
        };
        if let Some(name) = name {
            if !names.contains(&name) {
                names.push(name);
            }
        }
    }
    names
}

/// Every term the rules use must exist in the variable, and every term of the variable must
/// be used.
fn match_names(variable: &LinguisticVariable, used: &[&str]) -> Result<(), FuzzyError> {
    let expected = used.join(", ");
    if let Some(name) = used.iter().find(|n| variable.term_index(n).is_none()) {
        return Err(FuzzyError::MissingTerm {
            key: variable.key.clone(),
            name: (*name).to_string(),
            expected,
        });
    }
    if let Some(name) = variable
        .term_names()
        .iter()
        .find(|n| !used.contains(&n.as_str()))
    {
        return Err(FuzzyError::UnusedTerm {
            key: variable.key.clone(),
            name: name.clone(),
            expected,
        });
    }
    Ok(())
}

impl RuleBase {
    /// The rule table of `rules` over `inputs` concluding on `output`. Refuses term names the
    /// variables lack, terms no rule uses, two rules with one premise and a missing
    /// combination.
    pub fn complete(
        inputs: &[&LinguisticVariable],
        output: &LinguisticVariable,
        rules: &[Rule<'_>],
    ) -> Result<RuleBase, FuzzyError> {
        let shape_error = |problem: String| FuzzyError::RuleShape {
            key: output.key.clone(),
            problem,
        };
        if inputs.is_empty() || inputs.len() > MAX_INPUTS {
            return Err(shape_error(format!(
                "{} inputs; 1 to {MAX_INPUTS} are supported",
                inputs.len()
            )));
        }
        if let Some(rule) = rules.iter().find(|r| r.premise.len() != inputs.len()) {
            return Err(shape_error(format!(
                "the rule {:?} -> {} has {} premises for {} inputs",
                rule.premise,
                rule.conclusion,
                rule.premise.len(),
                inputs.len()
            )));
        }
        for (position, variable) in inputs.iter().enumerate() {
            match_names(variable, &used_names(rules, Some(position)))?;
        }
        match_names(output, &used_names(rules, None))?;
        let mut sizes = [1; MAX_INPUTS];
        let mut strides = [0; MAX_INPUTS];
        let mut cells = 1;
        for (i, variable) in inputs.iter().enumerate().rev() {
            sizes[i] = variable.len;
            strides[i] = cells;
            cells *= variable.len;
        }
        const UNSET: u8 = u8::MAX;
        let mut consequents = vec![UNSET; cells];
        let premise_text = |premise: &[&str]| premise.join(" and ");
        for rule in rules {
            let mut cell = 0;
            for (i, (variable, name)) in inputs.iter().zip(rule.premise).enumerate() {
                // The names were matched above, so the lookups succeed.
                cell += variable.term_index(name).unwrap_or(0) * strides[i];
            }
            if consequents[cell] != UNSET {
                return Err(FuzzyError::DuplicateRule {
                    key: output.key.clone(),
                    premise: premise_text(rule.premise),
                });
            }
            // Output term indices are below MAX_TERMS, so they fit a u8.
            consequents[cell] = output.term_index(rule.conclusion).unwrap_or(0) as u8;
        }
        if let Some(cell) = consequents.iter().position(|c| *c == UNSET) {
            let premise: Vec<&str> = inputs
                .iter()
                .enumerate()
                .map(|(i, v)| v.names[(cell / strides[i]) % sizes[i]].as_str())
                .collect();
            return Err(FuzzyError::MissingRule {
                key: output.key.clone(),
                premise: premise_text(&premise),
            });
        }
        Ok(RuleBase {
            inputs: inputs.len(),
            sizes,
            strides,
            output_terms: output.len,
            consequents,
        })
    }

    /// Number of input variables.
    pub fn input_count(&self) -> usize {
        self.inputs
    }

    /// Number of rules (cells of the table).
    pub fn rule_count(&self) -> usize {
        self.consequents.len()
    }

    /// The output term index the rule with these input term indices concludes; `None` if the
    /// arity is wrong or an index is out of range.
    pub fn consequent(&self, premise: &[usize]) -> Option<usize> {
        if premise.len() != self.inputs {
            return None;
        }
        let mut cell = 0;
        for (i, &term) in premise.iter().enumerate() {
            if term >= self.sizes[i] {
                return None;
            }
            cell += term * self.strides[i];
        }
        self.consequents.get(cell).map(|c| usize::from(*c))
    }

    /// Min–max inference: the clip level of every output term, the largest firing strength
    /// (minimum premise degree) of the rules concluding it. `degrees` holds one entry per
    /// input, in order; missing entries fire nothing. Only combinations of terms with
    /// non-zero degrees are visited (the others fire with strength 0).
    pub fn fire(&self, degrees: &[Degrees]) -> Degrees {
        let mut clips = Degrees::zeros(self.output_terms);
        if degrees.len() < self.inputs {
            return clips;
        }
        // The non-zero degrees of each input: (cell offset, degree).
        let mut offsets = [[0usize; MAX_TERMS]; MAX_INPUTS];
        let mut values = [[0.0f64; MAX_TERMS]; MAX_INPUTS];
        let mut counts = [0usize; MAX_INPUTS];
        for i in 0..self.inputs {
            for (term, &degree) in degrees[i].as_slice().iter().enumerate().take(self.sizes[i]) {
                if degree > 0.0 {
                    offsets[i][counts[i]] = term * self.strides[i];
                    values[i][counts[i]] = degree;
                    counts[i] += 1;
                }
            }
            if counts[i] == 0 {
                return clips;
            }
        }
        let mut position = [0usize; MAX_INPUTS];
        loop {
            let mut strength = f64::INFINITY;
            let mut cell = 0;
            for i in 0..self.inputs {
                strength = strength.min(values[i][position[i]]);
                cell += offsets[i][position[i]];
            }
            let out = usize::from(self.consequents[cell]);
            if strength > clips.values[out] {
                clips.values[out] = strength;
            }
            // Next combination (an odometer over the non-zero terms).
            let mut i = 0;
            loop {
                if i == self.inputs {
                    return clips;
                }
                position[i] += 1;
                if position[i] < counts[i] {
                    break;
                }
                position[i] = 0;
                i += 1;
            }
        }
    }
}

/// The piece of `min(clip, term)` that holds `mid`, as (slope, value at `from`): `mid` lies
/// strictly between two consecutive breakpoints, where the clipped term is linear.
#[inline]
fn piece(term: &Membership, clip: f64, mid: f64, from: f64) -> (f64, f64) {
    if mid <= term.a || mid >= term.d {
        return (0.0, 0.0);
    }
    let (rise_end, fall_start) = clip_points(term, clip);
    if mid < rise_end {
        // rise_end > mid > a implies b > a.
        let slope = 1.0 / (term.b - term.a);
        (slope, (from - term.a) * slope)
    } else if mid <= fall_start {
        (0.0, clip)
    } else {
        // fall_start < mid < d implies d > c.
        let slope = -1.0 / (term.d - term.c);
        (slope, (term.d - from) / (term.d - term.c))
    }
}

/// Where the edges of a bounded term reach the clip level `clip` (in (0, 1]): the end of the
/// rising edge and the start of the falling one (`b` and `c` themselves at a full clip).
#[inline]
fn clip_points(term: &Membership, clip: f64) -> (f64, f64) {
    if clip >= 1.0 {
        (term.b, term.c)
    } else {
        (
            term.a + clip * (term.b - term.a),
            term.d - clip * (term.d - term.c),
        )
    }
}

/// Area and first moment of the linear segment from (x0, y0) to (x1, y1).
#[inline]
fn segment(x0: f64, y0: f64, x1: f64, y1: f64) -> (f64, f64) {
    let h = x1 - x0;
    (
        0.5 * h * (y0 + y1),
        h * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1)) / 6.0,
    )
}

/// Sorts a short slice in place (insertion sort: at most [`MAX_BREAKPOINTS`] values, no
/// allocation). The values are finite.
#[inline]
fn sort_short(values: &mut [f64]) {
    for i in 1..values.len() {
        let v = values[i];
        let mut j = i;
        while j > 0 && values[j - 1] > v {
            values[j] = values[j - 1];
            j -= 1;
        }
        values[j] = v;
    }
}

/// The exact centroid of the aggregated output set `max_k min(clips[k], terms[k](y))`.
///
/// `terms` must be bounded (an output variable's [`LinguisticVariable::memberships`]); clip
/// levels are taken in [0, 1] (above 1 counts as 1, NaN and non-positive as 0). `None` when
/// the aggregated set is empty (no clip above zero). See the module docs for the method; the
/// result is exact up to rounding.
pub fn centroid(terms: &[Membership], clips: &[f64]) -> Option<f64> {
    let mut points = [0.0f64; MAX_BREAKPOINTS];
    let mut active = [0usize; MAX_TERMS];
    let mut levels = [0.0f64; MAX_TERMS];
    let (mut n, mut m) = (0, 0);
    for (k, (term, &clip)) in terms.iter().zip(clips).enumerate().take(MAX_TERMS) {
        if clip.is_nan() || clip <= 0.0 || !term.is_bounded() {
            continue;
        }
        let h = clip.min(1.0);
        let (rise_end, fall_start) = clip_points(term, h);
        active[m] = k;
        levels[m] = h;
        m += 1;
        points[n] = term.a;
        points[n + 1] = rise_end;
        points[n + 2] = fall_start;
        points[n + 3] = term.d;
        n += 4;
    }
    if m == 0 {
        return None;
    }
    let points = &mut points[..n];
    sort_short(points);
    let (mut area, mut moment) = (0.0, 0.0);
    let mut slopes = [0.0f64; MAX_TERMS];
    let mut starts = [0.0f64; MAX_TERMS];
    // The crossings inside a piece, then its end.
    let mut cuts = [0.0f64; MAX_CROSSINGS + 1];
    for w in points.windows(2) {
        let (p, q) = (w[0], w[1]);
        if q <= p {
            continue;
        }
        let mid = 0.5 * (p + q);
        // The lines of the terms whose support covers this piece (the others are 0 here).
        let mut lines = 0;
        for i in 0..m {
            let term = &terms[active[i]];
            if mid > term.a && mid < term.d {
                (slopes[lines], starts[lines]) = piece(term, levels[i], mid, p);
                lines += 1;
            }
        }
        if lines == 0 {
            continue;
        }
        if lines == 1 {
            // One line: the piece is one segment.
            let (a, mo) = segment(p, starts[0], q, starts[0] + slopes[0] * (q - p));
            area += a;
            moment += mo;
            continue;
        }
        let slopes = &slopes[..lines];
        let starts = &starts[..lines];
        // The upper envelope of the lines at x (x - p is the offset from the piece's start).
        let top = |x: f64| {
            let dx = x - p;
            let mut y = starts[0] + slopes[0] * dx;
            for i in 1..lines {
                y = y.max(starts[i] + slopes[i] * dx);
            }
            y
        };
        // Every crossing of two lines strictly inside the piece is a cut: between
        // consecutive cuts no two lines cross, so one line is on top and the envelope is
        // linear there, whichever line that is.
        let mut c = 0;
        for i in 0..lines {
            for j in i + 1..lines {
                let ds = slopes[j] - slopes[i];
                if ds != 0.0 {
                    let x = p + (starts[i] - starts[j]) / ds;
                    if x > p && x < q {
                        cuts[c] = x;
                        c += 1;
                    }
                }
            }
        }
        sort_short(&mut cuts[..c]);
        cuts[c] = q;
        let (mut x0, mut y0) = (p, top(p));
        for &x1 in &cuts[..=c] {
            let y1 = top(x1);
            let (a, mo) = segment(x0, y0, x1, y1);
            area += a;
            moment += mo;
            (x0, y0) = (x1, y1);
        }
    }
    if area > 0.0 {
        Some(moment / area)
    } else {
        None
    }
}

/// Input variables, a complete rule base and an output variable.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzySystem {
    inputs: Vec<LinguisticVariable>,
    output: LinguisticVariable,
    rules: RuleBase,
}

impl FuzzySystem {
    /// The system of `rules` (see [`RuleBase::complete`] for the checks).
    pub fn new(
        inputs: Vec<LinguisticVariable>,
        output: LinguisticVariable,
        rules: &[Rule<'_>],
    ) -> Result<FuzzySystem, FuzzyError> {
        let refs: Vec<&LinguisticVariable> = inputs.iter().collect();
        let rules = RuleBase::complete(&refs, &output, rules)?;
        Ok(FuzzySystem {
            inputs,
            output,
            rules,
        })
    }

    /// The input variables, in premise order.
    pub fn inputs(&self) -> &[LinguisticVariable] {
        &self.inputs
    }

    /// The output variable.
    pub fn output(&self) -> &LinguisticVariable {
        &self.output
    }

    /// The rule base.
    pub fn rules(&self) -> &RuleBase {
        &self.rules
    }

    /// The output term the rule with these input term names concludes, by name; `None` if a
    /// name is unknown or the arity is wrong.
    pub fn conclusion(&self, premise: &[&str]) -> Option<&str> {
        if premise.len() != self.inputs.len() {
            return None;
        }
        let mut indices = [0usize; MAX_INPUTS];
        for (slot, (variable, name)) in indices.iter_mut().zip(self.inputs.iter().zip(premise)) {
            *slot = variable.term_index(name)?;
        }
        let out = self.rules.consequent(&indices[..premise.len()])?;
        self.output.term_names().get(out).map(String::as_str)
    }

    /// The clip level of every output term for the crisp inputs `x` (one per input variable,
    /// in order; missing inputs fire nothing).
    pub fn clip_levels(&self, x: &[f64]) -> Degrees {
        let mut degrees = [Degrees::zeros(0); MAX_INPUTS];
        for ((slot, variable), &value) in degrees.iter_mut().zip(&self.inputs).zip(x) {
            *slot = variable.fuzzify(value);
        }
        let given = x.len().min(self.inputs.len());
        self.rules.fire(&degrees[..given])
    }

    /// The crisp output for the crisp inputs `x`: min–max inference and the exact centroid.
    /// `None` when no rule fires (a NaN input, or missing inputs; with covering input term
    /// sets and finite inputs some rule always fires).
    pub fn evaluate(&self, x: &[f64]) -> Option<f64> {
        let clips = self.clip_levels(x);
        centroid(self.output.memberships(), clips.as_slice())
    }
}
