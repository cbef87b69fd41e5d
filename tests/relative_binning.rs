//! Relative binning (Zackay, Dai & Venumadhav 2018, arXiv:1806.08792) against the exact overlap:
//! templates at the bin edges equal the full-grid ones bit for bit; the surrogate equals the exact
//! overlap at its reference and close to it; and the refinement that searches with it reaches the
//! refinement with exact evaluations on eccentric injections of the `paper` preset.

use fitfactor::campaign::profile::ProfileReport;
use fitfactor::campaign::refine::RefineMethod;
use fitfactor::campaign::results::ScanResults;
use fitfactor::campaign::scan::{run_scan, ScanControl, ScanEnd};
use fitfactor::campaign::{ScanSettings, Shard, Template};
use fitfactor::filter::relative_binning::{BinningRule, RelativeBinning, SurrogateScratch};
use fitfactor::filter::{MatchSetup, PeakRefinement};
use fitfactor::injection::InjectionSet;
use fitfactor::psd::ZdhpPsd;
use fitfactor::waveform::conditioning::strain_band;
use fitfactor::waveform::quasicircular::{QuasiCircularGenerator, SparseBins};
use fitfactor::waveform::{Approximant, BinaryParams};
use num_complex::Complex64;

fn params(m1: f64, m2: f64, s1: f64, s2: f64) -> BinaryParams {
    let mut p = BinaryParams::new(m1, m2).with_spins(s1, s2);
    p.f_lower = 15.0;
    p
}

/// A signal (IMRPhenomD, 30 + 12, spins 0.3/−0.1) and the generator and filter of its grid.
fn setup() -> (QuasiCircularGenerator, fitfactor::filter::SignalFilter, Vec<Complex64>) {
    let MatchSetup { filter, grid } = MatchSetup::for_duration(&ZdhpPsd, 16.0, 4096.0, 15.0, None).unwrap();
    let generator = QuasiCircularGenerator::new(Approximant::IMRPhenomD, &grid).unwrap();
    let mut signal = vec![Complex64::new(0.0, 0.0); grid.band.len()];
    generator.plus_band(&params(30.0, 12.0, 0.3, -0.1), &mut signal).unwrap();
    let sf = filter.with_signal_band(&signal).unwrap();
    (generator, sf, signal)
}

#[test]
fn templates_at_the_edges_equal_the_full_grid() {
    let (generator, _, _) = setup();
    let grid = *generator.grid();
    let edges = BinningRule::default().edges(grid.delta_f_hz, grid.band.k_lower, grid.band.k_upper).unwrap();
    let sparse = SparseBins::new(grid.delta_f_hz, edges.clone()).unwrap();
    for p in [params(30.0, 12.0, 0.3, -0.1), params(60.0, 40.0, 0.0, 0.0), params(9.0, 1.3, 0.6, 0.0)] {
        let mut full = vec![Complex64::new(0.0, 0.0); grid.band.len()];
        generator.plus_band(&p, &mut full).unwrap();
        let mut at = vec![Complex64::new(1.0, 1.0); edges.len()];
        generator.plus_at_bins(&p, &sparse, &mut at).unwrap();
        for (e, h) in edges.iter().zip(&at) {
            assert_eq!(*h, full[e - grid.band.k_lower], "bin {e}");
        }
        // the 60 + 40 template ends below Nyquist (Mf = 0.2): its last edges are zeros, as on the grid
        assert!(at.iter().any(|h| h.norm() > 0.0));
    }
    assert!(SparseBins::new(grid.delta_f_hz, vec![5, 5]).is_err());
}

#[test]
fn surrogate_equals_the_exact_overlap_at_and_near_its_reference() {
    let (generator, mut sf, _) = setup();
    let grid = *generator.grid();
    let lag = sf.lag_spacing_s();
    // the reference: a template off the signal, at its exact peak
    let reference = params(29.0, 12.5, 0.25, 0.0);
    let mut h0 = vec![Complex64::new(0.0, 0.0); grid.band.len()];
    generator.plus_band(&reference, &mut h0).unwrap();
    let exact0 = sf.overlap_band(&h0, PeakRefinement::Exact).unwrap();
    assert!(exact0.overlap > 0.9 && exact0.overlap < 0.9999, "{}", exact0.overlap);
    let first = h0.iter().position(|h| h.norm() > 0.0).unwrap() + grid.band.k_lower;
    let last = h0.iter().rposition(|h| h.norm() > 0.0).unwrap() + grid.band.k_lower;
    let edges = BinningRule::default().edges(grid.delta_f_hz, first, last + 1).unwrap();
    let n_edges = edges.len();
    assert!(n_edges > 100 && n_edges < 2000, "{n_edges} edges");
    let rb = RelativeBinning::new(&sf, &h0, exact0.t_c_s, edges.clone()).unwrap();
    let sparse = SparseBins::new(grid.delta_f_hz, edges).unwrap();
    let mut scratch = SurrogateScratch::default();
    let surrogate = |p: &BinaryParams, scratch: &mut SurrogateScratch| {
        let mut at = vec![Complex64::new(0.0, 0.0); n_edges];
        generator.plus_at_bins(p, &sparse, &mut at).unwrap();
        rb.overlap(&at, 8.0 * lag, scratch).unwrap()
    };
    // at the reference: the same number to rounding, at the same time
    let (o, t) = surrogate(&reference, &mut scratch);
    assert!((o - exact0.overlap).abs() < 1e-12, "{o} vs {}", exact0.overlap);
    assert!((t - exact0.t_c_s).abs() < 1e-9 * lag.max(1.0));
    // near it (the steps of a refinement's first simplex and beyond): within 1e-5, most much closer
    let mut worst = 0.0f64;
    for (dm1, dm2, ds) in [(0.05, 0.0, 0.0), (0.0, -0.05, 0.0), (0.2, -0.1, 0.02), (0.5, -0.3, 0.05), (1.0, -0.5, 0.05)]
    {
        let p = params(29.0 + dm1, 12.5 + dm2, 0.25 + ds, 0.0);
        let mut h = vec![Complex64::new(0.0, 0.0); grid.band.len()];
        generator.plus_band(&p, &mut h).unwrap();
        let exact = sf.overlap_band(&h, PeakRefinement::Exact).unwrap();
        let (o, t) = surrogate(&p, &mut SurrogateScratch::default());
        assert!((o - exact.overlap).abs() < 1e-5, "{p:?}: surrogate {o}, exact {}", exact.overlap);
        assert!((t - exact.t_c_s).abs() < 0.05 * lag, "t_c {t} vs {}", exact.t_c_s);
        worst = worst.max((o - exact.overlap).abs());
        // and not trivially: the overlaps differ from the reference's
        assert!((exact.overlap - exact0.overlap).abs() > 1e-6);
    }
    assert!(worst > 0.0);
}

