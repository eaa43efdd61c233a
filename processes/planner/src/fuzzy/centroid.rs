//! The exact centroid of the aggregated output set (see the module docs of `fuzzy`).

use super::capacity::{MAX_BREAKPOINTS, MAX_CROSSINGS, MAX_TERMS};
use auv_stage_config::planner::terms::Membership;

/// The piece of `min(clip, term)` that holds `mid`, as (slope, value at `from`): `mid` lies
/// strictly between two consecutive breakpoints, where the clipped term is linear.
#[inline]
fn piece(term: &Membership, clip: f64, mid: f64, from: f64) -> (f64, f64) {
    if mid <= term.a() || mid >= term.d() {
        return (0.0, 0.0);
    }
    let (rise_end, fall_start) = clip_points(term, clip);
    if mid < rise_end {
        // rise_end > mid > a implies b > a.
        let slope = 1.0 / (term.b() - term.a());
        (slope, (from - term.a()) * slope)
    } else if mid <= fall_start {
        (0.0, clip)
    } else {
        // fall_start < mid < d implies d > c.
        let slope = -1.0 / (term.d() - term.c());
        (slope, (term.d() - from) / (term.d() - term.c()))
    }
}

/// Where the edges of a bounded term reach the clip level `clip` (in (0, 1]): the end of the
/// rising edge and the start of the falling one (`b` and `c` themselves at a full clip).
#[inline]
fn clip_points(term: &Membership, clip: f64) -> (f64, f64) {
    if clip >= 1.0 {
        (term.b(), term.c())
    } else {
        (
            term.a() + clip * (term.b() - term.a()),
            term.d() - clip * (term.d() - term.c()),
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
/// `terms` must be bounded (an output variable's
/// [`LinguisticVariable::memberships`](super::LinguisticVariable::memberships)); clip levels
/// are taken in [0, 1] (above 1 counts as 1, NaN and non-positive as 0). `None` when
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
        points[n] = term.a();
        points[n + 1] = rise_end;
        points[n + 2] = fall_start;
        points[n + 3] = term.d();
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
            if mid > term.a() && mid < term.d() {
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
