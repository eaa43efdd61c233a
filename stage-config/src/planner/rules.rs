//! The paper's rule tables (Kwon, Cho and Joh, Tables I, II and III), fixed in code: they are
//! the paper, not configuration. The term names are the paper's; the launch file's term sets
//! must use exactly these names (checked when the MVFF is built).
//!
//! # Reading the tables
//!
//! * **Table I (alpha)**: rows are d_alpha in {Z, S, B} (the distance from the track),
//!   columns v_alpha in {S, M, B}. The printed table has its axis labels swapped (its corner
//!   reads "v_alpha \ d_alpha" over columns S, M, B, but its rows are Z, S, B, which are
//!   d_alpha's terms, and the text says "if d_alpha is small then alpha is big, if d_alpha is
//!   big then alpha is small without velocity"). So alpha = B, S, Z for d_alpha = Z, S, B,
//!   whatever v_alpha is.
//! * **Table II (beta)**: rows are Delta e_beta in {N, Z, P}, columns e_beta in {N, Z, P};
//!   the printed table writes the last heading (row and column) as B, which can only mean P
//!   (the text gives e_beta and Delta e_beta the terms {N, Z, P}).
//! * **Table III (gamma)**: four 5 x 7 tables, one per (d_rel, Delta d_rel) in
//!   {Near, Far} x {N, P}; rows are phi_obs in {LB, LS, F, RS, RB} (the obstacle's direction
//!   of motion in the vehicle's frame), columns theta_obs in {LB, LS, LF, F, RF, RS, RB} (its
//!   bearing); Delta d_rel N means closing. 4 x 5 x 7 = 140 rules with outputs
//!   {Z, S, M, B, VB}.

/// Terms of d_alpha (Table I's rows).
pub const D_ALPHA_TERMS: [&str; 3] = ["Z", "S", "B"];
/// Terms of v_alpha (Table I's columns).
pub const V_ALPHA_TERMS: [&str; 3] = ["S", "M", "B"];
/// Terms of alpha.
pub const ALPHA_TERMS: [&str; 3] = ["Z", "S", "B"];
/// Table I: `ALPHA_TABLE[d_alpha][v_alpha]`.
pub const ALPHA_TABLE: [[&str; 3]; 3] = [["B", "B", "B"], ["S", "S", "S"], ["Z", "Z", "Z"]];

/// Terms of Delta e_beta (Table II's rows).
pub const DE_BETA_TERMS: [&str; 3] = ["N", "Z", "P"];
/// Terms of e_beta (Table II's columns).
pub const E_BETA_TERMS: [&str; 3] = ["N", "Z", "P"];
/// Terms of beta.
pub const BETA_TERMS: [&str; 3] = ["Z", "S", "B"];
/// Table II: `BETA_TABLE[de_beta][e_beta]`.
pub const BETA_TABLE: [[&str; 3]; 3] = [["B", "S", "Z"], ["S", "Z", "S"], ["Z", "S", "B"]];

/// Terms of d_rel.
pub const D_REL_TERMS: [&str; 2] = ["Near", "Far"];
/// Terms of Delta d_rel (N: closing).
pub const DD_REL_TERMS: [&str; 2] = ["N", "P"];
/// Terms of phi_obs (Table III's rows).
pub const PHI_OBS_TERMS: [&str; 5] = ["LB", "LS", "F", "RS", "RB"];
/// Terms of theta_obs (Table III's columns).
pub const THETA_OBS_TERMS: [&str; 7] = ["LB", "LS", "LF", "F", "RF", "RS", "RB"];
/// Terms of gamma.
pub const GAMMA_TERMS: [&str; 5] = ["Z", "S", "M", "B", "VB"];

/// Table III: `GAMMA_TABLE[d_rel][dd_rel][phi_obs][theta_obs]`.
pub const GAMMA_TABLE: [[[[&str; 7]; 5]; 2]; 2] = [
    [
        // d_rel Near, Delta d_rel N.
        [
            ["Z", "M", "M", "VB", "M", "M", "Z"],
            ["S", "S", "S", "B", "VB", "VB", "S"],
            ["M", "B", "B", "M", "B", "B", "M"],
            ["S", "VB", "VB", "B", "S", "S", "S"],
            ["Z", "M", "M", "VB", "M", "M", "Z"],
        ],
        // d_rel Near, Delta d_rel P.
        [
            ["Z", "S", "S", "B", "S", "S", "Z"],
            ["Z", "Z", "Z", "M", "B", "B", "Z"],
            ["S", "M", "M", "S", "M", "M", "S"],
            ["Z", "B", "B", "M", "Z", "Z", "Z"],
            ["Z", "S", "S", "B", "S", "S", "Z"],
        ],
    ],
    [
        // d_rel Far, Delta d_rel N.
        [
            ["Z", "Z", "Z", "M", "Z", "Z", "Z"],
            ["Z", "Z", "Z", "S", "M", "M", "Z"],
            ["Z", "S", "S", "Z", "S", "S", "Z"],
            ["Z", "M", "M", "S", "Z", "Z", "Z"],
            ["Z", "Z", "Z", "M", "Z", "Z", "Z"],
        ],
        // d_rel Far, Delta d_rel P.
        [
            ["Z", "Z", "Z", "S", "Z", "Z", "Z"],
            ["Z", "Z", "Z", "Z", "S", "S", "Z"],
            ["Z", "Z", "Z", "Z", "Z", "Z", "Z"],
            ["Z", "S", "S", "Z", "Z", "Z", "Z"],
            ["Z", "Z", "Z", "S", "Z", "Z", "Z"],
        ],
    ],
];

/// Premises of a two-input rule: (term of input 1, term of input 2).
pub type Premise2 = [&'static str; 2];
/// Premises of a four-input rule.
pub type Premise4 = [&'static str; 4];

/// Table I as rules over (d_alpha, v_alpha).
pub fn alpha_rules() -> Vec<(Premise2, &'static str)> {
    let mut rules = Vec::with_capacity(D_ALPHA_TERMS.len() * V_ALPHA_TERMS.len());
    for (d, row) in D_ALPHA_TERMS.iter().zip(&ALPHA_TABLE) {
        for (v, out) in V_ALPHA_TERMS.iter().zip(row) {
            rules.push(([*d, *v], *out));
        }
    }
    rules
}

/// Table II as rules over (e_beta, Delta e_beta).
pub fn beta_rules() -> Vec<(Premise2, &'static str)> {
    let mut rules = Vec::with_capacity(DE_BETA_TERMS.len() * E_BETA_TERMS.len());
    for (de, row) in DE_BETA_TERMS.iter().zip(&BETA_TABLE) {
        for (e, out) in E_BETA_TERMS.iter().zip(row) {
            rules.push(([*e, *de], *out));
        }
    }
    rules
}

/// Table III as rules over (d_rel, Delta d_rel, theta_obs, phi_obs), the order of the
/// paper's Eq. 4.
pub fn gamma_rules() -> Vec<(Premise4, &'static str)> {
    let mut rules = Vec::with_capacity(
        D_REL_TERMS.len() * DD_REL_TERMS.len() * PHI_OBS_TERMS.len() * THETA_OBS_TERMS.len(),
    );
    for (d, by_rate) in D_REL_TERMS.iter().zip(&GAMMA_TABLE) {
        for (dd, table) in DD_REL_TERMS.iter().zip(by_rate) {
            for (phi, row) in PHI_OBS_TERMS.iter().zip(table) {
                for (theta, out) in THETA_OBS_TERMS.iter().zip(row) {
                    rules.push(([*d, *dd, *theta, *phi], *out));
                }
            }
        }
    }
    rules
}
