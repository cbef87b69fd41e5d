//! Every file format fitfactor reads or writes, in one place: two-column text series and tables
//! here; the native bincode files (with their versioned header) in [`native`].

pub mod native;
pub mod text;
