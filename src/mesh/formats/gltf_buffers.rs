//! The buffers of a glTF: which ones a read accessor needs, and the external files among them,
//! opened only when their URI is relative, percent-decoded, inside the glTF's folder (also once
//! links are resolved) and names a regular file, and read only within the input cap.

use std::borrow::Cow;
use std::path::Path;

use base64::Engine;
use nalgebra::Matrix4;
use rayon::prelude::*;

use super::{malformed, Format};
use crate::mesh::MeshError;

/// The bytes of every buffer that a read accessor (POSITION, indices, their sparse parts) of an
/// instanced mesh needs; the others stay empty and are never opened, so that a buffer naming a
/// FIFO or a huge file costs nothing unless it is used. External files are opened and measured
/// first, and refused together if they and the glTF (`file_bytes`) pass the cap.
pub(super) fn buffers_needed<'a>(
    gltf: &'a gltf::Gltf,
    instances: &[(gltf::Mesh, Matrix4<f64>)],
    path: &Path,
    file_bytes: usize,
    max_input_mb: u64,
) -> Result<Vec<Cow<'a, [u8]>>, MeshError> {
    let mut needed = vec![false; gltf.buffers().count()];
    let mut need = |view: Option<gltf::buffer::View>| {
        if let Some(view) = view {
            needed[view.buffer().index()] = true;
        }
    };
    for primitive in instances.iter().flat_map(|(instance, _)| instance.primitives()) {
        for accessor in primitive.get(&gltf::Semantic::Positions).into_iter().chain(primitive.indices()) {
            need(accessor.view());
            if let Some(sparse) = accessor.sparse() {
                need(Some(sparse.indices().view()));
                need(Some(sparse.values().view()));
            }
        }
    }
    let folder = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    // Every needed external file, opened and measured before any is read.
    let mut files: Vec<Option<(std::fs::File, u64)>> = Vec::with_capacity(needed.len());
    for buffer in gltf.buffers() {
        files.push(match buffer.source() {
            gltf::buffer::Source::Uri(uri) if needed[buffer.index()] && !uri.starts_with("data:") => {
                Some(open_buffer_file(folder, uri)?)
            }
            _ => None,
        });
    }
    let limit = max_input_mb.saturating_mul(1_000_000);
    let external = files.iter().flatten().fold(0u64, |sum, (_, length)| sum.saturating_add(*length));
    let total = external.saturating_add(file_bytes as u64);
    if total > limit {
        return Err(MeshError::BuffersTooLarge { megabytes: total.div_ceil(1_000_000), limit: max_input_mb });
    }
    // The buffers themselves, and what parsing holds per byte of them (as for the file's bytes).
    crate::mesh::buffer::headroom(
        usize::try_from(external).unwrap_or(usize::MAX).saturating_mul(6),
        "glTF buffers",
    )?;
    let mut left = limit - file_bytes as u64;
    gltf.buffers()
        .zip(files)
        .map(|(buffer, file)| {
            if !needed[buffer.index()] {
                return Ok(Cow::Borrowed(&[][..]));
            }
            let data = match file {
                Some((file, length)) => {
                    let data = read_buffer_file(file, length, left).map_err(|e| MeshError::Unreadable {
                        reason: format!("its buffer {} cannot be read ({e})", buffer.index()),
                    })?;
                    // A file that grew since it was measured still stops at the cap.
                    if data.len() as u64 > left {
                        return Err(MeshError::BuffersTooLarge {
                            megabytes: (limit + 1).div_ceil(1_000_000),
                            limit: max_input_mb,
                        });
                    }
                    left -= data.len() as u64;
                    Cow::Owned(data)
                }
                None => buffer_data(&buffer, gltf.blob.as_deref())?,
            };
            if data.len() < buffer.length() {
                return Err(malformed(
                    Format::Gltf,
                    format!(
                        "buffer {} holds {} of its {} bytes",
                        buffer.index(),
                        data.len(),
                        buffer.length()
                    ),
                ));
            }
            Ok(data)
        })
        .collect()
}

