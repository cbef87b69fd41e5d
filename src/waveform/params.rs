//! Binary parameters in LAL/PyCBC names and units, the approximant names, and the derived mass and
//! spin combinations.
//!
//! Units at this edge are LAL's and PyCBC's: masses in M☉, distance in Mpc, frequencies in Hz,
//! angles in rad. Spins are the dimensionless components χ_i = S_i·L̂/m_i² along the orbital
//! angular momentum. Masses are taken as given (no relabelling): the models relabel internally
//! where LAL does (IMRPhenomD and IMRPhenomXAS put the heavier body first).

use std::fmt;
use std::str::FromStr;

use crate::error::WaveformError;

/// The waveform models fitfactor can generate, by LAL's approximant names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[allow(clippy::upper_case_acronyms)]
pub enum Approximant {
    /// IMRPhenomD (Husa et al. 2016, Khan et al. 2016): aligned-spin (2,2) IMR, frequency domain.
    IMRPhenomD,
    /// IMRPhenomXAS (Pratten et al. 2020, arXiv:2001.11412): aligned-spin (2,2) IMR, frequency domain.
    IMRPhenomXAS,
    /// TaylorF2: 3.5PN stationary-phase inspiral with aligned-spin terms, frequency domain.
    TaylorF2,
    /// TaylorT4: 3.5PN non-spinning inspiral, time domain (in-house, [`crate::waveform::taylort4`]).
    TaylorT4,
    /// The eccentric IMR "ax" model of Huerta et al. 2017 (PRD 95, 024038), time domain.
    #[serde(rename = "ax", alias = "Ax")]
    Ax,
    /// axPhenomD: the ax model's eccentric inspiral with completed quasi-circular terms, joined to
    /// IMRPhenomD's merger-ringdown ([`crate::waveform::axphenomd`]); its e₀ → 0 limit is the
    /// quasi-circular signal. Time domain.
    #[serde(rename = "axPhenomD")]
    AxPhenomD,
}

/// Every approximant, in the order of the enum.
pub const APPROXIMANTS: [Approximant; 6] = [
    Approximant::IMRPhenomD,
    Approximant::IMRPhenomXAS,
    Approximant::TaylorF2,
    Approximant::TaylorT4,
    Approximant::Ax,
    Approximant::AxPhenomD,
];

impl Approximant {
    /// LAL's name (`XLALSimInspiralGetStringFromApproximant`); Huerta et al. 2017's "ax" for [`Self::Ax`],
    /// which LAL does not have.
    pub fn name(self) -> &'static str {
        match self {
            Self::IMRPhenomD => "IMRPhenomD",
            Self::IMRPhenomXAS => "IMRPhenomXAS",
            Self::TaylorF2 => "TaylorF2",
            Self::TaylorT4 => "TaylorT4",
            Self::Ax => "ax",
            Self::AxPhenomD => "axPhenomD",
        }
    }

    /// Whether the model takes aligned spins (spin1z, spin2z); TaylorT4 here and the ax model are
    /// non-spinning.
    pub fn has_aligned_spins(self) -> bool {
        self.is_frequency_domain()
    }

    /// Whether the model takes an eccentricity (the eccentric families ax and axPhenomD).
    pub fn is_eccentric(self) -> bool {
        matches!(self, Self::Ax | Self::AxPhenomD)
    }

    /// Whether the model produces h̃(f) directly (otherwise it produces h(t)).
    pub fn is_frequency_domain(self) -> bool {
        matches!(self, Self::IMRPhenomD | Self::IMRPhenomXAS | Self::TaylorF2)
    }
}

impl fmt::Display for Approximant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Approximant {
    type Err = WaveformError;

    /// LAL's names, case-sensitive as `XLALSimInspiralGetApproximantFromString`; "ax" or "Ax".
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "IMRPhenomD" => Ok(Self::IMRPhenomD),
            "IMRPhenomXAS" => Ok(Self::IMRPhenomXAS),
            "TaylorF2" => Ok(Self::TaylorF2),
            "TaylorT4" => Ok(Self::TaylorT4),
            "ax" | "Ax" => Ok(Self::Ax),
            "axPhenomD" => Ok(Self::AxPhenomD),
            other => Err(WaveformError::Invalid {
                model: "approximant",
                message: format!(
                    "unknown approximant '{other}' (known: {})",
                    APPROXIMANTS.iter().map(|a| a.name()).collect::<Vec<_>>().join(", ")
                ),
            }),
        }
    }
}

