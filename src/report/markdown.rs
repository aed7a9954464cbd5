//! `report.md`: the run for people. The first columns follow the thesis' Table 4.1 (object,
//! triangles, plane time, RE_V, mean tool distance), the rest add what cutsim measures beyond it;
//! objects the thesis measured get a side-by-side table against its published figures.
//! Numbers keep four significant digits and switch to scientific notation rather than round a
//! nonzero value to zero (`1.23e-13`, never `0.0000`); a value that was not measured prints `–`.

use std::fmt::Write as _;

use serde_json::Value;

use super::thesis::thesis_row_for;
use super::Exporter;
use crate::record::{row_fields, Row, RunRecord, Status};

/// What a cell shows for a value that was not measured.
pub(crate) const MISSING: &str = "–";

pub(crate) struct MarkdownExporter;

impl Exporter for MarkdownExporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>> {
        Ok(render(run).into_bytes())
    }
}

/// The whole report as text.
pub(crate) fn render(run: &RunRecord) -> String {
    let mut out = String::new();
    let ok = run.objects.iter().filter(|r| r.status == Status::Ok).count();
    let failed = run.objects.len() - ok;
    // Writing to a String cannot fail, hence the ignored results below.
    let _ = writeln!(out, "# cutsim report\n");
    let _ = writeln!(
        out,
        "{} {}: {} objects, {ok} ok, {failed} failed.\n",
        text(&run.tool),
        text(&run.version),
        run.objects.len()
    );

    out.push_str("## Configuration\n\n");
    let mut settings = Vec::new();
    flatten_config("", &run.config, &mut settings);
    if settings.is_empty() {
        out.push_str("No settings recorded.\n\n");
    } else {
        out.push_str("| setting | value |\n|---|---|\n");
        for (key, value) in settings {
            let _ = writeln!(out, "| {} | {} |", code(&key).replace('|', "\\|"), escape(&value));
        }
        out.push('\n');
    }

    out.push_str("## Results\n\n");
    if run.objects.is_empty() {
        out.push_str("No objects.\n\n");
    } else {
        results_table(&mut out, &run.objects);
    }
    thesis_table(&mut out, &run.objects);
    skipped_tables(&mut out, &run.objects);
    problem_lists(&mut out, &run.objects);
    // Sections end in a blank line; the file ends in exactly one newline.
    out.truncate(out.trim_end().len());
    out.push('\n');
    out
}

/// The results table's columns, in order: the `Row` field and its header. The first five are the
/// thesis' Table 4.1; a new column is one line here. Text columns are left-aligned, numbers right.
pub(crate) const RESULT_COLUMNS: &[(&str, &str)] = &[
    ("object", "object"),
    ("triangles", "triangles"),
    ("plane_ms", "plane time [ms]"),
    ("re_v_pct", "RE_V [%]"),
    ("mean_tool_distance_mm", "mean tool distance [mm]"),
    ("status", "status"),
    ("error", "error"),
    ("plane_method", "plane method"),
    ("loops", "loops"),
    ("holes", "holes"),
    ("cap_area", "cap area"),
    ("max_tool_distance_mm", "max distance [mm]"),
    ("p95_tool_distance_mm", "p95 distance [mm]"),
    ("feasible_pct", "feasible [%]"),
    ("skipped_targets", "skipped"),
    ("max_orientation_error_deg", "max orientation error [°]"),
    ("limit_violations", "limit violations"),
    ("colliding_poses", "colliding poses"),
    ("ccd_feasible_pct", "CCD feasible [%]"),
    ("cycle_time_s", "cycle time [s]"),
];

/// Columns holding text, which the table aligns left.
pub(crate) const TEXT_COLUMNS: [&str; 4] = ["object", "status", "error", "plane_method"];

/// Longest error a results table shows, characters: its first clause, cut with `…` (the whole
/// text is in the Errors section, and on hover in the HTML report).
pub(crate) const TABLE_ERROR_CHARS: usize = 60;

