//! The scan checkpoint: an append-only log of length-prefixed, checksummed records, so finished
//! work survives any interruption (SIGKILL included) and a damaged tail is detected and redone.
//!
//! Layout: the native container header (kind `scan-ckpt`) holding the run's identity, then records
//! `[u32 payload length][u32 CRC-32 of payload][payload]`, little-endian, each payload one
//! bincode-encoded value. Every append is flushed and fsynced before the next injection is
//! reported done.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::FormatError;
use crate::io::native;

const KIND: &str = "scan-ckpt";
const SCHEMA: u32 = 1;

/// An open checkpoint log.
pub struct CheckpointLog {
    path: PathBuf,
    file: File,
}

/// What [`CheckpointLog::open`] found in an existing log.
pub struct Recovered<T> {
    pub records: Vec<T>,
    /// Bytes of a damaged or partial tail that were cut off (0 for a clean log).
    pub truncated_bytes: u64,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> FormatError + '_ {
    move |source| FormatError::Io { path: path.display().to_string(), source }
}

impl CheckpointLog {
    /// Create a fresh log whose header holds `identity` (replacing any existing file).
    pub fn create<I: Serialize>(path: &Path, identity: &I) -> Result<Self, FormatError> {
        let header = native::to_bytes(KIND, SCHEMA, identity)
            .map_err(|message| FormatError::Invalid { path: path.display().to_string(), message })?;
        let mut bytes = (header.len() as u64).to_le_bytes().to_vec();
        bytes.extend_from_slice(&header);
        native::write_atomic(path, &bytes)?;
        let file = OpenOptions::new().append(true).open(path).map_err(io_err(path))?;
        Ok(Self { path: path.to_path_buf(), file })
    }

    /// Open an existing log: check that its identity equals `identity`, read every intact record,
    /// and cut off a damaged tail (which is then redone by the caller).
    pub fn open<I, T>(path: &Path, identity: &I) -> Result<(Self, Recovered<T>), FormatError>
    where
        I: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug,
        T: DeserializeOwned,
    {
        let p = path.display().to_string();
        let mut f = OpenOptions::new().read(true).write(true).open(path).map_err(io_err(path))?;
        let mut all = Vec::new();
        f.read_to_end(&mut all).map_err(io_err(path))?;
        if all.len() < 8 {
            return Err(FormatError::Invalid { path: p, message: "checkpoint header truncated".into() });
        }
        let hlen = u64::from_le_bytes(all[..8].try_into().expect("8 bytes")) as usize;
        if all.len() < 8 + hlen {
            return Err(FormatError::Invalid { path: p, message: "checkpoint header truncated".into() });
        }
        let found: I = native::from_bytes(&all[8..8 + hlen], KIND, SCHEMA, &p)?;
        if &found != identity {
            return Err(FormatError::Invalid {
                path: p,
                message: format!(
                    "the checkpoint belongs to a different run (bank, injections or settings changed):\n  checkpoint: {found:?}\n  this run:   {identity:?}"
                ),
            });
        }
        let mut records = Vec::new();
        let mut pos = 8 + hlen;
        while pos + 8 <= all.len() {
            let len = u32::from_le_bytes(all[pos..pos + 4].try_into().expect("4")) as usize;
            let crc = u32::from_le_bytes(all[pos + 4..pos + 8].try_into().expect("4"));
            let end = pos + 8 + len;
            if end > all.len() || native::crc32(&all[pos + 8..end]) != crc {
                break;
            }
            match native::decode_payload::<T>(&all[pos + 8..end]) {
                Ok(r) => records.push(r),
                Err(_) => break,
            }
            pos = end;
        }
        let truncated_bytes = (all.len() - pos) as u64;
        if truncated_bytes > 0 {
            f.set_len(pos as u64).map_err(io_err(path))?;
            f.sync_all().map_err(io_err(path))?;
        }
        f.seek(SeekFrom::End(0)).map_err(io_err(path))?;
        Ok((Self { path: path.to_path_buf(), file: f }, Recovered { records, truncated_bytes }))
    }

    /// Append one record and make it durable.
    pub fn append<T: Serialize>(&mut self, record: &T) -> Result<(), FormatError> {
        let payload = native::encode_payload(record)
            .map_err(|message| FormatError::Invalid { path: self.path.display().to_string(), message })?;
        let mut buf = Vec::with_capacity(payload.len() + 8);
        buf.extend_from_slice(&(payload.len() as u32).to_le_bytes());
        buf.extend_from_slice(&native::crc32(&payload).to_le_bytes());
        buf.extend_from_slice(&payload);
        self.file.write_all(&buf).map_err(io_err(&self.path))?;
        self.file.sync_data().map_err(io_err(&self.path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damaged_tail_is_cut_and_nothing_else_lost() {
        let dir = std::env::temp_dir().join(format!("ff-ckpt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("c.ckpt");
        let id = ("run".to_string(), 42u64);
        let mut log = CheckpointLog::create(&p, &id).unwrap();
        for i in 0..5u32 {
            log.append(&(i, i as f64 * 0.5)).unwrap();
        }
        drop(log);
        // corrupt the last record's payload and append half a record
        let mut bytes = std::fs::read(&p).unwrap();
        let n = bytes.len();
        bytes[n - 1] ^= 0xFF;
        bytes.extend_from_slice(&[7, 0, 0]);
        std::fs::write(&p, &bytes).unwrap();
        let (mut log, rec) = CheckpointLog::open::<_, (u32, f64)>(&p, &id).unwrap();
        assert_eq!(rec.records, (0..4).map(|i| (i, i as f64 * 0.5)).collect::<Vec<_>>());
        assert!(rec.truncated_bytes > 3);
        log.append(&(4u32, 2.0)).unwrap();
        drop(log);
        let (_, rec) = CheckpointLog::open::<_, (u32, f64)>(&p, &id).unwrap();
        assert_eq!(rec.records.len(), 5);
        assert_eq!(rec.truncated_bytes, 0);
        // a different run is refused
        assert!(CheckpointLog::open::<_, (u32, f64)>(&p, &("run".to_string(), 43u64)).is_err());
    }
}
