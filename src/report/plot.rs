//! `plane_time.svg`: plane search time against triangle count on log–log axes (the thesis'
//! Figure 4.3), one series per plane method in the run plus the thesis' 13 published points.
//! On log–log axes a power law `t ∝ N^k` is a straight line of slope `k`, so the plot shows at a
//! glance whether a method scales like O(N) (the blind search) or better (the BVH root finder).
//! Our objects are points only, each labelled with its name (and a hover `<title>`): a line through
//! them in triangle order would zig-zag wherever objects share a triangle count. The thesis'
//! series keeps its line, as in its figure. plotters' SVG backend writes text as `<text>` elements
//! and needs no font library for that.

use std::collections::BTreeMap;

use plotters::prelude::*;

use super::thesis::THESIS_TABLE_4_1;
use super::Exporter;
use crate::record::RunRecord;

/// Label of the reference series.
pub(crate) const THESIS_SERIES: &str = "thesis 2020 (Unity)";

const SIZE: (u32, u32) = (800, 560);

/// Series colours in method order; the thesis is always grey.
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];
const THESIS_COLOUR: RGBColor = RGBColor(110, 110, 110);

pub(crate) struct PlaneTimePlot;

impl Exporter for PlaneTimePlot {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>> {
        Ok(render(run)?.into_bytes())
    }
}

/// One timed object: triangles, plane ms and its name.
pub(crate) type TimedObject = (f64, f64, String);

/// The timed objects per plane method, each sorted by triangle count, then name. Points that a
/// log axis cannot show (zero or missing time) are left out.
pub(crate) fn series_by_method(run: &RunRecord) -> BTreeMap<String, Vec<TimedObject>> {
    let mut series: BTreeMap<String, Vec<TimedObject>> = BTreeMap::new();
    for row in &run.objects {
        if let (Some(method), Some(triangles), Some(ms)) = (&row.plane_method, row.triangles, row.plane_ms) {
            if triangles > 0 && ms > 0.0 && ms.is_finite() {
                series.entry(method.clone()).or_default().push((triangles as f64, ms, row.object.clone()));
            }
        }
    }
    for points in series.values_mut() {
        points.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.2.cmp(&b.2)));
    }
    series
}

/// The SVG document.
pub(crate) fn render(run: &RunRecord) -> anyhow::Result<String> {
    let ours = series_by_method(run);
    let thesis: Vec<(f64, f64)> =
        THESIS_TABLE_4_1.iter().map(|row| (row.triangles as f64, row.plane_ms)).collect();
    let all: Vec<(f64, f64)> =
        ours.values().flatten().map(|p| (p.0, p.1)).chain(thesis.iter().copied()).collect();
    let (x_range, y_range) = decade_ranges(all.iter());

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption("Halving-plane search time", ("sans-serif", 22))
            .margin(16)
            // Room for the last tick label, which is centred on the right edge.
            .margin_right(40)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d((x_range.0..x_range.1).log_scale(), (y_range.0..y_range.1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("triangles")
            .y_desc("plane search time [ms]")
            .label_style(("sans-serif", 14))
            .x_label_formatter(&|x| tick_label(*x))
            .y_label_formatter(&|y| tick_label(*y))
            .draw()?;

        for (i, (method, points)) in ours.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(points.iter().map(|p| Circle::new((p.0, p.1), 4, colour.filled())))?
                .label(crate::text::xml_chars(method))
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
            let font = ("sans-serif", 11).into_font().color(&colour);
            chart.draw_series(
                points.iter().map(|p| Text::new(crate::text::xml_chars(&p.2), (p.0, p.1), font.clone())),
            )?;
        }
        chart
            .draw_series(LineSeries::new(thesis.iter().copied(), THESIS_COLOUR.stroke_width(2)))?
            .label(THESIS_SERIES)
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], THESIS_COLOUR.stroke_width(2)));
        chart.draw_series(thesis.iter().map(|&p| Circle::new(p, 4, THESIS_COLOUR.filled())))?;

        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        root.present()?;
    }
    // Hover labels: our points are the first circles drawn, in series order.
    let labels = ours.values().flatten().map(|p| format!("{}: {} triangles, {} ms", p.2, p.0, p.1));
    Ok(with_titles(&svg, labels))
}

