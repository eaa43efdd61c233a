//! The rule tables the engine uses are the paper's: every cell of Tables I, II and III, read
//! from the paper's own text (copied below verbatim from the paper file, as printed, with its
//! swapped axis labels in Table I and its "B" for "P" in Table II) and compared with the rule
//! bases of the compiled MVFF. Also: the tables are mirror-symmetric (left and right swapped
//! in both theta_obs and phi_obs), which makes the choice of which side is "R" immaterial.

use std::collections::HashMap;

use auv_planner::fuzzy::FuzzySystem;
use auv_planner::{Mvff, MvffConfig};

/// The paper's Table I, verbatim.
const PAPER_TABLE_I: &str = r#"
TABLE I
RULE TABLE FOR α

| | | | |
|--------------------------------|---|---|---|
| $v_\alpha \backslash d_\alpha$ | S | M | B |
| Z | B | B | B |
| S | S | S | S |
| B | Z | Z | Z |
"#;

/// The paper's Table II, verbatim.
const PAPER_TABLE_II: &str = r#"
TABLE II
RULE TABLE FOR β

| | | | |
|-------------------------------------|---|---|---|
| $\Delta e_\beta \backslash e_\beta$ | N | Z | B |
| N | B | S | Z |
| Z | S | Z | S |
| B | Z | S | B |
"#;

/// The paper's Table III (four sub-tables), verbatim.
const PAPER_TABLE_III: &str = r#"
TABLE III
RULE TABLE FOR γ

IF d_{rel} is *Near* and Δd_{rel} is *N*,

| θ_{obs} φ_{obs} | LB | LS | LF | F | RF | RS | RB |
|-----------------------------------|----|----|----|----|----|----|----|
| LB | Z | M | M | VB | M | M | Z |
| LS | S | S | S | B | VB | VB | S |
| F | M | B | B | M | B | B | M |
| RS | S | VB | VB | B | S | S | S |
| RB | Z | M | M | VB | M | M | Z |

IF d_{rel} is *Near* and Δd_{rel} is *P*,

| θ_{obs} φ_{obs} | LB | LS | LF | F | RF | RS | RB |
|-----------------------------------|----|----|----|---|----|----|----|
| LB | Z | S | S | B | S | S | Z |
| LS | Z | Z | Z | M | B | B | Z |
| F | S | M | M | S | M | M | S |
| RS | Z | B | B | M | Z | Z | Z |
| RB | Z | S | S | B | S | S | Z |

IF d_{rel} is *Far* and Δd_{rel} is *N*,

| θ_{obs} φ_{obs} | LB | LS | LF | F | RF | RS | RB |
|-----------------------------------|----|----|----|---|----|----|----|
| LB | Z | Z | Z | M | Z | Z | Z |
| LS | Z | Z | Z | S | M | M | Z |
| F | Z | S | S | Z | S | S | Z |
| RS | Z | M | M | S | Z | Z | Z |
| RB | Z | Z | Z | M | Z | Z | Z |

IF d_{rel} is *Far* and Δd_{rel} is *P*,

| θ_{obs} φ_{obs} | LB | LS | LF | F | RF | RS | RB |
|-----------------------------------|----|----|----|---|----|----|----|
| LB | Z | Z | Z | S | Z | Z | Z |
| LS | Z | Z | Z | Z | S | S | Z |
| F | Z | Z | Z | Z | Z | Z | Z |
| RS | Z | S | S | Z | Z | Z | Z |
| RB | Z | Z | Z | S | Z | Z | Z |
"#;

/// One markdown table of the paper: column headings and rows (label, cells).
#[derive(Debug)]
struct Grid {
    columns: Vec<String>,
    rows: Vec<(String, Vec<String>)>,
}

