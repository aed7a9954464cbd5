//! Output formats for one run: every renderer turns a whole [`RunRecord`] into bytes and knows
//! nothing of files (the results folder that holds them is `output`, the per-object files
//! `export`). A new format is one file here plus one arm in [`Format`].

pub(crate) mod csv;
pub(crate) mod html;
pub(crate) mod json;
pub(crate) mod jsonl;
pub(crate) mod markdown;
pub(crate) mod plot;
pub(crate) mod thesis;

use crate::record::RunRecord;

/// Turns a run into the bytes of one output file.
pub(crate) trait Exporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>>;
}

/// The formats cutsim writes, each with its fixed file name under the results directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    Csv,
    Jsonl,
    Json,
    Markdown,
    Svg,
}

impl Format {
    /// All formats, in the order [`write_all`] writes them: `metrics.json` last, so that a
    /// `complete: true` there means every other file is complete too.
    pub(crate) const ALL: [Format; 5] =
        [Format::Csv, Format::Jsonl, Format::Markdown, Format::Svg, Format::Json];

    /// The formats appended row by row during a run; the others are written whole.
    pub(crate) fn is_appended(self) -> bool {
        matches!(self, Format::Csv | Format::Jsonl)
    }

    /// The file name inside the results directory (docs/design.md, "Outputs").
    pub(crate) fn file_name(self) -> &'static str {
        match self {
            Format::Csv => "metrics.csv",
            Format::Jsonl => "metrics.jsonl",
            Format::Json => "metrics.json",
            Format::Markdown => "report.md",
            Format::Svg => "plane_time.svg",
        }
    }

    pub(crate) fn exporter(self) -> Box<dyn Exporter> {
        match self {
            Format::Csv => Box::new(csv::CsvExporter),
            Format::Jsonl => Box::new(jsonl::JsonlExporter),
            Format::Json => Box::new(json::JsonExporter),
            Format::Markdown => Box::new(markdown::MarkdownExporter),
            Format::Svg => Box::new(plot::PlaneTimePlot),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests;
