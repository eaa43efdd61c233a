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

mod capacity;
mod centroid;
mod rules;
mod terms;

pub use auv_stage_config::planner::terms::{FuzzyError, Membership, Shape, TermConfig};
pub use capacity::{MAX_INPUTS, MAX_TERMS};
pub use centroid::centroid;
pub use rules::{Rule, RuleBase};
pub use terms::{Degrees, LinguisticVariable};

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
