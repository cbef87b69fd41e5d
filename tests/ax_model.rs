//! The ax model against its checks: the e0 = 0 inspiral with the 3.5PN add-on against TaylorT4, and the eccentric behaviour the
//! paper reports (overlaps with the quasi-circular twin, residual eccentricity near merger).
//!
//! The IMR comparison over m1, m2 ∈ [5, 50] is `fitfactor ax-validate`, quoted
//! from `results/ax_vs_phenomd.csv`; here one cheap point guards the merger's normalisation.

use fitfactor::detector::AntennaPattern;
use fitfactor::filter::{MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::psd::ZdhpPsd;
use fitfactor::series::TimeSeries;
use fitfactor::waveform::ax::imr::{ax_waveform, AxImrOptions};
use fitfactor::waveform::ax::inspiral::{ax_inspiral, AxInspiral, AxParams};
use fitfactor::waveform::ax::radiation::QuasiCircularCorrections;
use fitfactor::waveform::conditioning::{analysis_grid, strain_band, time_domain_to_band};
use fitfactor::waveform::quasicircular::FdGrid;
use fitfactor::waveform::{Approximant, BinaryParams};
use num_complex::Complex64;

/// Filter and grid (ZDHP, 15 Hz, 8192 Hz) long enough for `duration_s`.
fn filter_for(duration_s: f64) -> (MatchedFilter, FdGrid) {
    let (delta_f, n_bins) = analysis_grid(duration_s, 8192.0).unwrap();
    let w = NoiseWeighting::new(&ZdhpPsd, delta_f, n_bins, 15.0, None).unwrap();
    let grid = w.fd_grid();
    (MatchedFilter::new(w), grid)
}

/// (overlap maximised over t_c, φ_c; σ_b/σ_a).
fn overlap(mf: &MatchedFilter, a: &[Complex64], b: &[Complex64]) -> (f64, f64) {
    let mut sf = mf.with_signal_band(a).unwrap();
    let o = sf.overlap_band(b, PeakRefinement::Exact).unwrap();
    (o.overlap, (o.sigma_sq_template / sf.sigma_sq_signal()).sqrt())
}

fn ax_params(m1: f64, m2: f64, e0: f64, f_ecc_hz: f64) -> AxParams {
    let mut p = AxParams::new(m1, m2, e0);
    p.f_ecc_hz = f_ecc_hz;
    p
}

/// Huerta et al. 2017 Fig. overlap_with_t4: the e0 = 0 inspiral with Eq. def_35pn only agrees
/// with TaylorT4 3.5PN (this crate's, itself tested against LAL's fixture in tests/taylort4.rs)
/// to ≥ 0.99. The paper's 6PN add-ons move the phasing away from TaylorT4 (printed, not asserted).
#[test]
fn zero_eccentricity_inspiral_matches_taylort4() {
    for (m1, m2) in [(1.4, 1.4), (5.0, 5.0), (10.0, 1.4)] {
        let mut p = ax_params(m1, m2, 0.0, 15.0);
        p.qc_corrections = QuasiCircularCorrections::ThreePointFivePn;
        let ax35 = ax_inspiral(&p).unwrap();
        p.qc_corrections = QuasiCircularCorrections::SixPn;
        let ax6 = ax_inspiral(&p).unwrap();
        let (mf, grid) = filter_for(ax35.hplus.duration_s().max(ax6.hplus.duration_s()));
        let mut bp = BinaryParams::new(m1, m2);
        bp.f_lower = 15.0;
        let t4 = strain_band(Approximant::TaylorT4, &bp, &grid, AntennaPattern::OPTIMAL).unwrap();
        let b35 = time_domain_to_band(&ax35.hplus, &ax35.hcross, AntennaPattern::OPTIMAL, &grid).unwrap();
        let b6 = time_domain_to_band(&ax6.hplus, &ax6.hcross, AntennaPattern::OPTIMAL, &grid).unwrap();
        let (o35, _) = overlap(&mf, &t4, &b35);
        let (o6, _) = overlap(&mf, &t4, &b6);
        eprintln!("({m1}, {m2}): ax(3.5PN) vs TaylorT4 {o35:.5}; ax(6PN) vs TaylorT4 {o6:.5}");
        assert!(o35 >= 0.99, "({m1}, {m2}): {o35}");
        assert!(o6 < o35, "the 6PN add-ons should move away from TaylorT4 ({o6} vs {o35})");
    }
}

/// A finding, pinned: the paper's 6PN add-ons (Eq. dxdtT4_byho) move
/// the e0 = 0 inspiral away from TaylorT4 3.5PN before any merger is attached. Both inspirals
/// are stopped at the same radius r_end (the same GW frequency: the conservative orbit is the
/// same); the paper attached its merger somewhere in r ∈ [5, 8] M. At (5, 5) M☉ the overlap is
/// 0.966 at r = 8 M (f_GW ≈ 286 Hz, where TaylorT4 3.5PN tracks equal-mass NR and the ax 3.5PN
/// IMR model overlaps IMRPhenomD at 0.99) and 0.937 at 6 M. The printed gIRS merger can only be
/// attached inside r ≈ 4.5 M (see `imr.rs`), after the inspiral has drifted further, so the
/// IMR model stays near 0.90 there whatever the attachment.
#[test]
fn six_pn_add_ons_move_the_inspiral_before_the_seeds_attachment_window() {
    for (m1, m2) in [(5.0, 5.0), (10.0, 10.0), (30.0, 10.0)] {
        let mut o = Vec::new();
        for r_end in [10.0, 8.0, 6.0] {
            let mut p = ax_params(m1, m2, 0.0, 15.0);
            p.r_end_m = r_end;
            p.qc_corrections = QuasiCircularCorrections::ThreePointFivePn;
            let ax35 = ax_inspiral(&p).unwrap();
            p.qc_corrections = QuasiCircularCorrections::SixPn;
            let ax6 = ax_inspiral(&p).unwrap();
            let (mf, grid) = filter_for(ax35.hplus.duration_s().max(ax6.hplus.duration_s()));
            let b35 = time_domain_to_band(&ax35.hplus, &ax35.hcross, AntennaPattern::OPTIMAL, &grid).unwrap();
            let b6 = time_domain_to_band(&ax6.hplus, &ax6.hcross, AntennaPattern::OPTIMAL, &grid).unwrap();
            o.push(overlap(&mf, &b35, &b6).0);
        }
        eprintln!(
            "({m1}, {m2}): ax 6PN vs 3.5PN inspiral stopped at r = 10 / 8 / 6 M: {:.4} / {:.4} / {:.4}",
            o[0], o[1], o[2]
        );
        assert!(o[0] > o[1] && o[1] > o[2], "({m1}, {m2}): the add-ons should matter more the deeper: {o:?}");
        assert!(o[1] < 0.98, "({m1}, {m2}): already at r = 8 M: {o:?}");
    }
}

/// `first` up to its last sample, then `cont` from the sample where its orbital frequency
/// (backward difference of φ, per sample) first reaches `first`'s final one, rotated and scaled so
/// that h₊ − i h× is continuous there: a hybrid whose part after the join is `cont` exactly.
fn join(first: &AxInspiral, cont: &AxInspiral) -> (TimeSeries, TimeSeries) {
    let j = first.len() - 1;
    let omega_end = first.phi_rad[j] - first.phi_rad[j - 1];
    let k = (1..cont.len()).find(|&k| cont.phi_rad[k] - cont.phi_rad[k - 1] >= omega_end).unwrap();
    let (z1, z2) = (first.h_face_on(), cont.h_face_on());
    // The sample after the join continues from z1[j] as z2[k + 1] continues from z2[k].
    let rot = z1[j] / z2[k];
    let z: Vec<Complex64> = z1.iter().copied().chain(z2[k + 1..].iter().map(|&v| v * rot)).collect();
    let dt = first.hplus.delta_t_s;
    let hp = TimeSeries::new(z.iter().map(|v| v.re).collect(), dt, 0.0).unwrap();
    let hc = TimeSeries::new(z.iter().map(|v| -v.im).collect(), dt, 0.0).unwrap();
    (hp, hc)
}

/// A finding, pinned: even a correct continuation from the paper's
/// attachment window on leaves the paper's 6PN inspiral well below 0.95 (a merger whose errors
/// cancel part of the inspiral's is not covered). The 6PN inspiral is joined at r* in the window
/// [5, 8] M to the 3.5PN inspiral's own continuation (h, frequency continuous) and compared with
/// the whole 3.5PN inspiral: the part after r* is then exact, so what is lost is the 6PN
/// inspiral's before r*. The 3.5PN inspiral stands in for the quasi-circular reference: joined to
/// the exact IMRPhenomD or SEOBNRv2 merger instead it overlaps them at 0.9996–0.9998 at (5, 5),
/// while the 6PN inspiral then reaches at most 0.90 in the window (`benches/studies/ax_hybrid_bound.py`,
/// `results/ax_hybrid_bound*.csv`; with the merger's SNR in the comparison the cap is lower than
/// here). Measured here, r* = 8 / 6.5 / 5 M: (5, 5) 0.919 / 0.917 / 0.923, (10, 10) 0.919 /
/// 0.910 / 0.907.
#[test]
fn six_pn_inspiral_joined_to_the_exact_continuation_stays_below_0_93() {
    for (m1, m2) in [(5.0, 5.0), (10.0, 10.0)] {
        let mut p = ax_params(m1, m2, 0.0, 15.0);
        p.qc_corrections = QuasiCircularCorrections::ThreePointFivePn;
        let whole35 = ax_inspiral(&p).unwrap();
        let (mf, grid) = filter_for(whole35.hplus.duration_s());
        let band =
            |hp: &TimeSeries, hc: &TimeSeries| time_domain_to_band(hp, hc, AntennaPattern::OPTIMAL, &grid).unwrap();
        let reference = band(&whole35.hplus, &whole35.hcross);
        let mut o = Vec::new();
        for r_join in [8.0, 6.5, 5.0] {
            let mut q = p.clone();
            q.r_end_m = r_join;
            // Control: the 3.5PN inspiral joined to itself is the whole 3.5PN inspiral.
            let first35 = ax_inspiral(&q).unwrap();
            let (hp, hc) = join(&first35, &whole35);
            let control = overlap(&mf, &reference, &band(&hp, &hc)).0;
            assert!(control > 0.9999, "({m1}, {m2}) r* = {r_join}: self-join {control}");
            q.qc_corrections = QuasiCircularCorrections::SixPn;
            let first6 = ax_inspiral(&q).unwrap();
            let (hp, hc) = join(&first6, &whole35);
            o.push(overlap(&mf, &reference, &band(&hp, &hc)).0);
        }
        eprintln!(
            "({m1}, {m2}): ax 6PN inspiral to r* = 8 / 6.5 / 5 M + the exact continuation, vs 3.5PN: {:.4} / {:.4} / {:.4}",
            o[0], o[1], o[2]
        );
        assert!(o.iter().all(|&v| v < 0.93), "({m1}, {m2}): a join in r* ∈ [5, 8] M reaching 0.93: {o:?}");
        // … and not because the join or the overlap broke down (measured 0.907–0.923).
        assert!(o.iter().all(|&v| v > 0.88), "({m1}, {m2}): {o:?}");
    }
}

/// Overlaps of eccentric ax IMR signals (e0 at 14 Hz, f_lower 15 Hz) with their
/// quasi-circular twins near the paper's values ((5,5) e0 = 0.1 → ~0.75, (8.75,1.25) → ~0.6,
/// ±0.1), and falling with e0.
#[test]
fn eccentric_signals_lose_overlap_with_their_circular_twin_as_in_the_seed() {
    for (m1, m2, seed_value) in [(5.0, 5.0, 0.75), (8.75, 1.25, 0.6)] {
        let opts = AxImrOptions::default();
        let twin = ax_waveform(&ax_params(m1, m2, 0.0, 14.0), &opts).unwrap();
        let (mf, grid) = filter_for(twin.hplus.duration_s());
        let b0 = time_domain_to_band(&twin.hplus, &twin.hcross, AntennaPattern::OPTIMAL, &grid).unwrap();
        let mut previous = 1.0;
        for e0 in [0.05, 0.1, 0.2] {
            let w = ax_waveform(&ax_params(m1, m2, e0, 14.0), &opts).unwrap();
            let att = w.attachment.expect("IMR");
            assert!(att.eccentricity <= 0.05, "attached at e = {}", att.eccentricity);
            let b = time_domain_to_band(&w.hplus, &w.hcross, AntennaPattern::OPTIMAL, &grid).unwrap();
            let (o, _) = overlap(&mf, &b0, &b);
            eprintln!("({m1}, {m2}) e0 = {e0}: overlap with the e0 = 0 twin {o:.4}");
            assert!(o < previous, "overlap should fall with e0: {o} after {previous}");
            previous = o;
            if e0 == 0.1 {
                assert!((o - seed_value).abs() <= 0.1, "({m1}, {m2}) e0 = 0.1: {o}, seed ~{seed_value}");
            }
        }
    }
}

/// An e0 = 0.4 at 15 Hz circularises to e ≤ 0.1 by the ISCO frequency of Huerta et al. 2017 Eq.
/// final_gwf (Huerta et al. 2017 Fig. mer_ecc_15hz_3pn) — measured: true up to M = 80 M☉; at (50, 50) 15 Hz
/// is already x ≈ 0.08 and e_ISCO = 0.121 (0.121 with the published e-dot too), at the edge of
/// what the paper's figure shows. The e0 = 0.4 signal is about half as long as its twin at low
/// mass ((5, 5): 0.51); at high mass far less (it starts close to merger).
#[test]
fn high_initial_eccentricity_circularises_before_merger() {
    for (m1, m2, e_max) in
        [(5.0, 5.0, 0.1), (50.0, 5.0, 0.1), (40.0, 40.0, 0.1), (20.0, 12.0, 0.1), (50.0, 50.0, 0.125)]
    {
        let w = ax_inspiral(&ax_params(m1, m2, 0.4, 15.0)).unwrap();
        let e_isco = w.eccentricity_at_isco().unwrap();
        let twin = ax_inspiral(&ax_params(m1, m2, 0.0, 15.0)).unwrap();
        let ratio = w.hplus.duration_s() / twin.hplus.duration_s();
        eprintln!("({m1}, {m2}): e(f_ISCO) = {e_isco:.4}, duration ratio e0=0.4/e0=0 = {ratio:.3}");
        assert!(e_isco <= e_max, "({m1}, {m2}): e_ISCO = {e_isco}");
        assert!(ratio < 0.65, "({m1}, {m2}): {ratio}");
        if (m1, m2) == (5.0, 5.0) {
            assert!((0.4..0.6).contains(&ratio), "{ratio}");
        }
    }
}

/// The merger's normalisation: with the energy-balance amplitude and a continuous ḣ the ax IMR
/// waveform's σ stays within 15 % of IMRPhenomD's at M = 60 M☉, where the merger dominates the
/// SNR (the paper's printed amplitude, attached where the old map put it, gave 4.4×).
#[test]
fn imr_signal_strength_is_that_of_a_quasi_circular_imr_model() {
    let w = ax_waveform(&ax_params(30.0, 30.0, 0.0, 15.0), &AxImrOptions::default()).unwrap();
    let (mf, grid) = filter_for(w.hplus.duration_s());
    let mut bp = BinaryParams::new(30.0, 30.0);
    bp.f_lower = 15.0;
    let pd = strain_band(Approximant::IMRPhenomD, &bp, &grid, AntennaPattern::OPTIMAL).unwrap();
    let b = time_domain_to_band(&w.hplus, &w.hcross, AntennaPattern::OPTIMAL, &grid).unwrap();
    let (o, sigma_ratio) = overlap(&mf, &pd, &b);
    eprintln!("(30, 30) ax IMR vs IMRPhenomD: overlap {o:.4}, sigma ratio {sigma_ratio:.4}");
    assert!((sigma_ratio - 1.0).abs() < 0.15, "{sigma_ratio}");
}

/// The ax ringdown as the seed prints it, against the remnant's quasi-normal mode: the gIRS
/// frequency tends to Mω_QNM of Eq. omqnm in units of the total mass M (not the remnant's M_f) at
/// the printed remnant spin of Eq. fin_s (0.62 at q = 1 against NR's 0.686), so it rings 5 % low at
/// q = 1 (and 2 % high at q = 15, where both effects are small and the fits differ); and
/// its energy-balance amplitude decays as e^{−t/b} (ḟ̂ ∝ e^{−2t/b}), so the ringdown's damping
/// time is b of Eq. for_b, well above the QNM's 2Q/ω. Both are the printed model, not slips.
#[test]
fn girs_ringdown_is_the_printed_models() {
    use fitfactor::waveform::ax::merger::GirsParameters;
    // (q, NR remnant spin and mass / M, the ring-frequency ratio's range)
    for (q, chi_f, m_f, f_range) in [(1.0f64, 0.6865f64, 0.9516, (0.93, 0.97)), (15.0, 0.1809, 0.9937, (0.99, 1.05))] {
        let eta = q / ((1.0 + q) * (1.0 + q));
        let g = GirsParameters::new(eta).unwrap();
        // Kerr (2,2,0) for the NR remnant (Berti, Cardoso & Will 2006, Table VIII fits)
        let omega_kerr = (1.5251 - 1.1568 * (1.0 - chi_f).powf(0.1292)) / m_f;
        let tau_kerr = 2.0 * (0.7 + 1.4187 * (1.0 - chi_f).powf(-0.4990)) / omega_kerr;
        let (f_ratio, tau_ratio) = (g.omega_qnm / omega_kerr, g.b / tau_kerr);
        eprintln!("q = {q}: omega_gIRS/omega_Kerr = {f_ratio:.3}, b/tau_Kerr = {tau_ratio:.3}");
        assert!(f_ratio > f_range.0 && f_ratio < f_range.1, "q = {q}: {f_ratio}");
        assert!(tau_ratio > 1.25 && tau_ratio < 1.5, "q = {q}: {tau_ratio}");
    }
}
