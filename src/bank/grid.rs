//! Regular-grid banks: a grid in two mass coordinates — component masses (m₁, m₂), chirp mass and
//! symmetric mass ratio (𝓜, η), or chirp times (τ₀, τ₃) at f_lower — times a grid in (χ₁z, χ₂z), with
//! the points outside the [`Region`] (m₁ ≥ m₂, mass ranges, total mass, mass ratio, chirp mass, spin
//! ranges, and the neutron-star spin limits of light components) left out.
//!
//! Each axis has a range and either a number of points (end points included; one point is the
//! midpoint) or a step (from the minimum, up to the maximum). Values are computed as
//! (min·(n−1−i) + max·i)/(n−1), so symmetric spin ranges with an odd count contain χ = 0 exactly
//! and the χ = 0 slice of a spinning grid is the non-spinning grid with the same mass axes.
//! Templates are ordered by the first mass coordinate, then the second, then χ₁z, then χ₂z.

use super::{fmt_f64, region_arguments, settings_arguments, Bank, BankError, Builder, Interval, Region, Template};
use super::{masses_from_chirp_times, masses_from_mchirp_eta, MatchSettings};

/// Points along an axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Spacing {
    /// n points from min to max inclusive (n = 1: the midpoint).
    Count(usize),
    /// min, min + step, … ≤ max (to 1e-9 of a step).
    Step(f64),
}

/// One grid axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Axis {
    pub range: Interval,
    pub spacing: Spacing,
}

impl Axis {
    pub fn count(min: f64, max: f64, n: usize) -> Self {
        Self { range: Interval::new(min, max), spacing: Spacing::Count(n) }
    }
    pub fn step(min: f64, max: f64, step: f64) -> Self {
        Self { range: Interval::new(min, max), spacing: Spacing::Step(step) }
    }
    /// A single value.
    pub fn fixed(x: f64) -> Self {
        Self::count(x, x, 1)
    }

    /// The number of values, checked (a finite range with min ≤ max, 1 … [`MAX_AXIS_POINTS`]
    /// points, a positive step), without making them.
    pub fn n_points(&self) -> Result<usize, BankError> {
        let (a, b) = (self.range.min, self.range.max);
        if !(a.is_finite() && b.is_finite() && a <= b) {
            return Err(BankError::Settings(format!("axis range [{a}, {b}] must be finite with min ≤ max")));
        }
        match self.spacing {
            Spacing::Count(0) => Err(BankError::Settings("an axis needs at least one point".into())),
            Spacing::Count(n) if n > MAX_AXIS_POINTS => {
                Err(BankError::Settings(format!("an axis of {n} points: at most {MAX_AXIS_POINTS}")))
            }
            Spacing::Count(n) => Ok(n),
            Spacing::Step(s) if !(s > 0.0 && s.is_finite()) => {
                Err(BankError::Settings(format!("axis step {s} must be positive")))
            }
            Spacing::Step(s) => {
                let n = (((b - a) / s + 1e-9).floor() as usize).saturating_add(1);
                if n > MAX_AXIS_POINTS {
                    return Err(BankError::Settings(format!("axis step {s} over [{a}, {b}] gives {n} points")));
                }
                Ok(n)
            }
        }
    }

    /// The axis values.
    pub fn values(&self) -> Result<Vec<f64>, BankError> {
        let n = self.n_points()?;
        let (a, b) = (self.range.min, self.range.max);
        Ok(match self.spacing {
            Spacing::Count(1) => vec![if a == b { a } else { 0.5 * (a + b) }],
            Spacing::Count(_) => {
                let d = (n - 1) as f64;
                (0..n).map(|i| (a * (d - i as f64) + b * i as f64) / d).collect()
            }
            Spacing::Step(s) => (0..n).map(|i| a + s * i as f64).collect(),
        })
    }

    fn describe(&self) -> String {
        match self.spacing {
            Spacing::Count(n) => format!("[{}, {}] count {n}", fmt_f64(self.range.min), fmt_f64(self.range.max)),
            Spacing::Step(s) => {
                format!("[{}, {}] step {}", fmt_f64(self.range.min), fmt_f64(self.range.max), fmt_f64(s))
            }
        }
    }
}

/// Most points one grid axis may have.
pub const MAX_AXIS_POINTS: usize = 10_000_000;

/// The two mass coordinates of a grid.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum MassAxes {
    /// (m₁, m₂) in M☉.
    ComponentMasses { mass1: Axis, mass2: Axis },
    /// (𝓜 in M☉, η).
    ChirpMassEta { mchirp: Axis, eta: Axis },
    /// (τ₀, τ₃) in s at the bank's f_lower.
    ChirpTimes { tau0: Axis, tau3: Axis },
}

