//! [`FuzzyError`]: why a term set, a rule base or a fuzzy system was refused.

use thiserror::Error;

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
    /// A term set with more than [`MAX_TERMS`](super::MAX_TERMS) terms.
    #[error("`{key}` has {count} terms; at most {max} are supported")]
    TooManyTerms {
        /// The key.
        key: String,
        /// How many were given.
        count: usize,
        /// [`MAX_TERMS`](super::MAX_TERMS).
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
