//! IMRPhenomD, IMRPhenomXAS and TaylorF2 templates on the matched filter's frequency grid: a thin
//! adapter over the `waveformrs` crate (LALSimulation's models ported to Rust and tested against
//! LAL), producing the *values* of `XLALSimInspiralChooseFDWaveform` on its own uniform grid.
//!
//! What ChooseFDWaveform does on a uniform grid f_k = kΔf, and how it is reproduced here:
//!
//! - **Polarisations** (docs/equations.md §6): h̃₊ = ½(1 + cos²ι) h̃, h̃× = −i cos ι h̃ from the
//!   face-on h̃ (waveformrs builds them the same way).
//! - **Reference phase and time shift**: IMRPhenomD (docs/equations.md §6) Φ = φ(Mf) − t₀(Mf − Mf_ref) − φ_ref − 2φ₀;
//!   IMRPhenomXAS its `linb`/`phifRef`; TaylorF2 (docs/equations.md §6) Ψ − 2φ₀ − Ψ_ref − π/4. None of these depends
//!   on Δf or f_max. The only grid dependence of waveformrs' `FrequencyGrid` path is `f_ref = 0`,
//!   which waveformrs resolves to the *first frequency of the grid* (ChooseFDWaveformSequence's
//!   rule), whereas ChooseFDWaveform resolves it to `f_min`: here `f_ref = 0` is replaced by
//!   `f_lower` for IMRPhenomD and IMRPhenomXAS before waveformrs sees it (TaylorF2 keeps 0:
//!   "phase at coalescence", the same on any grid). TaylorF2 alone has a Δf-dependent term, 2π t_c f
//!   with t_c = −1/Δf (docs/equations.md §6): on f_k that is 2πk, dropped (the series' epoch carries it:
//!   [`QuasiCircularGenerator::generate_full`] sets epoch −1/Δf as LAL does), plus — because LAL
//!   stores t_c as a `LIGOTimeGPS`, rounded to a nanosecond — a residual 2π ε f_k, |ε| ≤ 0.5 ns,
//!   which is applied (it is 0 for power-of-two Δf; for Δf = 0.3 Hz it is 3e−10 s, a 6e−7 rad phase
//!   at 300 Hz).
//! - **Zeroing**: waveformrs' IMRPhenomD and TaylorF2 evaluate the formulas at any frequency; LAL's
//!   uniform-grid drivers zero outside their index ranges, which [`lal_nonzero_bins`] reproduces:
//!   IMRPhenomD ⌊f_min/Δf⌋ ≤ k < ⌊f′_max/Δf⌋ with f′_max = min(f_max or f_cut, f_cut), f_cut =
//!   0.2/M_s (upper index excluded, docs/equations.md §6); IMRPhenomXAS ⌊f_min/Δf⌋ ≤ k ≤ ⌊f′_max/Δf⌋ with f_cut =
//!   0.3/M_s (0.33/M_s for χ_eff > 0.99; upper index included); TaylorF2 ⌈f_min/Δf⌉ ≤ k <
//!   ⌊f_end/Δf + 1⌋ with f_end = f_max, or the Schwarzschild ISCO 6^{−3/2}/(πM_s) when f_max = 0
//!   (docs/equations.md §6). Bins outside are exactly 0.
//! - **Units**: masses in M☉ (converted to kg and back, as ChooseFDWaveform receives them),
//!   distance in Mpc.
//!
//! The generator's `f_max` is ChooseFDWaveform's: 0 (the default) ends each model at its own
//! cutoff (PhenomD Mf = 0.2, XAS Mf = 0.3, TaylorF2 at the ISCO, as PyCBC's default `f_final = 0`
//! does); a positive value is passed on as LAL would take it (TaylorF2 then runs past the ISCO up to
//! f_max, as LAL's TaylorF2 does).
//!
//! Evaluation uses waveformrs' `FrequencyGrid` path (parameter-independent powers of f stored once;
//! 1.5–2.5× faster per bin than per-frequency evaluation), split into blocks of [`GRID_BLOCK`] bins
//! so that only the blocks holding non-zero bins are evaluated (a TaylorF2 template ending at a
//! 200 Hz ISCO costs 5 % of the band). The split is exact: the block results are bit-identical to
//! one grid over the band.

