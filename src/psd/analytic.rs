//! LALSimulation's analytic noise models (`LALSimNoisePSD.c`), one-sided, in 1/Hz: the physical
//! aLIGO quantum + thermal configurations of LIGO-T0900288-v3 / LIGO-T070247-01, the
//! initial/enhanced LIGO component models, and the phenomenological fits to first- and
//! second-generation detectors (docs/equations.md §2.1, §2.3).
//!
//! Each model is LAL's `XLALSimNoisePSD<name>(f)` for the LAL name [`AnalyticPsd::lal_name`]. LAL
//! evaluates every one of them at any f > 0 (none has a seismic wall or a range check), so their
//! range here is f > 0; several are meaningful only above some frequency (the LAL documentation's
//! warnings are repeated on each variant).

use super::noise::{self, QuantumParameters, ShotParameters, ThermalParameters};
use super::PsdModel;

/// One degree in rad (LAL's `LAL_PI_180`).
const DEGREE_RAD: f64 = std::f64::consts::PI / 180.0;

// ---- initial/enhanced LIGO (LAL's LAL_ILIGO_* values) ----

/// iLIGO arm length in m.
const ILIGO_ARM_LENGTH_M: f64 = 3995.0;
/// iLIGO pendulum frequency in Hz.
const ILIGO_PENDULUM_FREQUENCY_HZ: f64 = 0.76;
/// iLIGO isolation-stack frequency in Hz.
const ILIGO_STACK_FREQUENCY_HZ: f64 = 10.0;

/// iLIGO thermal-noise inputs: 11 kg mirrors at 290 K, pendulum 0.76 Hz with Q = 10⁶, coating
/// modes at 10 kHz with Q = 10⁶.
const ILIGO_THERMAL: ThermalParameters = ThermalParameters {
    arm_length_m: ILIGO_ARM_LENGTH_M,
    mirror_mass_kg: 11.0,
    temperature_k: 290.0,
    suspension_frequency_hz: ILIGO_PENDULUM_FREQUENCY_HZ,
    suspension_quality: 1e6,
    coating_frequency_hz: 1e4,
    coating_quality: 1e6,
};

/// iLIGO/eLIGO shot-noise inputs: 250 W on the beam splitter, λ = 1.064 µm, finesse 220, with the
/// photodiode efficiency η of the readout.
const fn ligo_shot(quantum_efficiency: f64) -> ShotParameters {
    ShotParameters {
        beam_splitter_power_w: 250.0,
        wavelength_m: 1.064e-6,
        arm_length_m: ILIGO_ARM_LENGTH_M,
        finesse: 220.0,
        quantum_efficiency,
    }
}

/// iLIGO's RF readout: one third of the photodiode's 0.9 (`XLALSimNoisePSDiLIGOShot`).
const ILIGO_SHOT: ShotParameters = ligo_shot(0.9 / 3.0);
/// eLIGO's DC readout: 0.9 (`XLALSimNoisePSDeLIGOShot`).
const ELIGO_SHOT: ShotParameters = ligo_shot(0.9);

// ---- advanced LIGO (LAL's LAL_ALIGO_* values) ----

/// aLIGO thermal-noise inputs (phenomenological, per LAL): 40 kg mirrors at 290 K, pendulum 9 Hz
/// with Q = 6·10¹⁰, coating modes at 10 kHz with Q = 6·10⁶.
const ALIGO_THERMAL: ThermalParameters = ThermalParameters {
    arm_length_m: 3995.0,
    mirror_mass_kg: 40.0,
    temperature_k: 290.0,
    suspension_frequency_hz: 9.0,
    suspension_quality: 6e10,
    coating_frequency_hz: 1e4,
    coating_quality: 6e6,
};

/// The aLIGO interferometer configurations of LIGO-T0900288-v3 (and LIGO-T070247-01), as LAL's
/// `XLALSimNoisePSDaLIGOQuantum<configuration>` parametrise `XLALSimNoisePSDQuantum`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AligoConfiguration {
    /// "No SRM": no signal-recycling mirror, 25 W, ζ = 130°.
    NoSrmLowPower,
    /// "No SRM" at 125 W.
    NoSrmHighPower,
    /// "Zero Detune, Low Power": broadband signal recycling, 25 W, ζ = 116°.
    ZeroDetLowPower,
    /// "Zero Detune, High Power": broadband signal recycling, 125 W, ζ = 116°.
    ZeroDetHighPower,
    /// "NS-NS Opt": 125 W, detuning 11°, ζ = 103°.
    NsnsOpt,
    /// "BHBH 20-degree Detune": 20 W, detuning 20°, ζ = 105°.
    Bhbh20Deg,
    /// "High Freq": narrow band near 1 kHz, 125 W, T_SRM = 0.011, detuning 4.7°, ζ = 128°.
    HighFrequency,
}

