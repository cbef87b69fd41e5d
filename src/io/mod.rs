//! Every file format fitfactor reads or writes, in one place: two-column text series and tables
//! here; the native bincode files (with their versioned header) in [`native`].

#[cfg(feature = "hdf5")]
pub(crate) mod hdf5;
pub mod native;
pub mod text;
