//! HDF5 template banks (cargo feature `hdf5`, through the `hdf5-metno` crate and the system
//! libhdf5).
//!
//! **Written** in PyCBC's layout (`pycbc.waveform.bank.TemplateBank.write_to_hdf`): one dataset per
//! parameter at the root — `mass1`, `mass2`, `spin1z`, `spin2z`, `f_lower` (float64),
//! `approximant` (variable-length UTF-8 strings), `template_hash` (int64, PyCBC's hash, see
//! [`super::hash`]) — and the root attribute `parameters` listing those names. fitfactor adds the
//! root attribute `fitfactor_bank`: the bank's settings and provenance as JSON (its parameter table
//! left empty), so that importing the file gives back the identical bank.
//!
//! **Read**: that layout as PyCBC or h5py writes it, and sbank's HDF5 output (float32 `mass1`,
//! `mass2`, `spin1z`, `spin2z`, `template_duration`, `f_lower` and fixed-length `approximant`
//! strings, `parameters` as fixed-length byte strings; `empty_file` for an empty bank). Floats of
//! any width are converted to f64 by libhdf5; strings may be fixed- or variable-length, ASCII or
//! UTF-8.

use std::path::Path;

use h5::types::VarLenUnicode;
use hdf5_metno as h5;

use super::format::{approximant_name, ImportedTable};
use super::hash::template_hash;
use super::{Bank, BankError};

/// Name of the root attribute that carries fitfactor's bank metadata.
pub const METADATA_ATTR: &str = "fitfactor_bank";

fn err(path: &Path, what: impl std::fmt::Display) -> BankError {
    BankError::Import { path: path.display().to_string(), message: what.to_string() }
}

fn vlen(s: &str, path: &Path) -> Result<VarLenUnicode, BankError> {
    crate::io::hdf5::vlen(s).map_err(|m| err(path, m))
}

/// Write a bank in PyCBC's HDF5 layout (replacing the file; written beside it and renamed).
pub fn write_pycbc(bank: &Bank, path: &Path) -> Result<(), BankError> {
    let tmp = crate::io::output::temporary_path(path);
    write_to(bank, &tmp).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })?;
    crate::io::output::commit_temporary(&tmp, path)?;
    Ok(())
}

fn write_to(bank: &Bank, path: &Path) -> Result<(), BankError> {
    let e = |x: h5::Error| err(path, x);
    let f = h5::File::create(path).map_err(e)?;
    let t = &bank.templates;
    let col = |g: fn(&super::Template) -> f64| t.iter().map(g).collect::<Vec<f64>>();
    let n = t.len();
    for (name, data) in [
        ("mass1", col(|t| t.mass1)),
        ("mass2", col(|t| t.mass2)),
        ("spin1z", col(|t| t.spin1z)),
        ("spin2z", col(|t| t.spin2z)),
        ("f_lower", vec![bank.settings.f_lower_hz; n]),
    ] {
        f.new_dataset_builder().with_data(&data).create(name).map_err(e)?;
    }
    let approximant = vlen(bank.settings.approximant.name(), path)?;
    f.new_dataset_builder().with_data(&vec![approximant; n]).create("approximant").map_err(e)?;
    let hashes: Vec<i64> = t.iter().map(template_hash).collect();
    f.new_dataset_builder().with_data(&hashes).create("template_hash").map_err(e)?;
    let names = ["mass1", "mass2", "spin1z", "spin2z", "f_lower", "approximant", "template_hash"];
    let names: Vec<VarLenUnicode> = names.iter().map(|s| vlen(s, path)).collect::<Result<_, _>>()?;
    f.new_attr_builder().with_data(&names).create("parameters").map_err(e)?;
    let mut meta = bank.clone();
    meta.templates.clear();
    let json = serde_json::to_string(&meta).map_err(|x| err(path, x))?;
    let attr = f.new_attr_builder().empty::<VarLenUnicode>().create(METADATA_ATTR).map_err(e)?;
    attr.write_scalar(&vlen(&json, path)?).map_err(e)?;
    f.close().map_err(e)?;
    Ok(())
}

