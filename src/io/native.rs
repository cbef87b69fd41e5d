//! fitfactor's native binary files (banks, injection sets, checkpoints, results): one container
//! format with a versioned header, so the payload encoding can change without breaking old files.
//!
//! Layout (all integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `FITFACTR` |
//! | 2 | container version (this module's layout; currently 1) |
//! | 2 | payload encoding (1 = bincode 2 standard configuration over serde) |
//! | 16 | file kind, ASCII, zero-padded (e.g. `bank`, `injections`) |
//! | 4 | kind-specific schema version |
//! | 8 | payload length in bytes |
//! | 4 | CRC-32 (IEEE) of the payload |
//! | n | payload |
//!
//! Files are written atomically (temporary file, fsync, rename). A truncated, corrupted, foreign or
//! wrong-version file is refused with a message that says which.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::FormatError;

const MAGIC: &[u8; 8] = b"FITFACTR";
const CONTAINER_VERSION: u16 = 1;
const ENCODING_BINCODE2_STANDARD: u16 = 1;
const HEADER_LEN: usize = 8 + 2 + 2 + 16 + 4 + 8 + 4;

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), bitwise-table implementation.
pub fn crc32(data: &[u8]) -> u32 {
    static TABLE: std::sync::OnceLock<[u32; 256]> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let mut t = [0u32; 256];
        for (i, e) in t.iter_mut().enumerate() {
            let mut c = i as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
            }
            *e = c;
        }
        t
    });
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc = table[((crc ^ b as u32) & 0xFF) as usize] ^ (crc >> 8);
    }
    !crc
}

/// Encode a value with the payload encoding (bincode 2, standard configuration).
pub fn encode_payload<T: Serialize>(value: &T) -> Result<Vec<u8>, String> {
    bincode::serde::encode_to_vec(value, bincode::config::standard()).map_err(|e| e.to_string())
}

/// Most bytes the decoder may claim for containers (strings, vectors) of one payload, 4 GiB: a
/// damaged (or crafted) length field is refused before anything is allocated for it. The limit
/// only guards decoding; the encoding is bincode 2's standard configuration either way.
pub const DECODE_LIMIT_BYTES: usize = 1 << 32;

/// Decode a payload written by [`encode_payload`]; trailing bytes are an error.
pub fn decode_payload<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let config = bincode::config::standard().with_limit::<DECODE_LIMIT_BYTES>();
    let (v, used): (T, usize) = bincode::serde::decode_from_slice(bytes, config).map_err(|e| e.to_string())?;
    if used != bytes.len() {
        return Err(format!("{} trailing bytes after the payload", bytes.len() - used));
    }
    Ok(v)
}

fn kind_field(kind: &str) -> [u8; 16] {
    assert!(kind.len() <= 16 && kind.is_ascii(), "file kind must be ≤ 16 ASCII bytes");
    let mut f = [0u8; 16];
    f[..kind.len()].copy_from_slice(kind.as_bytes());
    f
}

/// Serialise `value` into a complete native file image.
pub fn to_bytes<T: Serialize>(kind: &str, schema_version: u32, value: &T) -> Result<Vec<u8>, String> {
    let payload = encode_payload(value)?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&CONTAINER_VERSION.to_le_bytes());
    out.extend_from_slice(&ENCODING_BINCODE2_STANDARD.to_le_bytes());
    out.extend_from_slice(&kind_field(kind));
    out.extend_from_slice(&schema_version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// Parse a native file image, checking magic, container version, encoding, kind, schema version,
/// length and checksum.
pub fn from_bytes<T: DeserializeOwned>(
    bytes: &[u8],
    kind: &str,
    schema_version: u32,
    path_for_errors: &str,
) -> Result<T, FormatError> {
    from_bytes_of_versions(bytes, kind, &[schema_version], path_for_errors)
}

/// [`from_bytes`] for a kind whose payload type decodes every schema version in `accepted` (a
/// schema that only appended enum variants reads its predecessors' payloads unchanged).
pub fn from_bytes_of_versions<T: DeserializeOwned>(
    bytes: &[u8],
    kind: &str,
    accepted: &[u32],
    path_for_errors: &str,
) -> Result<T, FormatError> {
    from_bytes_migrating(bytes, kind, accepted, path_for_errors, |_, payload| decode_payload(payload))
}

/// [`from_bytes_of_versions`] for a kind whose payload type changed between schema versions:
/// `decode` gets the file's schema version and its checked payload, and converts an older
/// payload into the current type.
pub fn from_bytes_migrating<T>(
    bytes: &[u8],
    kind: &str,
    accepted: &[u32],
    path_for_errors: &str,
    decode: impl FnOnce(u32, &[u8]) -> Result<T, String>,
) -> Result<T, FormatError> {
    let invalid = |message: String| FormatError::Invalid { path: path_for_errors.to_string(), message };
    if bytes.len() < HEADER_LEN {
        if bytes.len() >= 8 && &bytes[..8] != MAGIC {
            return Err(invalid("not a fitfactor file (bad magic)".into()));
        }
        return Err(invalid(format!("truncated: {} bytes, shorter than the {HEADER_LEN}-byte header", bytes.len())));
    }
    if &bytes[..8] != MAGIC {
        return Err(invalid("not a fitfactor file (bad magic)".into()));
    }
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
    let container = u16_at(8);
    if container != CONTAINER_VERSION {
        return Err(invalid(format!(
            "container version {container}, this build reads version {CONTAINER_VERSION}: upgrade fitfactor"
        )));
    }
    let encoding = u16_at(10);
    if encoding != ENCODING_BINCODE2_STANDARD {
        return Err(invalid(format!("unknown payload encoding {encoding}")));
    }
    let file_kind: String = bytes[12..28].iter().take_while(|&&b| b != 0).map(|&b| b as char).collect();
    if file_kind != kind {
        return Err(invalid(format!("this is a '{file_kind}' file, expected '{kind}'")));
    }
    let version = u32::from_le_bytes(bytes[28..32].try_into().expect("4 bytes"));
    if !accepted.contains(&version) {
        let reads = accepted.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" or ");
        return Err(invalid(format!("{kind} schema version {version}, this build reads version {reads}")));
    }
    let len = u64::from_le_bytes(bytes[32..40].try_into().expect("8 bytes")) as usize;
    let crc = u32::from_le_bytes(bytes[40..44].try_into().expect("4 bytes"));
    let payload = &bytes[HEADER_LEN..];
    if payload.len() < len {
        return Err(invalid(format!("truncated: payload has {} of {len} bytes", payload.len())));
    }
    if payload.len() > len {
        return Err(invalid(format!("{} unexpected bytes after the payload", payload.len() - len)));
    }
    if crc32(payload) != crc {
        return Err(invalid("corrupted: payload checksum mismatch".into()));
    }
    decode(version, payload).map_err(|m| invalid(format!("corrupted payload: {m}")))
}