fn finished(end: ScanEnd) -> (ScanResults, ProfileReport) {
    match end {
        ScanEnd::Finished { results, profile, .. } => (results, profile),
        other => panic!("expected a finished scan, got {other:?}"),
    }
}

/// Steps the profile counted for the stage named `name`.
fn steps(p: &ProfileReport, name: &str) -> u64 {
    p.stages.iter().find(|s| s.stage == name).map(|s| s.steps).expect("a profiled stage")
}

/// Eccentric ax injections of the `paper` preset (its GW150914-like system at e0 = 0, 0.1, 0.2),
/// from a coarse aligned-spin bank as the preset's, at the preset's 4096 Hz. The two methods run
/// the same search and differ only in how overlaps are evaluated near the optimum, so they end on
/// the same maximum to 1e-5. At e0 = 0 the overlap has two near-equal maxima (χ₁ = −0.99 or
/// χ₂ = −0.99 at nearly the same χ_eff, 5e-5 apart), which the two searches reached separately
/// before each searched from the other end of the constant-χ_eff line too. The reported FF is an
/// exact overlap of the reported template.
#[test]
fn relative_binning_refinement_reaches_the_exact_refinement() {
    let mut bank = Vec::new();
    for m1 in [30.0, 35.0, 40.0] {
        for m2 in [20.0, 25.0, 30.0] {
            for s in [-0.6, 0.0, 0.6] {
                if m1 >= m2 {
                    bank.push(Template { mass1: m1, mass2: m2, spin1z: s, spin2z: s });
                }
            }
        }
    }
    let mut set = InjectionSet::grid(&[36.0], &[29.0], &[0.0, 0.1, 0.2], 15.0, 14.0);
    set.meta.approximant = "ax".into();
    let base = ScanSettings {
        f_lower_hz: 15.0,
        sample_rate_hz: 4096.0,
        mchirp_window: 0.15,
        refine: true,
        ..ScanSettings::default()
    };
    let run = |method: RefineMethod, name: &str| {
        let dir = std::env::temp_dir().join(format!("ff-rb-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let s = ScanSettings { refine_method: method, ..base.clone() };
        let r = finished(run_scan(&bank, &set, &s, Shard::WHOLE, &dir, &ScanControl::default()).unwrap());
        let _ = std::fs::remove_dir_all(&dir);
        r
    };
    let (exact, exact_profile) = run(RefineMethod::Exact, "exact");
    let (rb, rb_profile) = run(RefineMethod::RelativeBinning, "rb");
    // the profile saw each method's work: surrogate evaluations only with relative binning, and
    // far fewer exact evaluations there
    let (surrogate, exact_evals) = ("refine: surrogate overlaps", "refine: exact overlaps");
    assert_eq!(steps(&exact_profile, surrogate), 0);
    assert!(steps(&rb_profile, surrogate) > 100);
    assert!(steps(&rb_profile, exact_evals) * 5 < steps(&exact_profile, exact_evals));
    assert_eq!(steps(&rb_profile, "screen: templates"), steps(&exact_profile, "screen: templates"));
    for ((ra, rb), inj) in exact.results.iter().zip(&rb.results).zip(&set.injections) {
        let (a, b) = (ra.recovery().unwrap(), rb.recovery().unwrap());
        let (fa, fb) = (a.fitting_factor_refined.unwrap(), b.fitting_factor_refined.unwrap());
        assert!((fb - fa).abs() < 1e-5, "e0 {}: relative binning {fb}, exact {fa}", ra.eccentricity);
        assert!(fb > a.fitting_factor + 1e-4, "the refinement gains over the bank");
        // the reported value is an exact overlap of the reported template, on the scan's grid
        let t = b.template_refined.unwrap();
        let MatchSetup { filter, grid } =
            MatchSetup::for_delta_f(&ZdhpPsd, b.delta_f_hz.unwrap(), 4096.0, 15.0, None).unwrap();
        let antenna = inj.antenna(&set.meta).unwrap();
        let signal = strain_band(Approximant::Ax, &inj.binary_params(&set.meta), &grid, antenna).unwrap();
        let mut sf = filter.with_signal_band(&signal).unwrap();
        let generator = QuasiCircularGenerator::new(Approximant::IMRPhenomD, &grid).unwrap();
        let mut h = vec![Complex64::new(0.0, 0.0); grid.band.len()];
        generator.plus_band(&params(t.mass1, t.mass2, t.spin1z, t.spin2z), &mut h).unwrap();
        let o = sf.overlap_band(&h, PeakRefinement::Exact).unwrap();
        assert!((o.overlap - fb).abs() < 1e-12, "reported {fb}, recomputed {}", o.overlap);
    }
}
