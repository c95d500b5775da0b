//! `flexwing sweep`: one analysis at every point of a parameter design, in parallel, each result
//! appended to a CSV as it completes (resumable), optionally one shard of a batch job.

use std::path::PathBuf;
use std::sync::Mutex;

use flexwing::io::journal::{Fingerprint, Journal, fnv1a64};
use flexwing::model::overrides::{self, Override};
use flexwing::sweep::{Analysis, Axis, Design, Shard, points};
use flexwing::{Error, InputError};

use crate::common::Options;

#[derive(clap::Args)]
pub struct Args {
    /// Case file (TOML); the built-in paper wing when omitted.
    case: Option<PathBuf>,
    /// What to compute at each point.
    #[arg(long, value_enum)]
    analysis: AnalysisArg,
    /// With --analysis modes: frequencies reported per point [default: 6].
    #[arg(long)]
    count: Option<usize>,
    /// flutter: structural modes in the p-k analysis [default: 10, or all if fewer].
    #[arg(long)]
    modes: Option<usize>,
    /// Design: the full grid of the --set axes, or --samples random / Latin-hypercube points
    /// over each axis's [min, max].
    #[arg(long, value_enum, default_value_t = SampleArg::Grid)]
    sample: SampleArg,
    /// Number of points of a random or Latin-hypercube design.
    #[arg(long, default_value_t = 100)]
    samples: usize,
    /// Seed of a random or Latin-hypercube design (the same seed gives the same points).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads [default: all cores].
    #[arg(long)]
    jobs: Option<usize>,
    /// Results, one row per point as it completes, under a first comment line that fingerprints
    /// the sweep; an existing file of the same sweep is resumed (--force starts afresh).
    #[arg(long, value_name = "FILE")]
    csv: PathBuf,
    /// Run only shard I of N (I = 1..=N): points p with p mod N = I − 1.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum AnalysisArg {
    Modes,
    Flutter,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SampleArg {
    Grid,
    Random,
    Lhs,
}

/// What makes two runs the same sweep: the case text, the axes (paths and values, bit for bit),
/// the analysis, the design and the shard.
fn fingerprint(
    case_text: &str,
    axes: &[Axis],
    analysis: &Analysis,
    design: Design,
    shard: Shard,
) -> Fingerprint {
    let mut bytes = Vec::new();
    for ax in axes {
        bytes.extend_from_slice(ax.path.as_bytes());
        bytes.push(0);
        bytes.push(u8::from(ax.log));
        for v in &ax.values {
            bytes.extend_from_slice(&v.to_bits().to_le_bytes());
        }
    }
    let names: Vec<String> = axes
        .iter()
        .map(|ax| format!("{}[{}]", ax.path, ax.values.len()))
        .collect();
    let analysis = match analysis {
        Analysis::Modes { count } => format!("modes:count={count}"),
        Analysis::Flutter { modes } => format!("flutter:modes={modes}"),
    };
    let design = match design {
        Design::Grid => "grid".to_string(),
        Design::Random { count, seed } => format!("random:samples={count}:seed={seed}"),
        Design::LatinHypercube { count, seed } => format!("lhs:samples={count}:seed={seed}"),
    };
    Fingerprint(vec![
        ("case".into(), fnv1a64(case_text.as_bytes())),
        (
            "axes".into(),
            format!("{}:{}", names.join("+"), fnv1a64(&bytes)),
        ),
        ("analysis".into(), analysis),
        ("design".into(), design),
        ("shard".into(), format!("{}/{}", shard.index, shard.count)),
    ])
}

pub fn run(a: Args, sets: &[String], opts: &Options) -> Result<(), Error> {
    if sets.is_empty() {
        return Err(
            InputError::new("--set", "a sweep needs at least one --set PATH=VALUES")
                .hint("e.g. --set segment.1.EI=1e6:2e6:11")
                .into(),
        );
    }
    let axes = sets
        .iter()
        .map(|s| Axis::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some((i, j)) = (0..axes.len())
        .flat_map(|j| (0..j).map(move |i| (i, j)))
        .find(|&(i, j)| axes[i].path == axes[j].path)
    {
        return Err(InputError::new(
            "--set",
            format!(
                "'{}' is swept twice (--set number {} and {}): a point would have two values for it",
                axes[j].path,
                i + 1,
                j + 1
            ),
        )
        .hint("give each path once, with all its values (e.g. PATH=V1,V2,V3)")
        .into());
    }
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()?
        .unwrap_or(Shard::ALL);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max_jobs = 4 * cores;
    if let Some(j) = a.jobs
        && !(1..=max_jobs).contains(&j)
    {
        return Err(InputError::new(
            "--jobs",
            format!("{j} worker threads: must be 1..={max_jobs} (4 × the {cores} cores)"),
        )
        .hint(format!("use --jobs {cores}, or omit it for one per core"))
        .into());
    }
    let design = match a.sample {
        SampleArg::Grid => Design::Grid,
        SampleArg::Random => Design::Random {
            count: a.samples,
            seed: a.seed,
        },
        SampleArg::Lhs => Design::LatinHypercube {
            count: a.samples,
            seed: a.seed,
        },
    };
    // A flag of the other analysis is refused rather than ignored in silence.
    let stray = match a.analysis {
        AnalysisArg::Modes => a
            .modes
            .map(|_| ("--modes", "--analysis flutter", "--count")),
        AnalysisArg::Flutter => a.count.map(|_| ("--count", "--analysis modes", "--modes")),
    };
    if let Some((flag, owner, instead)) = stray {
        return Err(InputError::new(flag, format!("applies to {owner} only"))
            .hint(format!("use {instead} with this analysis"))
            .into());
    }
    let analysis = match a.analysis {
        AnalysisArg::Modes => Analysis::Modes {
            count: a.count.unwrap_or(6),
        },
        AnalysisArg::Flutter => Analysis::Flutter {
            modes: a.modes.unwrap_or(10),
        },
    };
    if flexwing::io::atomic::is_stdout(&a.csv) {
        return Err(InputError::new(
            "--csv",
            "a sweep writes a file it can resume and lock, not standard output",
        )
        .hint("name a file, e.g. --csv sweep.csv")
        .into());
    }
    // A resumable file may exist; it must be a regular file in an existing directory.
    flexwing::io::atomic::check_target(&a.csv, true).map_err(|e| match e {
        Error::Input(mut i) => {
            i.field = "--csv".into();
            Error::Input(i)
        }
        e => e,
    })?;
    let (table, text) = overrides::case_table(a.case.as_deref())?;
    let fingerprint = fingerprint(&text, &axes, &analysis, design, shard);
    flexwing::sweep::count(&axes, design)?;
    let pts = points(&axes, design);
    let at = |p: &[f64]| -> Vec<Override> { flexwing::sweep::overrides_at(&axes, p) };
    // Fail fast on a path that names no field or an analysis the case cannot run: point 0 is
    // analysed first, and its results are kept for its row.
    let first = pts
        .first()
        .ok_or_else(|| InputError::new("--samples", "the design has no points"))?;
    let probe = overrides::model_from_table(&table, &text, a.case.as_deref(), &at(first))?;
    // An explicit --modes the model cannot give is refused, not silently clamped.
    if let (AnalysisArg::Flutter, Some(n)) = (a.analysis, a.modes) {
        flexwing::analysis::mode_count(Some(n), &flexwing::assembly::assemble(&probe))?;
    }
    let first_values = analysis.evaluate(&probe)?;
    let mut header = vec!["point".to_string()];
    header.extend(axes.iter().map(|ax| ax.path.clone()));
    header.extend(analysis.columns());
    header.push("error".into());
    let journal = Journal::open(&a.csv, &fingerprint, &header, opts.force)?;
    let mut stray: Vec<usize> = journal
        .done
        .iter()
        .filter_map(|p| p.parse::<usize>().ok())
        .filter(|&p| p >= pts.len() || !shard.owns(p))
        .collect();
    stray.sort_unstable();
    if let Some(p) = stray.first() {
        return Err(InputError::new(
            "--csv",
            format!(
                "'{}' has a row for point {p}, which is not a point of this sweep{} ({} points)",
                a.csv.display(),
                if shard == Shard::ALL {
                    String::new()
                } else {
                    format!(" shard {}/{}", shard.index, shard.count)
                },
                pts.len()
            ),
        )
        .hint("use another file, or --force to start this sweep afresh in it")
        .into());
    }
    // A resumed row must hold this sweep's axis values for its point (exactly: they are written
    // as shortest round-trip numbers), or it is another sweep's row or an edited one.
    let mut resumed_rows: Vec<(&String, &Vec<String>)> = journal.rows.iter().collect();
    resumed_rows.sort();
    for (point, cells) in resumed_rows {
        let Ok(p) = point.parse::<usize>() else {
            continue;
        };
        for (k, ax) in axes.iter().enumerate() {
            let cell = cells.get(1 + k).map_or("", String::as_str);
            if cell.parse::<f64>().ok() != Some(pts[p][k]) {
                return Err(InputError::new(
                    "--csv",
                    format!(
                        "'{}': the row of point {p} has {} = '{cell}', this sweep's point {p} has {}",
                        a.csv.display(),
                        ax.path,
                        pts[p][k]
                    ),
                )
                .hint("use another file, or --force to start this sweep afresh in it")
                .into());
            }
        }
    }
    let todo: Vec<usize> = (0..pts.len())
        .filter(|&p| shard.owns(p) && !journal.done.contains(&p.to_string()))
        .collect();
    let resumed = (0..pts.len()).filter(|&p| shard.owns(p)).count() - todo.len();
    let journal = Mutex::new(journal);
    let jobs = a.jobs.unwrap_or(cores);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::NoConvergence {
            what: format!("thread pool: {e}"),
        })?;
    let bar = crate::progress::Progress::new(opts, todo.len() as u64, "sweep", "points");
    let failures = Mutex::new(0usize);
    let start = std::time::Instant::now();
    let result: Result<(), Error> = pool.install(|| {
        use rayon::prelude::*;
        todo.par_iter().try_for_each(|&p| {
            let mut row = vec![p.to_string()];
            row.extend(pts[p].iter().map(|v| v.to_string()));
            let outcome = if p == 0 {
                Ok(first_values.clone())
            } else {
                overrides::model_from_table(&table, &text, a.case.as_deref(), &at(&pts[p]))
                    .and_then(|m| analysis.evaluate(&m))
            };
            let (cells, failed) = flexwing::sweep::result_cells(&analysis, outcome);
            if failed {
                *failures.lock().expect("counter") += 1;
            }
            row.extend(cells);
            journal.lock().expect("journal").append(&row)?;
            bar.inc();
            Ok(())
        })
    });
    bar.finish();
    result?;
    journal.into_inner().expect("journal").finish()?;
    let failed = *failures.lock().expect("counter");
    eprintln!(
        "sweep: {} points computed{} in {:.2} s with {jobs} job(s){}{} → {}",
        todo.len(),
        if resumed > 0 {
            format!(" ({resumed} already in the file)")
        } else {
            String::new()
        },
        start.elapsed().as_secs_f64(),
        if shard == Shard::ALL {
            String::new()
        } else {
            format!(", shard {}/{}", shard.index, shard.count)
        },
        if failed > 0 {
            format!(", {failed} with an error (see the error column)")
        } else {
            String::new()
        },
        a.csv.display()
    );
    Ok(())
}
