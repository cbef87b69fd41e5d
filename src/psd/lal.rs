//! Every PSD model LALSimulation makes from what the lalsuite wheel ships, by LAL's names (which
//! are PyCBC's: `pycbc.psd.analytical.get_lalsim_psd_list()`).
//!
//! A model named N is LAL's `XLALSimNoisePSD<N>`: either an analytic formula ([`AnalyticPsd`]) or
//! a LIGO document's ASD table read by `XLALSimNoisePSDFromFile` (all of LAL's table models read
//! their file the same way: column 2 is the ASD, interpolated linearly in ln ASD against f;
//! [`Interpolation::LalLinearFrequencyLogAsd`]). The tables are the wheel's gzip'ed files, shipped
//! under their LAL file names in `data/psd/`, embedded in the binary and decompressed when a model
//! is loaded. A table covers [f₁, f_last] of its rows (see [`TabulatedPsd`]).
//!
//! LAL keeps ten deprecated names (`aLIGOaLIGOO3LowT1800545` for `aLIGOO3LowT1800545`, ...) which
//! PyCBC lists too; they are accepted as aliases of the current names, as is fitfactor's older
//! `aLIGOZeroDetHighPowerTable` for `aLIGOZeroDetHighPowerGWINC`.

use std::io::Read;
use std::sync::Arc;

use super::analytic::{AligoConfiguration, AnalyticPsd, NamedAnalyticPsd};
use super::{Interpolation, PsdModel, TabulatedPsd};
use crate::error::PsdError;

/// Where a LAL model's numbers come from.
#[derive(Debug, Clone, Copy)]
pub enum LalSource {
    /// An analytic formula.
    Analytic(AnalyticPsd),
    /// An ASD table: `file` is LAL's file name (gzip'ed, as the wheel ships it), `gz` its bytes.
    Table { file: &'static str, gz: &'static [u8] },
}

/// One LAL model: its name, the other spellings accepted, and its source.
#[derive(Debug, Clone, Copy)]
pub struct LalModel {
    /// LAL's current name (`XLALSimNoisePSD<name>`), PyCBC's too.
    pub name: &'static str,
    /// Other accepted spellings (LAL's deprecated names).
    pub aliases: &'static [&'static str],
    pub source: LalSource,
}

impl LalModel {
    /// The LIGO document a table comes from (its file name without `.txt.gz`), or `None`.
    pub fn document(&self) -> Option<&'static str> {
        match self.source {
            LalSource::Table { file, .. } => Some(file.trim_end_matches(".txt.gz")),
            LalSource::Analytic(_) => None,
        }
    }
}

macro_rules! lal_models {
    ($( $kind:ident $name:literal [$($alias:literal),*] $what:tt; )*) => {
        /// Every LAL model, in `LALSimNoisePSD.c`'s order.
        pub static LAL_MODELS: &[LalModel] = &[
            $( LalModel { name: $name, aliases: &[$($alias),*], source: lal_models!(@source $kind $what) } ),*
        ];
        /// Every accepted spelling: each model's name followed by its aliases, in [`LAL_MODELS`]'s order.
        pub const LAL_NAMES: &[&str] = &[ $( $name, $($alias,)* )* ];
    };
    (@source analytic $model:tt) => { LalSource::Analytic $model };
    (@source table $file:tt) => {
        LalSource::Table { file: $file, gz: include_bytes!(concat!("../../data/psd/", $file)) }
    };
}

use AligoConfiguration::*;