use std::f64::consts::PI;
use std::ops::Range;

use num_complex::Complex64;
use waveformrs::grid::FrequencyGrid;
use waveformrs::imrphenomd::IMRPhenomD;
use waveformrs::imrphenomx::IMRPhenomXAS;
use waveformrs::taylor::TaylorF2;
use waveformrs::waveform::Waveform;
use waveformrs::{Binary, FrequencyDomainModel};

use crate::constants::{MSUN_SI, MTSUN_SI};
use crate::error::{FilterError, WaveformError};
pub use crate::series::FdGrid;
use crate::series::FrequencySeries;
use crate::waveform::params::{chi_eff_mass_weighted, mass_ratio, Approximant, BinaryParams};

/// Bins per precomputed `FrequencyGrid` block.
pub const GRID_BLOCK: usize = 4096;

/// IMRPhenomD: end of the waveform in Mf (`f_CUT`, `LALSimIMRPhenomD.h`; docs/equations.md §6).
pub const PHENOMD_MF_CUT: f64 = 0.2;
/// IMRPhenomD: largest mass ratio accepted here, q ≤ 18 — the largest calibration point (paper II,
/// arXiv:1508.07253, and the `LALSimIMRPhenomD.c` doc block; docs/equations.md §6). LAL itself
/// only warns up to q = 5000; fitfactor refuses beyond the calibration.
pub const PHENOMD_MAX_MASS_RATIO: f64 = 18.0;
/// IMRPhenomD: largest |χ_i| accepted here (calibrated to |χ| ≲ 0.98 at q = 1, 0.85 elsewhere; LAL
/// errors only beyond 1).
pub const PHENOMD_MAX_ABS_SPIN: f64 = 0.99;
/// IMRPhenomXAS: default end of the waveform in Mf (`IMRPhenomXSetWaveformVariables`, `fCutDef`).
pub const XAS_MF_CUT: f64 = 0.3;
/// IMRPhenomXAS: end of the waveform in Mf for χ_eff > 0.99.
pub const XAS_MF_CUT_HIGH_SPIN: f64 = 0.33;
/// IMRPhenomXAS: largest mass ratio, q ≤ 1000 (`IMRPhenomXSetWaveformVariables`: "Model not valid at
/// mass ratios beyond 1000"; the model is calibrated to NR up to q = 18 and to Teukolsky-based
/// waveforms at q = 200 and 1000, Pratten et al. 2020, arXiv:2001.11412 §I).
pub const XAS_MAX_MASS_RATIO: f64 = 1000.0;
/// IMRPhenomXAS and TaylorF2: |χ_i| ≤ 1 (the Kerr bound; LAL refuses beyond it for XAS).
pub const KERR_MAX_ABS_SPIN: f64 = 1.0;

/// The masses as LAL sees them after ChooseFDWaveform's kg round trip (m·M☉/M☉), and M_s = M·MTSUN_SI.
fn lal_total_mass_s(p: &BinaryParams) -> f64 {
    let m1 = p.mass1 * MSUN_SI / MSUN_SI;
    let m2 = p.mass2 * MSUN_SI / MSUN_SI;
    (m1 + m2) * MTSUN_SI
}

/// The frequency in Hz at which `approximant` ends by itself (LAL's cutoff with f_max = 0):
///
/// - IMRPhenomD: f_cut = 0.2/M_s (docs/equations.md §6);
/// - IMRPhenomXAS: f_cut = 0.3/M_s, or 0.33/M_s when χ_eff > 0.99 (`IMRPhenomXSetWaveformVariables`);
/// - TaylorF2 and TaylorT4: the Schwarzschild ISCO, f = v³/(πM_s) with v = 1/√6, i.e.
///   1/(6^{3/2} π M_s) (docs/equations.md §6, docs/equations.md §7);
/// - ax: `f64::INFINITY` (an IMR model that ends with its ringdown, not at a fixed frequency).
pub fn model_end_frequency_hz(approximant: Approximant, p: &BinaryParams) -> f64 {
    let m_s = lal_total_mass_s(p);
    match approximant {
        Approximant::IMRPhenomD => PHENOMD_MF_CUT / m_s,
        Approximant::IMRPhenomXAS => xas_mf_cut(p) / m_s,
        Approximant::TaylorF2 | Approximant::TaylorT4 => {
            // LAL's TaylorF2: vISCO = 1/sqrt(6), fISCO = vISCO³/(π M_s)
            let v_isco = 1.0 / 6.0_f64.sqrt();
            v_isco * v_isco * v_isco / (PI * m_s)
        }
        Approximant::Ax | Approximant::AxPhenomD => f64::INFINITY,
    }
}