fn default_distance() -> f64 {
    1.0
}
fn default_f_lower() -> f64 {
    DEFAULT_F_LOWER_HZ
}
fn default_f_ecc() -> f64 {
    DEFAULT_F_ECC_HZ
}

/// An angle in rad brought to [0, 2π) when it lies outside [−2π, 2π] (values inside keep their
/// bits). Any finite angle is a valid phase or anomaly; reducing it first keeps a huge one from
/// costing precision (a phase of 1e12 rad carries no digits below 1e-4 rad) or iterations.
pub fn wrap_angle_rad(angle_rad: f64) -> f64 {
    if angle_rad.abs() <= std::f64::consts::TAU {
        angle_rad
    } else {
        angle_rad.rem_euclid(std::f64::consts::TAU)
    }
}

/// Default starting frequency of [`BinaryParams::new`], in Hz (the band's lower edge used
/// throughout fitfactor).
pub const DEFAULT_F_LOWER_HZ: f64 = 15.0;

/// Default frequency at which the ax model's initial eccentricity is given, in Hz.
pub const DEFAULT_F_ECC_HZ: f64 = 14.0;

/// The parameters of a compact binary, in the names and units of LAL's `SimInspiralChooseFDWaveform`
/// / PyCBC's `get_fd_waveform` (PyCBC spells them exactly so).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BinaryParams {
    /// Mass of body 1 in M☉ (detector frame, as LAL's `m1` / PyCBC's `mass1`).
    pub mass1: f64,
    /// Mass of body 2 in M☉.
    pub mass2: f64,
    /// Dimensionless spin of body 1 along L̂ (LAL's `S1z`, PyCBC's `spin1z`), in [−1, 1].
    #[serde(default)]
    pub spin1z: f64,
    /// Dimensionless spin of body 2 along L̂ (LAL's `S2z`, PyCBC's `spin2z`), in [−1, 1].
    #[serde(default)]
    pub spin2z: f64,
    /// Luminosity distance in Mpc (LAL takes metres; PyCBC Mpc). Default 1.
    #[serde(default = "default_distance")]
    pub distance: f64,
    /// Angle between L̂ and the line of sight in rad (LAL's `inclination`). Default 0 (face-on).
    #[serde(default)]
    pub inclination: f64,
    /// Orbital reference phase in rad (LAL's `phiRef`, PyCBC's `coa_phase`): the (2,2) mode moves by
    /// twice it. Default 0.
    #[serde(default)]
    pub coa_phase: f64,
    /// Starting gravitational-wave frequency in Hz (LAL's `f_min`, PyCBC's `f_lower`).
    #[serde(default = "default_f_lower")]
    pub f_lower: f64,
    /// Reference frequency in Hz (LAL's `f_ref`), where `coa_phase` is the orbital phase.
    /// 0 (the default, as in PyCBC, which passes it through to LAL) keeps LAL's meaning of 0:
    /// f_lower for IMRPhenomD, IMRPhenomXAS, TaylorT4 and the ax model, coalescence for TaylorF2.
    /// The reference phase only rotates a template, so it never changes a match.
    #[serde(default)]
    pub f_ref: f64,
    /// Orbital eccentricity e₀ at `f_ecc` (the ax model only; 0 for the quasi-circular models).
    #[serde(default)]
    pub eccentricity: f64,
    /// Gravitational-wave frequency in Hz at which `eccentricity` and `mean_per_ano` are given (ax
    /// model). Default 14.
    #[serde(default = "default_f_ecc")]
    pub f_ecc: f64,
    /// Mean (periastron) anomaly l₀ in rad at `f_ecc` (ax model; PyCBC's `mean_per_ano`). Default 0.
    #[serde(default, alias = "mean_anomaly")]
    pub mean_per_ano: f64,
}