impl AligoConfiguration {
    /// Every configuration.
    pub const ALL: [Self; 7] = [
        Self::NoSrmLowPower,
        Self::NoSrmHighPower,
        Self::ZeroDetLowPower,
        Self::ZeroDetHighPower,
        Self::NsnsOpt,
        Self::Bhbh20Deg,
        Self::HighFrequency,
    ];

    /// The configuration's part of LAL's function names (`aLIGO<part>`, `aLIGOQuantum<part>`).
    pub fn lal_suffix(self) -> &'static str {
        match self {
            Self::NoSrmLowPower => "NoSRMLowPower",
            Self::NoSrmHighPower => "NoSRMHighPower",
            Self::ZeroDetLowPower => "ZeroDetLowPower",
            Self::ZeroDetHighPower => "ZeroDetHighPower",
            Self::NsnsOpt => "NSNSOpt",
            Self::Bhbh20Deg => "BHBH20Deg",
            Self::HighFrequency => "HighFrequency",
        }
    }

    /// `XLALSimNoisePSDQuantum`'s inputs in this configuration. Common to all: λ = 1.064 µm,
    /// L = 3995 m, M = 40 kg, A = 37.5 ppm, A_BS = 0.002, T_ITM = 0.014, T_PRM = 0.027, η = 0.9;
    /// T_SRM = 0.2 unless stated.
    pub fn quantum_parameters(self) -> QuantumParameters {
        const LOW_POWER_W: f64 = 25.0;
        const HIGH_POWER_W: f64 = 125.0;
        const SRM_TRANSMITTANCE: f64 = 0.2;
        // (I₀ W, T_SRM, detuning °, homodyne phase °)
        let (laser_power_w, srm_transmittance, detuning_deg, homodyne_deg) = match self {
            Self::NoSrmLowPower => (LOW_POWER_W, 1.0, 0.0, 130.0),
            Self::NoSrmHighPower => (HIGH_POWER_W, 1.0, 0.0, 130.0),
            Self::ZeroDetLowPower => (LOW_POWER_W, SRM_TRANSMITTANCE, 0.0, 116.0),
            Self::ZeroDetHighPower => (HIGH_POWER_W, SRM_TRANSMITTANCE, 0.0, 116.0),
            Self::NsnsOpt => (HIGH_POWER_W, SRM_TRANSMITTANCE, 11.0, 103.0),
            Self::Bhbh20Deg => (20.0, SRM_TRANSMITTANCE, 20.0, 105.0),
            Self::HighFrequency => (HIGH_POWER_W, 0.011, 4.7, 128.0),
        };
        QuantumParameters {
            laser_power_w,
            wavelength_m: 1.064e-6,
            arm_length_m: 3995.0,
            mirror_mass_kg: 40.0,
            mirror_loss: 37.5e-6,
            beam_splitter_loss: 0.002,
            itm_transmittance: 0.014,
            prm_transmittance: 0.027,
            srm_transmittance,
            detuning_rad: detuning_deg * DEGREE_RAD,
            homodyne_phase_rad: homodyne_deg * DEGREE_RAD,
            photodiode_efficiency: 0.9,
        }
    }
}

/// An analytic LALSimulation noise model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AnalyticPsd {
    /// `iLIGOSRD`: fit to the initial-LIGO Science Requirements Document curve (LIGO-E950018-02).
    ILigoSrd,
    /// `iLIGOSeismic`: iLIGO seismic noise, four stack layers; LAL: valid only above 10 Hz.
    ILigoSeismic,
    /// `iLIGOThermal`: iLIGO suspension + coating thermal noise (broadband fit).
    ILigoThermal,
    /// `iLIGOShot`: iLIGO shot noise (RF readout).
    ILigoShot,
    /// `iLIGOModel`: iLIGO seismic + thermal + shot (no actuation noise: not the S5 spectrum).
    ILigoModel,
    /// `eLIGOShot`: eLIGO shot noise (DC readout).
    ELigoShot,
    /// `eLIGOModel`: iLIGO seismic + thermal + eLIGO shot (not the S6 spectrum).
    ELigoModel,
    /// `Virgo`: the initial-Virgo design fit of LAL's old `LALVIRGOPsd`.
    Virgo,
    /// `GEO`: GEO600, Table IV of Damour, Iyer & Sathyaprakash, PRD 63, 044023 (2001).
    Geo,
    /// `GEOHF`: GEO-HF, a fit to Fig. 6 of Grote et al., CQG 27, 084003 (2010); good 50 Hz–8 kHz.
    GeoHf,
    /// `TAMA`: TAMA300, Table IV of Damour, Iyer & Sathyaprakash (2001).
    Tama,
    /// `aLIGOThermal`: aLIGO suspension + coating thermal noise (phenomenological).
    AligoThermal,
    /// `aLIGOQuantum<configuration>`: quantum noise alone.
    AligoQuantum(AligoConfiguration),
    /// `aLIGO<configuration>`: quantum + thermal noise; LAL: only valid above about 9 Hz.
    Aligo(AligoConfiguration),
    /// `AdvVirgo`: Eq. 6 of Manzotti & Dietz, arXiv:1202.4031 (2012), a fit to the AdV design.
    AdvVirgo,
    /// `KAGRA`: Eq. 5 of Manzotti & Dietz (2012), a fit to the KAGRA design.
    Kagra,
}

