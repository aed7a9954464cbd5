//! Byte-level reading of the text formats (OBJ, OFF, ASCII PLY and STL). Files are bytes, not
//! UTF-8: only numbers must be ASCII, so a Latin-1 comment or name never stops a load. Lines are
//! found with `memchr`, tokens are runs of non-whitespace bytes, and [`Words`] parses numbers in
//! place with `fast-float2` (exact, round-trip correct, several times faster than `str::parse`).
//! Big files are cut into chunks at line ends so that rayon can parse them in parallel; chunk
//! boundaries depend on the bytes only, and results are joined in file order, so the output never
//! depends on threads.

use memchr::memchr;
use rayon::prelude::*;

use crate::mesh::Mesh;

/// Bytes per parallel chunk: big enough that per-chunk overhead vanishes, small enough that two
/// cores share a 50 MB file evenly.
pub(crate) const CHUNK_BYTES: usize = 1 << 20;

/// The UTF-8 byte order mark some Windows exporters put first.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// `bytes` without a leading UTF-8 byte order mark.
pub(crate) fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(BOM).unwrap_or(bytes)
}

/// Whitespace between tokens: ASCII space, tab, CR, vertical tab and form feed.
pub(crate) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// The lines of `bytes` (without their `\n`), each with its byte offset.
pub(crate) fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let mut start = 0;
    std::iter::from_fn(move || {
        if start >= bytes.len() {
            return None;
        }
        let end = memchr(b'\n', &bytes[start..]).map_or(bytes.len(), |i| start + i);
        let line = (start, &bytes[start..end]);
        start = end + 1;
        Some(line)
    })
}

/// The whitespace-separated tokens of one line.
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|&b| is_space(b)).filter(|t| !t.is_empty())
}

/// `(offset, chunk)` pieces of about [`CHUNK_BYTES`] that end at line ends and cover `bytes`.
pub(crate) fn chunks(bytes: &[u8]) -> Vec<(usize, &[u8])> {
    let mut pieces = Vec::with_capacity(bytes.len() / CHUNK_BYTES + 1);
    let mut start = 0;
    while start < bytes.len() {
        let mut end = (start + CHUNK_BYTES).min(bytes.len());
        if end < bytes.len() {
            end = memchr(b'\n', &bytes[end..]).map_or(bytes.len(), |i| end + i + 1);
        }
        pieces.push((start, &bytes[start..end]));
        start = end;
    }
    pieces
}

/// Whether a line holds content: something other than whitespace and a `#` comment.
pub(crate) fn is_content(line: &[u8]) -> bool {
    line.iter().find(|&&b| !is_space(b)).is_some_and(|&b| b != b'#')
}

/// How many lines `chunk` holds: its line ends, and one more if its last line has none.
fn line_count(chunk: &[u8]) -> usize {
    bytecount::count(chunk, b'\n') + usize::from(!chunk.is_empty() && !chunk.ends_with(b"\n"))
}