impl BinaryParams {
    /// Masses in M☉; every other field at its default: no spins, 1 Mpc, face-on, zero phase,
    /// f_lower = [`DEFAULT_F_LOWER_HZ`], f_ref = 0 (LAL's default), circular (f_ecc =
    /// [`DEFAULT_F_ECC_HZ`]).
    pub fn new(mass1: f64, mass2: f64) -> Self {
        Self {
            mass1,
            mass2,
            spin1z: 0.0,
            spin2z: 0.0,
            distance: default_distance(),
            inclination: 0.0,
            coa_phase: 0.0,
            f_lower: DEFAULT_F_LOWER_HZ,
            f_ref: 0.0,
            eccentricity: 0.0,
            f_ecc: DEFAULT_F_ECC_HZ,
            mean_per_ano: 0.0,
        }
    }

    /// Refuse what `approximant` cannot represent instead of ignoring it: aligned spins for the
    /// non-spinning models (TaylorT4 here, the ax model), and eccentricity for the quasi-circular
    /// ones. Each failure names the parameter and the model's limit (0).
    pub fn check_supported_by(&self, approximant: Approximant) -> Result<(), WaveformError> {
        let model = approximant.name();
        if !approximant.has_aligned_spins() {
            for (name, chi) in [("spin1z", self.spin1z), ("spin2z", self.spin2z)] {
                if chi != 0.0 {
                    return Err(WaveformError::Invalid {
                        model,
                        message: format!("{name} = {chi}: the model is non-spinning, so the spins must be 0"),
                    });
                }
            }
        }
        if !approximant.is_eccentric() && self.eccentricity != 0.0 {
            return Err(WaveformError::Invalid {
                model,
                message: format!(
                    "eccentricity = {}: the model is quasi-circular, so the eccentricity must be 0",
                    self.eccentricity
                ),
            });
        }
        Ok(())
    }

    /// Builder: aligned spins.
    pub fn with_spins(mut self, spin1z: f64, spin2z: f64) -> Self {
        self.spin1z = spin1z;
        self.spin2z = spin2z;
        self
    }

    /// Builder: starting frequency in Hz.
    pub fn with_f_lower(mut self, f_lower: f64) -> Self {
        self.f_lower = f_lower;
        self
    }

    /// Total mass M = m₁ + m₂ in M☉.
    pub fn total_mass(&self) -> f64 {
        total_mass(self.mass1, self.mass2)
    }
    /// Symmetric mass ratio η = m₁m₂/M².
    pub fn eta(&self) -> f64 {
        eta(self.mass1, self.mass2)
    }
    /// Chirp mass 𝓜 = (m₁m₂)^{3/5}/M^{1/5} in M☉.
    pub fn chirp_mass(&self) -> f64 {
        chirp_mass(self.mass1, self.mass2)
    }
    /// Mass ratio q = max(m₁, m₂)/min(m₁, m₂) ≥ 1.
    pub fn mass_ratio(&self) -> f64 {
        mass_ratio(self.mass1, self.mass2)
    }
    /// The standard χ_eff, [`chi_eff_mass_weighted`].
    pub fn chi_eff(&self) -> f64 {
        chi_eff_mass_weighted(self.mass1, self.mass2, self.spin1z, self.spin2z)
    }

