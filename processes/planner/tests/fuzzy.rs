//! The fuzzy engine: membership values, fuzzification, min–max inference, the exact centroid
//! against hand-computed values, against a fine numerical integration and against an
//! independent exact integration on 100,000 seeded random clip sets, and the refusal of bad
//! term sets and rule bases (every error names its key).

use auv_planner::fuzzy::{
    centroid, FuzzyError, FuzzySystem, LinguisticVariable, Rule, Shape, TermConfig, MAX_TERMS,
};
use auv_planner::mvff::evenly_spaced_output;
use auv_planner::{Mvff, MvffConfig};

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

/// The MVFF's default alpha terms (`ALPHA_POINTS` in the planner's MVFF configuration).
const ALPHA_Z: [f64; 3] = [0.0, 1.0 / 3.0, 2.0 / 3.0];
const ALPHA_S: [f64; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];
const ALPHA_B: [f64; 3] = [2.0 / 3.0, 1.0, 4.0 / 3.0];

fn memberships(terms: &[&[f64]]) -> Vec<auv_planner::fuzzy::Membership> {
    terms
        .iter()
        .map(|p| {
            term("T", shape_of(p), p)
                .membership("t")
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect()
}

/// A triangle for 3 points, a trapezoid for 4.
fn shape_of(points: &[f64]) -> Shape {
    if points.len() == 3 {
        Shape::Triangle
    } else {
        Shape::Trapezoid
    }
}

fn check_centroid(case: &CentroidCase) {
    let got = centroid(&memberships(case.terms), case.clips);
    // The reference of the random comparisons below must agree with the hand too.
    let corners: Vec<[f64; 4]> = case
        .terms
        .iter()
        .map(|p| corners(&term("T", shape_of(p), p)))
        .collect();
    let reference = reference_centroid(&corners, case.clips);
    for (what, got) in [("centroid", got), ("reference", reference)] {
        match (got, case.want) {
            (Some(g), Some(w)) => assert!(
                (g - w).abs() <= EXACT,
                "{}: {what} {g}, want {w}",
                case.name
            ),
            (None, None) => {}
            _ => panic!("{}: {what} {got:?}, want {:?}", case.name, case.want),
        }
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
        // The MVFF's alpha set clipped at 0, 0.5, 0.5: S and B overlap with equal slopes
        // at one level, and the shape (rising to 0.5 at 1/2, flat to 7/6, falling to 0 at 4/3)
        // is symmetric about 5/6.
        CentroidCase {
            name: "two overlapping terms clipped at one level (alpha S, B at 0.5)",
            terms: &[&ALPHA_Z, &ALPHA_S, &ALPHA_B],
            clips: &[0.0, 0.5, 0.5],
            want: Some(5.0 / 6.0),
        },
        CentroidCase {
            name: "three terms clipped at 1: the whole union, symmetric about 2/3",
            terms: &[&ALPHA_Z, &ALPHA_S, &ALPHA_B],
            clips: &[1.0, 1.0, 1.0],
            want: Some(2.0 / 3.0),
        },
        CentroidCase {
            name: "two terms clipped at 1 (alpha Z, S): symmetric about 1/2",
            terms: &[&ALPHA_Z, &ALPHA_S, &ALPHA_B],
            clips: &[1.0, 1.0, 0.0],
            want: Some(0.5),
        },
        // y on [0,0.5], 0.5 on [0.5,2.5], 3-y on [2.5,2.75], 0.25 on [2.75,3.75], 4-y on
        // [3.75,4]: areas 1/8, 1, 3/32, 1/4, 1/32 (total 3/2), moments 1/24, 3/2, 47/192,
        // 13/16, 23/192 (total 87/32).
        CentroidCase {
            name: "two terms at one level, a third lower: the envelope steps down",
            terms: &[&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], &[2.0, 3.0, 4.0]],
            clips: &[0.5, 0.5, 0.25],
            want: Some(29.0 / 16.0),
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
// The exact centroid against an independent exact integration, on random clip sets.

/// splitmix64: a small seeded generator, so that every run draws the same cases.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n (n > 0).
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// True with probability `p`.
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// A bounded term as the trapezoid (a, b, c, d), straight from its `TermConfig` points.
fn corners(config: &TermConfig) -> [f64; 4] {
    let p = &config.points;
    match config.shape {
        Shape::Triangle => [p[0], p[1], p[1], p[2]],
        Shape::Trapezoid => [p[0], p[1], p[2], p[3]],
        shape => panic!("{}: output terms are bounded", shape.name()),
    }
}

/// The degree of the trapezoid `t` just right of `x` (`right`) or just left of it: the
/// one-sided limits, which differ only at a vertical edge.
fn degree_beside(t: [f64; 4], x: f64, right: bool) -> f64 {
    let [a, b, c, d] = t;
    let (rising, flat, falling) = if right {
        (x >= a && x < b, x >= b && x < c, x >= c && x < d)
    } else {
        (x > a && x <= b, x > b && x <= c, x > c && x <= d)
    };
    if rising {
        (x - a) / (b - a)
    } else if flat {
        1.0
    } else if falling {
        (d - x) / (d - c)
    } else {
        0.0
    }
}

/// A linear piece `y = slope x + intercept` of a clipped term, on `[from, to]`.
#[derive(Clone, Copy, Default)]
struct Line {
    from: f64,
    to: f64,
    slope: f64,
    intercept: f64,
}

/// The linear pieces of the trapezoid `t` clipped at `h`: the flat top, the rising edge up to
/// the clip level, the falling edge (vertical edges have no piece). Returns how many.
fn clipped_lines(t: [f64; 4], h: f64, lines: &mut [Line; 3]) -> usize {
    let [a, b, c, d] = t;
    let top_from = a + h * (b - a);
    let top_to = d - h * (d - c);
    lines[0] = Line {
        from: top_from,
        to: top_to,
        slope: 0.0,
        intercept: h,
    };
    let mut n = 1;
    if b > a {
        lines[n] = Line {
            from: a,
            to: top_from,
            slope: 1.0 / (b - a),
            intercept: -a / (b - a),
        };
        n += 1;
    }
    if d > c {
        lines[n] = Line {
            from: top_to,
            to: d,
            slope: -1.0 / (d - c),
            intercept: d / (d - c),
        };
        n += 1;
    }
    n
}

/// The aggregated set beside `x`: `max_k min(h_k, degree_k)` over the clipped terms
/// `(corners, h, flat top)`. On its flat top (compared with the top's ends) a term counts as
/// exactly `h`: its edge's degree at a point computed as `a + h (b - a)` carries the
/// rounding of that sum, relatively large for tiny clips, and the top is the widest piece.
fn aggregated_beside(clipped: &[([f64; 4], f64, Line)], x: f64, right: bool) -> f64 {
    let mut mu = 0.0f64;
    for &(t, h, top) in clipped {
        let on_top = if right {
            x >= top.from && x < top.to
        } else {
            x > top.from && x <= top.to
        };
        mu = mu.max(if on_top {
            h
        } else {
            degree_beside(t, x, right).min(h)
        });
    }
    mu
}

/// Partition points of the reference: 2 feet and 2 ends of the flat top per term, and up to
/// 9 crossings per pair of terms.
const REFERENCE_POINTS: usize = 4 * MAX_TERMS + 9 * MAX_TERMS * (MAX_TERMS - 1) / 2;

/// The centroid of `max_k min(clips[k], terms[k](y))` computed another way than the engine,
/// from the terms' corners `(a, b, c, d)`: the partition is every breakpoint of every clipped
/// term and every crossing of a linear piece of one clipped term with one of another (inside
/// both pieces), so the aggregated set is linear between consecutive partition points; each
/// of those segments is integrated from the one-sided limits at its ends (trapezoid area, and
/// its first moment as area x midpoint + slope term). Clips are taken as the engine documents
/// them: above 1 counts as 1, NaN and non-positive as 0.
fn reference_centroid(terms: &[[f64; 4]], clips: &[f64]) -> Option<f64> {
    let mut clipped = [([0.0; 4], 0.0, Line::default()); MAX_TERMS];
    let mut lines = [[Line::default(); 3]; MAX_TERMS];
    let mut counts = [0; MAX_TERMS];
    let mut partition = [0.0; REFERENCE_POINTS];
    let (mut n, mut p) = (0, 0);
    for (&t, &c) in terms.iter().zip(clips) {
        if c > 0.0 {
            counts[n] = clipped_lines(t, c.min(1.0), &mut lines[n]);
            clipped[n] = (t, c.min(1.0), lines[n][0]);
            // The feet and the ends of the flat top (the other pieces' ends are among them).
            let top = lines[n][0];
            partition[p..p + 4].copy_from_slice(&[t[0], top.from, top.to, t[3]]);
            p += 4;
            n += 1;
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            for u in &lines[i][..counts[i]] {
                for v in &lines[j][..counts[j]] {
                    if u.slope != v.slope {
                        let x = (v.intercept - u.intercept) / (u.slope - v.slope);
                        if x >= u.from.max(v.from) && x <= u.to.min(v.to) {
                            partition[p] = x;
                            p += 1;
                        }
                    }
                }
            }
        }
    }
    let clipped = &clipped[..n];
    let partition = &mut partition[..p];
    partition.sort_unstable_by(f64::total_cmp);
    let (mut area, mut moment) = (0.0, 0.0);
    for w in partition.windows(2) {
        let (x0, x1) = (w[0], w[1]);
        if x1 <= x0 {
            continue;
        }
        let y0 = aggregated_beside(clipped, x0, true);
        let y1 = aggregated_beside(clipped, x1, false);
        let width = x1 - x0;
        let a = 0.5 * width * (y0 + y1);
        area += a;
        moment += a * 0.5 * (x0 + x1) + (y1 - y0) * width * width / 12.0;
    }
    (area > 0.0).then(|| moment / area)
}

/// How the output term set of a random case is drawn.
enum OutputTerms {
    /// A fixed set (one of the MVFF's defaults).
    Fixed(Vec<TermConfig>),
    /// `evenly_spaced_output` with 2 to 8 terms over a random universe.
    EvenlySpaced,
    /// 1 to 8 overlapping triangles and trapezoids with random points; with a grid step, the
    /// points are snapped to it (shared feet, equal slopes, vertical edges, equal terms).
    Random { grid: Option<f64> },
}

struct RandomCentroidCase {
    name: &'static str,
    terms: OutputTerms,
    /// Clip sets drawn (a quarter of them with several terms at one level).
    count: usize,
}

/// Names of generated terms.
const NAMES: [&str; MAX_TERMS] = ["t0", "t1", "t2", "t3", "t4", "t5", "t6", "t7"];

/// 1 to 8 random triangles and trapezoids, each overlapping the next.
fn random_terms(rng: &mut SplitMix64, grid: Option<f64>) -> Vec<TermConfig> {
    let snap = |x: f64| grid.map_or(x, |g| (x / g).round() * g);
    let n = 1 + rng.below(8);
    let mut terms = Vec::with_capacity(n);
    let mut left = rng.range(-1.0, 0.5);
    while terms.len() < n {
        let width = rng.range(0.1, 1.0);
        let mut points: Vec<f64> = (0..if rng.chance(0.5) { 3 } else { 4 })
            .map(|_| snap(rng.range(left, left + width)))
            .collect();
        points.sort_by(f64::total_cmp);
        let (first, last) = (points[0], points[points.len() - 1]);
        if last <= first {
            continue;
        }
        terms.push(term(NAMES[terms.len()], shape_of(&points), &points));
        // The next term starts inside this one (or, now and then, at its end).
        left = if rng.chance(0.1) {
            last
        } else {
            rng.range(first, last)
        };
    }
    terms
}

/// A clip level as the engine may see it: mostly in (0, 1), sometimes exactly 0 or 1, above
/// 1 (counts as 1), negative or NaN (count as 0).
fn random_clip(rng: &mut SplitMix64) -> f64 {
    match rng.below(20) {
        0 => f64::NAN,
        1 => -rng.unit(),
        2..=4 => 0.0,
        5..=6 => 1.0,
        7 => rng.range(1.0, 2.0),
        _ => rng.unit(),
    }
}

/// Levels that several terms share in the equal-level clip sets.
const SHARED_LEVELS: [f64; 6] = [0.5, 1.0, 0.25, 1.0 / 3.0, 2.0 / 3.0, 0.75];

/// A clip set for `n` terms; `equal`: at least two terms (all if `n` is 2) clipped at exactly
/// one level, the others at 0 or random levels.
fn random_clips(rng: &mut SplitMix64, n: usize, equal: bool) -> Vec<f64> {
    let mut clips: Vec<f64> = (0..n).map(|_| random_clip(rng)).collect();
    if equal && n >= 2 {
        let level = if rng.chance(0.75) {
            SHARED_LEVELS[rng.below(SHARED_LEVELS.len())]
        } else {
            rng.unit().max(1e-3)
        };
        let zero_others = rng.chance(0.5);
        let first = rng.below(n - 1);
        for (k, clip) in clips.iter_mut().enumerate() {
            if k == first || k == first + 1 || rng.chance(0.3) {
                *clip = level;
            } else if zero_others {
                *clip = 0.0;
            }
        }
    }
    clips
}

/// An output term set compiled for the engine and as corners for the reference.
struct Compared {
    memberships: Vec<auv_planner::fuzzy::Membership>,
    corners: Vec<[f64; 4]>,
}

fn compared(terms: &[TermConfig]) -> Compared {
    Compared {
        memberships: terms
            .iter()
            .map(|t| t.membership("t").unwrap_or_else(|e| panic!("{e}")))
            .collect(),
        corners: terms.iter().map(corners).collect(),
    }
}

/// The reference's own membership evaluation agrees with [`Membership::degree`] at `x`
/// (which takes one of the one-sided limits at a vertical edge).
///
/// [`Membership::degree`]: auv_planner::fuzzy::Membership::degree
fn check_own_degrees(set: &Compared, x: f64) {
    for (m, &t) in set.memberships.iter().zip(&set.corners) {
        let (degree, right, left) = (
            m.degree(x),
            degree_beside(t, x, true),
            degree_beside(t, x, false),
        );
        assert!(
            (degree - right).abs() <= EXACT || (degree - left).abs() <= EXACT,
            "{t:?} at {x}: degree {degree}, one-sided limits {left} and {right}"
        );
    }
}

/// The difference between the engine and the reference, when above [`EXACT`], with a
/// description of the case.
fn compare_centroid(set: &Compared, clips: &[f64]) -> Option<(f64, String)> {
    let got = centroid(&set.memberships, clips);
    let want = reference_centroid(&set.corners, clips);
    let error = match (got, want) {
        (Some(g), Some(w)) => (g - w).abs(),
        (None, None) => 0.0,
        _ => f64::INFINITY,
    };
    (error > EXACT).then(|| {
        (
            error,
            format!(
                "corners {:?}, clips {clips:?}: centroid {got:?}, reference {want:?}",
                set.corners
            ),
        )
    })
}

#[test]
fn centroid_agrees_with_an_independent_exact_integration() {
    let defaults = auv_planner::TermSets::default();
    let cases = [
        RandomCentroidCase {
            name: "MVFF alpha",
            terms: OutputTerms::Fixed(defaults.alpha),
            count: 16_000,
        },
        RandomCentroidCase {
            name: "MVFF beta",
            terms: OutputTerms::Fixed(defaults.beta),
            count: 16_000,
        },
        RandomCentroidCase {
            name: "MVFF gamma",
            terms: OutputTerms::Fixed(defaults.gamma),
            count: 20_000,
        },
        RandomCentroidCase {
            name: "evenly spaced whole triangles",
            terms: OutputTerms::EvenlySpaced,
            count: 16_000,
        },
        RandomCentroidCase {
            name: "random triangles and trapezoids",
            terms: OutputTerms::Random { grid: None },
            count: 16_000,
        },
        RandomCentroidCase {
            name: "random triangles and trapezoids on a grid of 1/12",
            terms: OutputTerms::Random {
                grid: Some(1.0 / 12.0),
            },
            count: 16_000,
        },
    ];
    let mut rng = SplitMix64(0x5eed_f022_c3e7_0001);
    let mut drawn = 0;
    for case in &cases {
        let (mut failures, mut worst) = (0, None::<(f64, String)>);
        let fixed = match &case.terms {
            OutputTerms::Fixed(terms) => Some(compared(terms)),
            _ => None,
        };
        let mut generated;
        for i in 0..case.count {
            let set = match (&fixed, &case.terms) {
                (Some(set), _) => set,
                (None, OutputTerms::EvenlySpaced) => {
                    let lo = rng.range(-1.0, 0.5);
                    let hi = lo + rng.range(0.25, 2.0);
                    let terms = evenly_spaced_output(&NAMES[..2 + rng.below(7)], lo, hi);
                    generated = compared(&terms);
                    &generated
                }
                (None, OutputTerms::Random { grid }) => {
                    generated = compared(&random_terms(&mut rng, *grid));
                    &generated
                }
                (None, OutputTerms::Fixed(_)) => unreachable!("fixed sets are compiled once"),
            };
            check_own_degrees(set, rng.range(-1.5, 2.5));
            let clips = random_clips(&mut rng, set.corners.len(), i % 4 == 0);
            if let Some(found) = compare_centroid(set, &clips) {
                failures += 1;
                if worst.as_ref().is_none_or(|w| found.0 > w.0) {
                    worst = Some(found);
                }
            }
        }
        drawn += case.count;
        if let Some((error, text)) = worst {
            panic!(
                "{}: {failures} of {} clip sets off by more than {EXACT}; the worst, by \
                 {error:e}: {text}",
                case.name, case.count
            );
        }
    }
    assert!(drawn >= 100_000, "{drawn} clip sets");
}

/// The gamma system of the MVFF on random crisp inputs: its output is the reference centroid
/// of its clip levels.
#[test]
fn gamma_system_output_is_the_exact_centroid() {
    let mvff = Mvff::new(&MvffConfig::default()).unwrap_or_else(|e| panic!("{e}"));
    let system = mvff.gamma_system();
    let corners: Vec<[f64; 4]> = auv_planner::TermSets::default()
        .gamma
        .iter()
        .map(corners)
        .collect();
    let mut rng = SplitMix64(0x6a33_a000_0000_0002);
    let (mut failures, mut worst) = (0, None::<(f64, String)>);
    const INPUTS: usize = 10_000;
    for _ in 0..INPUTS {
        let x: Vec<f64> = system
            .inputs()
            .iter()
            .map(|v| {
                let (lo, hi) = v.universe();
                rng.range(lo, hi)
            })
            .collect();
        let clips = system.clip_levels(&x);
        let got = system.evaluate(&x);
        let want = reference_centroid(&corners, clips.as_slice());
        let error = match (got, want) {
            (Some(g), Some(w)) => (g - w).abs(),
            _ => f64::INFINITY,
        };
        if error > EXACT {
            failures += 1;
            if worst.as_ref().is_none_or(|w| error > w.0) {
                worst = Some((error, format!("x {x:?}: {got:?}, reference {want:?}")));
            }
        }
    }
    if let Some((error, text)) = worst {
        panic!("{failures} of {INPUTS} inputs off; the worst, by {error:e}: {text}");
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