lal_models! {
    // first-generation detectors
    analytic "iLIGOSRD" [] (AnalyticPsd::ILigoSrd);
    analytic "iLIGOSeismic" [] (AnalyticPsd::ILigoSeismic);
    analytic "iLIGOThermal" [] (AnalyticPsd::ILigoThermal);
    analytic "iLIGOShot" [] (AnalyticPsd::ILigoShot);
    analytic "eLIGOShot" [] (AnalyticPsd::ELigoShot);
    analytic "iLIGOModel" [] (AnalyticPsd::ILigoModel);
    analytic "eLIGOModel" [] (AnalyticPsd::ELigoModel);
    analytic "Virgo" [] (AnalyticPsd::Virgo);
    analytic "GEO" [] (AnalyticPsd::Geo);
    analytic "GEOHF" [] (AnalyticPsd::GeoHf);
    analytic "TAMA" [] (AnalyticPsd::Tama);
    // second-generation detectors: aLIGO (LIGO-T0900288-v3, LIGO-T070247-01), AdV and KAGRA fits
    analytic "aLIGOThermal" [] (AnalyticPsd::AligoThermal);
    analytic "aLIGOQuantumNoSRMLowPower" [] (AnalyticPsd::AligoQuantum(NoSrmLowPower));
    analytic "aLIGOQuantumNoSRMHighPower" [] (AnalyticPsd::AligoQuantum(NoSrmHighPower));
    analytic "aLIGOQuantumZeroDetLowPower" [] (AnalyticPsd::AligoQuantum(ZeroDetLowPower));
    analytic "aLIGOQuantumZeroDetHighPower" [] (AnalyticPsd::AligoQuantum(ZeroDetHighPower));
    analytic "aLIGOQuantumNSNSOpt" [] (AnalyticPsd::AligoQuantum(NsnsOpt));
    analytic "aLIGOQuantumBHBH20Deg" [] (AnalyticPsd::AligoQuantum(Bhbh20Deg));
    analytic "aLIGOQuantumHighFrequency" [] (AnalyticPsd::AligoQuantum(HighFrequency));
    analytic "aLIGONoSRMLowPower" [] (AnalyticPsd::Aligo(NoSrmLowPower));
    analytic "aLIGONoSRMHighPower" [] (AnalyticPsd::Aligo(NoSrmHighPower));
    analytic "aLIGOZeroDetLowPower" [] (AnalyticPsd::Aligo(ZeroDetLowPower));
    analytic "aLIGOZeroDetHighPower" [] (AnalyticPsd::Aligo(ZeroDetHighPower));
    analytic "aLIGONSNSOpt" [] (AnalyticPsd::Aligo(NsnsOpt));
    analytic "aLIGOBHBH20Deg" [] (AnalyticPsd::Aligo(Bhbh20Deg));
    analytic "aLIGOHighFrequency" [] (AnalyticPsd::Aligo(HighFrequency));
    analytic "KAGRA" [] (AnalyticPsd::Kagra);
    analytic "AdvVirgo" [] (AnalyticPsd::AdvVirgo);
    // LIGO-T0900288-v3: GWINC curves of the aLIGO configurations (the tables beside the analytic
    // aLIGO<configuration> models above)
    table "aLIGONoSRMLowPowerGWINC" [] "LIGO-T0900288-v3-NO_SRM.txt.gz";
    table "aLIGOZeroDetLowPowerGWINC" [] "LIGO-T0900288-v3-ZERO_DET_low_P.txt.gz";
    table "aLIGOZeroDetHighPowerGWINC" ["aLIGOZeroDetHighPowerTable"] "LIGO-T0900288-v3-ZERO_DET_high_P.txt.gz";
    table "aLIGONSNSOptGWINC" [] "LIGO-T0900288-v3-NSNS_Opt.txt.gz";
    table "aLIGOBHBH20DegGWINC" [] "LIGO-T0900288-v3-BHBH_20deg.txt.gz";
    table "aLIGOHighFrequencyGWINC" [] "LIGO-T0900288-v3-High_Freq.txt.gz";
    // LIGO-P1200087-v18: the aLIGO and AdV curves of the observing-scenarios paper
    // (Living Rev. Relativ. 19, 1 (2016), arXiv:1304.0670)
    table "aLIGOEarlyLowSensitivityP1200087" [] "LIGO-P1200087-v18-aLIGO_EARLY_LOW.txt.gz";
    table "aLIGOEarlyHighSensitivityP1200087" [] "LIGO-P1200087-v18-aLIGO_EARLY_HIGH.txt.gz";
    table "aLIGOMidLowSensitivityP1200087" [] "LIGO-P1200087-v18-aLIGO_MID_LOW.txt.gz";
    table "aLIGOMidHighSensitivityP1200087" [] "LIGO-P1200087-v18-aLIGO_MID_HIGH.txt.gz";
    table "aLIGOLateLowSensitivityP1200087" [] "LIGO-P1200087-v18-aLIGO_LATE_LOW.txt.gz";
    table "aLIGOLateHighSensitivityP1200087" [] "LIGO-P1200087-v18-aLIGO_LATE_HIGH.txt.gz";
    table "aLIGODesignSensitivityP1200087" [] "LIGO-P1200087-v18-aLIGO_DESIGN.txt.gz";
    table "aLIGOBNSOptimizedSensitivityP1200087" [] "LIGO-P1200087-v18-aLIGO_BNS_OPTIMIZED.txt.gz";
    table "AdVEarlyLowSensitivityP1200087" [] "LIGO-P1200087-v18-AdV_EARLY_LOW.txt.gz";
    table "AdVEarlyHighSensitivityP1200087" [] "LIGO-P1200087-v18-AdV_EARLY_HIGH.txt.gz";
    table "AdVMidLowSensitivityP1200087" [] "LIGO-P1200087-v18-AdV_MID_LOW.txt.gz";
    table "AdVMidHighSensitivityP1200087" [] "LIGO-P1200087-v18-AdV_MID_HIGH.txt.gz";
    table "AdVLateLowSensitivityP1200087" [] "LIGO-P1200087-v18-AdV_LATE_LOW.txt.gz";
    table "AdVLateHighSensitivityP1200087" [] "LIGO-P1200087-v18-AdV_LATE_HIGH.txt.gz";
    table "AdVDesignSensitivityP1200087" [] "LIGO-P1200087-v18-AdV_DESIGN.txt.gz";
    table "AdVBNSOptimizedSensitivityP1200087" [] "LIGO-P1200087-v18-AdV_BNS_OPTIMIZED.txt.gz";
    // LIGO-P1600143-v18: Cosmic Explorer and Einstein Telescope (ET-D) curves
    table "CosmicExplorerP1600143" [] "LIGO-P1600143-v18-CE.txt.gz";
    table "CosmicExplorerPessimisticP1600143" [] "LIGO-P1600143-v18-CE_Pessimistic.txt.gz";
    table "CosmicExplorerWidebandP1600143" [] "LIGO-P1600143-v18-CE_Wideband.txt.gz";
    table "EinsteinTelescopeP1600143" [] "LIGO-P1600143-v18-ET_D.txt.gz";
    // LIGO-T1600593-v1: KAGRA's phased sensitivity curves
    table "KAGRAOpeningSensitivityT1600593" [] "LIGO-T1600593-v1-KAGRA_Opening.txt.gz";
    table "KAGRAEarlySensitivityT1600593" [] "LIGO-T1600593-v1-KAGRA_Early.txt.gz";
    table "KAGRAMidSensitivityT1600593" [] "LIGO-T1600593-v1-KAGRA_Mid.txt.gz";
    table "KAGRALateSensitivityT1600593" [] "LIGO-T1600593-v1-KAGRA_Late.txt.gz";
    table "KAGRADesignSensitivityT1600593" [] "LIGO-T1600593-v1-KAGRA_Design.txt.gz";
    // LIGO-T1800042-v5: the A+ design curve
    table "aLIGOAPlusDesignSensitivityT1800042" [] "LIGO-T1800042-v5-aLIGO_APLUS.txt.gz";
    // LIGO-T1800044-v5: the aLIGO design curve (2018 update)
    table "aLIGODesignSensitivityT1800044" ["aLIGOaLIGODesignSensitivityT1800044"] "LIGO-T1800044-v5-aLIGO_DESIGN.txt.gz";
    // LIGO-T1800545-v1: O3/O4 curves of aLIGO, AdV and KAGRA; LAL's deprecated aLIGO-prefixed names as aliases
    table "aLIGOO3LowT1800545" ["aLIGOaLIGOO3LowT1800545"] "LIGO-T1800545-v1-aLIGO_O3low.txt.gz";
    table "aLIGO140MpcT1800545" ["aLIGOaLIGO140MpcT1800545"] "LIGO-T1800545-v1-aLIGO_140Mpc.txt.gz";
    table "aLIGO175MpcT1800545" ["aLIGOaLIGO175MpcT1800545"] "LIGO-T1800545-v1-aLIGO_175Mpc.txt.gz";
    table "AdVO4IntermediateT1800545" ["aLIGOAdVO4IntermediateT1800545"] "LIGO-T1800545-v1-AdV_O4intermediate.txt.gz";
    table "AdVO4T1800545" ["aLIGOAdVO4T1800545"] "LIGO-T1800545-v1-AdV_O4.txt.gz";
    table "AdVO3LowT1800545" ["aLIGOAdVO3LowT1800545"] "LIGO-T1800545-v1-AdV_O3low.txt.gz";
    table "KAGRA128MpcT1800545" ["aLIGOKAGRA128MpcT1800545"] "LIGO-T1800545-v1-KAGRA_128Mpc.txt.gz";
    table "KAGRA25MpcT1800545" ["aLIGOKAGRA25MpcT1800545"] "LIGO-T1800545-v1-KAGRA_25Mpc.txt.gz";
    table "KAGRA80MpcT1800545" ["aLIGOKAGRA80MpcT1800545"] "LIGO-T1800545-v1-KAGRA_80Mpc.txt.gz";
}

