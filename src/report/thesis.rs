//! The published figures of the 2020 thesis (Table 4.1: Unity, C#, 2020 hardware), the baseline
//! cutsim is compared against in `report.md` and in the plane-time plot. An object of ours is the
//! thesis' object when its name starts with the thesis name followed by nothing or a non-letter
//! (`bunny`, `bunny_closed`, `cube2` match; `cartoon` is not `car`, `pigeon` is not `pig`).

/// One row of the thesis' Table 4.1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ThesisRow {
    pub object: &'static str,
    pub triangles: u64,
    pub plane_ms: f64,
    pub re_v_pct: f64,
    pub mean_tool_distance_mm: f64,
}

const fn row(
    object: &'static str,
    triangles: u64,
    plane_ms: f64,
    re_v_pct: f64,
    mean_tool_distance_mm: f64,
) -> ThesisRow {
    ThesisRow { object, triangles, plane_ms, re_v_pct, mean_tool_distance_mm }
}

/// Table 4.1 of the thesis, in its own order (by triangle count).
pub(crate) const THESIS_TABLE_4_1: [ThesisRow; 13] = [
    row("cube", 12, 4.0, 0.0, 4.40),
    row("shield", 1070, 9.0, 0.1738, 2.74),
    row("stone", 1470, 10.0, 0.0062, 3.10),
    row("car", 2164, 11.0, 0.0296, 4.42),
    row("fish", 2277, 13.0, 2.8369, 2.84),
    row("pig", 2340, 13.0, 0.8341, 2.90),
    row("wolf", 2457, 14.0, 0.2266, 4.64),
    row("barrel", 2682, 16.0, 0.0035, 3.08),
    row("orange", 2846, 17.0, 0.0539, 2.85),
    row("pear", 3208, 16.0, 0.0022, 2.81),
    row("banana", 4608, 20.0, 0.1969, 3.77),
    row("teapot", 8160, 32.0, 0.0008, 8.56),
    row("bunny", 17582, 65.0, 0.7107, 3.30),
];

/// The thesis row for one of our objects, if the object is one the thesis measured.
pub(crate) fn thesis_row_for(object: &str) -> Option<&'static ThesisRow> {
    let name = object.to_ascii_lowercase();
    THESIS_TABLE_4_1.iter().find(|row| {
        name.strip_prefix(row.object).is_some_and(|rest| !rest.starts_with(|c: char| c.is_ascii_alphabetic()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_on_their_prefix_only() {
        assert_eq!(thesis_row_for("bunny").unwrap().triangles, 17582);
        assert_eq!(thesis_row_for("Bunny_closed").unwrap().triangles, 17582);
        assert_eq!(thesis_row_for("teapot-utah").unwrap().triangles, 8160);
        assert_eq!(thesis_row_for("cube2").unwrap().triangles, 12);
        assert!(thesis_row_for("cartoon").is_none());
        assert!(thesis_row_for("torus").is_none());
    }
}
