//! Template generation per template (IMRPhenomD, IMRPhenomXAS, TaylorF2 via waveformrs) on the grid
//! the filter uses: 8192 Hz sampling, Δf = 1/T with T the next power of two ≥ the Newtonian chirp
//! time from 15 Hz plus 1 s, band [15 Hz, 4096 Hz) (bins above each model's cutoff are zeroed, not
//! evaluated). Binaries (m₁, m₂, χ₁, χ₂) = (10, 10, 0, 0), (36, 29, 0, 0), (8.75, 1.25, 0, 0).
//!
//! `cargo bench --bench templates` (prints Δf and the band's bin count for each binary).

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use fitfactor::constants::MTSUN_SI;
use fitfactor::filter::NoiseWeighting;
use fitfactor::psd::ZdhpPsd;
use fitfactor::waveform::quasicircular::QuasiCircularGenerator;
use fitfactor::waveform::{Approximant, BinaryParams};
use num_complex::Complex64;

const SAMPLE_RATE_HZ: f64 = 8192.0;
const F_LOWER_HZ: f64 = 15.0;

/// Newtonian chirp time from f to coalescence, τ₀ = 5/(256 π f η) (π M_s f)^(−5/3) (Sathyaprakash &
/// Dhurandhar 1991, Eq. 2.6), in s.
fn newtonian_chirp_time_s(m1: f64, m2: f64, f_hz: f64) -> f64 {
    let m = m1 + m2;
    let eta = m1 * m2 / (m * m);
    let m_s = m * MTSUN_SI;
    5.0 / (256.0 * std::f64::consts::PI * f_hz * eta) * (std::f64::consts::PI * m_s * f_hz).powf(-5.0 / 3.0)
}

/// The filter's grid for a binary: T = 2^⌈log₂(τ₀ + 1 s)⌉, Δf = 1/T, n_bins = 8192 T/2 + 1.
fn weighting_for(m1: f64, m2: f64) -> NoiseWeighting {
    let duration = newtonian_chirp_time_s(m1, m2, F_LOWER_HZ) + 1.0;
    let t = duration.log2().ceil().exp2();
    let delta_f = 1.0 / t;
    let n_bins = (SAMPLE_RATE_HZ * t) as usize / 2 + 1;
    NoiseWeighting::new(&ZdhpPsd, delta_f, n_bins, F_LOWER_HZ, None).unwrap()
}

fn bench_templates(c: &mut Criterion) {
    let mut group = c.benchmark_group("template");
    group.sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    for (m1, m2) in [(10.0, 10.0), (36.0, 29.0), (8.75, 1.25)] {
        let w = weighting_for(m1, m2);
        let grid = w.fd_grid();
        let p = BinaryParams::new(m1, m2).with_f_lower(F_LOWER_HZ);
        let zero = Complex64::new(0.0, 0.0);
        let (mut hp, mut hc) = (vec![zero; grid.band.len()], vec![zero; grid.band.len()]);
        for a in [Approximant::IMRPhenomD, Approximant::IMRPhenomXAS, Approximant::TaylorF2] {
            let gen = QuasiCircularGenerator::new(a, &grid).unwrap();
            let active = gen.active_bins(&p);
            println!(
                "{a} ({m1}, {m2}): τ₀(15 Hz) = {:.2} s, Δf = 1/{} Hz, {} bins, band {} bins [{}, {}), non-zero {} \
                 bins [{:.2}, {:.2}) Hz",
                newtonian_chirp_time_s(m1, m2, F_LOWER_HZ),
                1.0 / grid.delta_f_hz,
                grid.n_bins,
                grid.band.len(),
                grid.band.k_lower,
                grid.band.k_upper,
                active.len(),
                active.start as f64 * grid.delta_f_hz,
                active.end as f64 * grid.delta_f_hz,
            );
            let id = format!("{a}/{m1}+{m2}");
            group.bench_with_input(BenchmarkId::new("hp_hc", &id), &p, |b, p| {
                b.iter(|| gen.generate_band(black_box(p), &mut hp, &mut hc).unwrap())
            });
            group.bench_with_input(BenchmarkId::new("hp_only", &id), &p, |b, p| {
                b.iter(|| gen.plus_band(black_box(p), &mut hp).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_templates);
criterion_main!(benches);
