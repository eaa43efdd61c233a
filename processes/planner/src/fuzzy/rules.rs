//! Complete rule tables ([`RuleBase`] of [`Rule`]s) and their min-max firing.

use super::capacity::{MAX_INPUTS, MAX_TERMS};
use super::terms::{Degrees, LinguisticVariable};
use super::FuzzyError;
use auv_stage_config::planner::terms::{check_names, used_names};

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

/// The rules' term names for `variable`'s position (`None`: the conclusions) must be exactly
/// its terms (the configuration's [`check_names`]).
fn match_names(
    variable: &LinguisticVariable,
    rules: &[(&[&str], &str)],
    position: Option<usize>,
) -> Result<(), FuzzyError> {
    let names: Vec<&str> = variable.term_names().iter().map(String::as_str).collect();
    check_names(variable.key(), &names, &used_names(rules, position))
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
        let table: Vec<(&[&str], &str)> = rules.iter().map(|r| (r.premise, r.conclusion)).collect();
        for (position, variable) in inputs.iter().enumerate() {
            match_names(variable, &table, Some(position))?;
        }
        match_names(output, &table, None)?;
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
