//! `report.html`: the run in one self-contained page that works offline from `file://` and
//! fetches nothing. It has the metrics table (click a header to sort, pick the columns; it scrolls
//! sideways under a fixed object column), inline SVG plots with hover labels, the comparison with
//! the thesis, the skipped targets by reason, the errors and warnings, and for every object exported
//! with `--export` an interactive view of its `.glb` scene, embedded as base64. The viewer is our
//! own ~600 lines of WebGL 2 (`math.js`, `glb.js`, `viewer.js`, with the tables' `tables.js`), not a
//! vendored engine: it needs only the glTF subset cutsim writes, and keeps the page a few tens of
//! kilobytes plus the scenes (three.js with its loader would add about 700 kB to every report).

mod charts;

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use base64::Engine as _;
use serde_json::Value;

use self::charts::{Axis, Dot, Point, Series};
use super::markdown::{format_significant, MISSING, RESULT_COLUMNS, TABLE_ERROR_CHARS, TEXT_COLUMNS};
use super::thesis::{thesis_row_for, THESIS_TABLE_4_1};
use crate::record::{row_fields, Row, RunRecord, Status};
use crate::robot::feasibility::REASON_FAMILIES;

/// The report's file name inside the results directory.
pub(crate) const FILE_NAME: &str = "report.html";

/// The page's script, in order: each file is a part of one function scope (see math.js).
const SCRIPTS: [&str; 4] =
    [include_str!("math.js"), include_str!("glb.js"), include_str!("viewer.js"), include_str!("tables.js")];
const STYLE: &str = include_str!("report.css");

/// Series colours: ours in method order, the thesis grey.
const PALETTE: [&str; 4] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];
const THESIS_COLOUR: &str = "#6e6e6e";

/// One object's scene to embed.
pub(crate) struct EmbeddedScene {
    pub(crate) object: String,
    pub(crate) glb: Vec<u8>,
}

/// Writes `report.html` into `out_dir`, embedding the scene `<object>.glb` of every ok object
/// from the first of `scene_dirs` that has it. Returns the ok objects none of them has (without
/// `scene_dirs` the report has no 3D views, and nothing is missing).
pub(crate) fn write_report(
    run: &RunRecord,
    out_dir: &Path,
    scene_dirs: &[&Path],
) -> anyhow::Result<Vec<String>> {
    let mut scenes = Vec::new();
    let mut missing = Vec::new();
    // Without folders to look in, the report has no views and none is missing.
    let wanted = run.objects.iter().filter(|r| r.status == Status::Ok && !scene_dirs.is_empty());
    for row in wanted {
        let name = format!("{}.glb", crate::export::stem::export_stem(&row.object));
        match scene_dirs.iter().map(|dir| dir.join(&name)).find(|path| path.is_file()) {
            Some(path) => {
                let glb = std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
                scenes.push(EmbeddedScene { object: row.object.clone(), glb });
            }
            None => missing.push(row.object.clone()),
        }
    }
    crate::files::write_replacing(&out_dir.join(FILE_NAME), render(run, &scenes).as_bytes())?;
    Ok(missing)
}

/// Text made safe for HTML and SVG, in elements and in quoted attributes.
use crate::text::escape_markup as escape;

/// An id made of letters, digits and `-` for an object name, different for different names.
fn anchor(object: &str) -> String {
    crate::text::element_id(object)
}

/// The whole page.
pub(crate) fn render(run: &RunRecord, scenes: &[EmbeddedScene]) -> String {
    let mut out = String::new();
    let ok = run.objects.iter().filter(|r| r.status == Status::Ok).count();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>cutsim report</title>\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><style>{STYLE}</style></head><body>\
         <h1>cutsim report</h1><p>{} {}: {} objects, {ok} ok, {} failed.</p>",
        escape(&run.tool),
        escape(&run.version),
        run.objects.len(),
        run.objects.len() - ok
    );
    if !scenes.is_empty() {
        out.push_str("<p>Scenes: ");
        let links: Vec<String> = scenes
            .iter()
            .map(|s| format!("<a href=\"#scene-{}\">{}</a>", anchor(&s.object), escape(&s.object)))
            .collect();
        out.push_str(&links.join(", "));
        out.push_str("</p>");
    }
    results_table(&mut out, &run.objects);
    plots(&mut out, &run.objects);
    thesis_table(&mut out, &run.objects);
    skipped_tables(&mut out, &run.objects);
    problems(&mut out, &run.objects);
    for scene in scenes {
        scene_view(&mut out, scene);
    }
    let _ = writeln!(
        out,
        "<script>\"use strict\";\n(function () {{\n{}}})();</script></body></html>",
        SCRIPTS.join("\n")
    );
    out
}