fn results_table(out: &mut String, rows: &[Row]) {
    let headers: Vec<&str> = RESULT_COLUMNS.iter().map(|(_, header)| *header).collect();
    let rule: Vec<&str> = RESULT_COLUMNS
        .iter()
        .map(|(field, _)| if TEXT_COLUMNS.contains(field) { "---" } else { "--:" })
        .collect();
    let _ = writeln!(out, "| {} |", headers.join(" | "));
    let _ = writeln!(out, "|{}|", rule.join("|"));
    for row in rows {
        let fields = row_fields(row);
        let cells: Vec<String> = RESULT_COLUMNS
            .iter()
            .map(|(name, _)| match *name {
                "error" => escape(&row.error_summary(TABLE_ERROR_CHARS)),
                _ => fields.iter().find(|(field, _)| field == name).map_or_else(missing, |(_, v)| cell(v)),
            })
            .collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    out.push('\n');
}

fn missing() -> String {
    MISSING.to_string()
}

/// One table cell: integers as they are, floats to four significant digits, text escaped.
fn cell(value: &Value) -> String {
    match value {
        Value::Null => missing(),
        Value::Number(n) if n.is_f64() => n.as_f64().map_or_else(missing, format_significant),
        Value::Number(n) => n.to_string(),
        Value::String(s) => escape(s),
        other => escape(&other.to_string()),
    }
}

/// Our figures beside the thesis' for every object it also measured.
fn thesis_table(out: &mut String, rows: &[Row]) {
    let matched: Vec<_> =
        rows.iter().filter_map(|row| thesis_row_for(&row.object).map(|thesis| (row, thesis))).collect();
    if matched.is_empty() {
        return;
    }
    out.push_str("## cutsim vs the 2020 thesis\n\n");
    out.push_str(
        "Thesis figures: Table 4.1, measured in Unity (C#) on 2020 hardware; \
         each cutsim column is followed by the thesis' value. Objects are matched by name: the \
         triangle counts show where a mesh is not the thesis' own (a different resolution of the \
         same model, or a generated stand-in of the same kind).\n\n",
    );
    if matched.iter().any(|(row, _)| row.plane_method.as_deref() == Some("robot")) {
        out.push_str(
            "These planes are `--plane robot`'s, chosen by what the robot executes: their plane time \
             includes every placement and plan the search compared. The thesis' own problem is the \
             `exact` plane (`--plane exact`, the default).\n\n",
        );
    }
    out.push_str(
        "| object | triangles | thesis | plane time [ms] | thesis | RE_V [%] | thesis \
         | mean tool distance [mm] | thesis |\n",
    );
    out.push_str("|---|--:|--:|--:|--:|--:|--:|--:|--:|\n");
    for (row, thesis) in matched {
        let thesis_re_v =
            if thesis.re_v_pct == 0.0 { "0".to_string() } else { format!("{:.4}", thesis.re_v_pct) };
        let cells = [
            escape(&row.object),
            row.triangles.map_or_else(missing, |n| n.to_string()),
            thesis.triangles.to_string(),
            number(row.plane_ms),
            format!("{:.0}", thesis.plane_ms),
            number(row.re_v_pct),
            thesis_re_v,
            number(row.mean_tool_distance_mm),
            format!("{:.2}", thesis.mean_tool_distance_mm),
        ];
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    out.push('\n');
}

/// For every object with skipped cut targets, how many per loop and reason.
fn skipped_tables(out: &mut String, rows: &[Row]) {
    let skipped: Vec<&Row> = rows.iter().filter(|r| !r.skipped_reasons.is_empty()).collect();
    if skipped.is_empty() {
        return;
    }
    out.push_str("## Skipped targets\n\n");
    out.push_str(
        "Cut targets the robot did not execute, by loop (its number in `loops.csv`) and reason \
         (as in `joints.csv`; the families are the `skipped_*` columns).\n\n",
    );
    for row in skipped {
        let _ = writeln!(
            out,
            "### {}: {} of {} targets skipped\n",
            text(&row.object),
            row.skipped_targets.unwrap_or(0),
            row.targets.unwrap_or(0)
        );
        out.push_str("| loop | reason | targets |\n|--:|---|--:|\n");
        for group in &row.skipped_reasons {
            let _ = writeln!(out, "| {} | {} | {} |", group.loop_index, escape(&group.reason), group.targets);
        }
        out.push('\n');
    }
}

/// Failed objects with their error, then repairs and suspicions of the others.
fn problem_lists(out: &mut String, rows: &[Row]) {
    let failed: Vec<_> = rows.iter().filter(|r| r.status == Status::Error).collect();
    if !failed.is_empty() {
        out.push_str("## Errors\n\n");
        for row in failed {
            let _ = writeln!(out, "- {} ({}): {}", code(&row.object), text(&row.file), text(&row.error));
        }
        out.push('\n');
    }
    let warned: Vec<_> = rows.iter().filter(|r| !r.warnings.is_empty()).collect();
    if !warned.is_empty() {
        out.push_str("## Warnings\n\n");
        for row in warned {
            let _ = writeln!(out, "- {}: {}", code(&row.object), text(&row.warnings.join("; ")));
        }
        out.push('\n');
    }
}

fn number(value: Option<f64>) -> String {
    value.map_or_else(|| MISSING.to_string(), format_significant)
}

/// Up to four significant digits in fixed notation between 0.001 and 100 000, scientific
/// outside, so no nonzero value ever prints as zero: `0.7107`, `65.27`, `17582`, `1.23e-13`.
/// Trailing zeros are dropped (`4.4`, not `4.400`): they would claim digits nobody measured.
pub(crate) fn format_significant(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs();
    if (1e-3..1e5).contains(&magnitude) {
        let decimals = (3 - magnitude.log10().floor() as i32).max(0) as usize;
        trim_zeros(&format!("{x:.decimals$}")).to_string()
    } else {
        let text = format!("{x:.3e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        format!("{}e{exponent}", trim_zeros(mantissa))
    }
}

/// `4.400` → `4.4`, `100.0` → `100`; text without a decimal point is left alone.
fn trim_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// `a.b.c = value` lines for a nested JSON config, keys sorted (serde_json's map order).
fn flatten_config(prefix: &str, value: &Value, out: &mut Vec<(String, String)>) {
    match value {
        Value::Object(map) => {
            for (key, inner) in map {
                let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
                flatten_config(&path, inner, out);
            }
        }
        Value::Null if prefix.is_empty() => {}
        Value::String(s) => out.push((prefix.to_string(), s.clone())),
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

/// Table cells cannot hold `|` or line breaks.
/// A table cell's text: one line, HTML's `&`, `<` and `>` as entities (Markdown renderers pass raw
/// HTML through, so a name must not carry a tag), and `|` escaped.
fn escape(value: &str) -> String {
    text(value).replace('|', "\\|")
}

/// Text from an input on one line, with `&`, `<` and `>` as entities.
fn text(value: &str) -> String {
    one_line(value).replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// `value` on one line as a code span that it cannot end early: fenced by one backtick more than
/// its longest run of them, with spaces inside when it starts or ends with one. Inside a code
/// span nothing is markup.
fn code(value: &str) -> String {
    let value = one_line(value);
    let longest = value.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest + 1);
    if value.starts_with('`') || value.ends_with('`') {
        format!("{fence} {value} {fence}")
    } else {
        format!("{fence}{value}{fence}")
    }
}

fn one_line(text: &str) -> String {
    text.split(['\n', '\r']).filter(|part| !part.is_empty()).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::sample_run;

    #[test]
    fn report_snapshot() {
        insta::assert_snapshot!(render(&sample_run()));
    }

    #[test]
    fn empty_run_snapshot() {
        let run = RunRecord::new(Value::Null, Vec::new());
        insta::assert_snapshot!(render(&run));
    }

    #[test]
    fn significant_digits_never_hide_a_nonzero_value() {
        assert_eq!(format_significant(0.0), "0");
        assert_eq!(format_significant(1.2e-13), "1.2e-13");
        assert_eq!(format_significant(1.234_567e-13), "1.235e-13");
        assert_eq!(format_significant(0.0008), "8e-4");
        assert_eq!(format_significant(0.001_234_5), "0.001234");
        assert_eq!(format_significant(0.7107), "0.7107");
        assert_eq!(format_significant(4.4), "4.4");
        assert_eq!(format_significant(65.27), "65.27");
        assert_eq!(format_significant(100.0), "100");
        assert_eq!(format_significant(17582.0), "17582");
        assert_eq!(format_significant(2.5e7), "2.5e7");
        assert_eq!(format_significant(-0.5), "-0.5");
        assert_eq!(format_significant(f64::NAN), "NaN");
    }
}
