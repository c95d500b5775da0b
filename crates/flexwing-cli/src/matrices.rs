//! `flexwing matrices`: the assembled sparse M and K as .npz, for scipy or any other solver.

use std::path::PathBuf;

use flexwing::Error;
use flexwing::assembly::assemble;

use crate::common::{Options, check_named_outputs, load_model};

#[derive(clap::Args)]
pub struct Args {
    /// Case file (TOML); the built-in paper wing when omitted.
    case: Option<PathBuf>,
    /// Output file (.npz): M_data/M_indices/M_indptr, K_…, shape, dofs.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    check_named_outputs(&[("--out", &Some(a.out.clone()))], opts)?;
    let model = load_model(a.case.as_deref())?;
    let s = opts.timed("assembly", || assemble(&model));
    opts.timed("write", || {
        flexwing::io::export::write_matrices_npz(&s, None, &a.out, opts.force)
    })?;
    eprintln!(
        "wrote {} ({} DoFs, {} stored entries per matrix)",
        a.out.display(),
        s.len(),
        s.mass_sparse().compute_nnz()
    );
    Ok(())
}