fn results_table(out: &mut String, rows: &[Row]) {
    out.push_str(
        "<h2>Results</h2><p class=\"hint\">Click a column header to sort; the table scrolls sideways \
         with the object column in place.</p><details class=\"columns\"><summary>Columns</summary>",
    );
    for (column, (_, header)) in RESULT_COLUMNS.iter().enumerate().skip(1) {
        let _ = write!(
            out,
            "<label><input type=\"checkbox\" checked data-column=\"{column}\"> {}</label>",
            escape(header)
        );
    }
    out.push_str("</details><div class=\"wide\"><table class=\"sortable results\"><thead><tr>");
    for (_, header) in RESULT_COLUMNS {
        let _ = write!(out, "<th>{}</th>", escape(header));
    }
    out.push_str("</tr></thead><tbody>");
    for row in rows {
        out.push_str("<tr>");
        let fields = row_fields(row);
        for (name, _) in RESULT_COLUMNS {
            let value = fields.iter().find(|(field, _)| field == name).map_or(&Value::Null, |(_, v)| v);
            let class = if TEXT_COLUMNS.contains(name) { "" } else { " class=\"num\"" };
            match value {
                // The error's first clause, the whole text on hover.
                Value::String(s) if *name == "error" => {
                    let _ = write!(
                        out,
                        "<td class=\"error\" title=\"{}\">{}</td>",
                        escape(s),
                        escape(&row.error_summary(TABLE_ERROR_CHARS))
                    );
                }
                Value::Number(n) => {
                    let x = n.as_f64().unwrap_or(f64::NAN);
                    let text = if n.is_f64() { format_significant(x) } else { n.to_string() };
                    let _ = write!(out, "<td{class} data-value=\"{x:e}\">{text}</td>");
                }
                Value::String(s) => {
                    let _ = write!(out, "<td{class}>{}</td>", escape(s));
                }
                Value::Null => {
                    let _ = write!(out, "<td{class} data-value=\"NaN\">{MISSING}</td>");
                }
                other => {
                    let _ = write!(out, "<td{class}>{}</td>", escape(&other.to_string()));
                }
            }
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table></div>");
}

/// For every object with skipped cut targets, a folded table of them by loop and reason.
fn skipped_tables(out: &mut String, rows: &[Row]) {
    let skipped: Vec<&Row> = rows.iter().filter(|r| !r.skipped_reasons.is_empty()).collect();
    if skipped.is_empty() {
        return;
    }
    out.push_str(
        "<h2>Skipped targets</h2><p class=\"hint\">Cut targets the robot did not execute, by loop \
         (its number in <code>loops.csv</code>) and reason (as in <code>joints.csv</code>). Click an \
         object to unfold.</p>",
    );
    for row in skipped {
        let families: Vec<String> = REASON_FAMILIES
            .iter()
            .zip([
                row.skipped_reach,
                row.skipped_range,
                row.skipped_singular,
                row.skipped_collision,
                row.skipped_access,
            ])
            .filter_map(|(family, n)| n.filter(|&n| n > 0).map(|n| format!("{family} {n}")))
            .collect();
        let _ = write!(
            out,
            "<details class=\"skipped\"><summary><code>{}</code>: {} of {} targets skipped ({})</summary>\
             <table><thead><tr><th>loop</th><th>reason</th><th>targets</th></tr></thead><tbody>",
            escape(&row.object),
            row.skipped_targets.unwrap_or(0),
            row.targets.unwrap_or(0),
            families.join(", ")
        );
        for group in &row.skipped_reasons {
            let _ = write!(
                out,
                "<tr><td class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td></tr>",
                group.loop_index,
                escape(&group.reason),
                group.targets
            );
        }
        out.push_str("</tbody></table></details>");
    }
}

fn plots(out: &mut String, rows: &[Row]) {
    out.push_str("<h2>Plots</h2><p class=\"hint\">Hover a point for its object and value.</p>");
    // Plane time against triangles: one series per method, points only.
    let mut methods: Vec<&str> = rows.iter().filter_map(|r| r.plane_method.as_deref()).collect();
    methods.sort_unstable();
    methods.dedup();
    let mut series: Vec<Series<Point>> = methods
        .iter()
        .enumerate()
        .map(|(i, method)| Series {
            name: (*method).to_string(),
            colour: PALETTE[i % PALETTE.len()],
            points: rows
                .iter()
                .filter(|r| r.plane_method.as_deref() == Some(method))
                .filter_map(|r| {
                    let (n, ms) = (r.triangles? as f64, r.plane_ms?);
                    Some(Point {
                        x: n,
                        y: ms,
                        label: format!("{}: {n} triangles, {} ms", r.object, format_significant(ms)),
                    })
                })
                .collect(),
        })
        .collect();
    series.push(Series {
        name: "thesis 2020 (Unity)".into(),
        colour: THESIS_COLOUR,
        points: THESIS_TABLE_4_1
            .iter()
            .map(|t| Point {
                x: t.triangles as f64,
                y: t.plane_ms,
                label: format!("thesis {}: {} triangles, {} ms", t.object, t.triangles, t.plane_ms),
            })
            .collect(),
    });
    out.push_str(&charts::scatter(
        "Halving-plane search time",
        "triangles",
        "plane search time [ms]",
        &series,
    ));

    let names: Vec<String> = rows.iter().map(|r| r.object.clone()).collect();
    let ours = |value: fn(&Row) -> Option<f64>| -> Vec<Dot> {
        rows.iter().enumerate().filter_map(|(row, r)| value(r).map(|value| Dot { row, value })).collect()
    };
    let thesis = |value: fn(&super::thesis::ThesisRow) -> f64| -> Vec<Dot> {
        rows.iter()
            .enumerate()
            .filter_map(|(row, r)| thesis_row_for(&r.object).map(|t| Dot { row, value: value(t) }))
            .collect()
    };
    let with_thesis = |points: Vec<Dot>, thesis_points: Vec<Dot>| {
        vec![
            Series { name: "cutsim".into(), colour: PALETTE[0], points },
            Series { name: "thesis 2020".into(), colour: THESIS_COLOUR, points: thesis_points },
        ]
    };
    let series = with_thesis(ours(|r| r.mean_tool_distance_mm), thesis(|t| t.mean_tool_distance_mm));
    out.push_str(&charts::dots(
        "Mean tool distance (executed cut targets)",
        "mm",
        &names,
        Axis::Log,
        &series,
    ));
    let series = with_thesis(ours(|r| r.re_v_pct), thesis(|t| t.re_v_pct));
    out.push_str(&charts::dots("RE_V: volume error of the two halves", "%", &names, Axis::Log, &series));
    let series = [Series { name: "feasible".into(), colour: PALETTE[2], points: ours(|r| r.feasible_pct) }];
    let axis = Axis::Linear { min: 0.0, max: 100.0 };
    out.push_str(&charts::dots("The robot's feasible share of cut targets", "%", &names, axis, &series));
}

fn thesis_table(out: &mut String, rows: &[Row]) {
    let matched: Vec<_> = rows.iter().filter_map(|r| thesis_row_for(&r.object).map(|t| (r, t))).collect();
    if matched.is_empty() {
        return;
    }
    out.push_str(
        "<h2>cutsim vs the 2020 thesis</h2><p>Thesis figures: Table 4.1, measured in Unity (C#) on 2020 hardware. \
         Objects are matched by name; the triangle counts show where a mesh is not the thesis' own.</p>\
         <table class=\"sortable\"><thead><tr><th>object</th><th>triangles</th><th>thesis</th><th>plane time [ms]</th>\
         <th>thesis</th><th>RE_V [%]</th><th>thesis</th><th>mean tool distance [mm]</th><th>thesis</th></tr></thead><tbody>",
    );
    let number = |x: Option<f64>| match x {
        Some(v) => format!("<td class=\"num\" data-value=\"{v:e}\">{}</td>", format_significant(v)),
        None => format!("<td class=\"num\" data-value=\"NaN\">{MISSING}</td>"),
    };
    for (row, t) in matched {
        let _ = write!(
            out,
            "<tr><td>{}</td>{}{}{}{}{}{}{}{}</tr>",
            escape(&row.object),
            number(row.triangles.map(|n| n as f64)),
            number(Some(t.triangles as f64)),
            number(row.plane_ms),
            number(Some(t.plane_ms)),
            number(row.re_v_pct),
            number(Some(t.re_v_pct)),
            number(row.mean_tool_distance_mm),
            number(Some(t.mean_tool_distance_mm)),
        );
    }
    out.push_str("</tbody></table>");
}

fn problems(out: &mut String, rows: &[Row]) {
    let failed: Vec<_> = rows.iter().filter(|r| r.status == Status::Error).collect();
    if !failed.is_empty() {
        out.push_str("<h2>Errors</h2><ul>");
        for r in failed {
            let _ = write!(
                out,
                "<li><code>{}</code> ({}): {}</li>",
                escape(&r.object),
                escape(&r.file),
                escape(&r.error)
            );
        }
        out.push_str("</ul>");
    }
    let warned: Vec<_> = rows.iter().filter(|r| !r.warnings.is_empty()).collect();
    if !warned.is_empty() {
        out.push_str("<h2>Warnings</h2><ul>");
        for r in warned {
            let _ = write!(
                out,
                "<li><code>{}</code>: {}</li>",
                escape(&r.object),
                escape(&r.warnings.join("; "))
            );
        }
        out.push_str("</ul>");
    }
}

fn scene_view(out: &mut String, scene: &EmbeddedScene) {
    let id = anchor(&scene.object);
    let _ = write!(
        out,
        "<section class=\"scene-section\" id=\"scene-{id}\"><h2>Scene: {name}</h2>\
         <figure class=\"scene\" data-glb=\"glb-{id}\"><canvas></canvas>\
         <figcaption class=\"controls\"><button class=\"play\" type=\"button\">pause</button>\
         <input class=\"scrub\" type=\"range\" min=\"0\" max=\"1\" step=\"0.001\" value=\"0\" aria-label=\"time\">\
         <span class=\"clock\"></span><label>gap between halves (view only) \
         <input class=\"gap\" type=\"range\" min=\"0\" max=\"0.06\" step=\"0.001\" value=\"0.02\"></label>\
         <button class=\"frame\" type=\"button\">whole cell</button>\
         </figcaption><div class=\"legend\"></div><p class=\"hint\">Drag to orbit, scroll to zoom; \
         <i>whole cell</i> frames the robot too. \
         The same scene is <code>{name}.glb</code> in the export folder.</p></figure>\
         <script type=\"application/octet-stream\" id=\"glb-{id}\">{data}</script></section>",
        name = escape(&scene.object),
        data = base64::engine::general_purpose::STANDARD.encode(&scene.glb),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::sample_run;

    #[test]
    fn the_page_is_self_contained_and_embeds_each_scene() {
        let run = sample_run();
        let scenes = [EmbeddedScene { object: run.objects[0].object.clone(), glb: b"glTF-bytes".to_vec() }];
        let html = render(&run, &scenes);
        assert!(html.starts_with("<!DOCTYPE html>"));
        // Nothing to fetch: no external scripts, styles, images or links to other hosts.
        for needle in ["src=", "href=\"http", "<link", "url(", "import "] {
            assert!(!html.contains(needle), "the page refers to something outside it: {needle}");
        }
        assert!(html.contains(&base64::engine::general_purpose::STANDARD.encode(b"glTF-bytes")));
        assert_eq!(html.matches("<figure class=\"scene\"").count(), 1);
        assert!(html.matches("<tr>").count() > run.objects.len(), "a header row and a row per object");
        for heading in ["Results", "Plots", "Halving-plane search time", "RE_V", "feasible share"] {
            assert!(html.contains(heading), "no {heading}");
        }
    }

    #[test]
    fn objects_whose_names_differ_only_in_punctuation_get_their_own_ids() {
        let run = sample_run();
        let scenes: Vec<EmbeddedScene> = ["a-b", "a_b", "a b"]
            .map(|n| EmbeddedScene { object: n.into(), glb: n.as_bytes().to_vec() })
            .into();
        let html = render(&run, &scenes);
        let ids: std::collections::BTreeSet<&str> =
            html.match_indices("id=\"glb-").map(|(at, _)| html[at..].split('"').nth(1).unwrap()).collect();
        assert_eq!(ids.len(), 3, "{ids:?}");
    }

    #[test]
    fn skipped_targets_are_listed_by_loop_and_reason_and_errors_show_in_the_table() {
        let html = render(&sample_run(), &[]);
        assert!(
            html.contains("<code>bunny</code>: 7 of 640 targets skipped (range 5, collision 2)"),
            "{html}"
        );
        assert!(
            html.contains("<tr><td class=\"num\">0</td><td>floor:forearm</td><td class=\"num\">2</td></tr>")
        );
        assert_eq!(html.matches("<details class=\"skipped\">").count(), 1, "only the bunny skipped targets");
        let error = "vertex 3 has a NaN coordinate | line 5";
        assert!(html.contains(&format!("<td class=\"error\" title=\"{error}\">{error}</td>")), "{html}");
        let long = "x".repeat(200);
        let mut run = sample_run();
        run.objects[4].error = long.clone();
        let html = render(&run, &[]);
        let shown = format!("{}…", "x".repeat(TABLE_ERROR_CHARS));
        assert!(html.contains(&format!("title=\"{long}\">{shown}</td>")), "shortened, the whole on hover");
    }

    #[test]
    fn text_from_rows_is_escaped() {
        let mut run = sample_run();
        run.objects[0].object = "<b>&".into();
        let html = render(&run, &[]);
        assert!(!html.contains("<b>&") && html.contains("&lt;b&gt;&amp;"));
    }
}
