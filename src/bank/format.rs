//! Banks as CSV tables, and the conversion of any imported parameter table into a [`Bank`].
//!
//! CSV export: a header `mass1,mass2,spin1z,spin2z,f_lower,approximant,template_hash` and one row per
//! template, floats in Rust's shortest round-trip form (full f64 precision: parsing gives back the
//! same bits), the hash as PyCBC computes it ([`super::hash`]).
//!
//! CSV import: a header naming the columns (any order; `mass1` and `mass2` required, `spin1z`,
//! `spin2z` default to 0, `f_lower` and `approximant` optional, other columns ignored), then rows;
//! blank lines and lines starting with `#` are skipped.

use std::path::Path;

use super::hash::template_hash;
use super::{fmt_f64, Bank, BankError, Builder, MatchSettings, Region, Template};
use crate::error::FormatError;
use crate::io::csv::{CsvTable, CsvWriter};
use crate::waveform::Approximant;

/// The CSV columns fitfactor writes.
pub const CSV_HEADER: &str = "mass1,mass2,spin1z,spin2z,f_lower,approximant,template_hash";

/// A parameter table read from a foreign file.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedTable {
    pub templates: Vec<Template>,
    /// Each template's f_lower in Hz, when the file has the column (else empty).
    pub f_lower_per_template_hz: Vec<f64>,
    /// Each template's approximant name as the file gives it (NUL and space padding removed),
    /// when the file has the column (else empty). Parsed where it is used, so that a name
    /// fitfactor cannot generate (PyCBC's `SPAtmplt`, `SEOBNRv4_ROM`) can still be overridden.
    pub approximant_per_template: Vec<String>,
    /// A complete fitfactor bank description stored with the table (fitfactor's own HDF5 exports);
    /// its parameter table is replaced by `templates`.
    pub metadata: Option<Bank>,
    /// The file's `template_hash` column, when it has one.
    pub template_hash: Option<Vec<i64>>,
    /// What was read, e.g. "CSV", "PyCBC HDF5".
    pub source_format: String,
}

impl ImportedTable {
    /// The templates' common f_lower in Hz (`None` without the column); an error naming the
    /// spread when templates differ.
    pub fn common_f_lower_hz(&self, path: &str) -> Result<Option<f64>, BankError> {
        common_value(&self.f_lower_per_template_hz, "f_lower", path)
    }

    /// The templates' common approximant (`None` without the column); an error naming the
    /// spread when templates differ.
    pub fn common_approximant(&self, path: &str) -> Result<Option<Approximant>, BankError> {
        common_value(&self.approximant_per_template, "approximant", path)?
            .map(|name| parse_approximant(&name, path))
            .transpose()
    }
}

/// Overrides and defaults for [`bank_from_table`].
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// Match settings for tables without fitfactor metadata; its approximant and f_lower are used
    /// only when the table has none (or when `force` is set).
    pub settings: MatchSettings,
    /// Use `settings`' approximant and f_lower even where the table has its own.
    pub force: bool,
}

/// The common value of a per-template column, or an error naming the spread.
pub(crate) fn common_value<T: PartialEq + Clone + std::fmt::Debug>(
    values: &[T],
    name: &str,
    path: &str,
) -> Result<Option<T>, BankError> {
    let Some(first) = values.first() else {
        return Ok(None);
    };
    if let Some(other) = values.iter().find(|v| *v != first) {
        return Err(BankError::Import {
            path: path.to_string(),
            message: format!(
                "column {name} differs between templates ({first:?} and {other:?}); a fitfactor bank file has one \
                 {name}: override it with the command-line option (`fitfactor scan` reads such a bank as it is, \
                 each template with its own {name})"
            ),
        });
    }
    Ok(Some(first.clone()))
}

/// An approximant name as stored in bank files, without the NUL or space padding.
pub(crate) fn approximant_name(s: &str) -> String {
    s.trim_matches(|c: char| c == '\0' || c.is_whitespace()).to_string()
}

