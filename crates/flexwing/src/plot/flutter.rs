//! V-g and V-f diagrams: damping ratio and frequency of every branch against speed, the flutter
//! points marked and annotated.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT_FAMILY, Figure, colour, err, house_legend, house_mesh, padded};
use crate::aero::{Branch, FlutterPoint};

pub struct FlutterDiagram<'a> {
    title: String,
    branches: &'a [Branch],
    points: &'a [FlutterPoint],
}

pub fn flutter_diagram<'a>(
    title: &str,
    branches: &'a [Branch],
    points: &'a [FlutterPoint],
) -> FlutterDiagram<'a> {
    FlutterDiagram {
        title: title.to_string(),
        branches,
        points,
    }
}

impl Figure for FlutterDiagram<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 850)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let root = root
            .titled(
                &format!("Flutter (V-g, V-f) — {}", self.title),
                (FONT_FAMILY, 22),
            )
            .map_err(err)?;
        let panels = root.split_evenly((2, 1));
        let all = |f: &dyn Fn(&Branch) -> &Vec<f64>| {
            self.branches
                .iter()
                .flat_map(|b| f(b).iter().copied())
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), v| {
                    (a.min(v), c.max(v))
                })
        };
        let (u0, u1) = all(&|b| &b.speed_m_s);
        for (p, area) in panels.iter().enumerate() {
            let (lo, hi) = if p == 0 {
                all(&|b| &b.damping)
            } else {
                all(&|b| &b.omega_rad_s)
            };
            let (lo, hi) = if p == 0 {
                (lo.max(-1.0), hi.min(1.0))
            } else {
                (0.0f64.min(lo), hi / (2.0 * std::f64::consts::PI))
            };
            let hi = if p == 1 { hi } else { hi.max(0.0) };
            let lo = if p == 0 { lo.min(0.0) } else { lo };
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(padded(u0, u1), padded(lo, hi))
                .map_err(err)?;
            house_mesh(&mut chart.configure_mesh())
                .x_desc("speed U (m/s)")
                .y_desc(if p == 0 {
                    "damping ratio ζ (-), < 0 unstable"
                } else {
                    "frequency f (Hz)"
                })
                .draw()
                .map_err(err)?;
            if p == 0 {
                chart
                    .draw_series(LineSeries::new(
                        vec![(u0, 0.0), (u1, 0.0)],
                        BLACK.stroke_width(1),
                    ))
                    .map_err(err)?;
            }
            for (i, b) in self.branches.iter().enumerate() {
                let c = colour(i);
                let ys: Vec<f64> = if p == 0 {
                    b.damping.clone()
                } else {
                    b.omega_rad_s
                        .iter()
                        .map(|w| w / (2.0 * std::f64::consts::PI))
                        .collect()
                };
                let pts: Vec<(f64, f64)> = b
                    .speed_m_s
                    .iter()
                    .copied()
                    .zip(ys)
                    .filter(|(_, y)| *y >= lo - 1.0 && *y <= hi + 1.0)
                    .collect();
                let s = chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(err)?;
                if p == 0 {
                    s.label(b.label.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                }
            }
            for f in self.points {
                let y = if p == 0 {
                    0.0
                } else {
                    f.omega_rad_s / (2.0 * std::f64::consts::PI)
                };
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (f.speed_m_s, y),
                        6,
                        BLACK.stroke_width(2),
                    )))
                    .map_err(err)?;
                let text = format!(
                    "flutter {:.1} m/s, {:.2} Hz",
                    f.speed_m_s,
                    f.omega_rad_s / (2.0 * std::f64::consts::PI)
                );
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (f.speed_m_s, y),
                        (FONT_FAMILY, 14).into_font().color(&BLACK),
                    )))
                    .map_err(err)?;
            }
            if p == 0 {
                house_legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
            }
        }
        Ok(())
    }
}