/// Parses the content lines of `body` in parallel chunks. `parse_line(k, words, out)` gets each
/// content line's number `k` among the content lines of the whole body (so a format that counts
/// its elements, like OFF or ASCII PLY, knows what each line is), the words of the chunk at that
/// line's first word (with `comment` as the comment byte), and the chunk's output. A failing
/// line gives its byte offset in `body` and the reason. The outputs come back in file order.
///
/// Exporters write no blank or comment lines in the body, so each chunk's lines are numbered
/// first from the line counts of the chunks before it (a SIMD count of line ends). A chunk that
/// finds lines without content says so by the count it returns; the chunks after the first such
/// one are then numbered again from exact counts and parsed again.
pub(crate) fn parse_content_lines<T, F>(
    body: &[u8],
    comment: Option<u8>,
    parse_line: F,
) -> Result<Vec<T>, (usize, String)>
where
    T: Default + Send,
    F: Fn(usize, &mut Words, &mut T) -> Result<(), String> + Sync,
{
    let pieces = chunks(body);
    let parse = |pieces: &[(usize, &[u8])], counts: &[usize], first: usize| {
        let firsts: Vec<usize> = counts
            .iter()
            .scan(first, |seen, &n| {
                let first = *seen;
                *seen += n;
                Some(first)
            })
            .collect();
        pieces
            .par_iter()
            .zip(firsts)
            .map(|(&(offset, chunk), first)| {
                let mut out = T::default();
                let mut words = Words::new(chunk, comment);
                let mut k = first;
                while !words.is_done() {
                    let start = words.at;
                    if words.is_at_content() {
                        parse_line(k, &mut words, &mut out).map_err(|reason| (offset + start, reason))?;
                        k += 1;
                    }
                    words.next_line();
                }
                Ok((out, k - first))
            })
            .collect::<Vec<Result<(T, usize), (usize, String)>>>()
    };
    let guessed: Vec<usize> = pieces.par_iter().map(|(_, chunk)| line_count(chunk)).collect();
    let mut parsed = parse(&pieces, &guessed, 0);
    // Every chunk up to the first miscounted one was numbered right, so its result stands.
    let miscounted =
        parsed.iter().zip(&guessed).position(|(p, &n)| p.as_ref().map_or(true, |(_, seen)| *seen != n));
    if let Some(i) = miscounted.filter(|&i| parsed[i].is_ok()) {
        let rest = &pieces[i + 1..];
        let exact: Vec<usize> =
            rest.par_iter().map(|(_, chunk)| lines(chunk).filter(|(_, l)| is_content(l)).count()).collect();
        let first: usize = parsed[..=i].iter().map(|p| p.as_ref().map_or(0, |(_, seen)| *seen)).sum();
        parsed.truncate(i + 1);
        parsed.extend(parse(rest, &exact, first));
    }
    parsed.into_iter().map(|p| p.map(|(out, _)| out)).collect()
}

/// The chunks' meshes end to end, in file order; positions and triangles are copied at the same
/// time, on two threads, each into a buffer sized once.
pub(crate) fn concatenate(parts: &[&Mesh]) -> Mesh {
    fn concat<T: Copy>(parts: impl Iterator<Item = impl AsRef<[T]>> + Clone) -> Vec<T> {
        let mut all = Vec::with_capacity(parts.clone().map(|p| p.as_ref().len()).sum());
        parts.for_each(|part| all.extend_from_slice(part.as_ref()));
        all
    }
    let (positions, triangles) = rayon::join(
        || concat(parts.iter().map(|p| &p.positions)),
        || concat(parts.iter().map(|p| &p.triangles)),
    );
    Mesh { positions, triangles }
}

/// The words of a text, read in place: runs of bytes between whitespace, each line ending at its
/// `\n` or at the format's comment byte. Numbers are parsed where they stand (`fast-float2`
/// reports how far a number reaches) and the next line is found from where the last word ended,
/// so each byte is looked at about once; a word that is not what was asked for comes back whole,
/// for the message. The cursor stops at the end of a line until [`Words::next_line`].
pub(crate) struct Words<'a> {
    text: &'a [u8],
    /// The current byte.
    pub(crate) at: usize,
    /// Which bytes end a word: whitespace, the line end and the format's comment byte (a `#`
    /// that starts a comment running to the line's end), looked up rather than compared in turn.
    ends_word: [bool; 256],
}

impl<'a> Words<'a> {
    /// The words of `text` (one line or many), from its start.
    pub(crate) fn new(text: &'a [u8], comment: Option<u8>) -> Self {
        let mut ends_word = [false; 256];
        for b in 0..=u8::MAX {
            ends_word[usize::from(b)] = is_space(b) || b == b'\n' || Some(b) == comment;
        }
        Self { text, at: 0, ends_word }
    }

    /// Whether the cursor has passed the whole text.
    pub(crate) fn is_done(&self) -> bool {
        self.at >= self.text.len()
    }

    /// Moves past whitespace; false at the line's end or a comment.
    fn has_more(&mut self) -> bool {
        while self.at < self.text.len() && is_space(self.text[self.at]) {
            self.at += 1;
        }
        !self.ends_at(self.at)
    }

    /// Whether a word ends at `at`: at whitespace, a comment or the line's end.
    fn ends_at(&self, at: usize) -> bool {
        self.text.get(at).is_none_or(|&b| self.ends_word[usize::from(b)])
    }

    /// Moves past leading whitespace; whether the line holds content (see [`is_content`]).
    fn is_at_content(&mut self) -> bool {
        while self.at < self.text.len() && is_space(self.text[self.at]) {
            self.at += 1;
        }
        self.text.get(self.at).is_some_and(|&b| b != b'\n' && b != b'#')
    }