/// Parse an approximant name as stored in bank files (bytes may be NUL- or space-padded).
pub(crate) fn parse_approximant(s: &str, path: &str) -> Result<Approximant, BankError> {
    approximant_name(s)
        .parse::<Approximant>()
        .map_err(|e| BankError::Import { path: path.to_string(), message: e.to_string() })
}

/// The bank of an imported table: the stored fitfactor metadata when present (and `force` is not
/// set), otherwise `options.settings` with the table's approximant and f_lower, the bounding box of
/// the templates as region, and builder `import`.
pub fn bank_from_table(table: ImportedTable, options: &ImportOptions, source_name: &str) -> Result<Bank, BankError> {
    if let (Some(mut bank), false) = (table.metadata.clone(), options.force) {
        bank.templates = table.templates;
        return Ok(bank);
    }
    let mut settings = options.settings.clone();
    if !options.force {
        if let Some(a) = table.common_approximant(source_name)? {
            settings.approximant = a;
        }
        if let Some(f) = table.common_f_lower_hz(source_name)? {
            settings.f_lower_hz = f;
        }
    }
    settings.validate()?;
    let region = Region::bounding(&table.templates)
        .ok_or_else(|| BankError::Import { path: source_name.to_string(), message: "no templates".into() })?;
    let mut args =
        vec![("source".to_string(), source_name.to_string()), ("format".into(), table.source_format.clone())];
    args.extend(super::settings_arguments(&settings));
    Ok(Bank::new(settings, region, Builder::new("import", args), None, None, table.templates))
}

/// The CSV text of a bank.
pub fn to_csv(bank: &Bank) -> String {
    let header: Vec<&str> = CSV_HEADER.split(',').collect();
    let mut w = CsvWriter::new::<&str>(&[], &header);
    let f_lower = fmt_f64(bank.settings.f_lower_hz);
    let approximant = bank.settings.approximant.name();
    for t in &bank.templates {
        w.row([
            fmt_f64(t.mass1),
            fmt_f64(t.mass2),
            fmt_f64(t.spin1z),
            fmt_f64(t.spin2z),
            f_lower.clone(),
            approximant.to_string(),
            template_hash(t).to_string(),
        ]);
    }
    w.into_string()
}

/// Write a bank as CSV (atomically).
pub fn write_csv(bank: &Bank, path: &Path) -> Result<(), BankError> {
    crate::io::native::write_atomic(path, to_csv(bank).as_bytes())?;
    Ok(())
}

