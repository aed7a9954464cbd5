//! How numbers meet text, in one place: floats are written in Rust's shortest round-trip form
//! (`1e-12`, `0.1`, never rounded, and `-0.0` as `0.0` so a zero reads as a zero), `x,y,z`
//! triples are read as three finite numbers, and counts in messages take the right plural.

/// `x` in shortest round-trip form; reads back bit for bit, except that `-0.0` prints as `0.0`.
pub(crate) fn round_trip(x: f64) -> String {
    if x == 0.0 {
        return "0.0".into();
    }
    format!("{x:?}")
}

/// Three comma-separated finite numbers (`0.3,0,0.3`; spaces around each allowed).
pub(crate) fn parse_xyz(s: &str) -> Option<[f64; 3]> {
    let values: Result<Vec<f64>, _> = s.split(',').map(|v| v.trim().parse::<f64>()).collect();
    match values.as_deref() {
        Ok(&[x, y, z]) if [x, y, z].iter().all(|v| v.is_finite()) => Some([x, y, z]),
        _ => None,
    }
}

/// `1 object`, `2 objects`: `count` with `noun`, plural by an added `s`.
pub(crate) fn plural(count: usize, noun: &str) -> String {
    if count == 1 {
        format!("{count} {noun}")
    } else {
        format!("{count} {noun}s")
    }
}

/// Text as XML, HTML or SVG character data or quoted attribute value: the five markup
/// characters as entities, other control characters than tab and newline as spaces, and the
/// characters XML 1.0 does not allow at all (U+FFFE, U+FFFF) as U+FFFD.
pub(crate) fn escape_markup(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() && c != '\n' && c != '\t' => out.push(' '),
            c => out.push(xml_char(c)),
        }
    }
    out
}

/// `c` where XML 1.0 allows it (tab, newline, carriage return, U+0020–U+D7FF, U+E000–U+FFFD,
/// U+10000 and up), else U+FFFD, the replacement character.
pub(crate) fn xml_char(c: char) -> char {
    match c {
        '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'.. => c,
        _ => '\u{FFFD}',
    }
}

/// Text for a writer that escapes markup itself (the SVG plot's labels): only the characters
/// XML 1.0 does not allow, replaced by U+FFFD.
pub(crate) fn xml_chars(text: &str) -> String {
    text.chars().map(xml_char).collect()
}

/// An HTML element id (or fragment) for `name`, different for different names: ASCII letters
/// and digits stay, and every other character becomes `-`, its code point in hex, `-` (so that
/// `a-b`, `a_b` and `a b` get `a-2d-b`, `a-5f-b` and `a-20-b`).
pub(crate) fn element_id(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c);
        } else {
            out.push_str(&format!("-{:x}-", u32::from(c)));
        }
    }
    out
}

/// Text for a CSV cell that a spreadsheet would not run as a formula: a cell that starts with
/// `=`, `+`, `-`, `@`, tab or carriage return gets a leading `'` (OWASP's advice against CSV
/// injection). Numbers are written by the caller and never pass through here.
pub(crate) fn csv_text(text: &str) -> std::borrow::Cow<'_, str> {
    if text.starts_with(['=', '+', '-', '@', '\t', '\r']) {
        format!("'{text}").into()
    } else {
        text.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_every_digit_and_has_no_negative_zero() {
        for x in [1e-12, 0.1, 1.0, 1.2345678901234e-13, -2.5, 1e300, f64::MIN_POSITIVE] {
            assert_eq!(round_trip(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
        assert_eq!(round_trip(-0.0), "0.0");
        assert_eq!(round_trip(1e-12), "1e-12");
    }

    #[test]
    fn xyz_needs_three_finite_numbers() {
        assert_eq!(parse_xyz("0.3,0,0.3"), Some([0.3, 0.0, 0.3]));
        assert_eq!(parse_xyz(" 1 , -2 ,3e-1"), Some([1.0, -2.0, 0.3]));
        for bad in ["", "1,2", "1,2,3,4", "1,x,3", "1,inf,3", "nan,0,0"] {
            assert_eq!(parse_xyz(bad), None, "{bad}");
        }
    }

    #[test]
    fn markup_is_escaped_and_characters_xml_forbids_are_replaced() {
        assert_eq!(
            escape_markup("<img src=x onerror=\"a('&')\">"),
            "&lt;img src=x onerror=&quot;a(&apos;&amp;&apos;)&quot;&gt;"
        );
        assert_eq!(escape_markup("a\u{FFFE}b\u{FFFF}c\u{1}d\te"), "a\u{FFFD}b\u{FFFD}c d\te");
        assert_eq!(xml_chars("x\u{FFFE}\u{0}y\u{1F600}"), "x\u{FFFD}\u{FFFD}y\u{1F600}");
    }

    #[test]
    fn element_ids_differ_for_names_that_differ() {
        let names = ["a-b", "a_b", "a b", "a-2d-b", "a", "a--", "é", "-e9-"];
        let ids: std::collections::BTreeSet<String> = names.iter().map(|n| element_id(n)).collect();
        assert_eq!(ids.len(), names.len(), "{ids:?}");
        assert!(ids.iter().all(|id| id.chars().all(|c| c.is_ascii_alphanumeric() || c == '-')));
        assert_eq!(element_id("cube2"), "cube2");
    }

    #[test]
    fn csv_cells_that_a_spreadsheet_would_run_get_a_quote() {
        for formula in ["=1+1", "+1", "-2", "@SUM(A1)", "\tx", "\rx"] {
            assert_eq!(csv_text(formula), format!("'{formula}"));
        }
        assert_eq!(csv_text("cube"), "cube");
        assert_eq!(csv_text("a=b"), "a=b");
    }

    #[test]
    fn plurals() {
        assert_eq!(plural(1, "object"), "1 object");
        assert_eq!(plural(0, "object"), "0 objects");
        assert_eq!(plural(32, "check"), "32 checks");
    }
}
