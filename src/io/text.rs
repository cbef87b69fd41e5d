//! Whitespace-separated text columns, the format LIGO tools exchange (`t h`, `f S_n`, …).

use std::io::Write;
use std::path::Path;

use crate::error::FormatError;
use crate::series::TimeSeries;

/// Read numeric columns from a text file: `#`/`%` comment lines and blank lines are skipped, every
/// other line must hold at least `min_columns` numbers.
pub fn read_columns(path: &Path, min_columns: usize) -> Result<Vec<Vec<f64>>, FormatError> {
    let p = path.display().to_string();
    let text = super::read_input_text(path)?;
    let mut rows = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with('%') {
            continue;
        }
        let mut row = Vec::new();
        for field in line.split(|c: char| c.is_whitespace() || c == ',').filter(|s| !s.is_empty()) {
            let v: f64 = field.parse().map_err(|_| FormatError::Malformed {
                path: p.clone(),
                line: i + 1,
                message: format!("'{field}' is not a number"),
            })?;
            if !v.is_finite() {
                return Err(FormatError::Malformed {
                    path: p.clone(),
                    line: i + 1,
                    message: format!("non-finite value '{field}'"),
                });
            }
            row.push(v);
        }
        if row.len() < min_columns {
            return Err(FormatError::Malformed {
                path: p.clone(),
                line: i + 1,
                message: format!("expected at least {min_columns} columns, found {}", row.len()),
            });
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Read a time series from columns `t value…`: time in s in column 0, the strain in `column`.
/// The times must be uniformly spaced (to 1e-6 of a step).
pub fn read_time_series(path: &Path, column: usize) -> Result<TimeSeries, FormatError> {
    let p = path.display().to_string();
    let rows = read_columns(path, column + 1)?;
    if rows.len() < 2 {
        return Err(FormatError::Invalid { path: p, message: "fewer than two samples".into() });
    }
    let dt = rows[1][0] - rows[0][0];
    if !(dt > 0.0) {
        return Err(FormatError::Invalid { path: p, message: format!("times must increase (step {dt} s)") });
    }
    for (j, r) in rows.iter().enumerate() {
        let expected = rows[0][0] + j as f64 * dt;
        if (r[0] - expected).abs() > 1e-6 * dt {
            return Err(FormatError::Invalid {
                path: p,
                message: format!(
                    "sample {j} at t = {} s breaks the uniform spacing {dt} s (expected {expected} s)",
                    r[0]
                ),
            });
        }
    }
    let data = rows.iter().map(|r| r[column]).collect();
    TimeSeries::new(data, dt, rows[0][0]).map_err(|e| FormatError::Invalid { path: p, message: e.to_string() })
}

/// Write rows of numbers as text columns (17 significant digits, so values round-trip), with an
/// optional `#` header line, to a file (atomically) or, with `None`, to standard output.
pub fn write_columns(
    path: Option<&Path>,
    header: &str,
    rows: impl Iterator<Item = Vec<f64>>,
) -> Result<(), FormatError> {
    let name = path.map(|p| p.display().to_string()).unwrap_or_else(|| "<stdout>".into());
    let io = |source| FormatError::Io { path: name.clone(), source };
    let write_all = |out: &mut dyn Write| -> std::io::Result<()> {
        if !header.is_empty() {
            writeln!(out, "# {header}")?;
        }
        for row in rows {
            let line: Vec<String> = row.iter().map(|v| format!("{v:.16e}")).collect();
            writeln!(out, "{}", line.join(" "))?;
        }
        out.flush()
    };
    match path {
        Some(p) => {
            let mut f = super::output::AtomicFile::create(p)?;
            write_all(&mut f).map_err(io)?;
            f.commit()
        }
        None => write_all(&mut std::io::BufWriter::new(std::io::stdout().lock())).map_err(io),
    }
}
