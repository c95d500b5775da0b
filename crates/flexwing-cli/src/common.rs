//! What every subcommand shares: the case (a file or the built-in paper wing), output options.

use std::path::{Path, PathBuf};

use flexwing::Error;
use flexwing::model::Model;

pub struct Options {
    pub force: bool,
}

/// The case file, or the built-in paper wing when none is given.
pub fn load_model(case: Option<&Path>) -> Result<Model, Error> {
    match case {
        Some(p) => Model::load(p),
        None => Ok(Model::paper_wing()),
    }
}

/// Checks every output target before any work is done, so a bad path fails fast.
pub fn check_outputs(paths: &[&Option<PathBuf>], opts: &Options) -> Result<(), Error> {
    for p in paths.iter().filter_map(|p| p.as_ref()) {
        flexwing::io::atomic::check_target(p, opts.force)?;
    }
    Ok(())
}

pub fn print_json(value: &serde_json::Value) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).unwrap_or_default()
    );
}