/// A LAL model, by name: what [`super::PsdSpec::Lal`] holds. Serialised as LAL's current name.
#[derive(Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct LalPsd {
    /// Index into [`LAL_MODELS`].
    index: usize,
}

impl LalPsd {
    /// The model named `name` (LAL's current name, a deprecated LAL name, or
    /// `aLIGOZeroDetHighPowerTable`).
    pub fn from_name(name: &str) -> Result<Self, PsdError> {
        LAL_MODELS
            .iter()
            .position(|m| m.name == name || m.aliases.contains(&name))
            .map(|index| Self { index })
            .ok_or_else(|| unknown_model(name))
    }

    /// Every LAL model.
    pub fn all() -> impl Iterator<Item = Self> {
        (0..LAL_MODELS.len()).map(|index| Self { index })
    }

    /// The model's table entry.
    pub fn model(self) -> &'static LalModel {
        &LAL_MODELS[self.index]
    }

    /// LAL's current name.
    pub fn name(self) -> &'static str {
        self.model().name
    }

    /// Build the model (a table is decompressed and parsed here).
    pub fn load(self) -> Result<Arc<dyn PsdModel>, PsdError> {
        let m = self.model();
        Ok(match m.source {
            LalSource::Analytic(model) => Arc::new(NamedAnalyticPsd { name: m.name.to_string(), model }),
            LalSource::Table { file, gz } => {
                Arc::new(load_table(&format!("{} ({})", m.name, self.model().document().unwrap_or(file)), file, gz)?)
            }
        })
    }
}