    /// Moves to the start of the next line.
    pub(crate) fn next_line(&mut self) {
        self.at = match self.text.get(self.at) {
            Some(b'\n') => self.at + 1,
            _ => memchr(b'\n', &self.text[self.at..]).map_or(self.text.len(), |i| self.at + i + 1),
        };
    }

    /// The next word of the line.
    pub(crate) fn word(&mut self) -> Option<&'a [u8]> {
        if !self.has_more() {
            return None;
        }
        let start = self.at;
        while !self.ends_at(self.at) {
            self.at += 1;
        }
        Some(&self.text[start..self.at])
    }

    /// The next word as a float: `Ok(None)` if the line has none, the word if it is not a number.
    pub(crate) fn float(&mut self) -> Result<Option<f64>, &'a [u8]> {
        if !self.has_more() {
            return Ok(None);
        }
        match fast_float2::parse_partial::<f64, _>(&self.text[self.at..]) {
            Ok((value, length)) if self.ends_at(self.at + length) => {
                self.at += length;
                Ok(Some(value))
            }
            _ => Err(self.word().unwrap_or_default()),
        }
    }

    /// The next word as an integer (see [`integer`]): `Ok(None)` if the line has none, the word
    /// if it is not one.
    pub(crate) fn integer(&mut self) -> Result<Option<i64>, &'a [u8]> {
        self.index_before(None)
    }

    /// The next word as an OBJ face corner's vertex index: an integer, then anything after a
    /// `/` (texture and normal indices are not read).
    pub(crate) fn corner(&mut self) -> Result<Option<i64>, &'a [u8]> {
        self.index_before(Some(b'/'))
    }

    /// The next word as an integer up to `stop` (or the word's end); the word if it is not one.
    fn index_before(&mut self, stop: Option<u8>) -> Result<Option<i64>, &'a [u8]> {
        if !self.has_more() {
            return Ok(None);
        }
        let start = self.at;
        // The common case in one pass: up to 18 digits (which cannot overflow), then the word's
        // end or `stop`. Anything else takes the general path below, with the same result.
        let negative = self.text[start] == b'-';
        let digits = start + usize::from(negative || self.text[start] == b'+');
        let mut end = digits;
        let mut value: i64 = 0;
        while let Some(&d) = self.text.get(end).filter(|d| d.is_ascii_digit() && end - digits < 18) {
            value = 10 * value + i64::from(d - b'0');
            end += 1;
        }
        let stopped = self.text.get(end).is_some_and(|&b| Some(b) == stop);
        if end > digits
            && !self.text.get(end).is_some_and(u8::is_ascii_digit)
            && (stopped || self.ends_at(end))
        {
            self.at = end;
            while !self.ends_at(self.at) {
                self.at += 1;
            }
            return Ok(Some(if negative { -value } else { value }));
        }
        let mut end = start;
        while !self.ends_at(end) && Some(self.text[end]) != stop {
            end += 1;
        }
        let value = integer(&self.text[start..end]);
        let word = self.word().unwrap_or_default();
        value.map(Some).ok_or(word)
    }
}

/// The 1-based line number of byte `offset`.
pub(crate) fn line_number(bytes: &[u8], offset: usize) -> usize {
    memchr::memchr_iter(b'\n', &bytes[..offset.min(bytes.len())]).count() + 1
}

/// A signed integer token (an optional sign and ASCII digits), or `None`.
pub(crate) fn integer(token: &[u8]) -> Option<i64> {
    let (negative, digits) = match token.first()? {
        b'-' => (true, &token[1..]),
        b'+' => (false, &token[1..]),
        _ => (false, token),
    };
    if digits.is_empty() {
        return None;
    }
    let mut value: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        value = value.checked_mul(10)?.checked_add(i64::from(d - b'0'))?;
    }
    Some(if negative { -value } else { value })
}

