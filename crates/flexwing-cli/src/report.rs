//! `flexwing report`: one self-contained HTML page (inline SVG, no scripts, no network) with the
//! case summary, modes, Bode plots, a chirp response and, with aerodynamic data, the flutter
//! summary; every figure also as SVG and PNG and every table as CSV beside it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use flexwing::aero::Finding;
use flexwing::analysis::flutter::{FlutterAnalysis, FlutterOptions};
use flexwing::analysis::structural::{
    ChannelOptions, DIRECT_MAX_DOFS, FrfMethod, FrfOptions, Method, ModesOptions, Note,
    SimulateOptions, Structural, default_omega_grid,
};
use flexwing::assembly::DofMap;
use flexwing::io::{Table, write_atomic};
use flexwing::modal::Modes;
use flexwing::model::Model;
use flexwing::plot::{self, Figure};
use flexwing::statespace;
use flexwing::time::Signal;
use flexwing::{Error, InputError, modal};

use crate::common::outln;
use crate::common::{Options, load_model};

#[derive(clap::Args)]
#[command(
    after_help = "EXAMPLE:\n  flexwing report examples/goland_wing.toml --out goland_report\n  (then open goland_report/index.html)"
)]
pub struct Args {
    /// Case file (TOML); the built-in paper wing when omitted.
    case: Option<PathBuf>,
    /// Output directory; index.html and the figure and table files go there. Built beside it and
    /// renamed into place when complete; an existing non-empty directory is replaced only with
    /// --force (and only when it holds files alone, as a report does).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A section of the page: heading, text, figures (file stem, SVG) and tables (file stem, table).
#[derive(Default)]
struct Page {
    body: String,
    files: Vec<(PathBuf, Vec<u8>)>,
}

impl Page {
    fn heading(&mut self, h: &str) {
        let _ = writeln!(self.body, "<h2>{}</h2>", esc(h));
    }
    fn para(&mut self, t: &str) {
        let _ = writeln!(self.body, "<p>{}</p>", esc(t));
    }
    fn figure(
        &mut self,
        dir: &Path,
        stem: &str,
        fig: &impl Figure,
        caption: &str,
        opts: &Options,
    ) -> Result<(), Error> {
        let svg = plot::to_svg(fig).map_err(|m| Error::Write {
            path: dir.join(format!("{stem}.svg")),
            message: m,
        })?;
        let _ = writeln!(
            self.body,
            "<figure id=\"{stem}\">{svg}<figcaption>{} (<a href=\"{stem}.svg\">SVG</a>, <a href=\"{stem}.png\">PNG</a>)</figcaption></figure>",
            esc(caption)
        );
        self.files
            .push((dir.join(format!("{stem}.svg")), svg.into_bytes()));
        plot::save(fig, &dir.join(format!("{stem}.png")), opts.force)
    }
    /// Each of the first [`ANIMATED_MODES`] modes as an animated SVG (SMIL, no scripts), in a row
    /// of small figures; each also as `mode_K.svg`.
    fn animated_modes(&mut self, dir: &Path, model: &Model, dofs: &DofMap, modes: &Modes) {
        let shown = modes.len().min(ANIMATED_MODES);
        let _ = writeln!(self.body, "<div class=\"animated\">");
        for k in 0..shown {
            let svg = plot::animated_mode(model, dofs, modes, k);
            let stem = format!("mode_{}", k + 1);
            let _ = writeln!(
                self.body,
                "<figure id=\"animated_{stem}\">{svg}<figcaption>{} animated (<a href=\"{stem}.svg\">SVG</a>)</figcaption></figure>",
                esc(&modes.names[k])
            );
            self.files
                .push((dir.join(format!("{stem}.svg")), svg.into_bytes()));
        }
        let _ = writeln!(
            self.body,
            "</div><p>The animations run one cycle in 2 s whatever the mode's frequency; the deflection is scaled to a fifth of the span, the chord is the aerodynamic chord where the case has one (else a tenth of the span).</p>"
        );
    }
    /// A table, its first `max_rows` rows on the page (numbers to 6 significant digits), all of
    /// it in the CSV.
    fn table(&mut self, dir: &Path, stem: &str, t: &Table, caption: &str, max_rows: usize) {
        let more = if t.rows.len() > max_rows {
            format!(", first {max_rows} of {} rows", t.rows.len())
        } else {
            String::new()
        };
        let head: String = t
            .headers
            .iter()
            .map(|h| format!("<th>{}</th>", esc(h)))
            .collect();
        let _ = writeln!(
            self.body,
            "<table id=\"{stem}\"><caption>{}{more} (<a href=\"{stem}.csv\">CSV</a>)</caption><tr>{head}</tr>",
            esc(caption)
        );
        let cell = |c: &str| match c.parse::<f64>() {
            Ok(x) if c.contains('.') || c.contains('e') => num(x),
            _ => c.to_string(),
        };
        for r in t.rows.iter().take(max_rows) {
            let row: String = r
                .iter()
                .map(|c| format!("<td>{}</td>", esc(&cell(c))))
                .collect();
            let _ = writeln!(self.body, "<tr>{row}</tr>");
        }
        let _ = writeln!(self.body, "</table>");
        self.files
            .push((dir.join(format!("{stem}.csv")), t.to_csv()));
    }
}

fn theory_text(model: &Model) -> &'static str {
    model.aero_theory.describe()
}

