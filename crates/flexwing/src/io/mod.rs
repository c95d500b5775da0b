//! Writers. Every file is written to a temporary name beside its target and renamed into place,
//! so a failed or killed run never leaves a half-written file.

pub mod atomic;
pub use atomic::{write_atomic, write_atomic_with};

pub mod table;
pub mod tables;
pub use table::Table;

pub mod dataset;
pub mod export;
pub mod f06;
pub mod import;
pub use import::read_state_space;
pub mod journal;
pub mod test_modes;
pub mod uff;
pub use export::write_state_space;