impl AnalyticPsd {
    /// Every analytic model.
    pub fn all() -> Vec<Self> {
        let mut v = vec![
            Self::ILigoSrd,
            Self::ILigoSeismic,
            Self::ILigoThermal,
            Self::ILigoShot,
            Self::ILigoModel,
            Self::ELigoShot,
            Self::ELigoModel,
            Self::Virgo,
            Self::Geo,
            Self::GeoHf,
            Self::Tama,
            Self::AligoThermal,
        ];
        v.extend(AligoConfiguration::ALL.map(Self::AligoQuantum));
        v.extend(AligoConfiguration::ALL.map(Self::Aligo));
        v.extend([Self::AdvVirgo, Self::Kagra]);
        v
    }

    /// LAL's (and PyCBC's) name: the function is `XLALSimNoisePSD<name>`.
    pub fn lal_name(self) -> String {
        match self {
            Self::ILigoSrd => "iLIGOSRD".into(),
            Self::ILigoSeismic => "iLIGOSeismic".into(),
            Self::ILigoThermal => "iLIGOThermal".into(),
            Self::ILigoShot => "iLIGOShot".into(),
            Self::ILigoModel => "iLIGOModel".into(),
            Self::ELigoShot => "eLIGOShot".into(),
            Self::ELigoModel => "eLIGOModel".into(),
            Self::Virgo => "Virgo".into(),
            Self::Geo => "GEO".into(),
            Self::GeoHf => "GEOHF".into(),
            Self::Tama => "TAMA".into(),
            Self::AligoThermal => "aLIGOThermal".into(),
            Self::AligoQuantum(c) => format!("aLIGOQuantum{}", c.lal_suffix()),
            Self::Aligo(c) => format!("aLIGO{}", c.lal_suffix()),
            Self::AdvVirgo => "AdvVirgo".into(),
            Self::Kagra => "KAGRA".into(),
        }
    }

    /// S_n(f) in 1/Hz, for f > 0.
    pub fn sn(self, f_hz: f64) -> f64 {
        match self {
            Self::ILigoSrd => iligo_srd(f_hz),
            Self::ILigoSeismic => iligo_seismic(f_hz),
            Self::ILigoThermal => noise::thermal(f_hz, &ILIGO_THERMAL),
            Self::ILigoShot => noise::shot(f_hz, &ILIGO_SHOT),
            // LAL sums shot + seismic + thermal, in that order
            Self::ILigoModel => {
                noise::shot(f_hz, &ILIGO_SHOT) + iligo_seismic(f_hz) + noise::thermal(f_hz, &ILIGO_THERMAL)
            }
            Self::ELigoShot => noise::shot(f_hz, &ELIGO_SHOT),
            Self::ELigoModel => {
                noise::shot(f_hz, &ELIGO_SHOT) + iligo_seismic(f_hz) + noise::thermal(f_hz, &ILIGO_THERMAL)
            }
            Self::Virgo => virgo(f_hz),
            Self::Geo => geo(f_hz),
            Self::GeoHf => geo_hf(f_hz),
            Self::Tama => tama(f_hz),
            Self::AligoThermal => noise::thermal(f_hz, &ALIGO_THERMAL),
            Self::AligoQuantum(c) => noise::quantum(f_hz, &c.quantum_parameters()),
            Self::Aligo(c) => noise::quantum(f_hz, &c.quantum_parameters()) + noise::thermal(f_hz, &ALIGO_THERMAL),
            Self::AdvVirgo => adv_virgo(f_hz),
            Self::Kagra => kagra(f_hz),
        }
    }
}

/// An analytic model under its LAL name.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedAnalyticPsd {
    pub name: String,
    pub model: AnalyticPsd,
}