/// `svg` with the `n`-th `<circle …/>` given the `n`-th label as its `<title>`.
fn with_titles(svg: &str, labels: impl Iterator<Item = String>) -> String {
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    for label in labels {
        let Some(start) = rest.find("<circle") else { break };
        let Some(end) = rest[start..].find("/>").map(|e| start + e) else { break };
        out.push_str(&rest[..end]);
        out.push_str("><title>");
        out.push_str(&crate::text::escape_markup(&label));
        out.push_str("</title></circle>");
        rest = &rest[end + 2..];
    }
    out.push_str(rest);
    out
}

/// `10`, `0.1`, `1000`: shortest form, no `10.0`.
fn tick_label(value: f64) -> String {
    format!("{value}")
}

/// Axis ranges that start and end on powers of ten around all points, at least one decade wide.
fn decade_ranges<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for &(px, py) in points {
        x = (x.0.min(px), x.1.max(px));
        y = (y.0.min(py), y.1.max(py));
    }
    (decades(x), decades(y))
}

fn decades((low, high): (f64, f64)) -> (f64, f64) {
    if !(low.is_finite() && high.is_finite()) {
        return (1.0, 10.0);
    }
    let lo = low.log10().floor();
    let hi = high.log10().ceil().max(lo + 1.0);
    (10f64.powf(lo), 10f64.powf(hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::sample_run;

    #[test]
    fn same_run_gives_the_same_bytes() {
        let run = sample_run();
        assert_eq!(render(&run).unwrap(), render(&run).unwrap());
    }

    #[test]
    fn has_title_axes_legend_and_a_series_per_method() {
        let svg = render(&sample_run()).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
        for text in [
            "Halving-plane search time",
            "triangles",
            "plane search time [ms]",
            "\nexact\n",
            "\nbox\n",
            THESIS_SERIES,
        ] {
            assert!(svg.contains(text), "no {text:?} in the SVG");
        }
        assert!(svg.contains("<text"));
        // 13 thesis points, one per timed object of ours and a legend mark per method.
        let circles = svg.matches("<circle").count();
        assert_eq!(circles, 13 + 4 + 2);
        assert_eq!(svg.matches("<title>").count(), 4, "each of our points has a hover label");
        // Points only for ours: the one line through more than two points is the thesis' 13.
        let long_lines: Vec<usize> = svg
            .split("<polyline")
            .skip(1)
            .map(|line| {
                line.split("points=\"")
                    .nth(1)
                    .unwrap_or("")
                    .split('"')
                    .next()
                    .unwrap_or("")
                    .split_whitespace()
                    .count()
            })
            .filter(|&points| points > 2)
            .collect();
        assert_eq!(long_lines, [13]);
    }

    #[test]
    fn series_are_sorted_by_triangles_then_name() {
        let series = series_by_method(&sample_run());
        assert_eq!(series.keys().collect::<Vec<_>>(), ["box", "exact"]);
        let exact = &series["exact"];
        assert!(exact.windows(2).all(|w| w[0].0 < w[1].0 || (w[0].0 == w[1].0 && w[0].2 <= w[1].2)));
        assert_eq!(exact.len(), 3);
    }

    #[test]
    fn every_object_point_is_named_in_the_svg() {
        let run = sample_run();
        let svg = render(&run).unwrap();
        for points in series_by_method(&run).values() {
            for p in points {
                assert!(
                    svg.contains(&format!(">{}<", p.2)) || svg.contains(&format!("\n{}\n", p.2)),
                    "no label {}",
                    p.2
                );
            }
        }
    }

    #[test]
    fn an_empty_run_still_plots_the_thesis() {
        let mut run = sample_run();
        run.objects.clear();
        let svg = render(&run).unwrap();
        assert!(svg.contains(THESIS_SERIES));
    }

    #[test]
    fn ranges_snap_to_decades() {
        assert_eq!(decades((12.0, 17582.0)), (10.0, 100_000.0));
        assert_eq!(decades((4.0, 4.0)), (1.0, 10.0));
    }
}