/// The doublet-lattice figures (issue 13 item 4): the planform with its boxes, and |Δcp| of the
/// flutter mode at the flutter k (the lowest-speed flutter point).
fn dlm_sections(
    page: &mut Page,
    dir: &Path,
    model: &Model,
    modes: usize,
    rho: f64,
    points: &[flexwing::aero::FlutterPoint],
    opts: &Options,
) -> Result<(), Error> {
    use flexwing::analysis::aero_tables::{AeroTablesOptions, box_records, flutter_mode_dcp};
    page.heading("Doublet-lattice boxes");
    let (boxes, strips) = box_records(model)?;
    let flap_boxes = boxes.iter().filter(|b| b.flap > 0).count();
    let area: f64 = boxes.iter().map(|b| b.area_m2).sum();
    page.figure(
        dir,
        "dlm_planform",
        &plot::planform(&format!("Doublet-lattice boxes — {}", model.title), &boxes),
        &format!(
            "Planform (planar, unswept; equal scale in x and y): {} boxes, {} chordwise × {} spanwise strips (aero.dlm.chordwise_panels; flap span ends add strips), {} flap boxes shaded; total box area {} m²; dashed red: the elastic axis (x = 0)",
            boxes.len(),
            model.dlm.chordwise_panels,
            strips,
            flap_boxes,
            num(area)
        ),
        opts,
    )?;
    // A flutter point beyond the tabulated k rests on Q_hh held at the table's end (the sweep
    // warns): its pressure field would be shown at a k the flutter solution never had.
    let k_max = model
        .dlm
        .reduced_frequencies
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let Some(p) = points.iter().find(|p| p.k <= k_max) else {
        page.para(&format!(
            "No flutter point with k within the tabulated aero.dlm.reduced_frequencies (k ≤ {k_max}): no Δcp of a flutter mode to show."
        ));
        return Ok(());
    };
    let f = flutter_mode_dcp(
        model,
        &AeroTablesOptions {
            modes: Some(modes),
            aic: false,
        },
        rho,
        p.speed_m_s,
        p.omega_rad_s,
    )?;
    let mag: Vec<f64> = f.dcp.iter().map(|c| c.norm()).collect();
    let r = &boxes[f.reference_box].three_quarter_chord_m;
    let mut warn = String::new();
    if f.residual > 1e-3 {
        warn = format!(
            " Warning: the undamped modal flutter matrix is not singular at this point (σ_min/σ_max = {}; the case's structural damping or the p-k table interpolation moves it), so this is its least singular vector, not an exact null vector.",
            num(f.residual)
        );
        eprintln!("warning: Δcp figure:{warn}");
    }
    page.figure(
        dir,
        "dlm_dcp",
        &plot::planform(&format!("|Δcp| of the flutter mode — {}", model.title), &boxes)
            .with_field(&mag, "|Δcp| per m"),
        &format!(
            "|Δcp| of the flutter mode ({}) at U = {} m/s, ω = {} rad/s, k = {}: Δcp = Q_jj(k) w/U with w the normalwash of the flutter mode (the least singular vector of −ω²I + Ω² − ½ρU² Q_hh(k), σ_min/σ_max = {}), per metre of peak deflection: max |z| over the 3/4-chord points = 1 m, phase reference that point (x = {} m, y = {} m) with z real and positive. Δcp > 0 lifts the box (docs/aeroelastic.md, Doublet-lattice method). Max |Δcp| = {} per m.{warn}",
            p.label,
            num(p.speed_m_s),
            num(p.omega_rad_s),
            num(f.k),
            num(f.residual),
            num(r[0]),
            num(r[1]),
            num(mag.iter().copied().fold(0.0, f64::max)),
        ),
        opts,
    )?;
    Ok(())
}

/// How many modes the report animates.
const ANIMATED_MODES: usize = 6;

/// Six significant digits, plain between 1e-3 and 1e6.
fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if (1e-3..1e6).contains(&x.abs()) {
        let decimals = (5 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.5e}")
    }
}

/// The Bode figure's caption: the channels, the marks, and what damping it uses — an undamped
/// case's phase is a 0/±180° square wave and its peaks only as high as the grid, which a reader
/// must not take for a plotting fault.
fn bode_caption(damping: &flexwing::model::Damping) -> String {
    let base = "Tip force and tip torque to tip deflection and twist; dashed vertical lines: natural frequencies";
    if damping.is_undamped() {
        format!(
            "{base}. The case is undamped: the phase jumps between 0 and ±180° at each resonance and antiresonance, and each peak is as high as the frequency grid happens to come to the resonance (give [damping] in the case file for finite peaks)."
        )
    } else {
        format!("{base}. Damping: {}.", damping.describe())
    }
}

