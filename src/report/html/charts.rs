//! The report's plots as inline SVG with a `<title>` on every point, so a browser shows the
//! object and its value on hover without any script: a log–log scatter (plane time against
//! triangles, points only, so equal triangle counts cannot draw zig-zags) and a dot chart with one
//! row per object (tool distance, RE_V, feasible share). Log axes span whole decades; a value a
//! log axis cannot show (zero) sits on the axis' left edge as a hollow dot, labelled with its value.

use std::fmt::Write as _;

use crate::report::markdown::format_significant;
use crate::text::escape_markup as escape;

/// One series: its name, CSS colour and points.
pub(super) struct Series<P> {
    pub(super) name: String,
    pub(super) colour: &'static str,
    pub(super) points: Vec<P>,
}

/// A scatter point: x, y and its hover label.
pub(super) struct Point {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) label: String,
}

/// A dot chart value: the row (object) index and the value.
pub(super) struct Dot {
    pub(super) row: usize,
    pub(super) value: f64,
}

/// How a dot chart's value axis is scaled.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Axis {
    Linear { min: f64, max: f64 },
    Log,
}

const WIDTH: f64 = 760.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;

/// Whole decades around the positive values, at least one decade wide.
fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let lo = lo.log10().floor();
    (lo, hi.log10().ceil().max(lo + 1.0))
}

fn tick(exponent: f64) -> String {
    format_significant(10f64.powf(exponent))
}

fn legend<P>(out: &mut String, series: &[Series<P>], y: f64) {
    let mut x = LEFT;
    for s in series {
        let _ = write!(
            out,
            r#"<circle cx="{x}" cy="{y}" r="4" fill="{c}"/><text x="{tx}" y="{ty}">{name}</text>"#,
            c = s.colour,
            tx = x + 8.0,
            ty = y + 4.0,
            name = escape(&s.name)
        );
        x += 16.0 + 7.0 * s.name.chars().count() as f64;
    }
}

