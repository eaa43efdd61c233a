//! The fuzzy engine: membership values, fuzzification, min–max inference, the exact centroid
//! against hand-computed values and against a fine numerical integration, and the refusal of
//! bad term sets and rule bases (every error names its key).

use auv_planner::fuzzy::{
    centroid, FuzzyError, FuzzySystem, LinguisticVariable, Rule, Shape, TermConfig,
};

/// Tolerance for values the engine computes in closed form.
const EXACT: f64 = 1e-12;

fn term(name: &str, shape: Shape, points: &[f64]) -> TermConfig {
    TermConfig::new(name, shape, points)
}

fn input(key: &str, terms: &[TermConfig], lo: f64, hi: f64) -> LinguisticVariable {
    LinguisticVariable::input(key, terms, lo, hi).unwrap_or_else(|e| panic!("{key}: {e}"))
}

fn output(key: &str, terms: &[TermConfig]) -> LinguisticVariable {
    LinguisticVariable::output(key, terms).unwrap_or_else(|e| panic!("{key}: {e}"))
}

// ---------------------------------------------------------------------------------------------
// Membership functions.

struct MembershipCase {
    name: &'static str,
    shape: Shape,
    points: &'static [f64],
    /// (x, degree).
    values: &'static [(f64, f64)],
}

fn check_membership(case: &MembershipCase) {
    let m = term("T", case.shape, case.points)
        .membership("t")
        .unwrap_or_else(|e| panic!("{}: refused: {e}", case.name));
    for &(x, want) in case.values {
        let got = m.degree(x);
        assert!(
            (got - want).abs() <= EXACT,
            "{}: degree({x}) = {got}, want {want}",
            case.name
        );
    }
}

#[test]
fn membership_values() {
    let cases = [
        MembershipCase {
            name: "asymmetric triangle",
            shape: Shape::Triangle,
            points: &[0.0, 1.0, 3.0],
            values: &[
                (-1.0, 0.0),
                (0.0, 0.0),
                (0.25, 0.25),
                (1.0, 1.0),
                (2.0, 0.5),
                (2.5, 0.25),
                (3.0, 0.0),
                (9.0, 0.0),
                (f64::NAN, 0.0),
            ],
        },
        MembershipCase {
            name: "trapezoid",
            shape: Shape::Trapezoid,
            points: &[0.0, 1.0, 2.0, 4.0],
            values: &[
                (0.5, 0.5),
                (1.0, 1.0),
                (1.5, 1.0),
                (2.0, 1.0),
                (3.0, 0.5),
                (4.0, 0.0),
            ],
        },
        MembershipCase {
            name: "trapezoid with a vertical rising edge",
            shape: Shape::Trapezoid,
            points: &[0.0, 0.0, 1.0, 2.0],
            values: &[(-1e-9, 0.0), (0.0, 1.0), (1.5, 0.5)],
        },
        MembershipCase {
            name: "left shoulder",
            shape: Shape::LeftShoulder,
            points: &[1.0, 3.0],
            values: &[(-1e9, 1.0), (1.0, 1.0), (2.0, 0.5), (3.0, 0.0), (5.0, 0.0)],
        },
        MembershipCase {
            name: "right shoulder",
            shape: Shape::RightShoulder,
            points: &[1.0, 3.0],
            values: &[(0.0, 0.0), (1.0, 0.0), (2.5, 0.75), (3.0, 1.0), (1e9, 1.0)],
        },
        MembershipCase {
            name: "crisp step (shoulder with equal points)",
            shape: Shape::RightShoulder,
            points: &[0.5, 0.5],
            values: &[(0.4999, 0.0), (0.5, 1.0), (0.7, 1.0)],
        },
    ];
    for case in &cases {
        check_membership(case);
    }
}

// ---------------------------------------------------------------------------------------------
// Fuzzification (clamping into the universe) and min–max inference.

/// Two inputs {lo, hi} over [0, 1] and an output {small, big}: an XOR-like table.
fn xor_system() -> FuzzySystem {
    let lo_hi = [
        term("lo", Shape::LeftShoulder, &[0.0, 1.0]),
        term("hi", Shape::RightShoulder, &[0.0, 1.0]),
    ];
    let a = input("a", &lo_hi, 0.0, 1.0);
    let b = input("b", &lo_hi, 0.0, 1.0);
    let y = output(
        "y",
        &[
            term("small", Shape::Triangle, &[-1.0, 0.0, 1.0]),
            term("big", Shape::Triangle, &[0.0, 1.0, 2.0]),
        ],
    );
    let rules = [
        Rule {
            premise: &["lo", "lo"],
            conclusion: "small",
        },
        Rule {
            premise: &["lo", "hi"],
            conclusion: "big",
        },
        Rule {
            premise: &["hi", "lo"],
            conclusion: "big",
        },
        Rule {
            premise: &["hi", "hi"],
            conclusion: "small",
        },
    ];
    FuzzySystem::new(vec![a, b], y, &rules).unwrap_or_else(|e| panic!("xor system: {e}"))
}

