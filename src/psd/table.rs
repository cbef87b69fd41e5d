//! Tabulated PSDs: the shipped design curves and two-column PSD/ASD text files.
//!
//! File format (what LIGO tools read and write, e.g. LAL's `XLALSimNoisePSDFromFile` and PyCBC's
//! `from_txt`): one row per frequency, two whitespace- or comma-separated numbers `f value`, in
//! strictly increasing f; lines starting with `#` or `%` and blank lines are ignored. `value` is
//! S_n(f) in 1/Hz, or the ASD √S_n in 1/√Hz when read as an ASD.

use super::PsdModel;
use crate::error::PsdError;

/// How a table is interpolated between its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Interpolation {
    /// Linear in (ln f, ln S): the default for user files (straight lines on a log-log plot).
    LogLog,
    /// Linear in ln ASD against linear f, with LAL's row search: exactly what
    /// `XLALSimNoisePSDFromFile` does (docs/equations.md §2.2), so the shipped T0900288
    /// table reproduces `XLALSimNoisePSDaLIGOZeroDetHighPowerGWINC` bit for bit.
    LalLinearFrequencyLogAsd,
}

/// A PSD table: rows (f_i, S_i) with f strictly increasing and S > 0.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedPsd {
    name: String,
    f_hz: Vec<f64>,
    /// ln ASD_i = ½ ln S_i.
    ln_asd: Vec<f64>,
    /// ln f_i (for log-log interpolation).
    ln_f: Vec<f64>,
    interpolation: Interpolation,
}

impl TabulatedPsd {
    /// Parse a two-column text table. `is_asd`: the second column is the ASD (1/√Hz), else the PSD
    /// (1/Hz). `source_name` names the table in error messages (e.g. its path).
    pub fn parse(text: &str, source_name: &str, is_asd: bool, interpolation: Interpolation) -> Result<Self, PsdError> {
        let malformed =
            |line: usize, message: String| PsdError::Malformed { source_name: source_name.to_string(), line, message };
        let mut f_hz = Vec::new();
        let mut ln_asd = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') || line.starts_with('%') {
                continue;
            }
            let fields: Vec<&str> =
                line.split(|c: char| c.is_whitespace() || c == ',').filter(|s| !s.is_empty()).collect();
            if fields.len() != 2 {
                return Err(malformed(
                    line_no,
                    format!("expected 2 columns (f value), found {}: '{line}'", fields.len()),
                ));
            }
            let parse = |s: &str, what: &str| -> Result<f64, PsdError> {
                s.parse::<f64>().map_err(|_| malformed(line_no, format!("{what} '{s}' is not a number")))
            };
            let f = parse(fields[0], "frequency")?;
            let v = parse(fields[1], if is_asd { "ASD" } else { "PSD" })?;
            if !f.is_finite() || !v.is_finite() {
                return Err(malformed(line_no, format!("non-finite value in '{line}'")));
            }
            if f < 0.0 {
                return Err(malformed(line_no, format!("negative frequency {f} Hz")));
            }
            if v <= 0.0 {
                return Err(malformed(line_no, format!("{} {v} is not positive", if is_asd { "ASD" } else { "PSD" })));
            }
            if let Some(&prev) = f_hz.last() {
                if f == prev {
                    return Err(malformed(line_no, format!("repeated frequency {f} Hz")));
                }
                if f < prev {
                    return Err(malformed(
                        line_no,
                        format!("frequency {f} Hz is below the previous row's {prev} Hz (rows must increase)"),
                    ));
                }
            }
            f_hz.push(f);
            ln_asd.push(if is_asd { v.ln() } else { 0.5 * v.ln() });
        }
        if f_hz.len() < 2 {
            return Err(PsdError::Empty { source_name: source_name.to_string() });
        }
        if interpolation == Interpolation::LogLog && f_hz[0] <= 0.0 {
            // ln 0: drop a leading DC row, which log-log interpolation cannot use.
            f_hz.remove(0);
            ln_asd.remove(0);
            if f_hz.len() < 2 {
                return Err(PsdError::Empty { source_name: source_name.to_string() });
            }
        }
        let ln_f = f_hz.iter().map(|f| f.ln()).collect();
        Ok(Self { name: source_name.to_string(), f_hz, ln_asd, ln_f, interpolation })
    }

    /// Read a two-column file from disk.
    pub fn from_file(path: &std::path::Path, is_asd: bool, interpolation: Interpolation) -> Result<Self, PsdError> {
        let text = crate::io::read_input_text(path)
            .map_err(|e| PsdError::Io { path: path.display().to_string(), message: e.to_string() })?;
        Self::parse(&text, &path.display().to_string(), is_asd, interpolation)
    }

    pub fn n_rows(&self) -> usize {
        self.f_hz.len()
    }

    /// Interpolation rule in use.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    fn ln_asd_at(&self, f_hz: f64) -> f64 {
        let n = self.f_hz.len();
        match self.interpolation {
            Interpolation::LalLinearFrequencyLogAsd => {
                // First row i ≥ 1 with f_i ≥ f; beyond the end use i = n − 1 (docs/equations.md §2.2).
                let i = self.f_hz[1..].partition_point(|&fi| fi < f_hz) + 1;
                let i = i.min(n - 1);
                let x = (self.f_hz[i] - f_hz) / (self.f_hz[i] - self.f_hz[i - 1]);
                x * self.ln_asd[i - 1] + (1.0 - x) * self.ln_asd[i]
            }
            Interpolation::LogLog => {
                let lf = f_hz.ln();
                let i = self.ln_f[1..].partition_point(|&l| l < lf) + 1;
                let i = i.min(n - 1);
                let x = (self.ln_f[i] - lf) / (self.ln_f[i] - self.ln_f[i - 1]);
                x * self.ln_asd[i - 1] + (1.0 - x) * self.ln_asd[i]
            }
        }
    }
}

