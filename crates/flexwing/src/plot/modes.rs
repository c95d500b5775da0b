//! Mode shapes along the span (paper Figs. 7–10): bending deflection and twist in separate panels,
//! each curve interpolated inside the elements with the element's own shape functions (Hermite
//! cubic for v, linear for φ), normalised to a unit peak.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT_FAMILY, Figure, colour, err, house_legend, house_mesh, padded};
use crate::assembly::{Dof, DofMap};
use crate::element::hermite;
use crate::modal::{ModeLabel, Modes};
use crate::model::Model;

/// At most this many modes are drawn (more are unreadable); the rest are in the tables.
pub const MAX_MODES: usize = 8;

/// Points per element for the interpolated curves.
const SUBDIV: usize = 12;

/// (mode index, legend, curve points (x, value), bending panel?)
type Curve = (usize, String, Vec<(f64, f64)>, bool);

pub struct ModeShapes {
    title: String,
    /// (mode index, legend, curve points (x, value), bending panel?)
    curves: Vec<Curve>,
    span_m: f64,
}

/// Nodal value of a DoF in a mode (0 where the support removed it).
fn nodal(dofs: &DofMap, modes: &Modes, mode: usize, node: usize, dof: Dof) -> f64 {
    dofs.eq(node, dof)
        .map_or(0.0, |e| modes.shapes()[(e, mode)])
}

/// Interpolated v(x) or φ(x) of one mode, root to tip.
pub fn interpolate(
    model: &Model,
    dofs: &DofMap,
    modes: &Modes,
    mode: usize,
    dof: Dof,
) -> Vec<(f64, f64)> {
    let mut pts = Vec::with_capacity(model.elements.len() * SUBDIV + 1);
    for (e, el) in model.elements.iter().enumerate() {
        let x0 = model.node_x_m[e];
        let a = [Dof::V, Dof::Theta].map(|d| nodal(dofs, modes, mode, e, d));
        let b = [Dof::V, Dof::Theta].map(|d| nodal(dofs, modes, mode, e + 1, d));
        let (p0, p1) = (
            nodal(dofs, modes, mode, e, Dof::Phi),
            nodal(dofs, modes, mode, e + 1, Dof::Phi),
        );
        let start = if e == 0 { 0 } else { 1 };
        for s in start..=SUBDIV {
            let xi = s as f64 / SUBDIV as f64;
            let y = match dof {
                Dof::Phi => p0 * (1.0 - xi) + p1 * xi,
                _ => {
                    let h = hermite(xi, el.length_m);
                    h[0] * a[0] + h[1] * a[1] + h[2] * b[0] + h[3] * b[1]
                }
            };
            pts.push((x0 + xi * el.length_m, y));
        }
    }
    let peak = pts.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    if peak > 0.0 {
        pts.iter_mut().for_each(|p| p.1 /= peak);
    }
    pts
}

/// The mode-shape figure: bending (and coupled) modes on top, torsion (and coupled) below.
pub fn mode_shapes(model: &Model, dofs: &DofMap, modes: &Modes) -> ModeShapes {
    let mut curves = Vec::new();
    let shown = modes.len().min(MAX_MODES);
    for i in 0..shown {
        let legend = format!(
            "{} {}: {:.2} rad/s ({:.2} Hz)",
            modes.names[i],
            modes.labels[i].as_str(),
            modes.omega_rad_s[i],
            modes.f_hz()[i]
        );
        let label = modes.labels[i];
        if label != ModeLabel::Torsion {
            curves.push((
                i,
                legend.clone(),
                interpolate(model, dofs, modes, i, Dof::V),
                true,
            ));
        }
        if label != ModeLabel::Bending {
            curves.push((
                i,
                legend,
                interpolate(model, dofs, modes, i, Dof::Phi),
                false,
            ));
        }
    }
    let title = if shown < modes.len() {
        format!("{} (first {shown} of {} modes)", model.title, modes.len())
    } else {
        model.title.clone()
    };
    ModeShapes {
        title,
        curves,
        span_m: model.span_m(),
    }
}

impl Figure for ModeShapes {
    fn size(&self) -> (u32, u32) {
        (1000, 900)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let root = root
            .titled(&format!("Mode shapes — {}", self.title), (FONT_FAMILY, 24))
            .map_err(err)?;
        let panels = root.split_evenly((2, 1));
        for (area, bending) in panels.iter().zip([true, false]) {
            let (caption, ylabel) = if bending {
                ("Bending: deflection v", "v / max|v| (-)")
            } else {
                ("Torsion: twist φ", "φ / max|φ| (-)")
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, (FONT_FAMILY, 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(padded(0.0, self.span_m), -1.1f64..1.1f64)
                .map_err(err)?;
            house_mesh(&mut chart.configure_mesh())
                .x_desc("span position x (m)")
                .y_desc(ylabel)
                .y_label_formatter(&|y| format!("{:.1}", if y.abs() < 1e-9 { 0.0 } else { *y }))
                .draw()
                .map_err(err)?;
            for (i, legend, pts, b) in &self.curves {
                if *b != bending {
                    continue;
                }
                let c = colour(*i);
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
                    .map_err(err)?
                    .label(legend.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            house_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        }
        Ok(())
    }
}
