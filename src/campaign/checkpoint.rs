//! The scan checkpoint: an append-only log of length-prefixed, checksummed records, so finished
//! work survives any interruption (SIGKILL included). Damage costs exactly the damaged records: a
//! record whose checksum fails is skipped and the reader resynchronises on the next intact record
//! (a valid length, checksum and payload), and a partial last record is cut; the log is then
//! rewritten with the intact records only, so the damaged ones are redone by the caller.
//!
//! Layout: the native container header (kind `scan-ckpt`) holding the run's identity, then records
//! `[u32 payload length][u32 CRC-32 of payload][payload]`, little-endian, each payload one
//! bincode-encoded value. Every append is flushed and fsynced before the next injection is
//! reported done.

use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::FormatError;
use crate::io::native;

const KIND: &str = "scan-ckpt";
/// Version 2: the scan's records carry typed skip reasons and the analysis grid (results schema 2);
/// version 3: the identity's settings carry the refinement method and the screen's precision.
/// Logs of earlier versions are refused by name rather than read as damaged records.
const SCHEMA: u32 = 3;

/// An open checkpoint log.
pub struct CheckpointLog {
    path: PathBuf,
    file: File,
}

/// What [`CheckpointLog::open`] found in an existing log.
pub struct Recovered<T> {
    /// The intact records, in file order.
    pub records: Vec<T>,
    /// Damaged stretches skipped (each one or more records lost; a partial last record counts).
    pub damaged_records: usize,
    /// Bytes dropped with them (0 for a clean log).
    pub damaged_bytes: u64,
}