fn read_strings(c: &h5::Container, path: &Path, what: &str) -> Result<Vec<String>, BankError> {
    crate::io::hdf5::read_strings(c, what).map_err(|m| err(path, m))
}

fn read_floats(f: &h5::File, name: &str, n: Option<usize>, path: &Path) -> Result<Option<Vec<f64>>, BankError> {
    if !f.link_exists(name) {
        return Ok(None);
    }
    let ds = f.dataset(name).map_err(|x| err(path, format!("{name}: {x}")))?;
    let v: Vec<f64> = ds.read_raw::<f64>().map_err(|x| err(path, format!("{name}: {x}")))?;
    if let Some(n) = n {
        if v.len() != n {
            return Err(err(path, format!("{name} has {} values, mass1 has {n}", v.len())));
        }
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(err(path, format!("{name}[{i}] = {} is not finite", v[i])));
    }
    Ok(Some(v))
}

/// Read a PyCBC- or sbank-layout HDF5 bank.
pub fn read(path: &Path) -> Result<ImportedTable, BankError> {
    let f = h5::File::open(path).map_err(|x| err(path, format!("not a readable HDF5 file: {x}")))?;
    let attrs = f.attr_names().map_err(|x| err(path, x))?;
    if attrs.iter().any(|a| a == "empty_file") {
        return Err(err(path, "the bank is empty (sbank's empty_file attribute)"));
    }
    let mass1 = read_floats(&f, "mass1", None, path)?.ok_or_else(|| err(path, "no mass1 dataset"))?;
    let n = mass1.len();
    if n == 0 {
        return Err(err(path, "no templates"));
    }
    let mass2 = read_floats(&f, "mass2", Some(n), path)?.ok_or_else(|| err(path, "no mass2 dataset"))?;
    let spin1z = read_floats(&f, "spin1z", Some(n), path)?.unwrap_or_else(|| vec![0.0; n]);
    let spin2z = read_floats(&f, "spin2z", Some(n), path)?.unwrap_or_else(|| vec![0.0; n]);
    let f_lower = read_floats(&f, "f_lower", Some(n), path)?;
    if let Some((i, v)) = f_lower.iter().flatten().enumerate().find(|(_, v)| !(**v > 0.0)) {
        return Err(err(path, format!("f_lower[{i}] = {v} Hz is not positive")));
    }
    let approximant = if f.link_exists("approximant") {
        let ds = f.dataset("approximant").map_err(|x| err(path, x))?;
        let names = read_strings(&ds, path, "approximant")?;
        names.iter().map(|s| approximant_name(s)).collect::<Vec<_>>()
    } else {
        Vec::new()
    };
    let template_hash = if f.link_exists("template_hash") {
        let ds = f.dataset("template_hash").map_err(|x| err(path, x))?;
        Some(ds.read_raw::<i64>().map_err(|x| err(path, format!("template_hash: {x}")))?)
    } else {
        None
    };
    let metadata = if attrs.iter().any(|a| a == METADATA_ATTR) {
        let a = f.attr(METADATA_ATTR).map_err(|x| err(path, x))?;
        let json: VarLenUnicode = a.read_scalar().map_err(|x| err(path, format!("{METADATA_ATTR}: {x}")))?;
        let bank: Bank = serde_json::from_str(json.as_str()).map_err(|x| err(path, format!("{METADATA_ATTR}: {x}")))?;
        Some(bank)
    } else {
        None
    };
    let sbank = f.link_exists("template_duration") && !f.link_exists("template_hash");
    let templates = (0..n).map(|i| super::Template::new(mass1[i], mass2[i], spin1z[i], spin2z[i])).collect();
    Ok(ImportedTable {
        templates,
        f_lower_per_template_hz: f_lower.unwrap_or_default(),
        approximant_per_template: approximant,
        metadata,
        template_hash,
        source_format: if sbank { "sbank HDF5".into() } else { "PyCBC HDF5".into() },
    })
}