fn summary_tables(model: &Model, dofs: usize) -> (Table, Table) {
    let mut t = Table::new(&["quantity", "value"]);
    for (k, v) in [
        ("title", model.title.clone()),
        ("span_m", num(model.span_m())),
        ("segments", model.segments.len().to_string()),
        ("elements", model.elements.len().to_string()),
        ("nodes", model.node_count().to_string()),
        ("free_dofs", dofs.to_string()),
        ("total_mass_kg", num(model.total_mass_kg())),
        ("point_masses", model.point_masses.len().to_string()),
        ("flaps", model.flaps.len().to_string()),
    ] {
        t.push(vec![k.to_string(), v]);
    }
    let mut s = Table::new(&[
        "segment",
        "length_m",
        "elements",
        "EI_N_m2",
        "GJ_N_m2",
        "m_kg_m",
        "j_kg_m",
        "cg_offset_m",
        "chord_m",
        "elastic_axis",
    ]);
    for (i, seg) in model.segments.iter().enumerate() {
        let p = seg.props;
        s.push(vec![
            (i + 1).to_string(),
            num(seg.length_m),
            seg.elements.to_string(),
            num(p.ei),
            num(p.gj),
            num(p.m),
            num(p.j),
            num(p.cg_offset_m),
            seg.aero.map_or("-".into(), |a| num(a.chord_m)),
            seg.aero.map_or("-".into(), |a| num(a.elastic_axis)),
        ]);
    }
    (t, s)
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// What a report directory may replace: nothing, or an empty directory; with --force a directory
/// of files only (a report's layout). A directory with subdirectories is never replaced.
fn check_report_dir(out: &Path, force: bool) -> Result<(), Error> {
    let refuse = |msg: String, hint: &str| -> Error {
        InputError::new("--out", format!("{}: {msg}", out.display()))
            .hint(hint)
            .into()
    };
    if flexwing::io::atomic::is_stdout(out) || out.file_name().is_none() {
        return Err(refuse(
            "a report is a directory; name one".into(),
            "e.g. --out wing_report",
        ));
    }
    let parent = flexwing::io::atomic::parent_dir(out);
    if !parent.is_dir() {
        return Err(refuse(
            format!("the parent directory {} does not exist", parent.display()),
            "create it first",
        ));
    }
    let meta = match std::fs::metadata(out) {
        Ok(m) => m,
        Err(_) => return Ok(()),
    };
    if !meta.is_dir() {
        return Err(refuse(
            "exists and is not a directory".into(),
            "choose another --out",
        ));
    }
    let mut entries = std::fs::read_dir(out)
        .map_err(io_error(out))?
        .collect::<Result<Vec<_>, _>>()
        .map_err(io_error(out))?;
    if entries.is_empty() {
        return Ok(());
    }
    if !force {
        return Err(refuse(
            format!(
                "directory exists and is not empty ({} entries)",
                entries.len()
            ),
            "pass --force to replace it with the new report, or choose another --out",
        ));
    }
    entries.retain(|e| e.file_type().map_or(true, |t| !t.is_file()));
    if let Some(e) = entries.first() {
        return Err(refuse(
            format!(
                "holds {} that is not a file, so it is not a report --force may replace",
                e.path().display()
            ),
            "choose another --out",
        ));
    }
    Ok(())
}

/// The temporary directory a report is built in; removed when dropped before [`Staging::commit`].
struct Staging(PathBuf);

impl Staging {
    fn create(out: &Path) -> Result<Staging, Error> {
        let tmp = flexwing::io::atomic::temp_path(out);
        let _ = std::fs::remove_dir_all(&tmp);
        flexwing::io::atomic::register_temp(&tmp);
        let staging = Staging(tmp.clone());
        std::fs::create_dir(&tmp).map_err(io_error(&tmp))?;
        Ok(staging)
    }

    /// Moves the finished report to `out`: a new name, an empty directory, or (`force`) the
    /// directory of an earlier report, which is removed.
    fn commit(self, out: &Path, force: bool) -> Result<(), Error> {
        check_report_dir(out, force)?;
        let tmp = &self.0;
        if let Ok(d) = std::fs::File::open(tmp) {
            let _ = d.sync_all();
        }
        let empty = std::fs::read_dir(out).map(|mut d| d.next().is_none());
        match empty {
            // Absent: claim the name exclusively (another run may have created it meanwhile);
            // a later failure (the summary on a full stdout) removes it again: all or nothing.
            Err(_) => rename_noreplace(tmp, out)
                .map_err(|e| {
                    if e.kind() == std::io::ErrorKind::AlreadyExists {
                        InputError::new(
                            "--out",
                            format!("{}: created by another run meanwhile", out.display()),
                        )
                        .hint("pass --force to replace it")
                        .into()
                    } else {
                        io_error(out)(e)
                    }
                })
                .map(|()| flexwing::io::atomic::register_created(out))?,
            // rename(2) replaces an empty directory atomically (the user's directory: kept,
            // like a file replaced with --force, if the command fails after this).
            Ok(true) => std::fs::rename(tmp, out).map_err(io_error(out))?,
            Ok(false) => {
                let old = out.with_file_name(format!(
                    ".{}.old-{}",
                    out.file_name().unwrap_or_default().to_string_lossy(),
                    std::process::id()
                ));
                std::fs::rename(out, &old).map_err(io_error(out))?;
                if let Err(e) = std::fs::rename(tmp, out) {
                    let _ = std::fs::rename(&old, out);
                    return Err(io_error(out)(e));
                }
                let _ = std::fs::remove_dir_all(&old);
            }
        }
        if let Ok(d) = std::fs::File::open(flexwing::io::atomic::parent_dir(out)) {
            let _ = d.sync_all();
        }
        flexwing::io::atomic::unregister_temp(tmp);
        std::mem::forget(self);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
        flexwing::io::atomic::unregister_temp(&self.0);
    }
}

/// rename(2) that fails when `to` exists (Linux renameat2 RENAME_NOREPLACE; elsewhere a check
/// first).
fn rename_noreplace(from: &Path, to: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes());
        let (f, t) = (c(from)?, c(to)?);
        // SAFETY: two NUL-terminated paths we own, relative to the working directory.
        let r = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                f.as_ptr(),
                libc::AT_FDCWD,
                t.as_ptr(),
                libc::RENAME_NOREPLACE,
            )
        };
        if r == 0 {
            return Ok(());
        }
        let e = std::io::Error::last_os_error();
        // File systems without RENAME_NOREPLACE: fall back to the check below.
        if !matches!(e.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS)) {
            return Err(e);
        }
    }
    if std::fs::symlink_metadata(to).is_ok() {
        return Err(std::io::ErrorKind::AlreadyExists.into());
    }
    std::fs::rename(from, to)
}

