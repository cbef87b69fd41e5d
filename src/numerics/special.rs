//! Special functions: the sine integral Si(x) = ∫₀ˣ sin t / t dt.
//!
//! |x| ≤ 4: the Maclaurin series Si(x) = Σₙ (−1)ⁿ x²ⁿ⁺¹ / ((2n+1)(2n+1)!) (Abramowitz & Stegun
//! 5.2.14). |x| > 4: Si(x) = π/2 + Im E₁(ix), with E₁(ix) from its continued fraction
//! E₁(z) = e⁻ᶻ / (z + 1 − 1²/(z + 3 − 2²/(z + 5 − …))) (A&S 5.1.22) evaluated by the modified
//! Lentz method (Press et al., Numerical Recipes, 3rd ed., §6.8 for the same use). Both branches
//! reach a few units in the last place; Si is odd.

use num_complex::Complex64;

/// Sine integral Si(x).
pub fn sine_integral(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    let ax = x.abs();
    let s = if ax <= 4.0 {
        let x2 = ax * ax;
        let mut term = ax; // x^(2n+1)/(2n+1)!
        let mut sum = ax;
        let mut n = 0.0;
        loop {
            term *= -x2 / ((2.0 * n + 2.0) * (2.0 * n + 3.0));
            n += 1.0;
            let add = term / (2.0 * n + 1.0);
            sum += add;
            if add.abs() <= 1e-17 * sum.abs() {
                break;
            }
        }
        sum
    } else if ax.is_infinite() {
        std::f64::consts::FRAC_PI_2
    } else {
        // E1(i x) by the modified Lentz method
        let tiny = 1e-300;
        let mut b = Complex64::new(1.0, ax);
        let mut c = Complex64::new(1.0 / tiny, 0.0);
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let a = -((i * i) as f64);
            b += 2.0;
            d = 1.0 / (a * d + b);
            c = b + a / c;
            let del = c * d;
            h *= del;
            if (del - 1.0).norm() <= 1e-16 {
                break;
            }
        }
        let e1 = Complex64::new(ax.cos(), -ax.sin()) * h;
        std::f64::consts::FRAC_PI_2 + e1.im
    };
    s.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_integral_reference_values() {
        // scipy.special.sici 1.16 (Cephes), which agrees with A&S Table 5.1 to its printed digits
        let cases = [
            (0.5, 0.49310741804306674),
            (1.0, 0.9460830703671831),
            (3.0, 1.848652527999468),
            (4.0, 1.758203138949053),
            (std::f64::consts::PI, 1.8519370519824658),
            (5.0, 1.549931244944674),
            (10.0, 1.658347594218874),
            (50.0, 1.551617072485936),
        ];
        for (x, want) in cases {
            let got = sine_integral(x);
            assert!((got - want).abs() < 3e-15, "Si({x}) = {got}, want {want}");
            assert_eq!(sine_integral(-x), -got);
        }
        assert_eq!(sine_integral(0.0), 0.0);
    }
}
