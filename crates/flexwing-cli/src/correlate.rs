//! `flexwing correlate CASE --test FILE`: measured modes against the model's (MAC, pairs,
//! frequency errors, COMAC). The analysis is `flexwing::correlation`.

use std::path::PathBuf;

use flexwing::correlation::{self, Correlation};
use flexwing::io::table::num;
use flexwing::io::{Table, test_modes};
use flexwing::{Error, plot};

use crate::common::{Options, check_named_outputs, json_error, load_model, outln, try_print_json};

#[derive(clap::Args)]
#[command(after_help = "TEST FILES:
  UFF (ASCII; datasets 2411 or 15 nodes, 55 normal or complex modes, 164 units) or CSV: a header
  row y_m,x_m,F1,F2,... (the mode columns' frequencies in Hz), then one row a point: y (m,
  spanwise from the root), x (m, aft of the elastic axis), the z translation in each mode (an
  empty cell: not measured). A point measures z = v(y) - x*phi(y). See docs/correlation.md.")]
pub struct Args {
    /// Case file (TOML); the built-in paper wing when omitted.
    case: Option<PathBuf>,
    /// Measured modes: a UFF or CSV file.
    #[arg(long, value_name = "FILE")]
    test: PathBuf,
    /// Pairs with a MAC below this are reported unpaired.
    #[arg(long, default_value_t = 0.6, value_name = "MAC")]
    mac_min: f64,
    /// Model modes to compare [default: 2 x the test modes, at least 6 more].
    #[arg(long, value_name = "N")]
    modes: Option<usize>,
    /// Print one JSON document on stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// Write the pairs as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the MAC matrix as CSV (a row a test mode, a column a model mode).
    #[arg(long, value_name = "FILE")]
    mac_csv: Option<PathBuf>,
    /// Plot the MAC matrix (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

/// The pairs as a table: what `--csv` writes.
pub fn pairs_table(c: &Correlation) -> Table {
    let mut t = Table::new(&[
        "test",
        "model",
        "model_name",
        "f_test_hz",
        "f_model_hz",
        "f_error",
        "mac",
    ]);
    for p in &c.pairs {
        t.push(vec![
            p.test.to_string(),
            p.model.to_string(),
            p.model_name.clone(),
            num(p.f_test_hz),
            num(p.f_model_hz),
            num(p.f_error),
            num(p.mac),
        ]);
    }
    t
}

/// The MAC matrix as a table: what `--mac-csv` writes.
pub fn mac_table(c: &Correlation) -> Table {
    let mut headers = vec!["test".to_string(), "f_test_hz".to_string()];
    headers.extend((1..=c.model_f_hz.len()).map(|j| format!("model_{j}")));
    let mut t = Table {
        headers,
        rows: Vec::new(),
    };
    for (i, row) in c.mac.iter().enumerate() {
        let mut r = vec![(i + 1).to_string(), num(c.test_f_hz[i])];
        r.extend(row.iter().map(|&m| num(m)));
        t.push(r);
    }
    t
}

/// Prints the pair table and the COMAC of the points (shared with `update`).
pub fn print_correlation(c: &Correlation) -> Result<(), Error> {
    outln!(
        "{:>4} {:>5} {:<5} {:>11} {:>11} {:>9} {:>7}",
        "test",
        "model",
        "name",
        "f_test_hz",
        "f_model_hz",
        "error_%",
        "MAC"
    )?;
    for i in 0..c.test_f_hz.len() {
        match c.pairs.iter().find(|p| p.test == i + 1) {
            Some(p) => outln!(
                "{:>4} {:>5} {:<5} {:>11.4} {:>11.4} {:>9.3} {:>7.4}",
                p.test,
                p.model,
                p.model_name,
                p.f_test_hz,
                p.f_model_hz,
                100.0 * p.f_error,
                p.mac
            )?,
            None => {
                let u = c.unpaired.iter().find(|u| u.test == i + 1);
                outln!(
                    "{:>4} {:>5} {:<5} {:>11.4} {:>11} {:>9} {:>7}  unpaired (best MAC {:.3} < {})",
                    i + 1,
                    "-",
                    "",
                    c.test_f_hz[i],
                    "-",
                    "-",
                    "-",
                    u.map_or(0.0, |u| u.best_mac),
                    c.mac_min
                )?
            }
        }
    }
    Ok(())
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    if let Some(p) = &a.plot {
        plot::Format::for_flag(p, "--plot")?;
    }
    check_named_outputs(
        &[
            ("--csv", &a.csv),
            ("--mac-csv", &a.mac_csv),
            ("--plot", &a.plot),
        ],
        opts,
    )?;
    correlation::check_mac_min(a.mac_min).map_err(|e| {
        let mut e = e;
        e.field = "--mac-min".into();
        Error::from(e)
    })?;
    let model = load_model(a.case.as_deref())?;
    let test = test_modes::read_test_modes(&a.test)?;
    let (c, _) = opts.timed("correlation", || {
        correlation::correlate_model(&model, &test, a.mac_min, a.modes)
    })?;
    for w in &c.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(p) = &a.csv {
        pairs_table(&c).write_csv(p, opts.force)?;
    }
    if let Some(p) = &a.mac_csv {
        mac_table(&c).write_csv(p, opts.force)?;
    }
    if let Some(p) = &a.plot {
        plot::save(&plot::mac_matrix(&model.title, &c), p, opts.force)?;
    }
    if a.json {
        return try_print_json(&serde_json::to_value(&c).map_err(json_error)?);
    }
    outln!(
        "{} — {} test mode(s) at {} point(s) against {} model mode(s); pairs from MAC {}",
        model.title,
        c.test_f_hz.len(),
        c.points.len(),
        c.model_f_hz.len(),
        c.mac_min
    )?;
    print_correlation(&c)?;
    outln!()?;
    outln!("{:>6} {:>10} {:>10} {:>7}", "point", "y_m", "x_m", "COMAC")?;
    for p in &c.points {
        outln!(
            "{:>6} {:>10.4} {:>10.4} {:>7.4}",
            p.label,
            p.y_m,
            p.x_m,
            p.comac
        )?;
    }
    Ok(())
}
