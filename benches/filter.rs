//! Overlap of one signal against one template (band-limited inverse FFT + product + peak search +
//! parabolic refinement) beside a bare rustfft inverse FFT of the same length, N = 2^16 … 2^19.
//! Target: overlap ≤ 1.3 × bare inverse FFT, for the f64 filter and for the f32 screen (each against
//! the bare inverse FFT of its own precision).
//!
//! The grid is the campaign's: 8192 Hz sampling, f_lower 15 Hz, f_upper 4096 Hz, so a one-sided
//! series has N + 1 bins and the inverse FFT over [0, f_upper) has length N.
//! `cargo run --release -- bench filter` prints the same comparison as a ratio table.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use fitfactor::filter::{MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::psd::ZdhpPsd;
use num_complex::{Complex32, Complex64};
use rustfft::FftPlanner;

fn chirp(n_bins: usize, delta_f: f64, m: f64) -> Vec<Complex64> {
    // a stationary-phase Newtonian chirp: |h̃| ∝ f^(−7/6), Ψ = 3/128 (π M f)^(−5/3)
    (0..n_bins)
        .map(|k| {
            let f = (k as f64 * delta_f).max(1.0);
            let v = (std::f64::consts::PI * m * 4.925e-6 * f).powf(1.0 / 3.0);
            Complex64::from_polar(f.powf(-7.0 / 6.0), -3.0 / 128.0 / 0.25 * v.powi(-5))
        })
        .collect()
}

fn bench_overlap(c: &mut Criterion) {
    let mut group = c.benchmark_group("overlap_vs_ifft");
    group.sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    for log2n in 16..=19 {
        let n = 1usize << log2n;
        let delta_f = 4096.0 / n as f64;
        let signal = chirp(n + 1, delta_f, 20.0);
        let template = chirp(n + 1, delta_f, 20.2);
        let w = NoiseWeighting::new(&ZdhpPsd, delta_f, n + 1, 15.0, Some(4096.0)).unwrap();
        let mf = MatchedFilter::new(w);
        assert_eq!(mf.n_fft(), n);
        let mut sf = mf.with_signal(&signal).unwrap();
        group.bench_with_input(BenchmarkId::new("overlap", n), &n, |b, _| {
            b.iter(|| black_box(sf.overlap(black_box(&template), PeakRefinement::Quadratic).unwrap()))
        });
        let mut screen = mf.screen_with_signal(&signal).unwrap();
        group.bench_with_input(BenchmarkId::new("screen_f32", n), &n, |b, _| {
            b.iter(|| black_box(screen.overlap(black_box(&template)).unwrap()))
        });
        let ifft32 = FftPlanner::<f32>::new().plan_fft_inverse(n);
        let mut buf32 = vec![Complex32::new(0.0, 0.0); n];
        let mut scratch32 = vec![Complex32::new(0.0, 0.0); ifft32.get_inplace_scratch_len()];
        group.bench_with_input(BenchmarkId::new("bare_ifft_f32", n), &n, |b, _| {
            b.iter(|| {
                ifft32.process_with_scratch(black_box(&mut buf32), &mut scratch32);
            })
        });
        let ifft = FftPlanner::<f64>::new().plan_fft_inverse(n);
        let mut buf = vec![Complex64::new(0.0, 0.0); n];
        let mut scratch = vec![Complex64::new(0.0, 0.0); ifft.get_inplace_scratch_len()];
        group.bench_with_input(BenchmarkId::new("bare_ifft", n), &n, |b, _| {
            b.iter(|| {
                ifft.process_with_scratch(black_box(&mut buf), &mut scratch);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_overlap);
criterion_main!(benches);
