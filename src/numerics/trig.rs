//! sin and cos of many angles at once, written so that the compiler vectorises the loop (no
//! branches, no library calls per element). Used for the polarisations' cos 2Φ, sin 2Φ at every
//! sample (Huerta et al. 2017 Eqs. `h_plus`, `h_cross`).
//!
//! Method (textbook, e.g. Muller, *Elementary Functions*, 3rd ed., §11.1–11.2):
//! - Quadrant: q = nearest integer to a·2/π, by adding and subtracting 1.5·2⁵² (exact for
//!   |a·2/π| < 2⁵¹); the low two bits of the sum's bit pattern are q mod 4.
//! - Cody–Waite reduction r = a − q·π/2 with π/2 = P₁ + P₂ + P₃, P₁ and P₂ holding 32 significant
//!   bits each, so that q·P₁ and q·P₂ are exact for |q| < 2²⁰; |r| ≤ π/4 (plus rounding).
//! - Taylor series of sin r to r¹⁹ and cos r to r²⁰: the first omitted terms are below 1.4e-19
//!   and 3e-21 at |r| = π/4, far under rounding.
//! - The quadrant swaps sin and cos and flips signs through the sign bits.
//!
//! Larger |a| (≥ [`REDUCTION_LIMIT`]) falls back to `f64::sin_cos` for the whole call. Absolute
//! errors are a few 1e-16 (tested against `f64::sin_cos`).

/// π/2 = P1 + P2 + P3 (P1, P2: 32 significant bits; computed with 300-bit arithmetic).
const P1: f64 = 1.570_796_326_734_125_6; // 0x1.921fb544p+0
const P2: f64 = 6.077_100_506_303_966e-11; // 0x1.0b4611a6p-34
const P3: f64 = 2.022_266_248_795_950_6e-21;
/// 1.5·2⁵²: adding and subtracting it rounds to the nearest integer.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
/// |a| up to which the three-part reduction is exact enough: |q| < 2¹⁹.
pub const REDUCTION_LIMIT: f64 = 524_288.0 * std::f64::consts::FRAC_PI_2;

/// Taylor coefficients (−1)ᵏ/(2k+1)! of sin r/r in r², k = 1 … 9.
const SIN_C: [f64; 9] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
    -1.0 / 121_645_100_408_832_000.0,
];
/// Taylor coefficients (−1)ᵏ/(2k)! of cos r in r², k = 1 … 10.
const COS_C: [f64; 10] = [
    -1.0 / 2.0,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
    -1.0 / 6_402_373_705_728_000.0,
    1.0 / 2_432_902_008_176_640_000.0,
];

/// (sin a, cos a) for |a| < [`REDUCTION_LIMIT`] (no check; see [`sin_cos_into`]).
#[inline(always)]
fn sin_cos_reduced(a: f64) -> (f64, f64) {
    let y = a * std::f64::consts::FRAC_2_PI + ROUND_MAGIC;
    let quadrant = y.to_bits() & 3;
    let q = y - ROUND_MAGIC;
    let r = ((a - q * P1) - q * P2) - q * P3;
    let r2 = r * r;
    let mut ps = SIN_C[8];
    for &k in SIN_C[..8].iter().rev() {
        ps = k + r2 * ps;
    }
    let sr = r + r * r2 * ps;
    let mut pc = COS_C[9];
    for &k in COS_C[..9].iter().rev() {
        pc = k + r2 * pc;
    }
    let cr = 1.0 + r2 * pc;
    // Quadrant 0: (sr, cr); 1: (cr, −sr); 2: (−sr, −cr); 3: (−cr, sr).
    let swap = quadrant & 1 == 1;
    let (s0, c0) = if swap { (cr, sr) } else { (sr, cr) };
    let sign_s = (quadrant & 2) << 62;
    let sign_c = ((quadrant + 1) & 2) << 62;
    (f64::from_bits(s0.to_bits() ^ sign_s), f64::from_bits(c0.to_bits() ^ sign_c))
}

crate::numerics::simd::dispatch_avx2! {
    /// sin and cos of every element of `a` into `sin`, `cos` (at least as long as `a`).
    pub fn sin_cos_into(a: &[f64], sin: &mut [f64], cos: &mut [f64]) => sin_cos_body
}

#[inline(always)]
fn sin_cos_body(a: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    let n = a.len();
    let (sin, cos) = (&mut sin[..n], &mut cos[..n]);
    let in_range = a.iter().fold(true, |ok, v| ok & (v.abs() < REDUCTION_LIMIT));
    if in_range {
        for i in 0..n {
            let (s, c) = sin_cos_reduced(a[i]);
            sin[i] = s;
            cos[i] = c;
        }
    } else {
        for i in 0..n {
            let (s, c) = a[i].sin_cos();
            sin[i] = s;
            cos[i] = c;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_library_sin_cos() {
        let mut worst = 0.0_f64;
        let mut a = Vec::new();
        // Dense near 0 and the quadrant boundaries, and spread up to the reduction limit.
        for k in -2000..=2000 {
            a.push(k as f64 * 1e-3 * std::f64::consts::FRAC_PI_4);
        }
        for j in 0..20_000 {
            let u = (j as f64 * 0.618_033_988_749_894_9).fract();
            a.push((2.0 * u - 1.0) * REDUCTION_LIMIT * 0.999);
            a.push(j as f64 * std::f64::consts::FRAC_PI_2 * 13.0 + 1e-9 * u);
        }
        let (mut s, mut c) = (vec![0.0; a.len()], vec![0.0; a.len()]);
        sin_cos_into(&a, &mut s, &mut c);
        for (i, &x) in a.iter().enumerate() {
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s[i] - s0).abs()).max((c[i] - c0).abs());
        }
        assert!(worst < 1e-15, "worst {worst:e}");
        // Exact zero and the sign pattern of the four quadrants.
        let a = [0.0, 1.0, 2.5, 4.0, 5.5, -1.0, -2.5, -4.0, -5.5];
        let (mut s, mut c) = ([0.0; 9], [0.0; 9]);
        sin_cos_into(&a, &mut s, &mut c);
        for i in 0..9 {
            let (s0, c0) = a[i].sin_cos();
            assert!((s[i] - s0).abs() < 4e-16 && (c[i] - c0).abs() < 4e-16, "{} {} {}", a[i], s[i], c[i]);
        }
        assert_eq!((s[0], c[0]), (0.0, 1.0));
    }

    #[test]
    fn beyond_the_reduction_limit_falls_back() {
        let a = [1.0, 3.0 * REDUCTION_LIMIT, -7.5e7];
        let (mut s, mut c) = ([0.0; 3], [0.0; 3]);
        sin_cos_into(&a, &mut s, &mut c);
        for i in 0..3 {
            assert_eq!((s[i], c[i]), a[i].sin_cos());
        }
    }
}