/// IMRPhenomXAS' `fCutDef`: 0.33 when χ_eff > 0.99, else 0.3.
fn xas_mf_cut(p: &BinaryParams) -> f64 {
    if chi_eff_mass_weighted(p.mass1, p.mass2, p.spin1z, p.spin2z) > 0.99 {
        XAS_MF_CUT_HIGH_SPIN
    } else {
        XAS_MF_CUT
    }
}

/// Check that fitfactor (and LAL) accept `p` for a quasi-circular frequency-domain `approximant`.
/// Each failure is a [`WaveformError::OutOfRange`] naming the parameter and the limit: masses,
/// distance and f_lower > 0, f_ref ≥ 0, eccentricity = 0; IMRPhenomD q ≤ 18 and |χ_i| ≤ 0.99;
/// IMRPhenomXAS q ≤ 1000 and |χ_i| ≤ 1; TaylorF2 |χ_i| ≤ 1; f_lower below
/// [`model_end_frequency_hz`].
pub fn validate(approximant: Approximant, p: &BinaryParams) -> Result<(), WaveformError> {
    let model = approximant.name();
    if !approximant.is_frequency_domain() {
        return Err(WaveformError::Invalid {
            model,
            message: "not a frequency-domain approximant (use its time-domain generator)".into(),
        });
    }
    WaveformError::check_min(model, "mass1", p.mass1, 0.0, true)?;
    WaveformError::check_min(model, "mass2", p.mass2, 0.0, true)?;
    let (max_q, max_spin) = match approximant {
        Approximant::IMRPhenomD => (Some(PHENOMD_MAX_MASS_RATIO), PHENOMD_MAX_ABS_SPIN),
        Approximant::IMRPhenomXAS => (Some(XAS_MAX_MASS_RATIO), KERR_MAX_ABS_SPIN),
        _ => (None, KERR_MAX_ABS_SPIN),
    };
    if let Some(max_q) = max_q {
        WaveformError::check_max(model, "mass_ratio", mass_ratio(p.mass1, p.mass2), max_q, false)?;
    }
    for (name, chi) in [("spin1z", p.spin1z), ("spin2z", p.spin2z)] {
        WaveformError::check_min(model, name, chi, -max_spin, false)?;
        WaveformError::check_max(model, name, chi, max_spin, false)?;
    }
    WaveformError::check_min(model, "distance", p.distance, 0.0, true)?;
    WaveformError::check_min(model, "f_lower", p.f_lower, 0.0, true)?;
    WaveformError::check_min(model, "f_ref", p.f_ref, 0.0, false)?;
    WaveformError::check_max(model, "eccentricity", p.eccentricity, 0.0, false)?;
    WaveformError::check_min(model, "eccentricity", p.eccentricity, 0.0, false)?;
    for (name, x) in [("inclination", p.inclination), ("coa_phase", p.coa_phase)] {
        if !x.is_finite() {
            return Err(WaveformError::Invalid { model, message: format!("{name} = {x} is not finite") });
        }
    }
    WaveformError::check_max(model, "f_lower", p.f_lower, model_end_frequency_hz(approximant, p), true)?;
    Ok(())
}