/// Write `bytes` to `path` atomically ([`super::output::write_atomic`]: a temporary file beside
/// it, fsync, rename).
pub use super::output::write_atomic;

/// Write a native file atomically.
pub fn write<T: Serialize>(path: &Path, kind: &str, schema_version: u32, value: &T) -> Result<(), FormatError> {
    let bytes = to_bytes(kind, schema_version, value)
        .map_err(|message| FormatError::Invalid { path: path.display().to_string(), message })?;
    write_atomic(path, &bytes)
}

/// Read a native file of the given kind and schema version.
pub fn read<T: DeserializeOwned>(path: &Path, kind: &str, schema_version: u32) -> Result<T, FormatError> {
    read_of_versions(path, kind, &[schema_version])
}

/// Read a native file of the given kind written with any schema version in `accepted` (see
/// [`from_bytes_of_versions`]).
pub fn read_of_versions<T: DeserializeOwned>(path: &Path, kind: &str, accepted: &[u32]) -> Result<T, FormatError> {
    let p = path.display().to_string();
    let bytes = super::read_input(path)?;
    from_bytes_of_versions(&bytes, kind, accepted, &p)
}

/// Read a native file with [`from_bytes_migrating`].
pub fn read_migrating<T>(
    path: &Path,
    kind: &str,
    accepted: &[u32],
    decode: impl FnOnce(u32, &[u8]) -> Result<T, String>,
) -> Result<T, FormatError> {
    let p = path.display().to_string();
    let bytes = super::read_input(path)?;
    from_bytes_migrating(&bytes, kind, accepted, &p, decode)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Demo {
        name: String,
        values: Vec<f64>,
    }

    fn demo() -> Demo {
        Demo { name: "bank".into(), values: vec![1.0, -2.5, f64::MIN_POSITIVE, 1e300] }
    }

    #[test]
    fn crc32_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn round_trip_is_exact() {
        let bytes = to_bytes("demo", 3, &demo()).unwrap();
        let back: Demo = from_bytes(&bytes, "demo", 3, "mem").unwrap();
        assert_eq!(back, demo());
        let dir = std::env::temp_dir().join(format!("ff-native-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("d.ffb");
        write(&p, "demo", 3, &demo()).unwrap();
        assert_eq!(read::<Demo>(&p, "demo", 3).unwrap(), demo());
        assert_eq!(std::fs::read(&p).unwrap(), bytes, "deterministic bytes");
    }

    fn refusal(bytes: &[u8], kind: &str, version: u32) -> String {
        match from_bytes::<Demo>(bytes, kind, version, "f") {
            Err(FormatError::Invalid { message, .. }) => message,
            other => panic!("expected refusal, got {other:?}"),
        }
    }

    #[test]
    fn damaged_files_are_refused_with_a_reason() {
        let good = to_bytes("demo", 3, &demo()).unwrap();
        assert!(refusal(&good[..good.len() - 3], "demo", 3).contains("truncated"));
        assert!(refusal(&good[..20], "demo", 3).contains("truncated"));
        let mut flipped = good.clone();
        *flipped.last_mut().unwrap() ^= 0x40;
        assert!(refusal(&flipped, "demo", 3).contains("checksum"));
        assert!(refusal(&good, "demo", 4).contains("schema version 3"));
        assert!(refusal(&good, "other", 3).contains("'demo' file"));
        let mut foreign = good.clone();
        foreign[0] = b'X';
        assert!(refusal(&foreign, "demo", 3).contains("magic"));
        let mut future = good;
        future[8] = 9;
        assert!(refusal(&future, "demo", 3).contains("container version 9"));
    }
}