impl PsdModel for NamedAnalyticPsd {
    fn name(&self) -> String {
        self.name.clone()
    }
    /// f > 0: LAL evaluates these formulas at every positive frequency.
    fn frequency_range_hz(&self) -> (f64, f64) {
        (f64::MIN_POSITIVE, f64::INFINITY)
    }
    fn psd_unchecked(&self, f_hz: f64) -> f64 {
        self.model.sn(f_hz)
    }
}

/// iLIGO seismic noise (`XLALSimNoisePSDiLIGOSeismic`): [`noise::seismic`] with L = 3995 m,
/// f_pend = 0.76 Hz, f_stack = 10 Hz and four stack layers. A phenomenological fit, valid above 10 Hz.
pub fn iligo_seismic(f_hz: f64) -> f64 {
    noise::seismic(f_hz, ILIGO_ARM_LENGTH_M, ILIGO_PENDULUM_FREQUENCY_HZ, ILIGO_STACK_FREQUENCY_HZ, 4.0)
}

/// Fit to the initial-LIGO SRD curve (`XLALSimNoisePSDiLIGOSRD`; SRD: LIGO-E950018-02), 1/Hz:
/// S = a_s² f^{-28} + a_t² f^{-4} + a_p² (1 + (f/f_p)²) with a_s = 1.57271, a_t = 3.80591·10⁻¹⁹,
/// a_p = 1.12277·10⁻²³, f_p = 89.3676 Hz (f in Hz).
pub fn iligo_srd(f_hz: f64) -> f64 {
    let (a_seismic, p_seismic) = (1.57271_f64, -14.0);
    let (a_thermal, p_thermal) = (3.80591e-19_f64, -2.0);
    let (a_shot, f_shot) = (1.12277e-23_f64, 89.3676);
    a_seismic * a_seismic * f_hz.powf(2.0 * p_seismic)
        + a_thermal * a_thermal * f_hz.powf(2.0 * p_thermal)
        + a_shot * a_shot * (1.0 + (f_hz / f_shot).powf(2.0))
}

/// Initial-Virgo design fit (`XLALSimNoisePSDVirgo`, from LAL's old `LALVIRGOPsd`, which gives no
/// reference), 1/Hz: with x = f/500 Hz, S = 10.2·10⁻⁴⁶ ((7.87x)^{-4.8} + 6/(17x) + 1 + x²).
pub fn virgo(f_hz: f64) -> f64 {
    let x = f_hz / 500.0;
    10.2e-46 * ((7.87 * x).powf(-4.8) + 6.0 / 17.0 / x + 1.0 + x * x)
}

/// GEO600 (`XLALSimNoisePSDGEO`; Damour, Iyer & Sathyaprakash, PRD 63, 044023 (2001), Table IV),
/// 1/Hz: with x = f/150 Hz, S = 10⁻⁴⁶ (10⁻¹⁶ x⁻³⁰ + 34/x + 20 (1 − x² + x⁴/2)/(1 + x²/2)).
pub fn geo(f_hz: f64) -> f64 {
    let x = f_hz / 150.0;
    let seismic = 1e-16 * x.powf(-30.0);
    let thermal = 34.0 / x;
    let shot = 20.0 * (1.0 - x.powf(2.0) + 0.5 * x.powf(4.0)) / (1.0 + 0.5 * x.powf(2.0));
    1e-46 * (seismic + thermal + shot)
}

/// GEO-HF (`XLALSimNoisePSDGEOHF`; a fit to Fig. 6 of Grote et al., CQG 27, 084003 (2010),
/// within 1 % for 50 Hz–8 kHz), 1/Hz (f in Hz):
/// S = 7.18·10⁻⁴⁶ (1 + f²/1059²) + 4.90·10⁻⁴¹/f² + 8.91·10⁻⁴³/f + 1.6·10⁻¹⁷/f¹⁶.
pub fn geo_hf(f_hz: f64) -> f64 {
    let f2 = f_hz * f_hz;
    7.18e-46 * (1.0 + f2 / (1059.0 * 1059.0)) + 4.90e-41 / f2 + 8.91e-43 / f_hz + 1.6e-17 / f_hz.powf(16.0)
}

/// TAMA300 (`XLALSimNoisePSDTAMA`; Damour, Iyer & Sathyaprakash (2001), Table IV), 1/Hz: with
/// x = f/400 Hz, S = 75·10⁻⁴⁶ (x⁻⁵ + 13/x + 9 (1 + x²)).
pub fn tama(f_hz: f64) -> f64 {
    let x = f_hz / 400.0;
    75e-46 * (x.powf(-5.0) + 13.0 / x + 9.0 * (1.0 + x * x))
}

