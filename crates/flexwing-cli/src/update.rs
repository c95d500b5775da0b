//! `flexwing update CASE --test FILE --parameter PATH[:MIN:MAX] … --out UPDATED.toml`: model
//! updating against measured modes. The analysis is `flexwing::correlation::update`.

use std::path::PathBuf;

use flexwing::correlation::case_edit::replace_values;
use flexwing::correlation::sensitivity::{Case, Parameter};
use flexwing::correlation::update::{ShapeResidual, UpdateOptions, update};
use flexwing::io::test_modes;
use flexwing::{Error, InputError};

use crate::common::{Options, check_named_outputs, json_error, outln, overrides, try_print_json};

#[derive(clap::Args)]
#[command(after_help = "OBJECTIVE:
  For each pair (re-paired every evaluation): w_f*(f_model/f_test - 1) and, with --shape
  scaled (default), w_s*(a*psi - t)/|t| at each measured point (a the modal scale factor), or
  with --shape mac, w_s*(1 - MAC). Levenberg-Marquardt on p/p0 with analytic eigen-
  sensitivities; parameters the data cannot separate are named and left alone. See
  docs/correlation.md.")]
pub struct Args {
    /// Case file (TOML).
    case: PathBuf,
    /// Measured modes: a UFF or CSV file.
    #[arg(long, value_name = "FILE")]
    test: PathBuf,
    /// A case-file value to update, as --set takes it, with optional bounds:
    /// segment.2.GJ, segment.1.EI:2000:3000, point_mass.1.mass, support.k_v. Repeatable.
    #[arg(long = "parameter", value_name = "PATH[:MIN:MAX]", required = true)]
    parameters: Vec<String>,
    /// The updated case file: the original text with the parameter values changed.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Weight of the frequency residuals (1/their standard deviation for a statistical fit).
    #[arg(long, default_value_t = 1.0)]
    freq_weight: f64,
    /// Weight of the shape residuals.
    #[arg(long, default_value_t = 1.0)]
    shape_weight: f64,
    /// Shape residuals: scaled (a*psi - t per point), mac (1 - MAC per pair) or none.
    #[arg(long, value_enum, default_value_t = ShapeArg::Scaled)]
    shape: ShapeArg,
    /// Pairs with a MAC below this are left out.
    #[arg(long, default_value_t = 0.6)]
    mac_min: f64,
    /// Convergence: largest relative parameter step.
    #[arg(long, default_value_t = 1e-8)]
    tol: f64,
    /// Largest number of model evaluations.
    #[arg(long, default_value_t = 50)]
    max_iterations: usize,
    /// Print one JSON document on stdout instead of the tables.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ShapeArg {
    Scaled,
    Mac,
    None,
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    check_named_outputs(&[("--out", &Some(a.out.clone()))], opts)?;
    for (flag, w) in [
        ("--freq-weight", a.freq_weight),
        ("--shape-weight", a.shape_weight),
    ] {
        if !(w.is_finite() && w >= 0.0) {
            return Err(InputError::new(flag, format!("{w}: a weight is ≥ 0")).into());
        }
    }
    let parameters = a
        .parameters
        .iter()
        .map(|s| Parameter::parse(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|mut e| {
            e.field = "--parameter".into();
            Error::from(e)
        })?;
    let (table, text) = flexwing::model::overrides::case_table(Some(&a.case))?;
    let case = Case {
        table,
        text: text.clone(),
        file: Some(a.case.clone()),
        sets: overrides().to_vec(),
        parameters,
    };
    let test = test_modes::read_test_modes(&a.test)?;
    let o = UpdateOptions {
        freq_weight: a.freq_weight,
        shape_weight: a.shape_weight,
        shape: match a.shape {
            ShapeArg::Scaled => ShapeResidual::Scaled,
            ShapeArg::Mac => ShapeResidual::Mac,
            ShapeArg::None => ShapeResidual::None,
        },
        mac_min: a.mac_min,
        tol: a.tol,
        max_iterations: a.max_iterations,
    };
    let mut r = opts
        .timed("model updating", || update(&case, &test, &o))
        .map_err(|e| {
            crate::common::flag_names(
                e,
                &[
                    ("parameter", "--parameter"),
                    ("test", "--test"),
                    ("mac_min", "--mac-min"),
                ],
            )
        })?;
    if !case.sets.is_empty() {
        r.warnings.push(format!(
            "the --set edits ({}) were applied during the update but are not written into {}",
            case.sets
                .iter()
                .map(|s| format!("{}={}", s.path, s.value))
                .collect::<Vec<_>>()
                .join(", "),
            a.out.display()
        ));
    }
    let edits: Vec<(String, f64)> = r
        .parameters
        .iter()
        .map(|p| (p.path.clone(), p.updated))
        .collect();
    let updated = replace_values(&text, &edits, Some(&a.case)).map_err(|e| {
        let mut e = e;
        e.field = "--parameter".into();
        Error::from(e)
    })?;
    // The written file must read back with the updated values.
    flexwing::model::Model::from_toml_str(&updated, Some(&a.out)).map_err(|e| Error::Write {
        path: a.out.clone(),
        message: format!("the updated case does not read back: {e}"),
    })?;
    flexwing::io::write_atomic(&a.out, updated.as_bytes(), opts.force)?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        return try_print_json(&serde_json::to_value(&r).map_err(json_error)?);
    }
    outln!(
        "{} evaluation(s), {}; residual {:.4e} -> {:.4e}; updated case: {}",
        r.iterations,
        if r.converged {
            "converged"
        } else {
            "NOT converged"
        },
        r.residual_initial,
        r.residual_updated,
        a.out.display()
    )?;
    outln!(
        "{:<24} {:>14} {:>14} {:>12} {:>8}",
        "parameter",
        "initial",
        "updated",
        "std",
        "change_%"
    )?;
    for p in &r.parameters {
        outln!(
            "{:<24} {:>14.6} {:>14.6} {:>12} {:>8.3}",
            p.path,
            p.initial,
            p.updated,
            p.std.map_or("-".into(), |s| format!("{s:.4e}")),
            100.0 * (p.updated / p.initial - 1.0)
        )?;
    }
    outln!()?;
    outln!(
        "{:>4} {:>5} {:>11} {:>11} {:>11} {:>8} {:>8}",
        "test",
        "model",
        "f_test_hz",
        "f_init_hz",
        "f_upd_hz",
        "MAC_init",
        "MAC_upd"
    )?;
    for p in &r.pairs {
        outln!(
            "{:>4} {:>5} {:>11.4} {:>11.4} {:>11.4} {:>8.4} {:>8.4}",
            p.test,
            p.model,
            p.f_test_hz,
            p.f_initial_hz,
            p.f_updated_hz,
            p.mac_initial,
            p.mac_updated
        )?;
    }
    Ok(())
}
