//! Validation against analytic solutions and published tables. Each file is one case and cites
//! its source; regression numbers live elsewhere and are labelled as such.

mod ase;
mod cantilever;
mod damping;
mod flutter;
mod frf;
mod goland;
mod paper_table2;
mod scale;
mod solver;
mod time;

use std::path::PathBuf;

pub fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}