fn cells(line: &str) -> Vec<String> {
    line.trim()
        .trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

/// The markdown tables in `text`, each with the last non-table line before it (its caption,
/// e.g. "IF d_{rel} is *Near* and Δd_{rel} is *N*,"). A table's first row of empty cells is
/// the markdown header; its second is the rule line; the next row holds the column headings
/// (its first cell is the corner), the others the rows.
fn grids(text: &str) -> Vec<(String, Grid)> {
    let mut out = Vec::new();
    let mut caption = String::new();
    let mut table: Vec<Vec<String>> = Vec::new();
    let mut flush = |table: &mut Vec<Vec<String>>, caption: &str| {
        let meaningful: Vec<Vec<String>> = table
            .drain(..)
            .filter(|r| {
                !r.iter()
                    .all(|c| c.is_empty() || c.chars().all(|ch| ch == '-'))
            })
            .collect();
        if let Some((head, body)) = meaningful.split_first() {
            out.push((
                caption.to_string(),
                Grid {
                    columns: head[1..].to_vec(),
                    rows: body
                        .iter()
                        .map(|r| (r[0].clone(), r[1..].to_vec()))
                        .collect(),
                },
            ));
        }
    };
    for line in text.lines() {
        if line.trim_start().starts_with('|') {
            table.push(cells(line));
        } else {
            flush(&mut table, &caption);
            if !line.trim().is_empty() {
                caption = line.trim().to_string();
            }
        }
    }
    flush(&mut table, &caption);
    out
}

fn mvff() -> Mvff {
    Mvff::new(&MvffConfig::default()).unwrap_or_else(|e| panic!("default MVFF refused: {e}"))
}

/// Compares one cell: the engine's conclusion for `premise` with the paper's `want`.
fn check_cell(table: &str, system: &FuzzySystem, premise: &[&str], want: &str) {
    let got = system.conclusion(premise);
    assert_eq!(
        got,
        Some(want),
        "{table}: rule {premise:?} concludes {got:?}, the paper says {want}"
    );
}

#[test]
fn table_i_alpha_every_cell() {
    let tables = grids(PAPER_TABLE_I);
    assert_eq!(tables.len(), 1);
    let grid = &tables[0].1;
    // As printed the corner reads "v_alpha \ d_alpha" over the columns S, M, B, but the rows
    // are Z, S, B: d_alpha's terms. Rows are d_alpha, columns v_alpha.
    assert_eq!(grid.columns, ["S", "M", "B"], "v_alpha's terms");
    let m = mvff();
    let mut compared = 0;
    for (d_alpha, row) in &grid.rows {
        assert_eq!(row.len(), grid.columns.len());
        for (v_alpha, want) in grid.columns.iter().zip(row) {
            check_cell("Table I", m.alpha_system(), &[d_alpha, v_alpha], want);
            compared += 1;
        }
    }
    assert_eq!(compared, 9);
    assert_eq!(m.alpha_system().rules().rule_count(), compared);
}

#[test]
fn table_ii_beta_every_cell() {
    let tables = grids(PAPER_TABLE_II);
    assert_eq!(tables.len(), 1);
    let grid = &tables[0].1;
    // e_beta and Delta e_beta have the terms {N, Z, P}; the table prints the last one as B.
    let term = |printed: &str| {
        if printed == "B" {
            "P".to_string()
        } else {
            printed.to_string()
        }
    };
    let m = mvff();
    let mut compared = 0;
    for (de_beta, row) in &grid.rows {
        for (e_beta, want) in grid.columns.iter().zip(row) {
            let premise = [term(e_beta), term(de_beta)];
            check_cell(
                "Table II",
                m.beta_system(),
                &[premise[0].as_str(), premise[1].as_str()],
                want,
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 9);
    assert_eq!(m.beta_system().rules().rule_count(), compared);
}

#[test]
fn table_iii_gamma_every_cell() {
    let tables = grids(PAPER_TABLE_III);
    assert_eq!(tables.len(), 4, "four sub-tables");
    let m = mvff();
    let mut compared = 0;
    let mut seen = Vec::new();
    for (caption, grid) in &tables {
        // "IF d_{rel} is *Near* and Δd_{rel} is *N*,"
        let emphasised: Vec<&str> = caption.split('*').skip(1).step_by(2).collect();
        let [d_rel, dd_rel] = emphasised[..] else {
            panic!("caption {caption:?} does not name d_rel and its rate");
        };
        seen.push(format!("{d_rel}/{dd_rel}"));
        assert_eq!(
            grid.columns,
            ["LB", "LS", "LF", "F", "RF", "RS", "RB"],
            "theta_obs"
        );
        let rows: Vec<&str> = grid.rows.iter().map(|(r, _)| r.as_str()).collect();
        assert_eq!(rows, ["LB", "LS", "F", "RS", "RB"], "phi_obs");
        for (phi, row) in &grid.rows {
            assert_eq!(row.len(), 7, "{caption}: row {phi}");
            for (theta, want) in grid.columns.iter().zip(row) {
                check_cell(
                    &format!("Table III ({caption})"),
                    m.gamma_system(),
                    &[d_rel, dd_rel, theta, phi],
                    want,
                );
                compared += 1;
            }
        }
    }
    assert_eq!(seen, ["Near/N", "Near/P", "Far/N", "Far/P"]);
    assert_eq!(compared, 140);
    assert_eq!(m.gamma_system().rules().rule_count(), compared);
}

#[test]
fn gamma_tables_are_mirror_symmetric() {
    let mirror: HashMap<&str, &str> = [
        ("LB", "RB"),
        ("LS", "RS"),
        ("LF", "RF"),
        ("F", "F"),
        ("RF", "LF"),
        ("RS", "LS"),
        ("RB", "LB"),
    ]
    .into_iter()
    .collect();
    let m = mvff();
    let g = m.gamma_system();
    for d in ["Near", "Far"] {
        for dd in ["N", "P"] {
            for theta in ["LB", "LS", "LF", "F", "RF", "RS", "RB"] {
                for phi in ["LB", "LS", "F", "RS", "RB"] {
                    assert_eq!(
                        g.conclusion(&[d, dd, theta, phi]),
                        g.conclusion(&[d, dd, mirror[theta], mirror[phi]]),
                        "{d}/{dd}: theta {theta}, phi {phi}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_order_of_terms_in_the_config_does_not_matter() {
    // The rules are matched to the term sets by name: reversing every set's order gives the
    // same conclusions and the same outputs.
    let mut config = MvffConfig::default();
    let t = &mut config.terms;
    for set in [
        &mut t.d_alpha,
        &mut t.v_alpha,
        &mut t.alpha,
        &mut t.e_beta,
        &mut t.de_beta,
        &mut t.beta,
        &mut t.d_rel,
        &mut t.dd_rel,
        &mut t.theta_obs,
        &mut t.phi_obs,
        &mut t.gamma,
    ] {
        set.reverse();
    }
    let reversed = Mvff::new(&config).unwrap_or_else(|e| panic!("reversed refused: {e}"));
    let m = mvff();
    for x in [
        [0.1, -0.3, 0.2, 0.9],
        [0.7, 0.4, -0.6, -0.1],
        [0.0, -1.0, 0.0, 1.0],
    ] {
        let (a, b) = (
            m.gamma_system().evaluate(&x),
            reversed.gamma_system().evaluate(&x),
        );
        match (a, b) {
            (Some(a), Some(b)) => assert!((a - b).abs() < 1e-12, "{x:?}: {a} vs {b}"),
            other => panic!("{x:?}: {other:?}"),
        }
    }
    assert_eq!(
        reversed
            .gamma_system()
            .conclusion(&["Near", "N", "RF", "LS"]),
        Some("VB")
    );
}
