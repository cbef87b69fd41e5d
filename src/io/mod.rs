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

#[cfg(feature = "hdf5")]
pub(crate) mod hdf5;
pub mod native;
pub mod output;
pub mod text;
