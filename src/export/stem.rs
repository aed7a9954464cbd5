//! The file stem of an object's export files. Names come from paths (`chairs__0001`) and may be
//! longer than a file name can be (255 bytes on common file systems), once `.joints.csv` and a
//! temporary's `.….tmp-XXXXXX` are added. A name over [`MAX_STEM_BYTES`] keeps its first bytes
//! and ends in `-` and 16 hex digits of its SHA-256, which is stable across runs and differs for
//! different names; the row says so (see [`shortened_note`]).

use std::borrow::Cow;

use sha2::{Digest, Sha256};

/// The longest stem written: 255 bytes less the longest suffix (`.joints.csv`, 11 bytes) and what
/// a temporary adds around the name (`.` before, `.tmp-` and 6 random characters after), with
/// room to spare.
pub(crate) const MAX_STEM_BYTES: usize = 200;

/// Hex digits of the hash that ends a shortened stem.
const HASH_DIGITS: usize = 16;

/// The stem of `object`'s export files: the name itself, or its shortened form.
pub(crate) fn export_stem(object: &str) -> Cow<'_, str> {
    if object.len() <= MAX_STEM_BYTES {
        return Cow::Borrowed(object);
    }
    let mut keep = MAX_STEM_BYTES - HASH_DIGITS - 1;
    while !object.is_char_boundary(keep) {
        keep -= 1;
    }
    let digest = Sha256::digest(object.as_bytes());
    let hash: String = digest.iter().take(HASH_DIGITS / 2).map(|b| format!("{b:02x}")).collect();
    Cow::Owned(format!("{}-{hash}", &object[..keep]))
}

/// The warning of an object whose export files carry a shortened stem, if they do.
pub(crate) fn shortened_note(object: &str) -> Option<String> {
    match export_stem(object) {
        Cow::Borrowed(_) => None,
        Cow::Owned(stem) => Some(format!(
            "the name is {} bytes, longer than a file name may be: its export files are named {stem}.*",
            object.len()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_names_are_shortened_stably_and_stay_distinct() {
        assert_eq!(export_stem("bunny"), "bunny");
        let a = "é".repeat(150);
        let b = format!("{}x", "é".repeat(149));
        let (sa, sb) = (export_stem(&a), export_stem(&b));
        assert!(sa.len() <= MAX_STEM_BYTES && sb.len() <= MAX_STEM_BYTES, "{} {}", sa.len(), sb.len());
        assert_ne!(sa, sb);
        assert_eq!(sa, export_stem(&a), "stable");
        assert!(shortened_note(&a).is_some_and(|n| n.contains(sa.as_ref())));
        assert_eq!(shortened_note("bunny"), None);
    }
}