/// Log–log scatter of `series`, points only.
pub(super) fn scatter(title: &str, x_label: &str, y_label: &str, series: &[Series<Point>]) -> String {
    let height = 420.0;
    let (bottom, plot_w, plot_h) = (50.0, WIDTH - LEFT - RIGHT, height - TOP - 50.0);
    let (x0, x1) = decades(series.iter().flat_map(|s| s.points.iter().map(|p| p.x)));
    let (y0, y1) = decades(series.iter().flat_map(|s| s.points.iter().map(|p| p.y)));
    let px = |x: f64| LEFT + (x.log10() - x0) / (x1 - x0) * plot_w;
    let py = |y: f64| TOP + plot_h - (y.log10() - y0) / (y1 - y0) * plot_h;
    let mut out = format!(
        r#"<svg class="chart" viewBox="0 0 {WIDTH} {height}" role="img"><text class="title" x="{LEFT}" y="20">{}</text>"#,
        escape(title)
    );
    let _ = write!(out, r#"<rect class="frame" x="{LEFT}" y="{TOP}" width="{plot_w}" height="{plot_h}"/>"#);
    for e in (x0 as i32)..=(x1 as i32) {
        let x = LEFT + (e as f64 - x0) / (x1 - x0) * plot_w;
        let _ = write!(
            out,
            r#"<line class="grid" x1="{x}" y1="{TOP}" x2="{x}" y2="{b}"/><text x="{x}" y="{t}" text-anchor="middle">{}</text>"#,
            tick(e as f64),
            b = TOP + plot_h,
            t = TOP + plot_h + 16.0
        );
    }
    for e in (y0 as i32)..=(y1 as i32) {
        let y = TOP + plot_h - (e as f64 - y0) / (y1 - y0) * plot_h;
        let _ = write!(
            out,
            r#"<line class="grid" x1="{LEFT}" y1="{y}" x2="{r}" y2="{y}"/><text x="{l}" y="{t}" text-anchor="end">{}</text>"#,
            tick(e as f64),
            r = LEFT + plot_w,
            l = LEFT - 6.0,
            t = y + 4.0
        );
    }
    let _ = write!(
        out,
        r#"<text x="{cx}" y="{by}" text-anchor="middle">{}</text><text transform="translate(16 {cy}) rotate(-90)" text-anchor="middle">{}</text>"#,
        escape(x_label),
        escape(y_label),
        cx = LEFT + plot_w / 2.0,
        by = height - bottom + 40.0,
        cy = TOP + plot_h / 2.0
    );
    for s in series {
        for p in s.points.iter().filter(|p| p.x > 0.0 && p.y > 0.0) {
            let _ = write!(
                out,
                r#"<circle class="point" cx="{:.1}" cy="{:.1}" r="4.5" fill="{}"><title>{}</title></circle>"#,
                px(p.x),
                py(p.y),
                s.colour,
                escape(&p.label)
            );
        }
    }
    legend(&mut out, series, TOP + 16.0);
    out.push_str("</svg>");
    out
}

/// One row per entry of `rows`, a dot per series value on a shared value axis.
pub(super) fn dots(title: &str, unit: &str, rows: &[String], axis: Axis, series: &[Series<Dot>]) -> String {
    let row_h = 18.0;
    let left = 190.0;
    let plot_w = WIDTH - left - RIGHT;
    let plot_h = row_h * rows.len().max(1) as f64;
    let height = TOP + 28.0 + plot_h + 40.0;
    let top = TOP + 28.0;
    let (v0, v1) = match axis {
        Axis::Linear { min, max } => (min, max),
        Axis::Log => decades(series.iter().flat_map(|s| s.points.iter().map(|d| d.value))),
    };
    let position = |v: f64| -> Option<f64> {
        let f = match axis {
            Axis::Linear { .. } => (v - v0) / (v1 - v0),
            Axis::Log if v > 0.0 => (v.log10() - v0) / (v1 - v0),
            Axis::Log => return None,
        };
        Some(left + f.clamp(0.0, 1.0) * plot_w)
    };
    let mut out = format!(
        r#"<svg class="chart" viewBox="0 0 {WIDTH} {height}" role="img"><text class="title" x="{left}" y="20">{}</text>"#,
        escape(title)
    );
    let _ = write!(out, r#"<rect class="frame" x="{left}" y="{top}" width="{plot_w}" height="{plot_h}"/>"#);
    let ticks: Vec<(f64, String)> = match axis {
        Axis::Linear { min, max } => {
            (0..=5).map(|k| min + (max - min) * k as f64 / 5.0).map(|v| (v, format_significant(v))).collect()
        }
        Axis::Log => ((v0 as i32)..=(v1 as i32)).map(|e| (10f64.powi(e), tick(e as f64))).collect(),
    };
    for (v, text) in ticks {
        if let Some(x) = position(v) {
            let _ = write!(
                out,
                r#"<line class="grid" x1="{x}" y1="{top}" x2="{x}" y2="{b}"/><text x="{x}" y="{t}" text-anchor="middle">{text}</text>"#,
                b = top + plot_h,
                t = top + plot_h + 16.0
            );
        }
    }
    let _ = write!(
        out,
        r#"<text x="{cx}" y="{y}" text-anchor="middle">{}</text>"#,
        escape(unit),
        cx = left + plot_w / 2.0,
        y = top + plot_h + 34.0
    );
    for (i, name) in rows.iter().enumerate() {
        let y = top + row_h * (i as f64 + 0.5);
        let _ = write!(
            out,
            r#"<text x="{x}" y="{t}" text-anchor="end">{}</text>"#,
            escape(name),
            x = left - 6.0,
            t = y + 4.0
        );
    }
    for s in series {
        for d in &s.points {
            let y = top + row_h * (d.row as f64 + 0.5);
            let label = format!("{}: {} ({}) {unit}", rows[d.row], format_significant(d.value), s.name);
            let (x, fill) = match position(d.value) {
                Some(x) => (x, s.colour.to_string()),
                None => (left, "none".to_string()),
            };
            let _ = write!(
                out,
                r#"<circle class="point" cx="{x:.1}" cy="{y:.1}" r="4.5" fill="{fill}" stroke="{c}"><title>{}</title></circle>"#,
                escape(&label),
                c = s.colour
            );
        }
    }
    legend(&mut out, series, TOP + 4.0);
    out.push_str("</svg>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_point_has_a_hover_label_and_zeros_sit_on_the_edge() {
        let series = [Series {
            name: "ours".into(),
            colour: "#1f77b4",
            points: vec![Dot { row: 0, value: 1e-13 }, Dot { row: 1, value: 0.0 }],
        }];
        let svg = dots("RE_V", "%", &["bunny".into(), "cube".into()], Axis::Log, &series);
        assert_eq!(svg.matches("<title>").count(), 2);
        assert!(svg.contains("<title>cube: 0 (ours) %</title>"));
        assert!(svg.contains(r#"fill="none""#));
    }

    #[test]
    fn the_scatter_draws_points_and_no_lines_between_them() {
        let points = vec![
            Point { x: 100.0, y: 1.0, label: "a".into() },
            Point { x: 100.0, y: 3.0, label: "b".into() },
            Point { x: 1000.0, y: 2.0, label: "c".into() },
        ];
        let svg = scatter("t", "x", "y", &[Series { name: "exact".into(), colour: "red", points }]);
        assert_eq!(svg.matches("<circle class=\"point\"").count(), 3);
        assert!(!svg.contains("<path") && !svg.contains("<polyline"));
    }
}