/// The bins that `XLALSimInspiralChooseFDWaveform(…, deltaF = delta_f_hz, f_min = p.f_lower,
/// f_max = f_max_hz, …)` fills (all others are exactly 0), on the grid f_k = kΔf. See the module
/// documentation for the rule of each model. Assumes `p` passed [`validate`].
pub fn lal_nonzero_bins(approximant: Approximant, p: &BinaryParams, delta_f_hz: f64, f_max_hz: f64) -> Range<usize> {
    let f_end = model_end_frequency_hz(approximant, p);
    let f_max_prime = if f_max_hz > 0.0 { f_max_hz.min(f_end) } else { f_end };
    let floor = |f: f64| (f / delta_f_hz) as usize;
    match approximant {
        Approximant::IMRPhenomD => floor(p.f_lower)..floor(f_max_prime),
        Approximant::IMRPhenomXAS => floor(p.f_lower)..floor(f_max_prime) + 1,
        Approximant::TaylorF2 => {
            let f_end = if f_max_hz > 0.0 { f_max_hz } else { f_end };
            ((p.f_lower / delta_f_hz).ceil() as usize)..((f_end / delta_f_hz + 1.0) as usize)
        }
        Approximant::TaylorT4 | Approximant::Ax | Approximant::AxPhenomD => 0..0,
    }
}

/// A time in s as a `LIGOTimeGPS` holds it (whole seconds towards zero plus nanoseconds rounded to
/// nearest, `XLALGPSSetREAL8`), read back as LAL's TaylorF2 does: s + 1e-9·ns.
fn lal_gps_rounded_s(t: f64) -> f64 {
    let s = t.trunc();
    let ns = ((t - s) * 1e9).round();
    s + 1e-9 * ns
}

/// A waveformrs model with every parameter fixed. A short-lived stack value (one per template), so
/// the size difference of the variants costs nothing and boxing would only add an allocation.
#[allow(clippy::large_enum_variant)]
enum Model {
    D(IMRPhenomD),
    Xas(IMRPhenomXAS),
    F2(TaylorF2),
}

impl Model {
    fn new(approximant: Approximant, p: &BinaryParams) -> Result<Self, WaveformError> {
        let model = approximant.name();
        // ChooseFDWaveform's f_ref = 0: f_min for IMRPhenomD/XAS (waveformrs' grid path would take the
        // first grid frequency instead), coalescence for TaylorF2.
        let f_ref = match approximant {
            Approximant::TaylorF2 => p.f_ref,
            _ if p.f_ref == 0.0 => p.f_lower,
            _ => p.f_ref,
        };
        let binary = Binary {
            mass_1: p.mass1,
            mass_2: p.mass2,
            spin_1: [0.0, 0.0, p.spin1z],
            spin_2: [0.0, 0.0, p.spin2z],
            luminosity_distance: p.distance,
            inclination: p.inclination,
            phi_ref: crate::waveform::params::wrap_angle_rad(p.coa_phase),
            f_ref,
        };
        let backend = |e: waveformrs::Error| WaveformError::Backend { model, message: e.to_string() };
        Ok(match approximant {
            Approximant::IMRPhenomD => Model::D(IMRPhenomD::from_binary(&binary).map_err(backend)?),
            Approximant::IMRPhenomXAS => Model::Xas(IMRPhenomXAS::from_binary(&binary).map_err(backend)?),
            Approximant::TaylorF2 => Model::F2(TaylorF2::from_binary(&binary).map_err(backend)?),
            _ => unreachable!("validate() admits frequency-domain approximants only"),
        })
    }

    fn polarizations(
        &self,
        grid: &FrequencyGrid,
        hp: &mut [Complex64],
        hc: &mut [Complex64],
    ) -> waveformrs::Result<()> {
        match self {
            Model::D(m) => m.polarizations_on_grid(grid, hp, hc),
            Model::Xas(m) => m.polarizations_on_grid(grid, hp, hc),
            Model::F2(m) => m.polarizations_on_grid(grid, hp, hc),
        }
    }

    /// The face-on h̃ (= h̃₊ at ι = 0) for the orbital phase φ₀.
    fn face_on(&self, grid: &FrequencyGrid, phi_ref: f64, out: &mut [Complex64]) {
        match self {
            Model::D(m) => m.waveform_on_grid(grid, phi_ref, out),
            Model::Xas(m) => m.waveform_on_grid(grid, phi_ref, out),
            Model::F2(m) => m.waveform_on_grid(grid, phi_ref, out),
        }
    }
}

/// A few bins of an [`FdGrid`] (absolute indices) with their frequencies' powers precomputed, for
/// [`QuasiCircularGenerator::plus_at_bins`].
#[derive(Debug, Clone)]
pub struct SparseBins {
    delta_f_hz: f64,
    bins: Vec<usize>,
    grid: FrequencyGrid,
}

