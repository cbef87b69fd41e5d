//! Every file format fitfactor reads or writes, in one place: two-column text series and tables
//! here; the native bincode files (with their versioned header) in [`native`].

/// FNV-1a, 64 bit (Fowler–Noll–Vo): the stable content hash that identifies inputs (banks,
/// injection sets, PSD files) in run identities, whatever their path.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// Most bytes read from an input that is not a regular file (a device or a pipe has no size to
/// check beforehand): 1 GiB.
pub const MAX_STREAM_INPUT_BYTES: u64 = 1 << 30;

/// Read a whole input file, the one way every reader does: a directory is refused, a regular file
/// larger than the machine's memory is refused before it is read, and a device or pipe is read up
/// to [`MAX_STREAM_INPUT_BYTES`] (`/dev/zero` is refused, not read forever).
pub fn read_input(path: &std::path::Path) -> Result<Vec<u8>, crate::FormatError> {
    use std::io::Read;
    let p = path.display().to_string();
    let io = |source| crate::FormatError::Io { path: p.clone(), source };
    let invalid = |message: String| crate::FormatError::Invalid { path: p.clone(), message };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(invalid("is a directory, not a file".into()));
    }
    let limit = if meta.is_file() {
        crate::input::check_memory("reading the file", meta.len() as u128, 1, "")
            .map_err(|e| invalid(e.to_string()))?;
        meta.len()
    } else {
        MAX_STREAM_INPUT_BYTES
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path).map_err(io)?.take(limit.saturating_add(1)).read_to_end(&mut bytes).map_err(io)?;
    if !meta.is_file() && bytes.len() as u64 > limit {
        return Err(invalid(format!("not a regular file, and longer than {limit} bytes: not read further")));
    }
    Ok(bytes)
}

/// [`read_input`] as UTF-8 text (a leading byte-order mark is dropped); invalid UTF-8 is refused
/// with its line.
pub fn read_input_text(path: &std::path::Path) -> Result<String, crate::FormatError> {
    text_from_bytes(path, read_input(path)?)
}

/// The text of an input already read (see [`read_input_text`]); `path` names it in errors.
pub fn text_from_bytes(path: &std::path::Path, bytes: Vec<u8>) -> Result<String, crate::FormatError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").map(<[u8]>::to_vec).unwrap_or(bytes);
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        crate::FormatError::Malformed {
            path: path.display().to_string(),
            line,
            message: format!("not UTF-8 text (byte {at})"),
        }
    })
}

/// The content hash of `bytes` as run identities record it: [`fnv1a64`] in 16 hex digits.
pub fn content_hash_hex(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a64(bytes))
}

pub mod csv;
#[cfg(feature = "hdf5")]
pub(crate) mod hdf5;
pub mod native;
pub mod output;
pub mod text;

/// An f64 as text in its shortest form that reads back to the same value (Rust's `{:?}`): every
/// number fitfactor writes to a text table.
pub fn fmt_f64(x: f64) -> String {
    format!("{x:?}")
}