    /// Parse `key=value` pairs separated by commas, e.g.
    /// `approximant=IMRPhenomD,mass1=36,mass2=29,spin1z=0.3` (the `--signal` argument of
    /// `fitfactor match`). Keys are the field names of [`BinaryParams`] plus `approximant`
    /// (required) and the aliases `distance_mpc`, `phi_ref` (= `coa_phase`), `f_min` (= `f_lower`),
    /// `ecc`/`e0` (= `eccentricity`) and `mean_anomaly`, `l0` (= `mean_per_ano`). `mass1`, `mass2` are required;
    /// unknown or repeated keys and unparsable numbers are errors naming the key.
    pub fn parse_kv(s: &str) -> Result<(Approximant, BinaryParams), WaveformError> {
        let bad = |message: String| WaveformError::Invalid { model: "parameters", message };
        let mut approximant = None;
        let mut p = BinaryParams::new(f64::NAN, f64::NAN);
        let mut seen: Vec<&'static str> = Vec::new();
        for item in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
            let (key, value) =
                item.split_once('=').ok_or_else(|| bad(format!("'{item}' is not of the form key=value (in '{s}')")))?;
            let (key, value) = (key.trim(), value.trim());
            let canonical: &'static str = match key {
                "approximant" => "approximant",
                "mass1" => "mass1",
                "mass2" => "mass2",
                "spin1z" => "spin1z",
                "spin2z" => "spin2z",
                "distance" | "distance_mpc" => "distance",
                "inclination" => "inclination",
                "coa_phase" | "phi_ref" => "coa_phase",
                "f_lower" | "f_min" => "f_lower",
                "f_ref" => "f_ref",
                "eccentricity" | "ecc" | "e0" => "eccentricity",
                "f_ecc" => "f_ecc",
                "mean_per_ano" | "mean_anomaly" | "l0" => "mean_per_ano",
                other => {
                    return Err(bad(format!(
                        "unknown parameter '{other}' (known: approximant, mass1, mass2, spin1z, spin2z, distance, \
                         inclination, coa_phase, f_lower, f_ref, eccentricity, f_ecc, mean_per_ano)"
                    )))
                }
            };
            if seen.contains(&canonical) {
                return Err(bad(format!("parameter '{canonical}' given twice")));
            }
            seen.push(canonical);
            if canonical == "approximant" {
                approximant = Some(value.parse::<Approximant>()?);
                continue;
            }
            let x: f64 = value.parse().map_err(|_| bad(format!("{key} = '{value}' is not a number")))?;
            if !x.is_finite() {
                return Err(bad(format!("{key} = {value} is not finite")));
            }
            let slot = match canonical {
                "mass1" => &mut p.mass1,
                "mass2" => &mut p.mass2,
                "spin1z" => &mut p.spin1z,
                "spin2z" => &mut p.spin2z,
                "distance" => &mut p.distance,
                "inclination" => &mut p.inclination,
                "coa_phase" => &mut p.coa_phase,
                "f_lower" => &mut p.f_lower,
                "f_ref" => &mut p.f_ref,
                "eccentricity" => &mut p.eccentricity,
                "f_ecc" => &mut p.f_ecc,
                "mean_per_ano" => &mut p.mean_per_ano,
                _ => unreachable!("every canonical key is handled"),
            };
            *slot = x;
        }
        let approximant = approximant.ok_or_else(|| bad(format!("'approximant=...' is required (in '{s}')")))?;
        for (name, v) in [("mass1", p.mass1), ("mass2", p.mass2)] {
            if v.is_nan() {
                return Err(bad(format!("'{name}=...' is required (in '{s}')")));
            }
        }
        Ok((approximant, p))
    }
}

/// Total mass M = m₁ + m₂ (docs/equations.md §5).
pub fn total_mass(m1: f64, m2: f64) -> f64 {
    m1 + m2
}

/// Symmetric mass ratio η = m₁m₂/M² ∈ (0, 1/4] (docs/equations.md §5).
pub fn eta(m1: f64, m2: f64) -> f64 {
    let m = m1 + m2;
    m1 * m2 / (m * m)
}

/// Chirp mass 𝓜 = (m₁m₂)^{3/5}/M^{1/5} = η^{3/5} M (Cutler & Flanagan 1994, Eq. 2.15), in the
/// unit of the masses.
pub fn chirp_mass(m1: f64, m2: f64) -> f64 {
    (m1 * m2).powf(0.6) / (m1 + m2).powf(0.2)
}

/// Mass ratio q = m_heavier/m_lighter ≥ 1 (LAL's convention for IMRPhenomD/X, e.g. the q ≤ 1000 check
/// of `IMRPhenomXSetWaveformVariables`).
pub fn mass_ratio(m1: f64, m2: f64) -> f64 {
    if m1 >= m2 {
        m1 / m2
    } else {
        m2 / m1
    }
}

