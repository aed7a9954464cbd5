//! `plane_time.svg`: plane search time against triangle count on log–log axes (the thesis'
//! Figure 4.3), one series per plane method in the run plus the thesis' 13 published points.
//! On log–log axes a power law `t ∝ N^k` is a straight line of slope `k`, so the plot shows at a
//! glance whether a method scales like O(N) (the blind search) or better (the BVH root finder).
//! plotters' SVG backend writes text as `<text>` elements and needs no font library for that.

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

/// `(triangles, plane ms)` per plane method, each sorted by triangle count. Points that a log
/// axis cannot show (zero or missing time) are left out.
pub(crate) fn series_by_method(run: &RunRecord) -> BTreeMap<String, Vec<(f64, f64)>> {
    let mut series: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for row in &run.objects {
        if let (Some(method), Some(triangles), Some(ms)) = (&row.plane_method, row.triangles, row.plane_ms) {
            if triangles > 0 && ms > 0.0 && ms.is_finite() {
                series.entry(method.clone()).or_default().push((triangles as f64, ms));
            }
        }
    }
    for points in series.values_mut() {
        points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    }
    series
}

/// The SVG document.
pub(crate) fn render(run: &RunRecord) -> anyhow::Result<String> {
    let ours = series_by_method(run);
    let thesis: Vec<(f64, f64)> =
        THESIS_TABLE_4_1.iter().map(|row| (row.triangles as f64, row.plane_ms)).collect();
    let all = ours.values().flatten().chain(&thesis);
    let (x_range, y_range) = decade_ranges(all);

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

        let mut draw = |name: &str, points: &[(f64, f64)], colour: RGBColor| {
            chart
                .draw_series(LineSeries::new(points.iter().copied(), colour.stroke_width(2)))?
                .label(name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
            anyhow::Ok(())
        };
        for (i, (method, points)) in ours.iter().enumerate() {
            draw(method, points, PALETTE[i % PALETTE.len()])?;
        }
        draw(THESIS_SERIES, &thesis, THESIS_COLOUR)?;

        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        root.present()?;
    }
    Ok(svg)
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
        // 13 thesis points, and one point per timed object of ours.
        let circles = svg.matches("<circle").count();
        assert_eq!(circles, 13 + 4);
    }

    #[test]
    fn series_are_sorted_by_triangles() {
        let series = series_by_method(&sample_run());
        assert_eq!(series.keys().collect::<Vec<_>>(), ["box", "exact"]);
        let exact = &series["exact"];
        assert!(exact.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(exact.len(), 3);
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
