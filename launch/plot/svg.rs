//! A small SVG plotter: panels with axes, ticks, unit labels, lines,
//! shapes and a legend. Enough for the thesis-style figures, no plotting
//! crate (the machine has 2 cores; the big ones pull in font rendering).
use std::fmt::Write as _;

/// A line's look.
#[derive(Debug, Clone, Copy)]
pub struct Pen {
    /// CSS colour.
    pub colour: &'static str,
    /// Stroke width, px.
    pub width: f64,
    /// Dashed.
    pub dashed: bool,
}

impl Pen {
    /// A solid line.
    pub const fn solid(colour: &'static str) -> Self {
        Self {
            colour,
            width: 1.6,
            dashed: false,
        }
    }

    /// A dashed line.
    pub const fn dashed(colour: &'static str) -> Self {
        Self {
            colour,
            width: 1.4,
            dashed: true,
        }
    }
}

/// Something drawn in data coordinates.
#[derive(Debug, Clone)]
pub enum Mark {
    /// A polyline.
    Line(Vec<[f64; 2]>, Pen),
    /// A filled polygon (a box obstacle).
    Polygon(Vec<[f64; 2]>, &'static str),
    /// A circle of a radius in data units (a disc obstacle).
    Disc([f64; 2], f64, &'static str),
    /// A marker of a fixed size in pixels, with a label.
    Point([f64; 2], &'static str, String),
}

/// One panel: axes and what is in them.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Above the panel.
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// Same scale on both axes (a map).
    pub equal_aspect: bool,
    /// The marks, drawn in order.
    pub marks: Vec<Mark>,
    /// Legend entries: pen and name.
    pub legend: Vec<(Pen, String)>,
}

impl Panel {
    fn bounds(&self) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut take = |p: [f64; 2], r: f64| {
            if p[0].is_finite() && p[1].is_finite() {
                b[0] = b[0].min(p[0] - r);
                b[1] = b[1].min(p[1] - r);
                b[2] = b[2].max(p[0] + r);
                b[3] = b[3].max(p[1] + r);
            }
        };
        for m in &self.marks {
            match m {
                Mark::Line(points, _) | Mark::Polygon(points, _) => {
                    points.iter().for_each(|p| take(*p, 0.0))
                }
                Mark::Disc(c, r, _) => take(*c, *r),
                Mark::Point(p, _, _) => take(*p, 0.0),
            }
        }
        if !b[0].is_finite() {
            return [0.0, 0.0, 1.0, 1.0];
        }
        for (lo, hi) in [(0, 2), (1, 3)] {
            let pad = ((b[hi] - b[lo]) * 0.08).max(1e-6);
            b[lo] -= pad;
            b[hi] += pad;
        }
        b
    }
}

/// Tick positions: about `n` round numbers across `lo..hi`.
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let raw = (hi - lo) / n as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + step * 1e-9 {
        out.push(if t.abs() < step * 1e-9 { 0.0 } else { t });
        t += step;
    }
    out
}

fn label(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

const PANEL_W: f64 = 620.0;
const MARGIN: [f64; 4] = [70.0, 40.0, 20.0, 55.0]; // left, top, right, bottom

/// Panels laid out `columns` wide, with an overall title; the SVG text.
pub fn figure(title: &str, panels: &[Panel], columns: usize, panel_h: f64) -> String {
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns);
    let (cell_w, cell_h) = (PANEL_W, panel_h);
    let (width, height) = (cell_w * columns as f64, cell_h * rows as f64 + 40.0);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="26" text-anchor="middle" font-size="16" font-weight="bold">{}</text>"#,
        width / 2.0,
        escape(title)
    );
    for (i, panel) in panels.iter().enumerate() {
        let (col, row) = (i % columns, i / columns);
        draw_panel(
            &mut svg,
            panel,
            [
                col as f64 * cell_w,
                40.0 + row as f64 * cell_h,
                cell_w,
                cell_h,
            ],
        );
    }
    svg.push_str("</svg>\n");
    svg
}

