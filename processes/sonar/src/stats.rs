//! The chi-square distribution, for the tracker's gate and the filter's consistency tests:
//! [`chi_square_cdf`] and its inverse [`chi_square_quantile`].

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, n = 9; relative error about 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised lower incomplete gamma function P(a, x), a > 0, x >= 0 (series below
/// a + 1, Lentz's continued fraction above).
fn gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let ln_front = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        let mut term = 1.0 / a;
        let mut sum = term;
        let mut n = a;
        for _ in 0..10_000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (sum.ln() + ln_front).exp().min(1.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (1.0 - (ln_front.exp() * h)).max(0.0)
    }
}

/// P(X <= x) for X chi-square with `dof` degrees of freedom.
pub fn chi_square_cdf(dof: f64, x: f64) -> f64 {
    gamma_p(dof / 2.0, x / 2.0)
}

/// The `p` quantile of the chi-square distribution with `dof` degrees of freedom, p in (0, 1)
/// (bisection on [`chi_square_cdf`], to about 1e-12 relative).
pub fn chi_square_quantile(dof: f64, p: f64) -> f64 {
    let mut low = 0.0;
    let mut high = dof + 10.0 * (2.0 * dof).sqrt() + 50.0;
    while chi_square_cdf(dof, high) < p {
        high *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if chi_square_cdf(dof, mid) < p {
            low = mid;
        } else {
            high = mid;
        }
        if high - low <= 1e-12 * high {
            break;
        }
    }
    0.5 * (low + high)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `p` quantile for `dof` degrees of freedom is `expected` (published tables) to
    /// within 1e-3, and the CDF gives `p` back.
    fn check(dof: f64, p: f64, expected: f64) {
        let q = chi_square_quantile(dof, p);
        assert!(
            (q - expected).abs() < 1e-3,
            "dof {dof}, p {p}: {q}, expected {expected}"
        );
        assert!((chi_square_cdf(dof, q) - p).abs() < 1e-9);
    }

    #[test]
    fn quantiles() {
        check(1.0, 0.95, 3.841);
        check(2.0, 0.99, 9.210);
        check(3.0, 0.95, 7.815);
        check(3.0, 0.999, 16.266);
        check(6.0, 0.025, 1.237);
        check(6.0, 0.975, 14.449);
        check(100.0, 0.025, 74.222);
        check(100.0, 0.975, 129.561);
        check(300.0, 0.5, 299.334);
    }
}