struct InferenceCase {
    name: &'static str,
    x: [f64; 2],
    /// Degrees of (lo, hi) of the first input after clamping.
    degrees_a: [f64; 2],
    /// Clip levels of (small, big).
    clips: [f64; 2],
    /// The crisp output (hand-computed centroid).
    output: f64,
}

fn check_inference(system: &FuzzySystem, case: &InferenceCase) {
    let name = case.name;
    let degrees = system.inputs()[0].fuzzify(case.x[0]);
    for (got, want) in degrees.as_slice().iter().zip(case.degrees_a) {
        assert!(
            (got - want).abs() <= EXACT,
            "{name}: degree {got}, want {want}"
        );
    }
    let clips = system.clip_levels(&case.x);
    for (got, want) in clips.as_slice().iter().zip(case.clips) {
        assert!(
            (got - want).abs() <= EXACT,
            "{name}: clip {got}, want {want}"
        );
    }
    let out = system
        .evaluate(&case.x)
        .unwrap_or_else(|| panic!("{name}: no rule fired"));
    assert!(
        (out - case.output).abs() <= EXACT,
        "{name}: output {out}, want {}",
        case.output
    );
}

#[test]
fn min_max_inference() {
    let system = xor_system();
    let cases = [
        // a = 0.25: lo 0.75, hi 0.25; b = 0.6: lo 0.4, hi 0.6. Strengths: (lo,lo) 0.4 -> small,
        // (lo,hi) 0.6 -> big, (hi,lo) 0.25 -> big, (hi,hi) 0.25 -> small; max per output:
        // small 0.4, big 0.6. The aggregated set: 0.4 up to y = 0.4, then big's rising edge to
        // 0.6 at y = 0.6, flat to 1.4, falling to 0 at 2 (and small's left edge from -1):
        // area 1.24, moment 0.72, centroid 18/31.
        InferenceCase {
            name: "both rules of each output fire, max aggregation",
            x: [0.25, 0.6],
            degrees_a: [0.75, 0.25],
            clips: [0.4, 0.6],
            output: 18.0 / 31.0,
        },
        // a = 0: lo 1; b = 0: lo 1: only (lo,lo) -> small with strength 1: the centroid of the
        // symmetric triangle around 0.
        InferenceCase {
            name: "one rule fires fully",
            x: [0.0, 0.0],
            degrees_a: [1.0, 0.0],
            clips: [1.0, 0.0],
            output: 0.0,
        },
        // Inputs beyond the universe are clamped: a = 7 counts as 1 (hi), b = -3 as 0 (lo):
        // only (hi,lo) -> big.
        InferenceCase {
            name: "inputs clamped into the universe",
            x: [7.0, -3.0],
            degrees_a: [0.0, 1.0],
            clips: [0.0, 1.0],
            output: 1.0,
        },
        // a = b = 0.5: every rule fires at 0.5; both outputs clipped at 0.5, mirror images
        // about 0.5.
        InferenceCase {
            name: "all rules at one half",
            x: [0.5, 0.5],
            degrees_a: [0.5, 0.5],
            clips: [0.5, 0.5],
            output: 0.5,
        },
    ];
    for case in &cases {
        check_inference(&system, case);
    }
    // A NaN input belongs to no term: nothing fires.
    assert_eq!(system.evaluate(&[f64::NAN, 0.5]), None);
    assert_eq!(
        system.evaluate(&[0.5]),
        None,
        "a missing input fires nothing"
    );
}

// ---------------------------------------------------------------------------------------------
// The exact centroid.

struct CentroidCase {
    name: &'static str,
    terms: &'static [&'static [f64]],
    clips: &'static [f64],
    want: Option<f64>,
}

