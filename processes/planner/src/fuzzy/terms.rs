//! Variables: the degrees of a variable's terms ([`Degrees`]) and the variable itself
//! ([`LinguisticVariable`]), compiled from the term sets of the configuration (whose checks,
//! [`check_input_set`] and [`check_output_set`], are the configuration's).

use auv_stage_config::planner::terms::{
    check_input_set, check_output_set, FuzzyError, Membership, TermConfig, MAX_TERMS,
};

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

impl LinguisticVariable {
    /// An input variable over the universe `[lo, hi]` (requires `lo < hi`, both finite);
    /// `key` names it in errors. Checks every term and that the terms cover the universe.
    pub fn input(
        key: &str,
        terms: &[TermConfig],
        lo: f64,
        hi: f64,
    ) -> Result<LinguisticVariable, FuzzyError> {
        let members = check_input_set(key, terms, lo, hi)?;
        Ok(Self::compile(key, terms, &members, lo, hi))
    }

    /// An output variable: every term bounded; the universe is the hull of their supports.
    pub fn output(key: &str, terms: &[TermConfig]) -> Result<LinguisticVariable, FuzzyError> {
        let members = check_output_set(key, terms)?;
        let lo = members.iter().map(|m| m.a()).fold(f64::INFINITY, f64::min);
        let hi = members
            .iter()
            .map(|m| m.d())
            .fold(f64::NEG_INFINITY, f64::max);
        Ok(Self::compile(key, terms, &members, lo, hi))
    }

    /// The variable of checked terms (`members`, one per term of `terms`).
    fn compile(
        key: &str,
        terms: &[TermConfig],
        members: &[Membership],
        lo: f64,
        hi: f64,
    ) -> LinguisticVariable {
        let mut compiled = [Membership::EMPTY; MAX_TERMS];
        compiled[..members.len()].copy_from_slice(members);
        LinguisticVariable {
            key: key.to_string(),
            names: terms.iter().map(|t| t.name.clone()).collect(),
            terms: compiled,
            len: members.len(),
            lo,
            hi,
        }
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