pub fn run(a: Args, opts: &Options) -> Result<(), Error> {
    let out = a.out.clone();
    // An error in the staging directory names the file the user asked for.
    let staged = flexwing::io::atomic::temp_path(&out);
    let unstage = |p: PathBuf| match p.strip_prefix(&staged) {
        Ok(rest) => out.join(rest),
        Err(_) => p,
    };
    build(a, opts).map_err(|e| match e {
        Error::Write { path, message } => Error::Write {
            path: unstage(path),
            message,
        },
        Error::Io { path, source } => Error::Io {
            path: unstage(path),
            source,
        },
        e => e,
    })
}

type ControlDesign = (
    flexwing::model::case::ControlSpec,
    flexwing::analysis::control::LqgDesign,
);

/// The case's `[control]` table, if any (the model does not carry it: only the report reads
/// it), and its LQG design, made before any other analysis so that a bad key fails fast. Input
/// errors name the key (`control.ltr`) and its line:column in the case file.
fn control_design(
    case: Option<&Path>,
    model: &Model,
    opts: &Options,
) -> Result<Option<ControlDesign>, Error> {
    let Some(path) = case else {
        return Ok(None);
    };
    let text = flexwing::model::case::read_text(path)?;
    let Some(spec) = flexwing::model::Case::from_toml_str(&text, Some(path))?.control else {
        return Ok(None);
    };
    let o = flexwing::analysis::control::lqg_options_of(&spec);
    let d = opts
        .timed("LQG design", || {
            flexwing::analysis::control::design_lqg(model, &o)
        })
        .map_err(|e| match e {
            Error::Input(mut ie) => {
                let key = match ie.field.as_str() {
                    "command_weight" => "weights",
                    "gust_intensity" | "sensor_noise" => "noise",
                    "speed_m_s" | "speed" => "speed_m_s",
                    f => f,
                };
                ie.field = format!("control.{key}");
                ie.location = flexwing::model::case::locate(&text, &ie.field);
                ie.file = Some(path.to_path_buf());
                Error::Input(ie)
            }
            e => e,
        })?;
    Ok(Some((spec, d)))
}

/// Speeds of the report's margin sweep (each is a frequency scan of the loop).
const REPORT_MARGIN_SPEEDS: usize = 26;