fn draw_panel(svg: &mut String, panel: &Panel, cell: [f64; 4]) {
    let [cx, cy, cw, ch] = cell;
    let (left, top) = (cx + MARGIN[0], cy + MARGIN[1]);
    let (w, h) = (cw - MARGIN[0] - MARGIN[2], ch - MARGIN[1] - MARGIN[3]);
    let mut b = panel.bounds();
    if panel.equal_aspect {
        // Widen the short side so one metre is as long both ways.
        let scale = ((b[2] - b[0]) / w).max((b[3] - b[1]) / h);
        let (mx, my) = ((b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0);
        b = [
            mx - scale * w / 2.0,
            my - scale * h / 2.0,
            mx + scale * w / 2.0,
            my + scale * h / 2.0,
        ];
    }
    let sx = |x: f64| left + (x - b[0]) / (b[2] - b[0]) * w;
    let sy = |y: f64| top + h - (y - b[1]) / (b[3] - b[1]) * h;
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{}" text-anchor="middle" font-size="13" font-weight="bold">{}</text>"#,
        left + w / 2.0,
        top - 10.0,
        escape(&panel.title)
    );
    let _ = writeln!(
        svg,
        r##"<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="#444"/>"##
    );
    for t in ticks(b[0], b[2], 8) {
        let x = sx(t);
        let _ = writeln!(
            svg,
            r##"<line x1="{x}" y1="{top}" x2="{x}" y2="{}" stroke="#ddd"/><text x="{x}" y="{}" text-anchor="middle">{}</text>"##,
            top + h,
            top + h + 16.0,
            label(t)
        );
    }
    for t in ticks(b[1], b[3], 6) {
        let y = sy(t);
        let _ = writeln!(
            svg,
            r##"<line x1="{left}" y1="{y}" x2="{}" y2="{y}" stroke="#ddd"/><text x="{}" y="{}" text-anchor="end">{}</text>"##,
            left + w,
            left - 6.0,
            y + 4.0,
            label(t)
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        left + w / 2.0,
        top + h + 36.0,
        escape(&panel.x_label)
    );
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})">{}</text>"#,
        cx + 18.0,
        top + h / 2.0,
        cx + 18.0,
        top + h / 2.0,
        escape(&panel.y_label)
    );
    let _ = writeln!(
        svg,
        r#"<svg x="{left}" y="{top}" width="{w}" height="{h}" viewBox="{left} {top} {w} {h}" overflow="hidden">"#
    );
    for m in &panel.marks {
        match m {
            Mark::Line(points, pen) => {
                let path: Vec<String> = points
                    .iter()
                    .filter(|p| p[0].is_finite() && p[1].is_finite())
                    .map(|p| format!("{:.1},{:.1}", sx(p[0]), sy(p[1])))
                    .collect();
                let dash = if pen.dashed {
                    r#" stroke-dasharray="6 4""#
                } else {
                    ""
                };
                let _ = writeln!(
                    svg,
                    r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{}"{dash}/>"#,
                    path.join(" "),
                    pen.colour,
                    pen.width
                );
            }
            Mark::Polygon(points, fill) => {
                let path: Vec<String> = points
                    .iter()
                    .map(|p| format!("{:.1},{:.1}", sx(p[0]), sy(p[1])))
                    .collect();
                let _ = writeln!(
                    svg,
                    r##"<polygon points="{}" fill="{fill}" stroke="#333"/>"##,
                    path.join(" ")
                );
            }
            Mark::Disc(c, r, fill) => {
                let radius = r / (b[2] - b[0]) * w;
                let _ = writeln!(
                    svg,
                    r##"<circle cx="{:.1}" cy="{:.1}" r="{radius:.1}" fill="{fill}" stroke="#333"/>"##,
                    sx(c[0]),
                    sy(c[1])
                );
            }
            Mark::Point(p, colour, text) => {
                let (x, y) = (sx(p[0]), sy(p[1]));
                let _ = writeln!(
                    svg,
                    r#"<circle cx="{x:.1}" cy="{y:.1}" r="5" fill="{colour}"/><text x="{:.1}" y="{:.1}">{}</text>"#,
                    x + 8.0,
                    y - 6.0,
                    escape(text)
                );
            }
        }
    }
    svg.push_str("</svg>\n");
    for (i, (pen, name)) in panel.legend.iter().enumerate() {
        let box_w = 40.0 + 7.0 * name.chars().count() as f64;
        let (x, y) = (left + w - box_w - 4.0, top + 16.0 + 18.0 * i as f64);
        let dash = if pen.dashed {
            r#" stroke-dasharray="6 4""#
        } else {
            ""
        };
        let _ = writeln!(
            svg,
            r#"<rect x="{}" y="{}" width="{box_w}" height="18" fill="white" fill-opacity="0.7"/><line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="{}" stroke-width="2.5"{dash}/><text x="{}" y="{}">{}</text>"#,
            x - 4.0,
            y - 11.0,
            x,
            x + 26.0,
            pen.colour,
            x + 32.0,
            y + 4.0,
            escape(name)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(-0.013, 0.27, 6);
        assert_eq!(t.first().copied(), Some(0.0));
        assert!(t.windows(2).all(|w| (w[1] - w[0] - 0.05).abs() < 1e-12));
    }

    #[test]
    fn a_figure_is_one_svg_with_every_label() {
        let panel = Panel {
            title: "Speed".into(),
            x_label: "time (s)".into(),
            y_label: "speed (m/s)".into(),
            marks: vec![Mark::Line(vec![[0.0, 0.0], [1.0, 0.25]], Pen::solid("red"))],
            legend: vec![(Pen::solid("red"), "v <ref>".into())],
            ..Panel::default()
        };
        let svg = figure("A & B", &[panel], 1, 300.0);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        for text in [
            "time (s)",
            "speed (m/s)",
            "v &lt;ref&gt;",
            "A &amp; B",
            "<polyline",
        ] {
            assert!(svg.contains(text), "{text}");
        }
    }
}