/// A token for a message: lossy UTF-8, at most 40 characters.
pub(crate) fn shown(token: &[u8]) -> String {
    String::from_utf8_lossy(token).chars().take(40).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_end_at_line_ends_and_cover_everything() {
        let text: Vec<u8> = (0..300_000).flat_map(|i| format!("v {i} 0 0\n").into_bytes()).collect();
        let pieces = chunks(&text);
        assert!(pieces.len() > 1);
        assert_eq!(pieces.iter().map(|(_, c)| c.len()).sum::<usize>(), text.len());
        assert!(pieces.iter().all(|(_, c)| c.ends_with(b"\n")));
        assert!(pieces.windows(2).all(|w| w[0].0 + w[0].1.len() == w[1].0));
    }

    #[test]
    fn numbers_are_parsed_exactly_and_junk_is_refused() {
        let float = |word: &'static [u8]| Words::new(word, None).float();
        assert_eq!(float(b"0.1"), Ok(Some(0.1)));
        assert_eq!(float(b" -1.5e-3\r"), Ok(Some(-1.5e-3)));
        assert_eq!(float(b"1e400"), Ok(Some(f64::INFINITY)));
        assert!(float(b"nan").is_ok_and(|v| v.is_some_and(f64::is_nan)));
        assert_eq!(float(b"1,5 2"), Err(&b"1,5"[..]));
        assert_eq!(float(b"\xe9"), Err(&b"\xe9"[..]));
        assert_eq!(float(b"  \n1"), Ok(None));
        let mut words = Words::new(b"f 1/2/3 -4//5 6#7\nv", Some(b'#'));
        assert_eq!(words.word(), Some(&b"f"[..]));
        assert_eq!(
            [words.corner(), words.corner(), words.corner(), words.corner()],
            [Ok(Some(1)), Ok(Some(-4)), Ok(Some(6)), Ok(None)]
        );
        words.next_line();
        assert_eq!((words.word(), words.is_done()), (Some(&b"v"[..]), true));
        // Indices: the one-pass common case and the general path agree at every edge.
        let index = |word: &'static [u8]| Words::new(word, Some(b'#')).corner();
        assert_eq!(index(b"+5"), Ok(Some(5)));
        assert_eq!(index(b"-0/1"), Ok(Some(0)));
        assert_eq!(index(b"123456789012345678/9"), Ok(Some(123_456_789_012_345_678)));
        assert_eq!(index(b"1234567890123456789"), Ok(Some(1_234_567_890_123_456_789)));
        assert_eq!(index(b"-9223372036854775808"), Err(&b"-9223372036854775808"[..]));
        assert_eq!(index(b"99999999999999999999//1"), Err(&b"99999999999999999999//1"[..]));
        assert_eq!(index(b"12x/3"), Err(&b"12x/3"[..]));
        assert_eq!(index(b"/3"), Err(&b"/3"[..]));
        assert_eq!(index(b"7#8"), Ok(Some(7)));
        assert_eq!(Words::new(b"4/5", None).integer(), Err(&b"4/5"[..]));
        assert_eq!(integer(b"-12"), Some(-12));
        assert_eq!(integer(b"99999999999999999999"), None);
        assert_eq!(integer(b"3a"), None);
        assert_eq!(integer(b"-"), None);
    }

    #[test]
    fn indices_read_as_the_integer_before_the_stop_byte() {
        // Random words against the definition: the integer up to the first `/`, or the word.
        let mut rng = crate::rng::SplitMix64::new(7);
        let alphabet = b"0123456789-+/x9";
        for _ in 0..200_000 {
            let length = 1 + (rng.next_u64() % 24) as usize;
            let word: Vec<u8> = (0..length).map(|_| alphabet[(rng.next_u64() % 15) as usize]).collect();
            let head = &word[..word.iter().position(|&b| b == b'/').unwrap_or(word.len())];
            let expected = integer(head).map(Some).ok_or(&word[..]);
            assert_eq!(Words::new(&word, None).corner(), expected, "{}", shown(&word));
            let expected = integer(&word).map(Some).ok_or(&word[..]);
            assert_eq!(Words::new(&word, None).integer(), expected, "{}", shown(&word));
        }
    }

    #[test]
    fn tokens_split_on_any_ascii_whitespace() {
        let line = b"v\t1  2\r";
        assert_eq!(tokens(line).collect::<Vec<_>>(), [&b"v"[..], b"1", b"2"]);
        assert_eq!(line_number(b"a\nb\nc", 4), 3);
        assert_eq!(strip_bom(b"\xEF\xBB\xBFv 1"), b"v 1");
    }
}
