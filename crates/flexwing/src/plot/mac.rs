//! The MAC matrix of a test–analysis correlation: one cell per (test mode, model mode), grey
//! from white (MAC 0) to black (MAC 1), the value printed in every cell, the pairs outlined in
//! red; the axes name the modes by number and frequency.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT_FAMILY, Figure, err};
use crate::correlation::Correlation;

pub struct MacMatrix<'a> {
    title: String,
    c: &'a Correlation,
}

/// The MAC matrix figure of a correlation.
pub fn mac_matrix<'a>(title: &str, c: &'a Correlation) -> MacMatrix<'a> {
    MacMatrix {
        title: title.to_string(),
        c,
    }
}

impl Figure for MacMatrix<'_> {
    fn size(&self) -> (u32, u32) {
        let cols = self.c.model_f_hz.len().max(1) as u32;
        let rows = self.c.test_f_hz.len().max(1) as u32;
        // 80 × 56 px a cell (room for a column's "2B 38.1 Hz"), within a legible frame.
        (
            (220 + 80 * cols).clamp(600, 2000),
            (200 + 56 * rows).clamp(400, 1400),
        )
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let (nt, nm) = (self.c.test_f_hz.len(), self.c.model_f_hz.len());
        let root = root
            .titled(&format!("MAC — {}", self.title), (FONT_FAMILY, 22))
            .map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(14)
            .x_label_area_size(70)
            .y_label_area_size(130)
            .build_cartesian_2d(0.0..nm.max(1) as f64, 0.0..nt.max(1) as f64)
            .map_err(err)?;
        let model = |v: &f64| -> String {
            let j = v.floor() as usize;
            match self.c.model_f_hz.get(j) {
                Some(f) if (v - j as f64 - 0.5).abs() < 1e-9 => {
                    format!("{} {:.1} Hz", self.c.model_names[j], f)
                }
                _ => String::new(),
            }
        };
        let test = |v: &f64| -> String {
            // Test mode 1 at the top: row i is drawn at nt − 1 − i.
            let r = v.floor() as usize;
            match nt
                .checked_sub(r + 1)
                .and_then(|i| self.c.test_f_hz.get(i).map(|f| (i, f)))
            {
                Some((i, f)) if (v - r as f64 - 0.5).abs() < 1e-9 => {
                    format!("test {} {:.3} Hz", i + 1, f)
                }
                _ => String::new(),
            }
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(2 * nm + 1)
            .y_labels(2 * nt + 1)
            .x_label_formatter(&model)
            .y_label_formatter(&test)
            .label_style((FONT_FAMILY, 12))
            .axis_desc_style((FONT_FAMILY, 14))
            .x_desc("model mode (name, frequency)")
            .y_desc("test mode")
            .draw()
            .map_err(err)?;
        for (i, row) in self.c.mac.iter().enumerate() {
            let y = (nt - 1 - i) as f64;
            for (j, &m) in row.iter().enumerate() {
                let g = (255.0 * (1.0 - m.clamp(0.0, 1.0))).round() as u8;
                let x = j as f64;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x, y), (x + 1.0, y + 1.0)],
                        RGBColor(g, g, g).filled(),
                    )))
                    .map_err(err)?;
                let ink = if m > 0.5 { WHITE } else { BLACK };
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{m:.2}"),
                        (x + 0.3, y + 0.6),
                        (FONT_FAMILY, 13).into_font().color(&ink),
                    )))
                    .map_err(err)?;
            }
        }
        for p in &self.c.pairs {
            let (x, y) = ((p.model - 1) as f64, (nt - p.test) as f64);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x, y), (x + 1.0, y + 1.0)],
                    RGBColor(214, 39, 40).stroke_width(3),
                )))
                .map_err(err)?;
        }
        Ok(())
    }
}
