//! An injection set in detector data: each injection's h₊, h× generated in the time domain and
//! projected into a detector's strain at its sky position ([`crate::detector::SkyInjection`]), as
//! PyCBC's `InjectionSet.apply` does.
//!
//! The polarisations follow PyCBC's `get_td_waveform` defaults for the row: f_lower and f_ref
//! from the set's static arguments (f_ref 0 when the set records none: the phase at the last
//! sample), distance, inclination and coa_phase from the row, TaylorT4 with every amplitude
//! correction (PyCBC's `amplitude_order` −1) and the 3.5PN phase. Frequency-domain approximants
//! are refused: PyCBC applies them after its own conditioning, which fitfactor reproduces only
//! for face-on signals ([`crate::waveform::td_from_fd`]).

use crate::detector::{DetectorName, GpsTime, Polarizations, SkyInjection, SkyPosition, TargetGrid};
use crate::error::WaveformError;
use crate::series::TimeSeries;
use crate::waveform::conditioning::{ax_params, taylort4_params};
use crate::waveform::Approximant;

use super::{Injection, InjectionSet};

/// Faults of applying an injection to detector data.
#[derive(Debug, thiserror::Error)]
pub enum ApplyError {
    #[error(
        "injection {index}: no sky position (ra, dec, tc); an optimally oriented signal has no place in detector data"
    )]
    NoSkyPosition { index: usize },
    #[error("injection {index}: {approximant} is a frequency-domain model; detector data need a time-domain one (TaylorT4, ax, axPhenomD)")]
    FrequencyDomain { index: usize, approximant: Approximant },
    #[error("injection {index}: {source}")]
    Waveform { index: usize, source: WaveformError },
    #[error("injection {index}: {source}")]
    Projection { index: usize, source: crate::DetectorError },
    #[error("the set's approximant: {0}")]
    Approximant(WaveformError),
    #[error("injection {index} is not in the set of {len}")]
    NoSuchInjection { index: usize, len: usize },
}

/// h₊, h× of injection `index` at `sample_rate_hz`, with the epoch relative to t_c.
pub fn polarizations(
    set: &InjectionSet,
    index: usize,
    sample_rate_hz: f64,
) -> Result<(TimeSeries, TimeSeries), ApplyError> {
    let inj = set.injections.get(index).ok_or(ApplyError::NoSuchInjection { index, len: set.len() })?;
    let approximant: Approximant = set.meta.approximant.parse().map_err(ApplyError::Approximant)?;
    let mut p = inj.binary_params(&set.meta);
    p.f_ref = set.meta.f_ref_hz.unwrap_or(0.0);
    if let Some(d) = inj.distance {
        p.distance = d;
    }
    let waveform = |source| ApplyError::Waveform { index, source };
    match approximant {
        Approximant::TaylorT4 => {
            let mut t = taylort4_params(&p, 1.0 / sample_rate_hz).map_err(waveform)?;
            t.amplitude_order = -1;
            crate::waveform::taylort4::taylort4_polarizations(&t).map_err(waveform)
        }
        Approximant::Ax => {
            let a = ax_params(&p, sample_rate_hz).map_err(waveform)?;
            let w = crate::waveform::ax::imr::ax_waveform(&a, &Default::default()).map_err(waveform)?;
            Ok((w.hplus, w.hcross))
        }
        Approximant::AxPhenomD => {
            let a = ax_params(&p, sample_rate_hz).map_err(waveform)?;
            let w = crate::waveform::axphenomd::axphenomd_waveform(&a).map_err(waveform)?;
            Ok((w.hplus, w.hcross))
        }
        Approximant::IMRPhenomD | Approximant::IMRPhenomXAS | Approximant::TaylorF2 => {
            Err(ApplyError::FrequencyDomain { index, approximant })
        }
    }
}

/// The sky position and t_c of an injection given with ra, dec and tc.
pub fn sky_injection(inj: &Injection, index: usize) -> Result<SkyInjection, ApplyError> {
    match (inj.ra, inj.dec, inj.tc) {
        (Some(ra_rad), Some(dec_rad), Some(tc_gps_s)) => {
            Ok(SkyInjection { sky: SkyPosition { ra_rad, dec_rad, polarization_rad: inj.polarization }, tc_gps_s })
        }
        _ => Err(ApplyError::NoSkyPosition { index }),
    }
}

/// Every injection of the set added into `detector`'s data on `grid` (zero where none is):
/// `InjectionSet.apply(strain, detector)` on a zero series of that grid.
pub fn apply(set: &InjectionSet, detector: DetectorName, grid: &TargetGrid) -> Result<Vec<f64>, ApplyError> {
    let mut data = vec![0.0; grid.length];
    for index in 0..set.len() {
        let sky = sky_injection(&set.injections[index], index)?;
        let (hp, hc) = polarizations(set, index, 1.0 / grid.delta_t_s)?;
        let pol = Polarizations { h_plus: &hp.data, h_cross: &hc.data, delta_t_s: hp.delta_t_s, epoch_s: hp.epoch_s };
        sky.add_to(detector, &pol, &mut data, grid.start, grid.delta_t_s)
            .map_err(|source| ApplyError::Projection { index, source })?;
    }
    Ok(data)
}

/// A target grid of `duration_s` at `sample_rate_hz` from GPS `start_s`.
pub fn target_grid(start_s: f64, duration_s: f64, sample_rate_hz: f64) -> Result<TargetGrid, crate::DetectorError> {
    let start = GpsTime::from_seconds(start_s)?;
    Ok(TargetGrid { start, delta_t_s: 1.0 / sample_rate_hz, length: (duration_s * sample_rate_hz).round() as usize })
}