/// The `[control]` section (issue 14 item 5): the LQG designed as `flexwing control` does, its
/// closed-loop flutter speed beside the open loop's (state-space method, the case's speeds), the
/// margins at the actuator input at the design speed and over speed, open- and closed-loop root
/// loci and V-g, and the closed-loop gust response with the actuator limits.
fn control_section(
    page: &mut Page,
    dir: &Path,
    model: &Model,
    spec: &flexwing::model::case::ControlSpec,
    d: &flexwing::analysis::control::LqgDesign,
    opts: &Options,
) -> Result<(), Error> {
    use flexwing::analysis::closed_loop::{ClosedLoopOptions, closed_loop_flutter};
    use flexwing::analysis::control::lqg_options_of;
    use flexwing::analysis::flutter::FlutterMethod;
    use flexwing::analysis::margins::margins_over_speeds;
    page.heading("Flutter suppression (LQG, [control])");
    let o = lqg_options_of(spec);
    let k = &d.controller;
    let fa = FlutterAnalysis::new(
        model,
        &FlutterOptions {
            method: FlutterMethod::Statespace,
            ..FlutterOptions::default()
        },
    )?;
    let open = fa.run()?;
    let speeds = fa.speeds_m_s().to_vec();
    let cl = opts.timed("closed-loop sweep", || {
        closed_loop_flutter(
            model,
            k,
            &ClosedLoopOptions {
                speeds_m_s: Some(speeds.clone()),
                ..ClosedLoopOptions::default()
            },
        )
    })?;
    let (u0, u1) = (speeds[0], speeds[speeds.len() - 1]);
    let margin_speeds: Vec<f64> = (0..REPORT_MARGIN_SPEEDS)
        .map(|i| u0 + (u1 - u0) * i as f64 / (REPORT_MARGIN_SPEEDS - 1) as f64)
        .collect();
    let ms = opts.timed("margins over speed", || {
        margins_over_speeds(
            model,
            k,
            &ClosedLoopOptions {
                speeds_m_s: Some(margin_speeds),
                ..ClosedLoopOptions::default()
            },
        )
    })?;
    let m = &d.margins;
    let open_flutter = open.sweep.points.first().map(|f| f.speed_m_s);
    let opt = |v: Option<f64>| v.map_or("-".to_string(), num);
    let mut t = Table::new(&["quantity", "value"]);
    let weights: Vec<String> = o
        .weights
        .iter()
        .map(|(l, w)| format!("{l}={w}"))
        .chain(std::iter::once(format!("command={}", o.command_weight)))
        .collect();
    for (q, v) in [
        ("design speed (m/s)", num(d.speed_m_s)),
        ("sensors", k.inputs.join(", ")),
        ("commands", k.outputs.join(", ")),
        (
            "weights",
            if o.weights.is_empty() {
                format!(
                    "default (root.bending_moment=1, tip.phi=1), command={}",
                    o.command_weight
                )
            } else {
                weights.join(", ")
            },
        ),
        (
            "noise",
            format!("gust={}, sensor={}", o.gust_intensity, o.sensor_noise),
        ),
        ("ltr q", o.ltr.map_or("off".to_string(), num)),
        ("compensator states", k.n_states().to_string()),
        ("open-loop flutter speed (m/s)", opt(open_flutter)),
        ("closed-loop flutter speed (m/s)", opt(cl.flutter_speed_m_s)),
        (
            "change of the flutter speed (%)",
            match (open_flutter, cl.flutter_speed_m_s) {
                (Some(a), Some(b)) => num(100.0 * (b / a - 1.0)),
                _ => "-".into(),
            },
        ),
        ("closed-loop status over the sweep", cl.status.to_string()),
        (
            "closed-loop divergence speed (m/s)",
            opt(cl.divergence_speed_m_s),
        ),
        ("GM+ at the design speed (dB)", opt(m.gain_margin_db_upper)),
        ("GM- at the design speed (dB)", opt(m.gain_margin_db_lower)),
        ("PM at the design speed (deg)", opt(m.phase_margin_deg)),
        ("disk margin α at the design speed", opt(m.disk_margin)),
        (
            "min σ(I + L) at the design speed",
            num(m.min_singular_value),
        ),
    ] {
        t.push(vec![q.to_string(), v]);
    }
    page.para(&format!(
        "LQG compensator designed at {} m/s on the state-space plant the case's theory builds (Jones' lags per strip, or Roger's fit of the doublet-lattice table; {} states), as `flexwing control` does (docs/control.md), and closed on the full plant at every speed of the case's sweep ({} speeds {u0}–{u1} m/s, ρ = {} kg/m³). Margins at the actuator input, loop broken at {}: gain margins from the Nyquist crossings (P = {} open-loop unstable poles at the design speed), phase margin, balanced disk margin.",
        d.speed_m_s,
        d.plant_states,
        speeds.len(),
        cl.density_kg_m3,
        k.outputs.join(", "),
        m.open_loop_unstable_poles
    ));
    for w in d.warnings.iter().chain(&cl.warnings).chain(&ms.warnings) {
        eprintln!("warning: control: {w}");
        page.para(&format!("Warning: {w}."));
    }
    page.table(
        dir,
        "control",
        &t,
        "LQG design, closed-loop flutter speed and margins",
        usize::MAX,
    );
    let mut mt = Table::new(&[
        "speed_m_s",
        "closed_loop_stable",
        "open_loop_unstable_poles",
        "gain_margin_db_upper",
        "gain_margin_db_lower",
        "phase_margin_deg",
        "disk_margin",
        "min_singular_value",
    ]);
    for s in &ms.margins {
        let x = &s.margins;
        mt.push(vec![
            num(s.speed_m_s),
            x.closed_loop_stable.to_string(),
            x.open_loop_unstable_poles.to_string(),
            opt(x.gain_margin_db_upper),
            opt(x.gain_margin_db_lower),
            opt(x.phase_margin_deg),
            opt(x.disk_margin),
            num(x.min_singular_value),
        ]);
    }
    page.table(
        dir,
        "margins",
        &mt,
        "Margins at the actuator input over speed",
        usize::MAX,
    );
    page.figure(
        dir,
        "margins_plot",
        &plot::margins_plot(&model.title, &ms, cl.flutter_speed_m_s),
        "Margins at the actuator input against speed: GM+ and GM- (Nyquist crossings), disk gain margin ±; phase margin and disk phase margin; disk margin α and min σ(I + L). Shaded: closed loop unstable (no margins); red line: closed-loop flutter speed",
        opts,
    )?;
    let w = &fa.modes().omega_rad_s;
    let top = 1.2 * w[w.len().min(4) - 1];
    if let Some(poles) = &open.poles {
        page.figure(
            dir,
            "root_locus_open",
            &plot::root_locus(&format!("{} (open loop)", model.title), &speeds, poles, &open.sweep.points, top),
            "Open-loop root locus of the aeroservoelastic plant over the speed sweep (state-space method), flutter points marked",
            opts,
        )?;
    }
    page.figure(
        dir,
        "root_locus_closed",
        &plot::root_locus(&format!("{} (closed loop)", model.title), &cl.speeds_m_s, &cl.poles, &[], top),
        "Closed-loop root locus with the LQG compensator over the same speeds (plant and compensator poles)",
        opts,
    )?;
    page.figure(
        dir,
        "vg_open_statespace",
        &plot::flutter_diagram(&model.title, &open.sweep.branches, &open.sweep.points)
            .with_divergence(open.divergence_m_s),
        "Open-loop V-g and V-f of the state-space plant",
        opts,
    )?;
    page.figure(
        dir,
        "vg_closed_statespace",
        &plot::flutter_diagram(
            &format!("{} (closed loop)", model.title),
            &cl.sweep.branches,
            &cl.sweep.points,
        )
        .with_divergence(cl.divergence_speed_m_s),
        "Closed-loop V-g and V-f: the structural branches followed through the loop's poles by nearest-pole continuity (compensator, servo and lag poles are kept off the branches as far as continuity allows; the root locus shows every pole, the findings any pole that goes unstable off a branch)",
        opts,
    )?;
    match open_flutter {
        Some(u) => gust_response_figure(page, dir, model, k, u, opts)?,
        None => page.para(
            "No open-loop flutter speed within the sweep: the closed-loop gust response at 1.1 × the flutter speed is not drawn.",
        ),
    }
    Ok(())
}

