//! ax waveform generation: the IMR waveform and the inspiral alone at
//! (5, 5) M☉, e₀ = 0 and 0.4 at 14 Hz, from 15 Hz at 8192 Hz (about 41 s and 23 s of signal), with
//! fresh output buffers every call and with freed buffers kept for reuse (as the CLI runs). The
//! quasi-circular TaylorT4 3.5PN time-domain generator (h₊, h×) at the same settings is the
//! baseline in the same run. LAL's EccentricTD at these settings is timed by
//! `benches/lal_timing.py`.
//!
//! `cargo bench --bench ax`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fitfactor::waveform::ax::imr::{ax_waveform, AxImrOptions};
use fitfactor::waveform::ax::{ax_inspiral, AxParams};
use fitfactor::waveform::taylort4::{taylort4_polarizations, TaylorT4Params};

fn bench_ax(c: &mut Criterion) {
    // Fresh buffers every call (the kernel faults in and zeroes each output page) …
    bench_group(c, "ax_5_5");
    // … and as the CLI runs (`platform::keep_freed_buffers`: freed buffers are reused).
    fitfactor::platform::keep_freed_buffers();
    bench_group(c, "ax_5_5_reused_buffers");
}

fn bench_group(c: &mut Criterion, name: &str) {
    let mut group = c.benchmark_group(name);
    group.sample_size(15).measurement_time(std::time::Duration::from_secs(4));
    let t4 = TaylorT4Params::new(5.0, 5.0, 15.0, 1.0 / 8192.0);
    group
        .bench_function("taylort4_baseline", |b| b.iter(|| black_box(taylort4_polarizations(black_box(&t4)).unwrap())));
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