/// Parse CSV text (see the module documentation).
pub fn parse_csv(text: &str, path: &str) -> Result<ImportedTable, BankError> {
    let bad = |line: usize, message: String| BankError::Import { path: format!("{path}, line {line}"), message };
    let table = CsvTable::parse(text, path).map_err(|e| match e {
        FormatError::Malformed { line, message, .. } => bad(line, message),
        other => BankError::Import { path: path.to_string(), message: other.to_string() },
    })?;
    let hline = table.header_line;
    let cols = &table.header;
    if let Some((i, c)) = cols.iter().enumerate().find(|(i, c)| cols[..*i].contains(c)) {
        return Err(bad(hline, format!("column '{c}' appears twice (column {} repeats an earlier one)", i + 1)));
    }
    let col = |name: &str| table.column(name);
    let (Some(i_m1), Some(i_m2)) = (col("mass1"), col("mass2")) else {
        let header = cols.join(",");
        let shown: String = header.chars().take(200).collect();
        let more = if header.chars().count() > 200 { "…" } else { "" };
        return Err(bad(hline, format!("the header must name columns mass1 and mass2 (got '{shown}{more}')")));
    };
    let (i_s1, i_s2, i_fl, i_ap) = (col("spin1z"), col("spin2z"), col("f_lower"), col("approximant"));
    let i_hash = col("template_hash");
    let mut hashes = Vec::new();
    let mut templates = Vec::new();
    let mut f_lowers = Vec::new();
    let mut approximants = Vec::new();
    for (line, fields) in &table.records {
        let i = line - 1;
        if fields.len() != cols.len() {
            return Err(bad(i + 1, format!("{} fields, the header has {}", fields.len(), cols.len())));
        }
        let num = |j: Option<usize>, name: &str| -> Result<f64, BankError> {
            match j {
                None => Ok(0.0),
                Some(j) => {
                    let v: f64 = fields[j]
                        .parse()
                        .map_err(|_| bad(i + 1, format!("{name} = '{}' is not a number", fields[j])))?;
                    if v.is_finite() {
                        Ok(v)
                    } else {
                        Err(bad(i + 1, format!("{name} = {v} is not finite")))
                    }
                }
            }
        };
        let t = Template::new(
            num(Some(i_m1), "mass1")?,
            num(Some(i_m2), "mass2")?,
            num(i_s1, "spin1z")?,
            num(i_s2, "spin2z")?,
        );
        t.validate().map_err(|e| bad(i + 1, e.to_string()))?;
        templates.push(t);
        if i_fl.is_some() {
            let f = num(i_fl, "f_lower")?;
            if !(f > 0.0) {
                return Err(bad(i + 1, format!("f_lower = {f}: must be positive (Hz)")));
            }
            f_lowers.push(f);
        }
        if let Some(j) = i_ap {
            approximants.push(approximant_name(&fields[j]));
        }
        if let Some(j) = i_hash {
            hashes.push(fields[j].parse::<i64>().map_err(|_| bad(i + 1, format!("template_hash = '{}'", fields[j])))?);
        }
    }
    if templates.is_empty() {
        return Err(bad(hline, "no template rows".into()));
    }
    Ok(ImportedTable {
        templates,
        f_lower_per_template_hz: f_lowers,
        approximant_per_template: approximants,
        metadata: None,
        template_hash: i_hash.map(|_| hashes),
        source_format: "CSV".into(),
    })
}

/// Read a CSV bank table.
pub fn read_csv(path: &Path) -> Result<ImportedTable, BankError> {
    let text = crate::io::read_input_text(path)?;
    parse_csv(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bank::Interval;

    #[test]
    fn csv_round_trip_is_exact() {
        let templates =
            vec![Template::new(10.1 / 3.0, 1.0 + 1e-15, -0.1, 0.7 / 3.0), Template::new(7.0, 6.5, 0.0, 0.0)];
        let region = Region::bounding(&templates).unwrap();
        let settings = MatchSettings::new(Approximant::IMRPhenomD, 15.0);
        let bank = Bank::new(settings.clone(), region, Builder::new("test", vec![]), None, None, templates.clone());
        let text = to_csv(&bank);
        assert!(text.starts_with(CSV_HEADER));
        let table = parse_csv(&text, "mem").unwrap();
        assert_eq!(table.templates, templates);
        assert_eq!(table.common_f_lower_hz("mem").unwrap(), Some(15.0));
        assert_eq!(table.common_approximant("mem").unwrap(), Some(Approximant::IMRPhenomD));
        let e = parse_csv("mass1,mass2\n1,x\n", "f").unwrap_err();
        assert!(e.to_string().contains("line 2") && e.to_string().contains("mass2 = 'x'"), "{e}");
        let e = parse_csv("mass1,spin1z\n1,0\n", "f").unwrap_err();
        assert!(e.to_string().contains("mass1 and mass2"), "{e}");
        let mixed = parse_csv("mass1,mass2,f_lower\n2,1,15\n2,1,20\n", "f").unwrap();
        assert_eq!(mixed.f_lower_per_template_hz, vec![15.0, 20.0]);
        let e = bank_from_table(mixed, &ImportOptions { settings: settings.clone(), force: false }, "f").unwrap_err();
        assert!(e.to_string().contains("f_lower differs"), "{e}");
        let t = parse_csv("# comment\nmass2,mass1\n\n1.5,2.5\n", "f").unwrap();
        assert_eq!(t.templates, vec![Template::new(2.5, 1.5, 0.0, 0.0)]);
        let b = bank_from_table(t, &ImportOptions { settings, force: false }, "f").unwrap();
        assert_eq!(b.region.mass1, Interval::new(2.5, 2.5));
        assert_eq!(b.builder.name, "import");
    }
}