/// Gust length of the report's closed-loop gust response, in chords of the first aerodynamic
/// segment (docs/control.md: the Goland demonstration's 25 chords, the discrete gust of the
/// former FAR 25.341 with its gradient distance of 12.5 mean chords).
const REPORT_GUST_CHORDS: f64 = 25.0;
/// Peak gust velocity of the report's run (m/s): the response is linear in it below the limits.
const REPORT_GUST_M_S: f64 = 1.0;

/// The closed-loop 1-cos gust response at 1.1 × the open-loop flutter speed with the actuator
/// limits of `[actuator]` (issue 14 item 5), as `flexwing simulate --controller` runs it.
fn gust_response_figure(
    page: &mut Page,
    dir: &Path,
    model: &Model,
    k: &flexwing::statespace::StateSpace,
    open_flutter_m_s: f64,
    opts: &Options,
) -> Result<(), Error> {
    use flexwing::analysis::gust_response::{
        Excitation, GustResponseOptions, simulate_closed_loop,
    };
    let Some(chord_m) = model
        .segments
        .iter()
        .find_map(|s| s.aero)
        .map(|a| a.chord_m)
    else {
        page.para("No aerodynamic segment: no gust response.");
        return Ok(());
    };
    let speed = 1.1 * open_flutter_m_s;
    let duration_s = REPORT_GUST_CHORDS * chord_m / speed;
    let gust = Excitation::Signal(Signal::OneMinusCos {
        duration_s,
        amplitude: REPORT_GUST_M_S,
        t0_s: 0.05,
    });
    let run = opts.timed("closed-loop gust response", || {
        simulate_closed_loop(
            model,
            k,
            &GustResponseOptions {
                duration_s: Some(2.0),
                ..GustResponseOptions::new(speed, gust)
            },
        )
    })?;
    let mut text = format!(
        "Closed-loop response to a 1-cos gust of {REPORT_GUST_CHORDS} root chords ({} m, {} s) and peak {REPORT_GUST_M_S} m/s at {} m/s, 1.1 × the open-loop flutter speed; {} s in steps of {} s (exact ZOH of the loop).",
        num(REPORT_GUST_CHORDS * chord_m),
        num(duration_s),
        num(speed),
        num(run.duration_s),
        num(run.dt_s)
    );
    for f in &run.flaps {
        let lim = |v: Option<f64>| v.map_or("none".to_string(), num);
        let _ = write!(
            text,
            " {}: peak |angle| {} rad (limit {}), peak |rate| {} rad/s (limit {}), {}.",
            f.flap,
            num(f.peak_angle_rad),
            lim(f.angle_limit_rad),
            num(f.peak_rate_rad_s),
            lim(f.rate_limit_rad_s),
            match f.first_limit_s {
                Some(t) => format!("LIMIT HIT first at {} s", num(t)),
                None => "within its limits".to_string(),
            }
        );
    }
    page.para(&text);
    for w in &run.warnings {
        eprintln!("warning: control: gust response: {w}");
        page.para(&format!("Warning: {w}."));
    }
    page.figure(
        dir,
        "gust_response_closed",
        &plot::time_response(&format!("{} (closed loop, 1-cos gust)", model.title), &run.history),
        "Closed-loop 1-cos gust response: the gust (top), the sensors, the flap angle, rate and command",
        opts,
    )
}

