//! Matched-filter acceptance tests (issue: foundation, items 1, 2 and 4).

mod common;

use common::{newtonian_chirp, shift, SplitMix};
use fitfactor::filter::{MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::psd::{PsdSpec, ZdhpPsd};
use fitfactor::FilterError;
use num_complex::Complex64;

const SAMPLE_RATE: f64 = 4096.0;
const N: usize = 4 * 4096;

fn chirp_fd() -> (Vec<Complex64>, f64) {
    let ts = newtonian_chirp(18.0, 3.0, SAMPLE_RATE, N, 900.0);
    let fs = ts.to_frequency_series(N).unwrap();
    (fs.data, fs.delta_f_hz)
}

fn zdhp_filter(delta_f: f64, n_bins: usize, f_upper: f64) -> MatchedFilter {
    let w = NoiseWeighting::new(&ZdhpPsd, delta_f, n_bins, 15.0, Some(f_upper)).unwrap();
    MatchedFilter::new(w)
}

#[test]
fn self_overlap_is_one() {
    let (h, df) = chirp_fd();
    let mf = zdhp_filter(df, h.len(), 1024.0);
    let mut sf = mf.with_signal(&h).unwrap();
    for refinement in [PeakRefinement::Quadratic, PeakRefinement::Exact] {
        let o = sf.overlap(&h, refinement).unwrap();
        assert!((o.overlap - 1.0).abs() < 1e-12, "{refinement:?}: {}", o.overlap);
        assert!(o.t_c_s.abs() < 1e-9 / SAMPLE_RATE, "t_c = {}", o.t_c_s);
        assert!(o.phi_c_rad.abs() < 1e-9, "φ_c = {}", o.phi_c_rad);
    }
    // overlap at fixed (t_c, φ_c) = (0, 0) of a signal with itself
    assert!((sf.overlap_at(&h, 0.0, 0.0).unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn shifted_rotated_copy_is_recovered() {
    let (h, df) = chirp_fd();
    let dt = 1.0 / SAMPLE_RATE;
    let mf = zdhp_filter(df, h.len(), 1024.0);
    // the template is h; the signal is h delayed by a non-integer number of samples and rotated
    for &(shift_samples, phi0) in &[(37.3, 0.7), (-211.61, -2.9), (1234.5, 3.1), (0.45, 0.01)] {
        let t0 = shift_samples * dt;
        let s = shift(&h, df, t0, phi0);
        let mut sf = mf.with_signal(&s).unwrap();
        let exact = sf.overlap(&h, PeakRefinement::Exact).unwrap();
        assert!(exact.overlap >= 0.9999 && exact.overlap <= 1.0 + 1e-12, "overlap {}", exact.overlap);
        assert!(
            (exact.overlap - 1.0).abs() < 1e-10,
            "exact refinement reaches the continuous maximum: {}",
            exact.overlap
        );
        assert!(((exact.t_c_s - t0) / dt).abs() < 0.1, "t_c off by {} samples", (exact.t_c_s - t0) / dt);
        let dphi = (exact.phi_c_rad - phi0 + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!(dphi.abs() < 1e-3, "φ_c off by {dphi}");

        // the cheap parabolic refinement on the coarser band-limited lag grid
        let quad = sf.overlap(&h, PeakRefinement::Quadratic).unwrap();
        // (lags here are 4 samples apart: the band stops at 1024 Hz of a 4096 Hz series)
        assert!(quad.overlap >= 0.998 && quad.overlap <= exact.overlap + 1e-12, "quadratic overlap {}", quad.overlap);
        assert!(((quad.t_c_s - t0) / dt).abs() < 0.1, "quadratic t_c off by {} samples", (quad.t_c_s - t0) / dt);
        let dphi = (quad.phi_c_rad - phi0 + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!(dphi.abs() < 2e-2, "quadratic φ_c off by {dphi}");
        // the fixed-(t_c, φ_c) overlap at the recovered point equals the maximised one
        let at = sf.overlap_at(&h, exact.t_c_s, exact.phi_c_rad).unwrap();
        assert!((at - exact.overlap).abs() < 1e-12);
    }
}

fn random_series(rng: &mut SplitMix, n: usize) -> Vec<Complex64> {
    (0..n).map(|_| Complex64::new(rng.next_f64(), rng.next_f64()) * 1e-22).collect()
}

#[test]
fn inner_products_match_naive_sums() {
    let mut rng = SplitMix(42);
    let (df, n_bins) = (0.5, 1025); // 2048 Hz sample rate, 2 s
    let w = NoiseWeighting::new(&ZdhpPsd, df, n_bins, 15.0, Some(500.0)).unwrap();
    for _ in 0..4 {
        let a = random_series(&mut rng, n_bins);
        let b = random_series(&mut rng, n_bins);
        // direct sum over frequencies with the PSD evaluated afresh
        let (k0, k1) = ((15.0 / df) as usize, (500.0 / df) as usize);
        let mut ab = 0.0;
        let mut aa = 0.0;
        for k in k0..k1 {
            let s = ZdhpPsd::sn(k as f64 * df);
            ab += 4.0 * df * (a[k].conj() * b[k]).re / s;
            aa += 4.0 * df * a[k].norm_sqr() / s;
        }
        let got_ab = w.inner_product(&a, &b).unwrap();
        let got_aa = w.sigma_sq(&a).unwrap();
        assert!((got_ab - ab).abs() <= 1e-10 * aa.abs(), "(a|b) {got_ab} vs {ab}");
        assert!((got_aa / aa - 1.0).abs() < 1e-10);
        assert!((w.sigma(&a).unwrap() / aa.sqrt() - 1.0).abs() < 1e-10);
        assert!((w.snr(&b, &a).unwrap() - ab / aa.sqrt()).abs() < 1e-10 * ab.abs().max(aa.sqrt()));
    }
}

#[test]
fn fft_correlation_matches_direct_lag_search() {
    let mut rng = SplitMix(7);
    let (df, n_bins) = (1.0, 513); // 1024 Hz, 1 s
    let w = NoiseWeighting::new(&ZdhpPsd, df, n_bins, 20.0, Some(400.0)).unwrap();
    let inv_psd: Vec<f64> =
        (0..n_bins).map(|k| if (20..400).contains(&k) { 1.0 / ZdhpPsd::sn(k as f64 * df) } else { 0.0 }).collect();
    let mf = MatchedFilter::new(w);
    let n_fft = mf.n_fft();
    assert!((400..513).contains(&n_fft), "band-limited IFFT length {n_fft}");
    for _ in 0..3 {
        let a = random_series(&mut rng, n_bins);
        let b = random_series(&mut rng, n_bins);
        let sa: f64 = (0..n_bins).map(|k| 4.0 * df * a[k].norm_sqr() * inv_psd[k]).sum();
        let sb: f64 = (0..n_bins).map(|k| 4.0 * df * b[k].norm_sqr() * inv_psd[k]).sum();
        let mut sf = mf.with_signal(&b).unwrap();
        let mut series = Vec::new();
        sf.correlation_series(&a, &mut series).unwrap();
        let mut best_direct: f64 = 0.0;
        for (j, zj) in series.iter().enumerate() {
            let t = j as f64 / (n_fft as f64 * df);
            let z: Complex64 = (0..n_bins)
                .map(|k| {
                    4.0 * df
                        * a[k].conj()
                        * b[k]
                        * inv_psd[k]
                        * Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 * df * t)
                })
                .sum::<Complex64>()
                / (sa * sb).sqrt();
            assert!((z - zj).norm() < 1e-10 * z.norm().max(1e-3), "lag {j}");
            best_direct = best_direct.max(z.norm());
        }
        let best_fft = series.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!((best_fft / best_direct - 1.0).abs() < 1e-10);
        // the parabolic refinement can only raise the discrete maximum, never lower it
        let o = sf.overlap(&a, PeakRefinement::Quadratic).unwrap();
        assert!(o.overlap >= best_direct * (1.0 - 1e-12));
        let e = sf.overlap(&a, PeakRefinement::Exact).unwrap();
        assert!(e.overlap >= best_direct * (1.0 - 1e-12));
    }
}

#[test]
fn bad_inputs_give_typed_errors() {
    let (h, df) = chirp_fd();
    let w = NoiseWeighting::new(&ZdhpPsd, df, h.len(), 15.0, Some(1024.0)).unwrap();
    // mismatched lengths
    assert!(matches!(w.inner_product(&h, &h[..100]), Err(FilterError::LengthMismatch { .. })));
    let mf = MatchedFilter::new(w.clone());
    let mut sf = mf.with_signal(&h).unwrap();
    assert!(matches!(
        sf.overlap(&h[..h.len() - 1], PeakRefinement::Quadratic),
        Err(FilterError::LengthMismatch { .. })
    ));
    // zero-norm template and signal
    let zeros = vec![Complex64::new(0.0, 0.0); h.len()];
    assert!(matches!(
        sf.overlap(&zeros, PeakRefinement::Quadratic),
        Err(FilterError::ZeroNorm { which: "template", .. })
    ));
    assert!(matches!(mf.with_signal(&zeros), Err(FilterError::ZeroNorm { which: "signal", .. })));
    // NaN in a template
    let mut bad = h.clone();
    bad[500] = Complex64::new(f64::NAN, 0.0);
    assert!(matches!(sf.overlap(&bad, PeakRefinement::Quadratic), Err(FilterError::NonFinite { index: 500, .. })));
    // f_lower ≥ f_upper
    assert!(matches!(NoiseWeighting::new(&ZdhpPsd, df, h.len(), 30.0, Some(30.0)), Err(FilterError::EmptyBand { .. })));
    assert!(matches!(NoiseWeighting::new(&ZdhpPsd, df, h.len(), 40.0, Some(30.0)), Err(FilterError::EmptyBand { .. })));
    // band above the grid's Nyquist bin
    assert!(matches!(
        NoiseWeighting::new(&ZdhpPsd, df, h.len(), 15.0, Some(4096.0)),
        Err(FilterError::BandAboveNyquist { .. })
    ));
    // mismatched Δf between a signal and a template series is a mismatched grid: caught by length
    let (h2, _) = {
        let ts = newtonian_chirp(18.0, 3.0, SAMPLE_RATE, N / 2, 900.0);
        let fs = ts.to_frequency_series(N / 2).unwrap();
        (fs.data, fs.delta_f_hz)
    };
    assert!(matches!(sf.overlap(&h2, PeakRefinement::Quadratic), Err(FilterError::LengthMismatch { .. })));
    // a PSD table that does not cover the band
    let dir = std::env::temp_dir().join(format!("ff-psd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("short.txt");
    std::fs::write(&p, "20 1e-46\n500 1e-46\n").unwrap();
    let spec = PsdSpec::File { path: p, is_asd: false };
    let model = spec.load().unwrap();
    assert!(matches!(
        NoiseWeighting::new(model.as_ref(), df, h.len(), 15.0, Some(1024.0)),
        Err(FilterError::Psd(fitfactor::PsdError::RangeNotCovered { .. }))
    ));
}
