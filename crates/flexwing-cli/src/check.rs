use std::path::PathBuf;

use flexwing::assembly::assemble;
use flexwing::model::{Damping, Support};
use flexwing::{Error, modal};

use crate::common::Options;
use crate::common::outln;

#[derive(clap::Args)]
pub struct Args {
    /// Case file (TOML).
    case: PathBuf,
}

pub fn run(a: Args, _opts: &Options) -> Result<(), Error> {
    let model = crate::common::load_model(Some(&a.case))?;
    let s = assemble(&model);
    let first = modal::solve(&s, Some(1))?;
    outln!("{}: ok", a.case.display())?;
    outln!("  title        {}", model.title)?;
    outln!("  segments     {}", model.segments.len())?;
    for (i, seg) in model.segments.iter().enumerate() {
        let p = seg.props;
        outln!(
            "    [{}] length {} m, {} elements, EI {:.4e} N·m², GJ {:.4e} N·m², m {} kg/m, j {:.4e} kg·m, cg_offset {} m",
            i + 1,
            seg.length_m,
            seg.elements,
            p.ei,
            p.gj,
            p.m,
            p.j,
            p.cg_offset_m
        )?;
    }
    outln!("  nodes        {}", model.node_count())?;
    outln!("  elements     {}", model.elements.len())?;
    outln!(
        "  DoFs         {} free{}",
        modal::available(&s),
        match model.support {
            Support::Clamped => " (root clamped by elimination)".to_string(),
            Support::Penalty { .. } =>
                format!(" + {} penalized root DoFs", s.dofs.penalized().len()),
        }
    )?;
    outln!("  span         {} m", model.span_m())?;
    outln!("  total mass   {:.6} kg", model.total_mass_kg())?;
    outln!("  point masses {}", model.point_masses.len())?;
    outln!(
        "  damping      {}",
        match &model.damping {
            Damping::None => "none".to_string(),
            Damping::Rayleigh { a0, a1 } => format!("Rayleigh a0 = {a0} 1/s, a1 = {a1} s"),
            Damping::Modal(m) => format!(
                "modal, {} ratios given, {} for the rest",
                m.per_mode.len(),
                m.rest
            ),
            Damping::Structural { g } => format!("structural g = {g}"),
        }
    )?;
    outln!(
        "  first mode   {:.4} rad/s ({:.4} Hz, {})",
        first.omega_rad_s[0],
        first.f_hz()[0],
        first.labels[0].as_str()
    )?;
    Ok(())
}