/// Longest record payload accepted when reading, bytes (a scan record is well under 1 KiB): a
/// damaged length field cannot make the reader look past this.
pub const MAX_RECORD_BYTES: usize = 1 << 20;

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
    /// and skip damaged ones (rewriting the log without them; the caller redoes their work).
    pub fn open<I, T>(path: &Path, identity: &I) -> Result<(Self, Recovered<T>), FormatError>
    where
        I: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug,
        T: DeserializeOwned,
    {
        let p = path.display().to_string();
        if !std::fs::metadata(path).map_err(io_err(path))?.is_file() {
            return Err(FormatError::Invalid { path: p, message: "a checkpoint must be a regular file".into() });
        }
        let all = crate::io::read_input(path)?;
        if all.len() < 8 {
            return Err(FormatError::Invalid { path: p, message: "checkpoint header truncated".into() });
        }
        let hlen = u64::from_le_bytes(all[..8].try_into().expect("8 bytes"));
        if hlen > (all.len() - 8) as u64 {
            return Err(FormatError::Invalid {
                path: p,
                message: format!(
                    "checkpoint header truncated or damaged: its length field says {hlen} bytes, the file has {}",
                    all.len()
                ),
            });
        }
        let hlen = hlen as usize;
        let found: I = native::from_bytes(&all[8..8 + hlen], KIND, SCHEMA, &p)?;
        if &found != identity {
            return Err(FormatError::Invalid {
                path: p,
                message: format!(
                    "the checkpoint belongs to a different run (bank, injections or settings changed):\n  checkpoint: {found:?}\n  this run:   {identity:?}"
                ),
            });
        }
        let body = 8 + hlen;
        let record_at = |pos: usize| -> Option<(T, usize)> {
            let head = all.get(pos..pos + 8)?;
            let len = u32::from_le_bytes(head[..4].try_into().expect("4")) as usize;
            let crc = u32::from_le_bytes(head[4..].try_into().expect("4"));
            if len > MAX_RECORD_BYTES {
                return None;
            }
            let payload = all.get(pos + 8..pos + 8 + len)?;
            if native::crc32(payload) != crc {
                return None;
            }
            native::decode_payload::<T>(payload).ok().map(|r| (r, pos + 8 + len))
        };
        let mut records = Vec::new();
        let mut intact: Vec<std::ops::Range<usize>> = Vec::new();
        let (mut damaged_records, mut damaged_bytes) = (0usize, 0u64);
        let mut pos = body;
        while pos < all.len() {
            // an intact record here, or (damage) the next position where one starts
            let found = record_at(pos).map(|r| (pos, r)).or_else(|| {
                let next = (pos + 1..all.len()).find_map(|q| record_at(q).map(|r| (q, r)));
                damaged_records += 1;
                damaged_bytes += (next.as_ref().map_or(all.len(), |n| n.0) - pos) as u64;
                next
            });
            let Some((start, (r, end))) = found else { break };
            records.push(r);
            intact.push(start..end);
            pos = end;
        }
        if damaged_records > 0 {
            // keep the intact records only, so an append continues a clean log
            let mut clean = all[..body].to_vec();
            for r in &intact {
                clean.extend_from_slice(&all[r.clone()]);
            }
            native::write_atomic(path, &clean)?;
        }
        let mut f = OpenOptions::new().read(true).write(true).open(path).map_err(io_err(path))?;
        f.seek(SeekFrom::End(0)).map_err(io_err(path))?;
        Ok((Self { path: path.to_path_buf(), file: f }, Recovered { records, damaged_records, damaged_bytes }))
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
        assert!(rec.damaged_bytes > 3 && rec.damaged_records == 1);
        log.append(&(4u32, 2.0)).unwrap();
        drop(log);
        let (_, rec) = CheckpointLog::open::<_, (u32, f64)>(&p, &id).unwrap();
        assert_eq!(rec.records.len(), 5);
        assert_eq!(rec.damaged_bytes, 0);
        // a different run is refused
        assert!(CheckpointLog::open::<_, (u32, f64)>(&p, &("run".to_string(), 43u64)).is_err());
    }

    /// One damaged record in the middle costs that record only, wherever the damage is (length
    /// field, checksum, payload), and the repaired log reads clean afterwards.
    #[test]
    fn damage_in_the_middle_costs_exactly_the_damaged_record() {
        let dir = std::env::temp_dir().join(format!("ff-ckpt-mid-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let id = ("run".to_string(), 7u64);
        let p = dir.join("c.ckpt");
        let mut log = CheckpointLog::create(&p, &id).unwrap();
        for i in 0..24u32 {
            log.append(&(i, i as f64 * 0.25, format!("record {i}"))).unwrap();
        }
        drop(log);
        let good = std::fs::read(&p).unwrap();
        let hlen = u64::from_le_bytes(good[..8].try_into().unwrap()) as usize;
        let body = 8 + hlen;
        let rec_len = 8 + u32::from_le_bytes(good[body..body + 4].try_into().unwrap()) as usize;
        for offset_in_record in [0usize, 2, 5, 8, 12, rec_len - 1] {
            let mut bytes = good.clone();
            let third = body + 3 * rec_len; // record 3 of 24 (records 0-9 have equal length)
            bytes[third + offset_in_record.min(rec_len - 1)] ^= 0x5A;
            std::fs::write(&p, &bytes).unwrap();
            let (_, rec) = CheckpointLog::open::<_, (u32, f64, String)>(&p, &id).unwrap();
            let kept: Vec<u32> = rec.records.iter().map(|r| r.0).collect();
            assert_eq!(kept, (0..24).filter(|&i| i != 3).collect::<Vec<_>>(), "offset {offset_in_record}");
            assert_eq!(rec.damaged_records, 1);
            let (_, again) = CheckpointLog::open::<_, (u32, f64, String)>(&p, &id).unwrap();
            assert_eq!((again.records.len(), again.damaged_records), (23, 0), "the log was repaired");
        }
        // an absurd header length is refused, not a panic
        let mut bytes = good.clone();
        bytes[..8].copy_from_slice(&u64::MAX.to_le_bytes());
        std::fs::write(&p, &bytes).unwrap();
        let e = CheckpointLog::open::<_, (u32, f64, String)>(&p, &id).err().unwrap().to_string();
        assert!(e.contains("length field"), "{e}");
    }
}
