//! ax waveform generation (issue 4's speed targets): the IMR waveform and the inspiral alone at
//! (5, 5) M☉, e₀ = 0 and 0.4 at 14 Hz, from 15 Hz at 8192 Hz (about 41 s and 23 s of signal). The
//! quasi-circular TaylorT4 time-domain generator at the same settings is the baseline in the same
//! run. LAL's EccentricTD at these settings is timed by `benches/lal_timing.py`.
//!
//! `cargo bench --bench ax`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fitfactor::waveform::ax::imr::{ax_waveform, AxImrOptions};
use fitfactor::waveform::ax::{ax_inspiral, AxParams};

fn bench_ax(c: &mut Criterion) {
    let mut group = c.benchmark_group("ax_5_5");
    group.sample_size(15).measurement_time(std::time::Duration::from_secs(4));
    for e0 in [0.0, 0.4] {
        let p = AxParams::new(5.0, 5.0, e0);
        group.bench_function(format!("imr_e{e0}"), |b| {
            b.iter(|| black_box(ax_waveform(black_box(&p), &AxImrOptions::default()).unwrap()))
        });
        group.bench_function(format!("inspiral_e{e0}"), |b| b.iter(|| black_box(ax_inspiral(black_box(&p)).unwrap())));
    }
    group.finish();
}

criterion_group!(benches, bench_ax);
criterion_main!(benches);