fn build(a: Args, opts: &Options) -> Result<(), Error> {
    let out = a.out.clone();
    check_report_dir(&out, opts.force)?;
    let model = load_model(a.case.as_deref())?;
    let control = control_design(a.case.as_deref(), &model, opts)?;
    // Built in a temporary sibling, renamed into place when complete: a failed or interrupted
    // report leaves nothing behind.
    let staging = Staging::create(&out)?;
    let dir = staging.0.clone();
    // One prepared structure for the page's analyses: the modes are solved once and the
    // frequency response and the chirp take theirs from them.
    let st = Structural::new(model.clone(), &ChannelOptions::default())?;
    let avail = modal::available(st.structure());
    let mr = st.modes(&ModesOptions::default())?;
    let modes = &mr.modes;
    let mut page = Page::default();

    page.heading("Case");
    if !model.description.is_empty() {
        page.para(&model.description);
    }
    let (summary, segments) = summary_tables(&model, avail);
    if let Some(sec) = model.section {
        // A typical section: its own quantities, not the lowered beam's segment table.
        page.para(&format!(
            "{}. Plunge h is positive down, pitch α nose up (channels section.h, section.alpha); \
             the section is computed as a rigid one-element wing on root springs \
             (docs/case-file.md, \"[section]\"), and Theodorsen's strip theory on it is the exact \
             2-D theory.",
            sec.describe(model.flight.map(|f| f.density_kg_m3))
        ));
    } else {
        page.table(
            &dir,
            "summary",
            &summary,
            "Model summary (SI units)",
            usize::MAX,
        );
        page.table(&dir, "segments", &segments, "Segments", usize::MAX);
    }

    page.heading("Modes");
    page.table(
        &dir,
        "modes",
        &modes.table(),
        "Natural frequencies, labels and kinetic-energy fractions",
        12,
    );
    // The shapes at every node, for scripts (the page shows them as the figure below).
    page.files.push((
        dir.join("mode_shapes.csv"),
        modes
            .shapes_table(&st.structure().dofs, &model.node_x_m)
            .to_csv(),
    ));
    // Shapes along the span mean nothing for a section (its span is rigid): no figure.
    if model.section.is_none() {
        page.figure(
            &dir,
            "mode_shapes",
            &plot::mode_shapes(&model, &st.structure().dofs, modes),
            "Mode shapes along the span, interpolated with the element shape functions",
            opts,
        )?;
        page.animated_modes(&dir, &model, &st.structure().dofs, modes);
    }

    page.heading("Frequency response");
    // The frf command's analysis on a 1500-point grid: the direct band solve, or above
    // DIRECT_MAX_DOFS the automatic modal superposition with static correction.
    let fr = st.frf(
        &FrfOptions {
            omega_rad_s: Some(default_omega_grid(modes, 1500)?),
            ..FrfOptions::default()
        },
        None,
    )?;
    for n in &fr.notes {
        match n {
            Note::AutoSuperposition { dofs, modes } => eprintln!(
                "note: {dofs} DoFs: modal superposition on the lowest {modes} modes for the frequency response"
            ),
            n => eprintln!("note: {}", crate::common::note_text(n)),
        }
    }
    let how = match fr.method {
        FrfMethod::Modal { modes: n, .. } => format!(
            "Modal superposition on the lowest {n} modes with static correction: the model has {} DoFs, above the {DIRECT_MAX_DOFS} of direct solves (as frf, simulate and statespace do).",
            st.structure().len()
        ),
        FrfMethod::Direct { dofs } => format!(
            "Direct solve in physical coordinates ({dofs} DoFs): band LU of (1 + ig)K − ω²M + iωC at each frequency."
        ),
    };
    let frf = &fr.frf;
    page.figure(
        &dir,
        "bode",
        &plot::bode(
            &model.title,
            frf,
            &modes.omega_rad_s,
            &model.damping.describe(),
        ),
        &bode_caption(&model.damping),
        opts,
    )?;
    page.files.push((dir.join("frf.csv"), frf.table().to_csv()));
    page.para(&format!("{how} The full response is in frf.csv."));

    // The chirp needs a viscous modal damping (structural damping has no time domain).
    let chirp_modes = modes.len().min(12);
    if statespace::modal_damping(&model.damping, modes, "time response").is_ok() {
        page.heading("Time response");
        let f_end = modes.f_hz()[modes.len().min(3) - 1] * 1.2;
        let chirp = Signal::Chirp {
            f0_hz: 0.0,
            f1_hz: f_end,
            t_s: 10.0,
            amplitude: 1.0,
        };
        let (at, input, outputs) = if model.section.is_some() {
            (
                "on the plunge (section.h, down)",
                "section.h",
                ["section.h.acc", "section.h"],
            )
        } else {
            ("at the tip", "tip.v", ["tip.v.acc", "tip.v"])
        };
        let st = st.with_channels(&ChannelOptions {
            inputs: vec![input.into()],
            outputs: outputs.iter().map(|s| s.to_string()).collect(),
        })?;
        // The simulate command's analysis on the lowest modes (from the ones solved above),
        // exact ZOH mode by mode.
        let r = st.simulate(
            &SimulateOptions {
                method: Method::Zoh,
                dt_s: 1e-3,
                duration_s: Some(10.0),
                signals: vec![chirp],
                initial_mode: None,
                modes: Some(chirp_modes),
            },
            &mut || {},
        )?;
        let h = &r.history;
        page.figure(
            &dir,
            "chirp",
            &plot::time_response(&model.title, h),
            &format!(
                "Response to a 1 N chirp 0–{f_end:.1} Hz {at} over 10 s (ZOH, {chirp_modes} modes); damping: {}",
                model.damping.describe()
            ),
            opts,
        )?;
        page.files.push((dir.join("chirp.csv"), h.table().to_csv()));
    }

    if model.segments.iter().any(|s| s.aero.is_some()) {
        page.heading("Flutter");
        // The case's p-k analysis (Theodorsen strip theory, the case's density and speeds).
        let fa = FlutterAnalysis::new(&model, &FlutterOptions::default())?;
        for w in fa.warnings() {
            eprintln!("warning: {w}");
            page.para(&format!("Warning: {w}."));
        }
        let result = fa.run()?;
        let (n, basis, rho, speeds) = (
            fa.modes().len(),
            crate::flutter::basis_text(&fa),
            result.density_kg_m3,
            fa.speeds_m_s(),
        );
        let sweep = &result.sweep;
        let (branches, points) = (&sweep.branches, &sweep.points);
        for w in sweep.warnings() {
            eprintln!("warning: {w}");
        }
        let div = result.divergence_m_s;
        // `branch` is the 1-based branch number and `label` its mode label, as in the
        // flutter CSV; divergence is no branch.
        let mut t = Table::new(&[
            "kind",
            "speed_m_s",
            "omega_rad_s",
            "f_hz",
            "k",
            "branch",
            "label",
        ]);
        for f in points {
            t.push(vec![
                "flutter".into(),
                num(f.speed_m_s),
                num(f.omega_rad_s),
                num(f.omega_rad_s / (2.0 * std::f64::consts::PI)),
                num(f.k),
                (f.branch + 1).to_string(),
                f.label.clone(),
            ]);
        }
        if let Some(u) = div {
            t.push(vec![
                "divergence".into(),
                num(u),
                "0".into(),
                "0".into(),
                "0".into(),
                "-".into(),
                "-".into(),
            ]);
        }
        page.para(&format!(
            "p-k method, {}, ρ = {rho} kg/m³, {basis}, {} speeds from {} to {} m/s.",
            theory_text(&model),
            speeds.len(),
            speeds[0],
            speeds[speeds.len() - 1]
        ));
        for f in &sweep.findings {
            // Branches unstable at the lowest speed and unresolved crossings as table rows too,
            // so the table never reads as "no flutter".
            let (speed, omega) = match f {
                Finding::UnstableAtLowest {
                    speed_m_s,
                    omega_rad_s,
                    ..
                } => (num(*speed_m_s), num(*omega_rad_s)),
                Finding::RealRootCrossing { speed_m_s, .. } => (num(*speed_m_s), "0".into()),
                Finding::Restabilises {
                    speed_m_s,
                    omega_rad_s,
                    ..
                } => (num(*speed_m_s), num(*omega_rad_s)),
                Finding::Unresolved { unstable_m_s, .. } => (num(*unstable_m_s), "-".into()),
                Finding::TrackingLost { speed_m_s, .. } => (num(*speed_m_s), "-".into()),
                Finding::UnresolvedByLattice {
                    speed_m_s,
                    omega_rad_s,
                    ..
                } => (num(*speed_m_s), num(*omega_rad_s)),
            };
            t.push(vec![
                f.kind().into(),
                speed,
                omega,
                "-".into(),
                "-".into(),
                (f.branch() + 1).to_string(),
                f.label().to_string(),
            ]);
        }
        if sweep.stable_everywhere() {
            page.para(&format!(
                "No flutter: every branch is stable at every speed up to {} m/s.",
                speeds[speeds.len() - 1]
            ));
        }
        for f in &sweep.findings {
            page.para(&if f.is_warning() {
                format!("Warning: {}.", f.message())
            } else {
                format!("{}.", f.message())
            });
        }
        page.table(&dir, "flutter", &t, "Flutter and divergence", usize::MAX);
        page.figure(
            &dir,
            "vg",
            &plot::flutter_diagram(&model.title, branches, points).with_divergence(div),
            &format!(
                "V-g and V-f diagrams; circles: flutter points; dashed red: divergence; right axis: NASTRAN's g = −2ζ. Structural damping: {}",
                model.damping.describe()
            ),
            opts,
        )?;
        if model.aero_theory.lifting_surface() {
            dlm_sections(&mut page, &dir, &model, n, rho, points, opts)?;
        }
    }

    if let Some((spec, d)) = &control {
        control_section(&mut page, &dir, &model, spec, d, opts)?;
    }

    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t} — flexwing report</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}caption{{text-align:left;font-weight:bold}}figure{{margin:1em 0}}figure svg{{max-width:100%;height:auto}}.animated{{display:flex;flex-wrap:wrap;gap:8px}}.animated figure{{width:48%;margin:0}}</style></head>\n<body><h1>{t}</h1>\n<p>flexwing {v}: Euler–Bernoulli beam elements with torsion, SI units.</p>\n{b}</body></html>\n",
        t = esc(&model.title),
        v = env!("CARGO_PKG_VERSION"),
        b = page.body
    );
    for (path, bytes) in &page.files {
        write_atomic(path, bytes, true)?;
    }
    write_atomic(&dir.join("index.html"), html.as_bytes(), true)?;
    staging.commit(&out, opts.force)?;
    outln!(
        "{}: report written to {} ({} files)",
        model.title,
        out.join("index.html").display(),
        page.files.len() + 1 + page.body.matches("<figure").count()
    )?;
    Ok(())
}