impl SparseBins {
    /// Bins `bins` (increasing, all > 0) of a grid of spacing `delta_f_hz`.
    pub fn new(delta_f_hz: f64, bins: Vec<usize>) -> Result<Self, FilterError> {
        if !(delta_f_hz.is_finite() && delta_f_hz > 0.0) {
            return Err(FilterError::BadDeltaF { delta_f_hz });
        }
        if bins.first() == Some(&0) || bins.windows(2).any(|w| w[1] <= w[0]) {
            return Err(FilterError::RelativeBinning("bins must be increasing and above f = 0".into()));
        }
        let freqs: Vec<f64> = bins.iter().map(|&k| k as f64 * delta_f_hz).collect();
        Ok(Self { delta_f_hz, grid: FrequencyGrid::new(&freqs), bins })
    }

    /// The bins (absolute indices).
    pub fn bins(&self) -> &[usize] {
        &self.bins
    }
}

/// Generates IMRPhenomD, IMRPhenomXAS or TaylorF2 templates on the band of one [`FdGrid`], with the
/// frequency powers precomputed once. `Sync`: share one generator between threads.
#[derive(Debug, Clone)]
pub struct QuasiCircularGenerator {
    approximant: Approximant,
    grid: FdGrid,
    f_max_hz: f64,
    /// TaylorF2 only: LAL's t_c = −1/Δf rounded to a whole nanosecond (`XLALGPSAdd`), minus −1/Δf, in
    /// s; 0 when −1/Δf is a whole number of ns (every power-of-two Δf).
    tf2_tc_residual_s: f64,
    /// First bin held by `blocks` (max(k_lower, 1): f = 0 is never evaluated).
    k_first_block: usize,
    /// Block b holds bins k_first_block + b·GRID_BLOCK … (up to k_upper).
    blocks: Vec<FrequencyGrid>,
}

impl QuasiCircularGenerator {
    /// A generator for `approximant` (IMRPhenomD, IMRPhenomXAS or TaylorF2) on the band of `grid`,
    /// with ChooseFDWaveform's f_max = 0 (each model ends at its own cutoff).
    pub fn new(approximant: Approximant, grid: &FdGrid) -> Result<Self, WaveformError> {
        if !approximant.is_frequency_domain() {
            return Err(WaveformError::Invalid {
                model: approximant.name(),
                message: "not a frequency-domain approximant".into(),
            });
        }
        let grid = FdGrid::new(grid.delta_f_hz, grid.n_bins, grid.band)?;
        let k_first_block = grid.band.k_lower.max(1);
        let freqs: Vec<f64> = (k_first_block..grid.band.k_upper).map(|k| grid.frequency_hz(k)).collect();
        let blocks = freqs.chunks(GRID_BLOCK).map(FrequencyGrid::new).collect();
        let tf2_tc_residual_s = match approximant {
            Approximant::TaylorF2 => lal_gps_rounded_s(-1.0 / grid.delta_f_hz) + 1.0 / grid.delta_f_hz,
            _ => 0.0,
        };
        Ok(Self { approximant, grid, f_max_hz: 0.0, tf2_tc_residual_s, k_first_block, blocks })
    }

    /// Set ChooseFDWaveform's `f_max` in Hz (0: the model's own end; see the module documentation).
    pub fn with_f_max(mut self, f_max_hz: f64) -> Result<Self, WaveformError> {
        WaveformError::check_min(self.approximant.name(), "f_max", f_max_hz, 0.0, false)?;
        self.f_max_hz = f_max_hz;
        Ok(self)
    }

    pub fn approximant(&self) -> Approximant {
        self.approximant
    }
    pub fn grid(&self) -> &FdGrid {
        &self.grid
    }
    pub fn f_max_hz(&self) -> f64 {
        self.f_max_hz
    }

    /// The band bins (absolute indices) that are non-zero for `p`: LAL's filled range ∩ the band.
    pub fn active_bins(&self, p: &BinaryParams) -> Range<usize> {
        let lal = lal_nonzero_bins(self.approximant, p, self.grid.delta_f_hz, self.f_max_hz);
        let start = lal.start.max(self.k_first_block);
        let end = lal.end.min(self.grid.band.k_upper);
        start..end.max(start)
    }

