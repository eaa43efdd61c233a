//! Global nearest neighbour association: [`assign`], an optimal assignment of rows (tracks) to
//! columns (detections) over a gated cost matrix, by the Hungarian (Kuhn-Munkres) method with
//! potentials, O(n^2 m).

/// The assignment of each row to at most one column that first maximises the number of
/// assigned pairs and then minimises the sum of their costs; `None` entries (outside the gate)
/// are never assigned. `cost` has one row per track and `columns` entries per row (finite costs
/// only; a non-finite one counts as `None`). Returns the column of each row.
pub fn assign(cost: &[Vec<Option<f64>>], columns: usize) -> Vec<Option<usize>> {
    let rows = cost.len();
    let at = |i: usize, j: usize| {
        cost[i]
            .get(j)
            .copied()
            .flatten()
            .filter(|c: &f64| c.is_finite())
    };
    let valid: Vec<f64> = (0..rows)
        .flat_map(|i| (0..columns).filter_map(move |j| at(i, j)))
        .collect();
    if valid.is_empty() {
        return vec![None; rows];
    }
    // Shift the costs to be non-negative; a forbidden pair costs more than all allowed ones
    // together, so the optimum leaves as few rows unassigned as it can.
    let low = valid.iter().copied().fold(f64::INFINITY, f64::min);
    let total: f64 = valid.iter().map(|c| c - low).sum();
    let forbidden = 1.0 + 2.0 * total;
    // The method needs rows <= columns: transpose if not.
    let transposed = rows > columns;
    let (n, m) = if transposed {
        (columns, rows)
    } else {
        (rows, columns)
    };
    let a = |i: usize, j: usize| {
        let (r, c) = if transposed { (j, i) } else { (i, j) };
        at(r, c).map_or(forbidden, |v| v - low)
    };
    let matched = hungarian(n, m, a);
    let mut result = vec![None; rows];
    for (i, j) in matched.into_iter().enumerate() {
        let (r, c) = if transposed { (j, i) } else { (i, j) };
        if at(r, c).is_some() {
            result[r] = Some(c);
        }
    }
    result
}

/// Minimum-cost assignment of every one of `n` rows to distinct columns among `m >= n`; returns
/// the column of each row.
fn hungarian(n: usize, m: usize, a: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    // 1-based with row/column 0 as the virtual start, after the classic formulation.
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut p = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if !used[j] {
                    let cur = a(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut column = vec![0; n];
    for j in 1..=m {
        if p[j] != 0 {
            column[p[j] - 1] = j - 1;
        }
    }
    column
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every assignment by brute force: (number assigned, total cost) of the best.
    fn brute_force(cost: &[Vec<Option<f64>>], columns: usize) -> (usize, f64) {
        fn go(
            cost: &[Vec<Option<f64>>],
            row: usize,
            taken: &mut Vec<bool>,
            count: usize,
            sum: f64,
            best: &mut (usize, f64),
        ) {
            if row == cost.len() {
                if count > best.0 || (count == best.0 && sum < best.1) {
                    *best = (count, sum);
                }
                return;
            }
            go(cost, row + 1, taken, count, sum, best);
            for j in 0..taken.len() {
                if let (false, Some(c)) = (taken[j], cost[row][j]) {
                    taken[j] = true;
                    go(cost, row + 1, taken, count + 1, sum + c, best);
                    taken[j] = false;
                }
            }
        }
        let mut best = (0, f64::INFINITY);
        go(cost, 0, &mut vec![false; columns], 0, 0.0, &mut best);
        if best.0 == 0 {
            best.1 = 0.0;
        }
        best
    }

    /// `assign` gives `expected` when it is given, and in any case a valid assignment as good
    /// as the brute-force optimum.
    fn check(cost: &[Vec<Option<f64>>], columns: usize, expected: Option<&[Option<usize>]>) {
        let got = assign(cost, columns);
        if let Some(expected) = expected {
            assert_eq!(got, expected, "{cost:?}");
        }
        let mut seen = vec![false; columns];
        let mut sum = 0.0;
        let mut count = 0;
        for (i, j) in got.iter().enumerate() {
            if let Some(j) = *j {
                assert!(!seen[j], "column {j} twice in {got:?}");
                seen[j] = true;
                sum += cost[i][j].expect("assigned inside the gate");
                count += 1;
            }
        }
        let (best_count, best_sum) = brute_force(cost, columns);
        assert_eq!(count, best_count, "{cost:?}: {got:?}");
        assert!(
            (sum - best_sum).abs() < 1e-9,
            "{cost:?}: {sum} vs {best_sum}"
        );
    }

    #[test]
    fn optimal_assignment() {
        let s = Some;
        // Greedy would take (0, 0) at 1 and leave row 1 to column 1 at 10; optimum is crossed.
        check(
            &[vec![s(1.0), s(2.0)], vec![s(2.0), s(10.0)]],
            2,
            Some(&[Some(1), Some(0)]),
        );
        // A gated-out pair is never used, even when it would be cheaper in total.
        check(
            &[vec![s(1.0), None], vec![s(0.5), None]],
            2,
            Some(&[None, Some(0)]),
        );
        // More assignments beat a lower cost.
        check(
            &[vec![s(1.0), s(9.0)], vec![s(1.5), None]],
            2,
            Some(&[Some(1), Some(0)]),
        );
        // More rows than columns, more columns than rows, empty, negative costs.
        check(
            &[vec![s(3.0)], vec![s(1.0)], vec![s(2.0)]],
            1,
            Some(&[None, Some(0), None]),
        );
        check(&[vec![s(3.0), s(-1.0), s(2.0)]], 3, Some(&[Some(1)]));
        check(&[], 3, Some(&[]));
        check(&[vec![], vec![]], 0, Some(&[None, None]));
        check(&[vec![None, None]], 2, Some(&[None]));
        // Random matrices against brute force.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..300 {
            let rows = rng.random_range(0..6);
            let columns = rng.random_range(0..6);
            let cost: Vec<Vec<Option<f64>>> = (0..rows)
                .map(|_| {
                    (0..columns)
                        .map(|_| rng.random_bool(0.7).then(|| rng.random_range(-5.0..20.0)))
                        .collect()
                })
                .collect();
            check(&cost, columns, None);
        }
    }
}
