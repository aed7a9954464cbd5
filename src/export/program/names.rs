//! Names and comments in programs. A program is code a controller runs, and an object's name comes
//! from a file's name, which may hold anything (a newline, a quote, `!`, `#`). Identifiers are
//! built here and only here, in the form RAPID and URScript both accept (a letter first, then
//! ASCII letters, digits and `_`, at most 32 characters); text in a comment is escaped to one line
//! of printable ASCII, so it can neither end the comment nor add a line.

use sha2::{Digest, Sha256};

/// The longest identifier written (RAPID's limit).
pub(crate) const MAX_NAME: usize = 32;

/// Hex digits of the hash that keeps names apart that were changed to fit.
const HASH_DIGITS: usize = 6;

/// The identifier of `object`'s program (RAPID's module, URScript's function): `cut_` and the
/// name with `_` for every character outside `[A-Za-z0-9_]`. A name that had to be changed or
/// shortened ends in `_` and 6 hex digits of its SHA-256, so two names stay two identifiers. The
/// prefix keeps it a letter first and clear of every keyword and of the program's own names.
pub(crate) fn program_name(object: &str) -> String {
    let cleaned: String =
        object.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    let name = format!("cut_{cleaned}");
    if name.len() <= MAX_NAME && cleaned == object {
        return name;
    }
    let digest = Sha256::digest(object.as_bytes());
    let hash: String = digest.iter().take(HASH_DIGITS / 2).map(|b| format!("{b:02x}")).collect();
    let keep = name.len().min(MAX_NAME - HASH_DIGITS - 1);
    format!("{}_{hash}", &name[..keep])
}

/// `text` as one line of printable ASCII: control characters, quotes, backslashes and everything
/// outside ASCII escaped as Rust writes them (`\n`, `\"`, `\u{e9}`).
pub(crate) fn comment_text(text: &str) -> String {
    text.escape_default().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_identifier(name: &str) -> bool {
        name.len() <= MAX_NAME
            && name.starts_with(|c: char| c.is_ascii_alphabetic())
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    }

    #[test]
    fn every_name_becomes_an_identifier_and_different_names_stay_different() {
        let names =
            ["cube", "3d-model", "a b", "a_b", "MODULE", "x\nENDMODULE", "é", "!", "", &"long".repeat(20)];
        let ids: Vec<String> = names.iter().map(|n| program_name(n)).collect();
        for (name, id) in names.iter().zip(&ids) {
            assert!(is_identifier(id), "{name:?} → {id:?}");
        }
        assert_eq!(ids[0], "cut_cube");
        let mut unique = ids.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), ids.len(), "{ids:?}");
        assert_eq!(program_name("a b"), program_name("a b"), "stable");
    }

    #[test]
    fn a_comment_is_one_line_of_printable_ascii() {
        let escaped = comment_text("bad\nMoveL x;\r\"q\" ! # é \\");
        assert!(escaped.bytes().all(|b| (0x20..0x7f).contains(&b)), "{escaped}");
        assert_eq!(escaped, r#"bad\nMoveL x;\r\"q\" ! # \u{e9} \\"#);
    }
}
