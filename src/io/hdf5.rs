//! HDF5 helpers shared by the bank and injection file formats (feature `hdf5`). Errors are plain
//! messages; each format wraps them in its own error type with the file's path.

use h5::types::{FixedAscii, FixedUnicode, TypeDescriptor, VarLenAscii, VarLenUnicode};
use hdf5_metno as h5;

/// A variable-length UTF-8 HDF5 string.
pub(crate) fn vlen(s: &str) -> Result<VarLenUnicode, String> {
    s.parse::<VarLenUnicode>().map_err(|e| format!("string '{s}': {e}"))
}

/// The strings of a dataset or attribute of any HDF5 string type (variable or fixed length,
/// ASCII or UTF-8), with trailing NULs and blanks trimmed; `what` names it in the message.
pub(crate) fn read_strings(c: &h5::Container, what: &str) -> Result<Vec<String>, String> {
    let e = |x: h5::Error| format!("{what}: {x}");
    let desc = c.dtype().map_err(e)?.to_descriptor().map_err(e)?;
    let trim = |s: &str| s.trim_end_matches('\0').trim().to_string();
    Ok(match desc {
        TypeDescriptor::VarLenUnicode => {
            c.read_raw::<VarLenUnicode>().map_err(e)?.iter().map(|s| trim(s.as_str())).collect()
        }
        TypeDescriptor::VarLenAscii => {
            c.read_raw::<VarLenAscii>().map_err(e)?.iter().map(|s| trim(s.as_str())).collect()
        }
        TypeDescriptor::FixedAscii(n) if n <= 256 => {
            c.read_raw::<FixedAscii<256>>().map_err(e)?.iter().map(|s| trim(s.as_str())).collect()
        }
        TypeDescriptor::FixedUnicode(n) if n <= 256 => {
            c.read_raw::<FixedUnicode<256>>().map_err(e)?.iter().map(|s| trim(s.as_str())).collect()
        }
        other => return Err(format!("{what}: expected strings, found {other:?}")),
    })
}
