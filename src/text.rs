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
/// characters as entities, and control characters other than tab and newline (not allowed in
/// XML 1.0) as spaces.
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
            c => out.push(c),
        }
    }
    out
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
    fn plurals() {
        assert_eq!(plural(1, "object"), "1 object");
        assert_eq!(plural(0, "object"), "0 objects");
        assert_eq!(plural(32, "check"), "32 checks");
    }
}