fn memberships(terms: &[&[f64]]) -> Vec<auv_planner::fuzzy::Membership> {
    terms
        .iter()
        .map(|p| {
            let shape = if p.len() == 3 {
                Shape::Triangle
            } else {
                Shape::Trapezoid
            };
            term("T", shape, p)
                .membership("t")
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect()
}

fn check_centroid(case: &CentroidCase) {
    let got = centroid(&memberships(case.terms), case.clips);
    match (got, case.want) {
        (Some(g), Some(w)) => assert!(
            (g - w).abs() <= EXACT,
            "{}: centroid {g}, want {w}",
            case.name
        ),
        (None, None) => {}
        _ => panic!("{}: centroid {got:?}, want {:?}", case.name, case.want),
    }
}

#[test]
fn centroid_hand_computed() {
    let cases = [
        CentroidCase {
            name: "symmetric triangle",
            terms: &[&[0.0, 1.0, 2.0]],
            clips: &[1.0],
            want: Some(1.0),
        },
        CentroidCase {
            name: "asymmetric triangle: (a + b + c) / 3",
            terms: &[&[0.0, 1.0, 3.0]],
            clips: &[1.0],
            want: Some(4.0 / 3.0),
        },
        // Clipped at 0.5: vertices (0,0) (0.5,0.5) (2,0.5) (3,0); area 1.125, moment 1.5625.
        CentroidCase {
            name: "asymmetric triangle clipped",
            terms: &[&[0.0, 1.0, 3.0]],
            clips: &[0.5],
            want: Some(25.0 / 18.0),
        },
        CentroidCase {
            name: "clip above 1 counts as 1",
            terms: &[&[0.0, 1.0, 3.0]],
            clips: &[7.0],
            want: Some(4.0 / 3.0),
        },
        // Areas 1 (centroid 1) and 0.75 (centroid 5): 4.75 / 1.75.
        CentroidCase {
            name: "two disjoint terms",
            terms: &[&[0.0, 1.0, 2.0], &[4.0, 5.0, 6.0]],
            clips: &[1.0, 0.5],
            want: Some(19.0 / 7.0),
        },
        // Envelope: y on [0,1], 2-y on [1,1.5], 0.5 on [1.5,2.5], 3-y on [2.5,3]: area 1.5,
        // moment 2.125.
        CentroidCase {
            name: "overlapping terms: the envelope switches at a crossing",
            terms: &[&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0]],
            clips: &[1.0, 0.5],
            want: Some(17.0 / 12.0),
        },
        CentroidCase {
            name: "overlap is counted once (max, not sum)",
            terms: &[&[0.0, 1.0, 2.0], &[0.0, 1.0, 2.0]],
            clips: &[1.0, 1.0],
            want: Some(1.0),
        },
        // Trapezoid (0,2,4,6) clipped at 0.5: vertices (0,0) (1,0.5) (5,0.5) (6,0), symmetric.
        CentroidCase {
            name: "trapezoid clipped",
            terms: &[&[0.0, 2.0, 4.0, 6.0]],
            clips: &[0.5],
            want: Some(3.0),
        },
        CentroidCase {
            name: "zero clips: empty set",
            terms: &[&[0.0, 1.0, 2.0]],
            clips: &[0.0],
            want: None,
        },
        CentroidCase {
            name: "NaN clip counts as zero",
            terms: &[&[0.0, 1.0, 2.0], &[4.0, 5.0, 6.0]],
            clips: &[f64::NAN, 1.0],
            want: Some(5.0),
        },
    ];
    for case in &cases {
        check_centroid(case);
    }
}

/// The centroid by brute force: the composite midpoint rule on a fine grid (error O(h^2)
/// away from the kinks, O(h) at them; 4e5 cells over a universe of width 1.5 keep it below
/// 1e-8).
fn centroid_by_grid(
    terms: &[auv_planner::fuzzy::Membership],
    clips: &[f64],
    lo: f64,
    hi: f64,
) -> f64 {
    const CELLS: usize = 400_000;
    let h = (hi - lo) / CELLS as f64;
    let (mut area, mut moment) = (0.0, 0.0);
    for i in 0..CELLS {
        let y = lo + (i as f64 + 0.5) * h;
        let mu = terms
            .iter()
            .zip(clips)
            .map(|(t, c)| t.degree(y).min(*c))
            .fold(0.0, f64::max);
        area += mu * h;
        moment += mu * y * h;
    }
    moment / area
}

#[test]
fn centroid_agrees_with_numerical_integration() {
    // The default gamma set of the MVFF (five whole triangles) with assorted clip levels,
    // including ones that make three terms meet in one piece.
    let gamma = auv_planner::TermSets::default().gamma;
    let y = output("gamma", &gamma);
    let (lo, hi) = y.universe();
    let clip_sets: [[f64; 5]; 6] = [
        [1.0, 0.0, 0.0, 0.0, 0.0],
        [0.3, 0.7, 0.0, 0.0, 0.0],
        [0.2, 0.9, 0.4, 0.6, 0.1],
        [0.0, 0.0, 0.5, 0.5, 0.5],
        [0.05, 0.0, 1.0, 0.0, 0.95],
        [0.33, 0.66, 0.99, 0.66, 0.33],
    ];
    for clips in &clip_sets {
        let exact = centroid(y.memberships(), clips).unwrap_or_else(|| panic!("{clips:?}"));
        let grid = centroid_by_grid(y.memberships(), clips, lo, hi);
        assert!(
            (exact - grid).abs() <= 1e-8,
            "{clips:?}: exact {exact}, grid {grid}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Refusals.

enum Build {
    /// An input variable over [0, 1].
    Input(Vec<TermConfig>),
    /// An output variable.
    Output(Vec<TermConfig>),
    /// A one-input system over {lo, hi} with these rules, the output {small, big}.
    Rules(Vec<(Vec<&'static str>, &'static str)>),
}

struct RefusalCase {
    name: &'static str,
    build: Build,
    expect: fn(&FuzzyError) -> bool,
    /// Text the message must contain (the key).
    key: &'static str,
}

fn check_refusal(case: &RefusalCase) {
    let result: Result<(), FuzzyError> = match &case.build {
        Build::Input(terms) => LinguisticVariable::input("var", terms, 0.0, 1.0).map(|_| ()),
        Build::Output(terms) => LinguisticVariable::output("var", terms).map(|_| ()),
        Build::Rules(rules) => {
            let x = input(
                "x",
                &[
                    term("lo", Shape::LeftShoulder, &[0.0, 1.0]),
                    term("hi", Shape::RightShoulder, &[0.0, 1.0]),
                ],
                0.0,
                1.0,
            );
            let y = output(
                "y",
                &[
                    term("small", Shape::Triangle, &[-1.0, 0.0, 1.0]),
                    term("big", Shape::Triangle, &[0.0, 1.0, 2.0]),
                ],
            );
            let rules: Vec<Rule<'_>> = rules
                .iter()
                .map(|(p, c)| Rule {
                    premise: p.as_slice(),
                    conclusion: c,
                })
                .collect();
            FuzzySystem::new(vec![x], y, &rules).map(|_| ())
        }
    };
    match result {
        Ok(()) => panic!("{}: accepted", case.name),
        Err(e) => {
            assert!((case.expect)(&e), "{}: unexpected error {e:?}", case.name);
            let message = e.to_string();
            assert!(
                message.contains(case.key),
                "{}: message {message:?} does not name {:?}",
                case.name,
                case.key
            );
        }
    }
}

fn cover() -> Vec<TermConfig> {
    vec![
        term("lo", Shape::LeftShoulder, &[0.0, 1.0]),
        term("hi", Shape::RightShoulder, &[0.0, 1.0]),
    ]
}

#[test]
fn bad_term_sets_and_rules_are_refused() {
    use FuzzyError as E;
    let with = |extra: TermConfig| {
        let mut t = cover();
        t.push(extra);
        t
    };
    let cases = vec![
        RefusalCase {
            name: "a triangle with two points",
            build: Build::Input(with(term("m", Shape::Triangle, &[0.0, 0.5]))),
            expect: |e| {
                matches!(
                    e,
                    E::WrongPointCount {
                        expected: 3,
                        got: 2,
                        ..
                    }
                )
            },
            key: "var[2].points",
        },
        RefusalCase {
            name: "a NaN point",
            build: Build::Input(with(term("m", Shape::Triangle, &[0.0, f64::NAN, 1.0]))),
            expect: |e| matches!(e, E::NonFinitePoint { .. }),
            key: "var[2].points[1]",
        },
        RefusalCase {
            name: "decreasing points",
            build: Build::Input(with(term("m", Shape::Trapezoid, &[0.0, 0.6, 0.4, 1.0]))),
            expect: |e| matches!(e, E::UnorderedPoints { .. }),
            key: "var[2].points",
        },
        RefusalCase {
            name: "a triangle without width",
            build: Build::Input(with(term("m", Shape::Triangle, &[0.5, 0.5, 0.5]))),
            expect: |e| matches!(e, E::ZeroWidth { .. }),
            key: "var[2].points",
        },
        RefusalCase {
            name: "two terms with one name",
            build: Build::Input(with(term("lo", Shape::Triangle, &[0.0, 0.5, 1.0]))),
            expect: |e| matches!(e, E::DuplicateTerm { name, .. } if name == "lo"),
            key: "var",
        },
        RefusalCase {
            name: "no terms",
            build: Build::Input(vec![]),
            expect: |e| matches!(e, E::NoTerms { .. }),
            key: "var",
        },
        RefusalCase {
            name: "more terms than supported",
            build: Build::Input(
                (0..9)
                    .map(|i| {
                        let c = f64::from(i) / 8.0;
                        term(&format!("t{i}"), Shape::Triangle, &[c - 0.2, c, c + 0.2])
                    })
                    .collect(),
            ),
            expect: |e| matches!(e, E::TooManyTerms { count: 9, .. }),
            key: "var",
        },
        RefusalCase {
            name: "a gap in the universe",
            build: Build::Input(vec![
                term("lo", Shape::LeftShoulder, &[0.0, 0.4]),
                term("hi", Shape::RightShoulder, &[0.6, 1.0]),
            ]),
            expect: |e| matches!(e, E::Uncovered { at, .. } if *at >= 0.4 && *at <= 0.6),
            key: "var",
        },
        RefusalCase {
            name: "an end of the universe uncovered",
            build: Build::Input(vec![term("mid", Shape::Triangle, &[0.0, 0.5, 1.0])]),
            expect: |e| matches!(e, E::Uncovered { at, .. } if *at == 0.0),
            key: "var",
        },
        RefusalCase {
            name: "a shoulder in an output set",
            build: Build::Output(cover()),
            expect: |e| matches!(e, E::UnboundedOutput { .. }),
            key: "var[0]",
        },
        RefusalCase {
            name: "the rules use a term the set lacks",
            build: Build::Rules(vec![
                (vec!["lo"], "small"),
                (vec!["hi"], "big"),
                (vec!["mid"], "big"),
            ]),
            expect: |e| matches!(e, E::MissingTerm { name, .. } if name == "mid"),
            key: "`x` has no term `mid`",
        },
        RefusalCase {
            name: "a term no rule uses",
            build: Build::Rules(vec![(vec!["lo"], "small"), (vec!["lo"], "big")]),
            expect: |e| matches!(e, E::UnusedTerm { name, .. } if name == "hi"),
            key: "`x` has the term `hi`",
        },
        RefusalCase {
            name: "an output term no rule concludes",
            build: Build::Rules(vec![(vec!["lo"], "small"), (vec!["hi"], "small")]),
            expect: |e| matches!(e, E::UnusedTerm { name, .. } if name == "big"),
            key: "`y`",
        },
        RefusalCase {
            name: "two rules for one premise",
            build: Build::Rules(vec![
                (vec!["lo"], "small"),
                (vec!["hi"], "big"),
                (vec!["lo"], "big"),
            ]),
            expect: |e| matches!(e, E::DuplicateRule { .. }),
            key: "`y`",
        },
        RefusalCase {
            name: "a rule with two premises for one input",
            build: Build::Rules(vec![(vec!["lo", "hi"], "small"), (vec!["hi"], "big")]),
            expect: |e| matches!(e, E::RuleShape { .. }),
            key: "`y`",
        },
    ];
    for case in &cases {
        check_refusal(case);
    }
}

#[test]
fn an_incomplete_table_is_refused() {
    // Two inputs, three of four combinations.
    let x = input("x", &cover(), 0.0, 1.0);
    let z = input("z", &cover(), 0.0, 1.0);
    let y = output(
        "y",
        &[
            term("small", Shape::Triangle, &[-1.0, 0.0, 1.0]),
            term("big", Shape::Triangle, &[0.0, 1.0, 2.0]),
        ],
    );
    let rules = [
        Rule {
            premise: &["lo", "lo"],
            conclusion: "small",
        },
        Rule {
            premise: &["hi", "lo"],
            conclusion: "big",
        },
        Rule {
            premise: &["lo", "hi"],
            conclusion: "big",
        },
    ];
    match FuzzySystem::new(vec![x, z], y, &rules) {
        Err(FuzzyError::MissingRule { premise, .. }) => assert_eq!(premise, "hi and hi"),
        other => panic!("accepted or wrong error: {other:?}"),
    }
}