/// At most `left + 1` bytes of an opened buffer file that measured `length`.
fn read_buffer_file(file: std::fs::File, length: u64, left: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut data = Vec::with_capacity(usize::try_from(length.min(left)).unwrap_or(0));
    file.take(left.saturating_add(1)).read_to_end(&mut data)?;
    Ok(data)
}

/// The longest part of a URI that messages quote.
const URI_SHOWN: usize = 120;

/// Opens the buffer file that relative `uri` names inside `folder`, and its length: the URI is
/// percent-decoded, may not be absolute, carry a scheme or climb out of the folder (lexically,
/// or through a symbolic link: the canonical path must stay under the canonical folder), and
/// must name a regular file, checked before opening and again on the opened handle (opened
/// without following a last link, and without blocking).
fn open_buffer_file(folder: &Path, uri: &str) -> Result<(std::fs::File, u64), MeshError> {
    let refuse = |reason: &str| {
        let mut shown: String = uri.chars().take(URI_SHOWN).collect();
        if shown.len() < uri.len() {
            shown.push('…');
        }
        MeshError::BufferUri { uri: shown, reason: reason.to_string() }
    };
    // RFC 3986: a scheme is a letter, then letters, digits, '+', '-' or '.', then ':'.
    let scheme = uri.split_once(':').is_some_and(|(head, _)| {
        head.starts_with(|c: char| c.is_ascii_alphabetic())
            && head.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
    });
    if scheme {
        return Err(refuse("has a scheme; only relative paths and data: URIs are read"));
    }
    let decoded = percent_decode(uri).ok_or_else(|| refuse("has a '%' not followed by two hex digits"))?;
    if decoded.first().is_some_and(|&b| b == b'/' || b == b'\\') {
        return Err(refuse("is an absolute path"));
    }
    if decoded.contains(&0) {
        return Err(refuse("contains a NUL byte"));
    }
    let mut depth = 0usize;
    for segment in decoded.split(|&b| b == b'/') {
        match segment {
            b"" | b"." => {}
            b".." => depth = depth.checked_sub(1).ok_or_else(|| refuse("leads out of the glTF's folder"))?,
            _ => depth += 1,
        }
    }
    if depth == 0 {
        return Err(refuse("names no file"));
    }
    let relative = relative_path(decoded).ok_or_else(|| refuse("is not UTF-8"))?;
    let root = folder
        .canonicalize()
        .map_err(|e| refuse(&format!("cannot be resolved: the glTF's folder {} ({e})", folder.display())))?;
    let target = root.join(relative).canonicalize().map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => refuse("names a file that does not exist"),
        _ => refuse(&format!("cannot be resolved ({e})")),
    })?;
    if !target.starts_with(&root) {
        return Err(refuse("leads out of the glTF's folder through a symbolic link"));
    }
    let not_regular = |kind: &str| refuse(&format!("is not a regular file (it is a {kind})"));
    let metadata = std::fs::metadata(&target).map_err(|e| refuse(&format!("cannot be read ({e})")))?;
    if !metadata.is_file() {
        return Err(not_regular(crate::mesh::load::kind_of(&metadata.file_type())));
    }
    let file = open_no_follow(&target).map_err(|e| refuse(&format!("cannot be opened ({e})")))?;
    let metadata = file.metadata().map_err(|e| refuse(&format!("cannot be read ({e})")))?;
    if !metadata.is_file() {
        return Err(not_regular(crate::mesh::load::kind_of(&metadata.file_type())));
    }
    Ok((file, metadata.len()))
}

#[cfg(unix)]
fn open_no_follow(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK).open(path)
}

#[cfg(not(unix))]
fn open_no_follow(path: &Path) -> std::io::Result<std::fs::File> {
    std::fs::File::open(path)
}

#[cfg(unix)]
fn relative_path(decoded: Vec<u8>) -> Option<std::path::PathBuf> {
    use std::os::unix::ffi::OsStringExt;
    Some(std::ffi::OsString::from_vec(decoded).into())
}