/// The standard effective spin χ_eff = (m₁χ₁ + m₂χ₂)/M (Ajith et al. 2011, arXiv:0909.2867, Eq. 1;
/// docs/equations.md §5 "χ_eff = X₁χ₁ + X₂χ₂"): the mass-weighted aligned spin, conserved to
/// 2PN.
pub fn chi_eff_mass_weighted(m1: f64, m2: f64, s1z: f64, s2z: f64) -> f64 {
    (m1 * s1z + m2 * s2z) / (m1 + m2)
}

/// Huerta et al. 2017's "χ_eff" (Huerta et al. 2017, Eq. `chi_eff`):
/// χ = (m₁χ₁ + m₂χ₂)/M − (38η/113)(χ₁ + χ₂).
///
/// This is *not* the standard χ_eff: it is the reduced spin χ_PN of Ajith 2011 (arXiv:1107.1267,
/// Eq. 5.9), χ_PN = ½[(χ₁ + χ₂)(1 − 76η/113) + δ(χ₁ − χ₂)], the spin combination of IMRPhenomD's fits
/// (docs/equations.md §5). Use it to compare with the paper's Fig. `spin_and_ecc`.
pub fn chi_pn(m1: f64, m2: f64, s1z: f64, s2z: f64) -> f64 {
    chi_eff_mass_weighted(m1, m2, s1z, s2z) - 38.0 * eta(m1, m2) / 113.0 * (s1z + s2z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn approximant_names_round_trip() {
        for a in APPROXIMANTS {
            assert_eq!(a.name().parse::<Approximant>().unwrap(), a);
            assert_eq!(a.to_string(), a.name());
        }
        assert_eq!("Ax".parse::<Approximant>().unwrap(), Approximant::Ax);
        assert!("imrphenomd".parse::<Approximant>().is_err());
        assert!(Approximant::TaylorF2.is_frequency_domain());
        assert!(!Approximant::TaylorT4.is_frequency_domain());
        assert_eq!(serde_json::to_string(&Approximant::Ax).unwrap(), "\"ax\"");
        assert_eq!(serde_json::from_str::<Approximant>("\"Ax\"").unwrap(), Approximant::Ax);
    }

    #[test]
    fn kv_parsing() {
        let (a, p) = BinaryParams::parse_kv("approximant=IMRPhenomD, mass1=36,mass2=29,spin1z=0.3").unwrap();
        assert_eq!(a, Approximant::IMRPhenomD);
        assert_eq!((p.mass1, p.mass2, p.spin1z, p.spin2z, p.distance), (36.0, 29.0, 0.3, 0.0, 1.0));
        assert_eq!(p.f_lower, DEFAULT_F_LOWER_HZ);
        let e = BinaryParams::parse_kv("approximant=TaylorF2,mass1=1.4,mass2=1.4,spin3z=1").unwrap_err();
        assert!(e.to_string().contains("unknown parameter 'spin3z'"), "{e}");
        let e = BinaryParams::parse_kv("approximant=TaylorF2,mass1=1.4x,mass2=1.4").unwrap_err();
        assert!(e.to_string().contains("mass1 = '1.4x' is not a number"), "{e}");
        assert!(BinaryParams::parse_kv("mass1=1,mass2=1").is_err());
        assert!(BinaryParams::parse_kv("approximant=TaylorF2,mass1=1").is_err());
        assert!(BinaryParams::parse_kv("approximant=TaylorF2,mass1=1,mass2=1,mass1=2").is_err());
        assert!(BinaryParams::parse_kv("approximant=Foo,mass1=1,mass2=1").is_err());
    }

    #[test]
    fn serde_defaults() {
        let p: BinaryParams = serde_json::from_str(r#"{"mass1": 10, "mass2": 5}"#).unwrap();
        assert_eq!(p, BinaryParams::new(10.0, 5.0));
    }

    #[test]
    fn derived_masses() {
        assert!((eta(10.0, 10.0) - 0.25).abs() < 1e-16);
        assert!((chirp_mass(10.0, 10.0) - 10.0 * 0.25f64.powf(0.6) * 2.0).abs() < 1e-12);
        assert_eq!(mass_ratio(2.0, 8.0), 4.0);
        let p = BinaryParams::new(36.0, 29.0);
        assert!((p.chirp_mass() - p.eta().powf(0.6) * p.total_mass()).abs() < 1e-12);
    }
}