    fn prepare(&self, p: &BinaryParams, lengths: &[usize]) -> Result<(Model, Range<usize>), WaveformError> {
        for &len in lengths {
            if len != self.grid.band.len() {
                return Err(FilterError::LengthMismatch { a: len, b: self.grid.band.len() }.into());
            }
        }
        validate(self.approximant, p)?;
        if self.f_max_hz > 0.0 {
            WaveformError::check_max(self.approximant.name(), "f_lower", p.f_lower, self.f_max_hz, true)?;
        }
        Ok((Model::new(self.approximant, p)?, self.active_bins(p)))
    }

    /// For each block overlapping `active`: (block, range of band-relative indices it covers, range of
    /// band-relative indices inside `active`).
    fn blocks_for(&self, active: &Range<usize>) -> impl Iterator<Item = (&FrequencyGrid, Range<usize>)> + '_ {
        let k_lower = self.grid.band.k_lower;
        let start = self.k_first_block;
        let (a, b) = (active.start, active.end);
        self.blocks.iter().enumerate().filter_map(move |(i, g)| {
            let k0 = start + i * GRID_BLOCK;
            let k1 = k0 + g.len();
            (k1 > a && k0 < b).then(|| (g, (k0 - k_lower)..(k1 - k_lower)))
        })
    }

    /// LAL's TaylorF2 phase carries 2π t_c f with t_c = −1/Δf rounded to a nanosecond: on f_k = kΔf
    /// that is 2πk (dropped) plus 2π ε f_k, ε = [`Self::tf2_tc_residual_s`]; multiply `bins` (starting
    /// at absolute bin `k0`) by e^{−2πiεf_k}. Nothing to do for power-of-two Δf.
    fn apply_tf2_tc_residual(&self, bins: &mut [Complex64], k0: usize) {
        let eps = self.tf2_tc_residual_s;
        if eps == 0.0 {
            return;
        }
        let df = self.grid.delta_f_hz;
        for (j, h) in bins.iter_mut().enumerate() {
            let f = (k0 + j) as f64 * df;
            *h *= Complex64::from_polar(1.0, -2.0 * PI * eps * f);
        }
    }

    /// Zero everything of a band buffer outside the band-relative range `keep`.
    fn zero_outside(buf: &mut [Complex64], keep: Range<usize>) {
        let zero = Complex64::new(0.0, 0.0);
        buf[..keep.start].fill(zero);
        buf[keep.end..].fill(zero);
    }

    /// h̃₊ and h̃× on the band bins (`hp`, `hc` of length band.len(), bin k_lower first), equal to
    /// ChooseFDWaveform's values there (zeros outside the model's range).
    pub fn generate_band(
        &self,
        p: &BinaryParams,
        hp: &mut [Complex64],
        hc: &mut [Complex64],
    ) -> Result<(), WaveformError> {
        let (model, active) = self.prepare(p, &[hp.len(), hc.len()])?;
        let k_lower = self.grid.band.k_lower;
        let keep = (active.start - k_lower)..(active.end - k_lower);
        if keep.is_empty() {
            Self::zero_outside(hp, 0..0);
            Self::zero_outside(hc, 0..0);
            return Ok(());
        }
        for (g, r) in self.blocks_for(&active) {
            model
                .polarizations(g, &mut hp[r.clone()], &mut hc[r])
                .map_err(|e| WaveformError::Backend { model: self.approximant.name(), message: e.to_string() })?;
        }
        self.apply_tf2_tc_residual(&mut hp[keep.clone()], active.start);
        self.apply_tf2_tc_residual(&mut hc[keep.clone()], active.start);
        Self::zero_outside(hp, keep.clone());
        Self::zero_outside(hc, keep);
        Ok(())
    }

    /// h̃₊ only on the band bins (the same values as [`Self::generate_band`]'s `hp`), without
    /// computing or storing h̃×.
    pub fn plus_band(&self, p: &BinaryParams, out: &mut [Complex64]) -> Result<(), WaveformError> {
        let (model, active) = self.prepare(p, &[out.len()])?;
        let k_lower = self.grid.band.k_lower;
        let keep = (active.start - k_lower)..(active.end - k_lower);
        if keep.is_empty() {
            Self::zero_outside(out, 0..0);
            return Ok(());
        }
        let cos_i = p.inclination.cos();
        let plus_factor = (1.0 + cos_i * cos_i) / 2.0;
        for (g, r) in self.blocks_for(&active) {
            let o = &mut out[r];
            model.face_on(g, crate::waveform::params::wrap_angle_rad(p.coa_phase), o);
            o.iter_mut().for_each(|h| *h *= plus_factor);
        }
        self.apply_tf2_tc_residual(&mut out[keep.clone()], active.start);
        Self::zero_outside(out, keep);
        Ok(())
    }

    /// h̃₊ at a chosen set of the grid's bins (absolute indices, increasing, inside the band):
    /// the same values [`Self::plus_band`] writes at those bins (each frequency is evaluated on its
    /// own, so the values are bit-identical), zero where the model is zero. For relative binning,
    /// which needs a template only at the bin edges ([`crate::filter::relative_binning`]).
    pub fn plus_at_bins(
        &self,
        p: &BinaryParams,
        bins: &SparseBins,
        out: &mut [Complex64],
    ) -> Result<(), WaveformError> {
        if out.len() != bins.bins.len() {
            return Err(FilterError::LengthMismatch { a: out.len(), b: bins.bins.len() }.into());
        }
        if bins.delta_f_hz != self.grid.delta_f_hz {
            return Err(WaveformError::Invalid {
                model: self.approximant.name(),
                message: format!("sparse bins of spacing {} Hz on a {} Hz grid", bins.delta_f_hz, self.grid.delta_f_hz),
            });
        }
        validate(self.approximant, p)?;
        if self.f_max_hz > 0.0 {
            WaveformError::check_max(self.approximant.name(), "f_lower", p.f_lower, self.f_max_hz, true)?;
        }
        let model = Model::new(self.approximant, p)?;
        let active = self.active_bins(p);
        let cos_i = p.inclination.cos();
        let plus_factor = (1.0 + cos_i * cos_i) / 2.0;
        model.face_on(&bins.grid, crate::waveform::params::wrap_angle_rad(p.coa_phase), out);
        let eps = self.tf2_tc_residual_s;
        for (h, &k) in out.iter_mut().zip(&bins.bins) {
            if !active.contains(&k) {
                *h = Complex64::new(0.0, 0.0);
                continue;
            }
            *h *= plus_factor;
            if eps != 0.0 {
                *h *= Complex64::from_polar(1.0, -2.0 * PI * eps * k as f64 * self.grid.delta_f_hz);
            }
        }
        Ok(())
    }

    /// h̃₊, h̃× as full one-sided series of n_bins bins (zero outside the band and the model's range),
    /// with LAL's epoch −1/Δf.
    pub fn generate_full(&self, p: &BinaryParams) -> Result<(FrequencySeries, FrequencySeries), WaveformError> {
        let zero = Complex64::new(0.0, 0.0);
        let band = self.grid.band;
        let mut hp = vec![zero; self.grid.n_bins];
        let mut hc = vec![zero; self.grid.n_bins];
        self.generate_band(p, &mut hp[band.range()], &mut hc[band.range()])?;
        let series =
            |data| FrequencySeries { data, delta_f_hz: self.grid.delta_f_hz, epoch_s: -1.0 / self.grid.delta_f_hz };
        Ok((series(hp), series(hc)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Bound;
    use crate::series::Band;

    fn grid(df: f64, f_lo: f64, f_hi: f64) -> FdGrid {
        let n = (f_hi / df) as usize + 2;
        FdGrid::new(df, n, Band { k_lower: (f_lo / df) as usize, k_upper: (f_hi / df) as usize + 1 }).unwrap()
    }

    #[test]
    fn blocks_match_one_call_and_plus_only() {
        let g = grid(0.125, 15.0, 1500.0);
        assert!(g.band.len() > 2 * GRID_BLOCK);
        for a in [Approximant::IMRPhenomD, Approximant::IMRPhenomXAS, Approximant::TaylorF2] {
            let gen = QuasiCircularGenerator::new(a, &g).unwrap();
            let mut p = BinaryParams::new(12.0, 7.0).with_spins(0.4, -0.3);
            p.inclination = 0.7;
            p.coa_phase = 1.1;
            let n = g.band.len();
            let zero = Complex64::new(0.0, 0.0);
            let (mut hp, mut hc, mut plus) = (vec![zero; n], vec![zero; n], vec![zero; n]);
            gen.generate_band(&p, &mut hp, &mut hc).unwrap();
            gen.plus_band(&p, &mut plus).unwrap();
            assert_eq!(hp, plus, "{a}");
            // per-frequency evaluation through waveformrs' public interface (agrees to rounding:
            // ~1e-16 of a phase of up to ~1e4 rad)
            let active = gen.active_bins(&p);
            let freqs: Vec<f64> = active.clone().map(|k| g.frequency_hz(k)).collect();
            let model = Model::new(a, &p).unwrap();
            let (rp, rc) = match &model {
                Model::D(m) => FrequencyDomainModel::polarizations(m, &freqs),
                Model::Xas(m) => FrequencyDomainModel::polarizations(m, &freqs),
                Model::F2(m) => FrequencyDomainModel::polarizations(m, &freqs),
            }
            .unwrap();
            let off = g.band.k_lower;
            for (j, k) in active.clone().enumerate() {
                assert!(
                    (hp[k - off] - rp[j]).norm() <= 1e-10 * rp[j].norm(),
                    "{a} bin {k}: {} vs {}",
                    hp[k - off],
                    rp[j]
                );
                assert!((hc[k - off] - rc[j]).norm() <= 1e-10 * rc[j].norm().max(1e-300), "{a} bin {k}");
            }
            assert!(hp[..active.start - off].iter().chain(&hp[active.end - off..]).all(|h| *h == zero));
        }
    }

    #[test]
    fn cutoffs() {
        let p = BinaryParams::new(10.0, 10.0);
        let m_s = 20.0 * MTSUN_SI;
        let f = model_end_frequency_hz(Approximant::IMRPhenomD, &p);
        assert!((f - 0.2 / m_s).abs() < 1e-9);
        let f = model_end_frequency_hz(Approximant::TaylorF2, &p);
        assert!((f - 1.0 / (6f64.powf(1.5) * PI * m_s)).abs() < 1e-9);
        let r = lal_nonzero_bins(Approximant::TaylorF2, &p, 1.0, 0.0);
        assert_eq!(r, 15..(f as usize + 1));
    }

    #[test]
    fn generator_is_shareable_between_threads() {
        fn assert_send_sync<T: Send + Sync>() {}
        assert_send_sync::<QuasiCircularGenerator>();
    }

    #[test]
    fn lal_gps_rounding() {
        // lal.LIGOTimeGPS(0) + (-1/0.3) is (-3 s, -333333333 ns) in lal 8.0.1.1
        assert_eq!(lal_gps_rounded_s(-1.0 / 0.3), -3.0 + 1e-9 * -333333333.0);
        for df in [0.25, 1.0 / 256.0, 1.0 / 7.0, 0.1] {
            assert_eq!(lal_gps_rounded_s(-1.0 / df), -1.0 / df, "{df}");
        }
        let g = FdGrid::new(0.3, 2000, Band { k_lower: 50, k_upper: 1900 }).unwrap();
        let gen = QuasiCircularGenerator::new(Approximant::TaylorF2, &g).unwrap();
        assert!((gen.tf2_tc_residual_s - 3.333e-10).abs() < 1e-12, "{}", gen.tf2_tc_residual_s);
        assert_eq!(QuasiCircularGenerator::new(Approximant::IMRPhenomD, &g).unwrap().tf2_tc_residual_s, 0.0);
    }

    #[test]
    fn refusals_name_the_limit() {
        let e = validate(Approximant::IMRPhenomD, &BinaryParams::new(40.0, 2.0)).unwrap_err();
        assert_eq!(
            e,
            WaveformError::OutOfRange {
                model: "IMRPhenomD",
                parameter: "mass_ratio",
                value: 20.0,
                limit: 18.0,
                bound: Bound::Above
            }
        );
        assert!(validate(Approximant::IMRPhenomXAS, &BinaryParams::new(40.0, 2.0)).is_ok());
    }
}