impl PsdModel for TabulatedPsd {
    fn name(&self) -> String {
        self.name.clone()
    }
    /// [f_0, f_last] for log-log tables. For LAL-interpolated tables [f_1, f_last]: LAL's row
    /// search never uses row 0 and extrapolates below f_1 from rows 1 and 2 (measured against LAL,
    /// tests/fixtures/psd_lal.json `mid_interpolation_note`), so only f ≥ f_1 agrees with both the
    /// table and LAL.
    fn frequency_range_hz(&self) -> (f64, f64) {
        let first = match self.interpolation {
            Interpolation::LogLog => self.f_hz[0],
            Interpolation::LalLinearFrequencyLogAsd => self.f_hz[1],
        };
        (first, *self.f_hz.last().expect("≥ 2 rows"))
    }
    fn psd_unchecked(&self, f_hz: f64) -> f64 {
        (2.0 * self.ln_asd_at(f_hz)).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err_line(text: &str) -> usize {
        match TabulatedPsd::parse(text, "t.txt", false, Interpolation::LogLog) {
            Err(PsdError::Malformed { line, .. }) => line,
            other => panic!("expected Malformed, got {other:?}"),
        }
    }

    #[test]
    fn malformed_files_name_the_line() {
        assert_eq!(err_line("# c\n10 1e-46\n20 abc\n"), 3);
        assert_eq!(err_line("10 1e-46\n20 1e-46\n20 2e-46\n"), 3);
        assert_eq!(err_line("10 1e-46\n30 1e-46\n20 2e-46\n"), 3);
        assert_eq!(err_line("10 1e-46\n20 -1e-46\n"), 2);
        assert_eq!(err_line("10 1e-46\n20 0\n"), 2);
        assert_eq!(err_line("10 1e-46\n20 NaN\n"), 2);
        assert_eq!(err_line("10 1e-46\n20 1e-46 3\n"), 2);
        assert_eq!(err_line("10 1e-46\n20\n"), 2);
        assert!(matches!(
            TabulatedPsd::parse("# nothing\n", "t.txt", false, Interpolation::LogLog),
            Err(PsdError::Empty { .. })
        ));
    }

    #[test]
    fn log_log_is_exact_on_power_laws() {
        // S = 1e-46 (f/100)^-3 is a straight line in log-log.
        let text: String =
            (1..=50).map(|i| format!("{} {:e}\n", 10.0 * i as f64, 1e-46 * (0.1 * i as f64).powi(-3))).collect();
        let t = TabulatedPsd::parse(&text, "pl", false, Interpolation::LogLog).unwrap();
        for f in [10.0, 13.7, 55.5, 233.3, 499.0, 500.0] {
            let want = 1e-46 * (f / 100.0_f64).powi(-3);
            assert!((t.psd_unchecked(f) / want - 1.0).abs() < 1e-12, "{f}");
        }
    }

    #[test]
    fn asd_columns_are_squared() {
        let a = TabulatedPsd::parse("10 2e-23\n20 3e-23\n", "a", true, Interpolation::LogLog).unwrap();
        assert!((a.psd_unchecked(10.0) / 4e-46 - 1.0).abs() < 1e-12);
        assert!((a.psd_unchecked(20.0) / 9e-46 - 1.0).abs() < 1e-12);
    }
}