/// The error for an unknown name, suggesting a name that differs only in case.
pub(crate) fn unknown_model(name: &str) -> PsdError {
    let hint = match super::PSD_NAMES.iter().find(|n| n.eq_ignore_ascii_case(name)) {
        Some(close) => format!("did you mean {close}? "),
        None => String::new(),
    };
    PsdError::UnknownModel(
        name.to_string(),
        format!("{hint}{} names are known; `fitfactor psd --list` lists them", super::PSD_NAMES.len()),
    )
}

/// Decompress and parse an embedded LAL ASD table, read as `XLALSimNoisePSDFromFile` reads it.
pub(crate) fn load_table(source_name: &str, file: &str, gz: &[u8]) -> Result<TabulatedPsd, PsdError> {
    let mut text = String::new();
    flate2::read::GzDecoder::new(gz)
        .read_to_string(&mut text)
        .map_err(|e| PsdError::Io { path: format!("data/psd/{file} (embedded)"), message: e.to_string() })?;
    TabulatedPsd::parse(&text, source_name, true, Interpolation::LalLinearFrequencyLogAsd)
}

impl std::fmt::Debug for LalPsd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LalPsd({})", self.name())
    }
}

impl From<LalPsd> for String {
    fn from(p: LalPsd) -> Self {
        p.name().to_string()
    }
}

impl TryFrom<String> for LalPsd {
    type Error = PsdError;
    fn try_from(name: String) -> Result<Self, PsdError> {
        Self::from_name(&name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_analytic_names_are_the_models_own() {
        let mut names = LAL_NAMES.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), LAL_NAMES.len());
        for m in LAL_MODELS {
            if let LalSource::Analytic(a) = m.source {
                assert_eq!(a.lal_name(), m.name);
            }
        }
        let analytic: Vec<_> = LAL_MODELS.iter().filter(|m| matches!(m.source, LalSource::Analytic(_))).collect();
        assert_eq!(analytic.len(), AnalyticPsd::all().len());
    }

    #[test]
    fn every_table_decompresses_and_parses() {
        for p in LalPsd::all() {
            if let LalSource::Table { .. } = p.model().source {
                let m = p.load().unwrap();
                let (lo, hi) = m.frequency_range_hz();
                assert!(lo > 0.0 && hi > lo, "{}", p.name());
            }
        }
    }

    #[test]
    fn serialises_as_the_current_name() {
        let p = LalPsd::from_name("aLIGOaLIGOO3LowT1800545").unwrap();
        assert_eq!(serde_json::to_string(&p).unwrap(), "\"aLIGOO3LowT1800545\"");
        let back: LalPsd = serde_json::from_str("\"aLIGOO3LowT1800545\"").unwrap();
        assert_eq!(back, p);
        assert!(serde_json::from_str::<LalPsd>("\"aLIGONoSuchModel\"").is_err());
    }
}