/// Advanced Virgo design fit (`XLALSimNoisePSDAdvVirgo`; Manzotti & Dietz, arXiv:1202.4031, Eq. 6),
/// 1/Hz: with x = ln(f/300 Hz), √S = 1.259·10⁻²⁴ (0.07 e^{−0.142−1.437x+0.407x²}
/// + 3.1 e^{−0.466−1.043x−0.548x²} + 0.4 e^{−0.304+2.896x−0.293x²} + 0.09 e^{1.466+3.722x−0.984x²}).
pub fn adv_virgo(f_hz: f64) -> f64 {
    let x = (f_hz / 300.0).ln();
    let x2 = x * x;
    let asd = 1.259e-24
        * (0.07 * (-0.142 - 1.437 * x + 0.407 * x2).exp()
            + 3.1 * (-0.466 - 1.043 * x - 0.548 * x2).exp()
            + 0.4 * (-0.304 + 2.896 * x - 0.293 * x2).exp()
            + 0.09 * (1.466 + 3.722 * x - 0.984 * x2).exp());
    asd * asd
}

/// KAGRA design fit (`XLALSimNoisePSDKAGRA`; Manzotti & Dietz, arXiv:1202.4031, Eq. 5), 1/Hz: with
/// x = ln(f/100 Hz), √S = 6.499·10⁻²⁵ (9.72·10⁻⁹ e^{−1.43−9.88x−0.23x²} + 1.17 e^{0.14−3.10x−0.26x²}
/// + 1.70 e^{0.14+1.09x−0.013x²} + 1.25 e^{0.071+2.83x−4.91x²}).
pub fn kagra(f_hz: f64) -> f64 {
    let x = (f_hz / 100.0).ln();
    let x2 = x * x;
    let asd = 6.499e-25
        * (9.72e-9 * (-1.43 - 9.88 * x - 0.23 * x2).exp()
            + 1.17 * (0.14 - 3.10 * x - 0.26 * x2).exp()
            + 1.70 * (0.14 + 1.09 * x - 0.013 * x2).exp()
            + 1.25 * (0.071 + 2.83 * x - 4.91 * x2).exp());
    asd * asd
}

/// The analytic aLIGO ZDHP PSD (LAL `aLIGOZeroDetHighPower`, PyCBC's name too), in 1/Hz: the
/// [`AnalyticPsd::Aligo`] model in the [`AligoConfiguration::ZeroDetHighPower`] configuration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ZdhpPsd;

impl ZdhpPsd {
    /// S_n(f) in 1/Hz, `XLALSimNoisePSDaLIGOZeroDetHighPower(f)`. Defined for f > 0.
    pub fn sn(f_hz: f64) -> f64 {
        AnalyticPsd::Aligo(AligoConfiguration::ZeroDetHighPower).sn(f_hz)
    }
}

impl PsdModel for ZdhpPsd {
    fn name(&self) -> String {
        "aLIGOZeroDetHighPower".into()
    }
    fn frequency_range_hz(&self) -> (f64, f64) {
        (f64::MIN_POSITIVE, f64::INFINITY)
    }
    fn psd_unchecked(&self, f_hz: f64) -> f64 {
        Self::sn(f_hz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/equations.md §2.1 spot values of `XLALSimNoisePSDaLIGOZeroDetHighPower` (13 digits
    /// printed there; the full-precision LAL comparison is in tests/psd.rs).
    #[test]
    fn reference_spot_values() {
        let spots = [
            (5.0, 2.397326927536e-43),
            (10.0, 9.466734353468e-45),
            (15.0, 1.509114004065e-45),
            (20.0, 4.286461090727e-46),
            (30.0, 8.675833346986e-47),
            (50.0, 2.475897902328e-47),
            (100.0, 1.523293093957e-47),
            (150.0, 1.373468185238e-47),
            (200.0, 1.316922579359e-47),
            (300.0, 1.310940165847e-47),
            (500.0, 1.506887439793e-47),
            (1000.0, 2.731538274975e-47),
            (2000.0, 7.847384300711e-47),
            (4000.0, 2.842373039083e-46),
            (8000.0, 1.107867911334e-45),
        ];
        for (f, want) in spots {
            let got = ZdhpPsd::sn(f);
            assert!((got / want - 1.0).abs() < 1e-11, "f = {f}: {got:e} vs {want:e}");
        }
    }

    #[test]
    fn names_are_distinct() {
        let all = AnalyticPsd::all();
        let mut names: Vec<String> = all.iter().map(|m| m.lal_name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), all.len());
    }
}