#[cfg(not(unix))]
fn relative_path(decoded: Vec<u8>) -> Option<std::path::PathBuf> {
    String::from_utf8(decoded).ok().map(Into::into)
}

/// `uri` with each `%XX` turned into its byte, or `None` at a `%` without two hex digits.
fn percent_decode(uri: &str) -> Option<Vec<u8>> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            let text = std::str::from_utf8(hex).ok()?;
            if !text.bytes().all(|b| b.is_ascii_hexdigit()) {
                return None;
            }
            out.push(u8::from_str_radix(text, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(out)
}

/// The bytes of one buffer held in the file itself: the GLB's binary chunk or a `data:` URI.
fn buffer_data<'a>(buffer: &gltf::Buffer, blob: Option<&'a [u8]>) -> Result<Cow<'a, [u8]>, MeshError> {
    match buffer.source() {
        gltf::buffer::Source::Bin => blob
            .map(Cow::Borrowed)
            .ok_or_else(|| malformed(Format::Gltf, "a buffer refers to a GLB binary chunk that is missing")),
        gltf::buffer::Source::Uri(uri) => {
            let data = uri
                .strip_prefix("data:")
                .and_then(|u| u.split_once(";base64,"))
                .map(|(_, d)| d)
                .ok_or_else(|| malformed(Format::Gltf, "a data: URI buffer is not base64"))?;
            decode_base64(data)
                .map(Cow::Owned)
                .map_err(|e| malformed(Format::Gltf, format!("a data: URI buffer is not base64 ({e})")))
        }
    }
}

/// Standard base64, decoded in parallel pieces of whole 4-character groups: the same bytes and
/// the same errors as one decode (which runs again whenever a piece fails, for its message).
fn decode_base64(data: &str) -> Result<Vec<u8>, base64::DecodeError> {
    /// Characters per piece: a multiple of 4.
    const PIECE: usize = 1 << 20;
    let engine = &base64::engine::general_purpose::STANDARD;
    if data.len() < 2 * PIECE {
        return engine.decode(data);
    }
    let mut out = vec![0u8; data.len().div_ceil(4) * 3];
    let slots = out.par_chunks_mut(PIECE / 4 * 3);
    let decoded: Vec<Option<usize>> = slots
        .zip(data.as_bytes().par_chunks(PIECE))
        .map(|(slot, piece)| engine.decode_slice(piece, slot).ok())
        .collect();
    // Every piece but the last must fill its slot: padding inside the data is an error.
    let (last, whole) = decoded.split_last().expect("at least two pieces");
    match (whole.iter().all(|&n| n == Some(PIECE / 4 * 3)), last) {
        (true, Some(n)) => {
            out.truncate(whole.len() * (PIECE / 4 * 3) + n);
            Ok(out)
        }
        _ => engine.decode(data),
    }
}

#[cfg(test)]
mod tests {
    use base64::Engine;

    use super::decode_base64;

    #[test]
    fn base64_in_parallel_pieces_decodes_and_fails_as_one_decode() {
        let engine = &base64::engine::general_purpose::STANDARD;
        // Long enough for several pieces; lengths whose last group is padded once, twice or not.
        for length in [3 << 20, (3 << 20) + 1, (3 << 20) + 2, 5_000_000] {
            let bytes: Vec<u8> =
                (0..length).map(|i: usize| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
            let text = engine.encode(&bytes);
            assert_eq!(decode_base64(&text).expect("valid base64"), bytes, "{length}");
            // Padding inside, a stray byte in a late piece, a missing final character.
            let mut padded = text.clone().into_bytes();
            padded[(1 << 20) - 2..1 << 20].copy_from_slice(b"==");
            let mut stray = text.clone().into_bytes();
            stray[text.len() - 10] = b'*';
            let short = &text[..text.len() - 1];
            for bad in [String::from_utf8(padded).unwrap(), String::from_utf8(stray).unwrap(), short.into()] {
                let expected = engine.decode(&bad).expect_err("invalid base64");
                assert_eq!(decode_base64(&bad).expect_err("invalid base64"), expected);
            }
        }
    }
}