impl MassAxes {
    /// Component masses (m₁ ≥ m₂) of the mass-grid points, in grid order (invalid points dropped).
    /// Its size is checked by [`GridSpec::templates`], its one caller, before it runs.
    fn mass_points(&self, f_lower_hz: f64) -> Result<Vec<(f64, f64)>, BankError> {
        let (a, b) = match self {
            Self::ComponentMasses { mass1, mass2 } => (mass1.values()?, mass2.values()?),
            Self::ChirpMassEta { mchirp, eta } => (mchirp.values()?, eta.values()?),
            Self::ChirpTimes { tau0, tau3 } => (tau0.values()?, tau3.values()?),
        };
        let mut out = Vec::with_capacity(a.len() * b.len());
        for &x in &a {
            for &y in &b {
                let m = match self {
                    Self::ComponentMasses { .. } => (x > 0.0 && y > 0.0).then_some((x, y)),
                    Self::ChirpMassEta { .. } => masses_from_mchirp_eta(x, y),
                    Self::ChirpTimes { .. } => masses_from_chirp_times(x, y, f_lower_hz),
                };
                if let Some(m) = m {
                    out.push(m);
                }
            }
        }
        Ok(out)
    }

    fn arguments(&self) -> Vec<(String, String)> {
        match self {
            Self::ComponentMasses { mass1, mass2 } => vec![
                ("mass-coordinates".into(), "m1m2".into()),
                ("mass1-axis".into(), mass1.describe()),
                ("mass2-axis".into(), mass2.describe()),
            ],
            Self::ChirpMassEta { mchirp, eta } => vec![
                ("mass-coordinates".into(), "mchirp-eta".into()),
                ("mchirp-axis".into(), mchirp.describe()),
                ("eta-axis".into(), eta.describe()),
            ],
            Self::ChirpTimes { tau0, tau3 } => vec![
                ("mass-coordinates".into(), "tau0-tau3".into()),
                ("tau0-axis".into(), tau0.describe()),
                ("tau3-axis".into(), tau3.describe()),
            ],
        }
    }
}

/// A grid bank's definition.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    pub region: Region,
    pub masses: MassAxes,
    pub spin1z: Axis,
    pub spin2z: Axis,
}

impl GridSpec {
    /// The grid's templates in the region, in grid order.
    pub fn templates(&self, f_lower_hz: f64) -> Result<Vec<Template>, BankError> {
        self.region.validate()?;
        let s1 = self.spin1z.values()?;
        let s2 = self.spin2z.values()?;
        let n_mass = match self.masses {
            MassAxes::ComponentMasses { mass1: a, mass2: b }
            | MassAxes::ChirpMassEta { mchirp: a, eta: b }
            | MassAxes::ChirpTimes { tau0: a, tau3: b } => a.n_points()? as u128 * b.n_points()? as u128,
        };
        crate::input::check_memory(
            format_args!("a grid of up to {n_mass} mass points × {} × {} spins", s1.len(), s2.len()),
            n_mass * s1.len() as u128 * s2.len() as u128,
            std::mem::size_of::<Template>() as u64,
            "; use fewer points per axis",
        )?;
        let mut out = Vec::new();
        for (m1, m2) in self.masses.mass_points(f_lower_hz)? {
            if !self.region.masses_allowed(m1, m2) {
                continue;
            }
            let (r1, r2) = self.region.spin_intervals(m1, m2);
            for &a in &s1 {
                if !r1.contains(a) {
                    continue;
                }
                for &b in &s2 {
                    if r2.contains(b) {
                        out.push(Template::new(m1, m2, a, b));
                    }
                }
            }
        }
        Ok(out)
    }

    /// The bank (builder `grid`).
    pub fn build(&self, settings: &MatchSettings) -> Result<Bank, BankError> {
        settings.validate()?;
        let templates = self.templates(settings.f_lower_hz)?;
        let mut a = region_arguments(&self.region);
        a.extend(settings_arguments(settings));
        a.extend(self.masses.arguments());
        a.push(("spin1z-axis".into(), self.spin1z.describe()));
        a.push(("spin2z-axis".into(), self.spin2z.describe()));
        Ok(Bank::new(settings.clone(), self.region.clone(), Builder::new("grid", a), None, None, templates))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_values() {
        assert_eq!(Axis::count(-0.5, 0.5, 5).values().unwrap(), vec![-0.5, -0.25, 0.0, 0.25, 0.5]);
        assert_eq!(Axis::count(-0.3, 0.3, 3).values().unwrap()[1], 0.0);
        assert_eq!(Axis::count(1.0, 3.0, 1).values().unwrap(), vec![2.0]);
        assert_eq!(Axis::step(1.0, 2.0, 0.25).values().unwrap(), vec![1.0, 1.25, 1.5, 1.75, 2.0]);
        assert_eq!(Axis::step(1.0, 2.0, 0.3).values().unwrap().len(), 4);
        assert!(Axis::count(1.0, 0.0, 3).values().is_err());
        assert!(Axis::step(0.0, 1.0, 0.0).values().is_err());
    }
}
