//! The tokens of one line (words, numbers, strings, marks) and a cursor that takes one
//! statement's tokens in order, each expectation an error naming the line and what was found.

use super::ReadError;

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Token {
    Word(String),
    Number(f64),
    Text(String),
    /// One of `[ ] ( ) , ; = : \` or `:=`.
    Mark(&'static str),
}

impl std::fmt::Display for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Word(w) => write!(f, "'{w}'"),
            Self::Number(n) => write!(f, "{n}"),
            Self::Text(t) => write!(f, "\"{}\"", t.escape_default()),
            Self::Mark(m) => write!(f, "'{m}'"),
        }
    }
}

const MARKS: [&str; 10] = [":=", "[", "]", "(", ")", ",", ";", "=", ":", "\\"];

/// The tokens of one line (without its comment, which starts at `comment`).
pub(super) fn tokens(text: &str, line: usize, comment: char) -> Result<Vec<Token>, ReadError> {
    let err = |message: String| ReadError { line, message };
    let mut out = Vec::new();
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        let Some(c) = rest.chars().next() else { return Ok(out) };
        if c == comment {
            return Ok(out);
        }
        if let Some(mark) = MARKS.iter().find(|m| rest.starts_with(**m)) {
            out.push(Token::Mark(mark));
            rest = &rest[mark.len()..];
        } else if c == '"' {
            let end = rest[1..].find('"').ok_or_else(|| err("a string without its closing quote".into()))?;
            out.push(Token::Text(rest[1..=end].to_owned()));
            rest = &rest[end + 2..];
        } else if c.is_ascii_alphabetic() || c == '_' {
            let end = rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(rest.len());
            out.push(Token::Word(rest[..end].to_owned()));
            rest = &rest[end..];
        } else if c.is_ascii_digit() || c == '-' || c == '.' {
            let end = number_end(rest);
            let value =
                rest[..end].parse::<f64>().map_err(|_| err(format!("'{}' is not a number", &rest[..end])))?;
            out.push(Token::Number(value));
            rest = &rest[end..];
        } else {
            return Err(err(format!("unexpected character '{}'", c.escape_default())));
        }
    }
}

/// Length of the number at the start of `s`: `-?digits[.digits][(E|e)[+-]digits]`.
fn number_end(s: &str) -> usize {
    let b = s.as_bytes();
    let mut i = usize::from(b.first() == Some(&b'-'));
    let digits = |i: &mut usize| {
        while b.get(*i).is_some_and(u8::is_ascii_digit) {
            *i += 1;
        }
    };
    digits(&mut i);
    if b.get(i) == Some(&b'.') {
        i += 1;
        digits(&mut i);
    }
    if matches!(b.get(i), Some(b'E' | b'e')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        digits(&mut i);
    }
    i
}

/// A cursor over one statement's tokens.
pub(super) struct Cursor {
    pub(super) tokens: Vec<Token>,
    pub(super) at: usize,
    line: usize,
}

impl Cursor {
    pub(super) fn new(tokens: Vec<Token>, line: usize) -> Self {
        Self { tokens, at: 0, line }
    }

    pub(super) fn err<T>(&self, message: String) -> Result<T, ReadError> {
        Err(ReadError { line: self.line, message })
    }

    pub(super) fn next(&mut self) -> Option<&Token> {
        let token = self.tokens.get(self.at);
        self.at += 1;
        token
    }

    pub(super) fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at)
    }

    pub(super) fn found(&self) -> String {
        self.tokens
            .get(self.at.saturating_sub(1))
            .map_or_else(|| "the end of the line".into(), ToString::to_string)
    }

    pub(super) fn mark(&mut self, mark: &str) -> Result<(), ReadError> {
        match self.next() {
            Some(Token::Mark(m)) if *m == mark => Ok(()),
            _ => self.err(format!("expected '{mark}', found {}", self.found())),
        }
    }

    pub(super) fn word(&mut self, word: &str) -> Result<(), ReadError> {
        match self.next() {
            Some(Token::Word(w)) if w == word => Ok(()),
            _ => self.err(format!("expected '{word}', found {}", self.found())),
        }
    }

    pub(super) fn any_word(&mut self) -> Result<String, ReadError> {
        match self.next() {
            Some(Token::Word(w)) => Ok(w.clone()),
            _ => self.err(format!("expected a name, found {}", self.found())),
        }
    }

    pub(super) fn number(&mut self) -> Result<f64, ReadError> {
        match self.next() {
            Some(Token::Number(n)) => Ok(*n),
            _ => self.err(format!("expected a number, found {}", self.found())),
        }
    }

    /// Whether the next token is `mark`, taking it if so.
    pub(super) fn take_mark(&mut self, mark: &str) -> bool {
        let hit = matches!(self.peek(), Some(Token::Mark(m)) if *m == mark);
        self.at += usize::from(hit);
        hit
    }

    pub(super) fn end(&self) -> Result<(), ReadError> {
        match self.peek() {
            None => Ok(()),
            Some(t) => self.err(format!("unexpected {t} after the statement")),
        }
    }

    /// `[[x, y, z], [q1, q2, q3, q4]]`: a position and a quaternion.
    pub(super) fn pose(&mut self) -> Result<([f64; 3], [f64; 4]), ReadError> {
        self.mark("[")?;
        let position = self.numbers::<3>()?;
        self.mark(",")?;
        let quaternion = self.numbers::<4>()?;
        self.mark("]")?;
        Ok((position, quaternion))
    }

    /// `[n, n, …]` of exactly `N` numbers.
    pub(super) fn numbers<const N: usize>(&mut self) -> Result<[f64; N], ReadError> {
        self.mark("[")?;
        let mut out = [0.0; N];
        for (i, slot) in out.iter_mut().enumerate() {
            if i > 0 {
                self.mark(",")?;
            }
            *slot = self.number()?;
        }
        self.mark("]")?;
        Ok(out)
    }
}

/// The lines of `text` as statements: (line number, tokens), empty and comment lines left out.
pub(super) fn statements(text: &str, comment: char) -> Result<Vec<Cursor>, ReadError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let tokens = tokens(line, i + 1, comment)?;
        if !tokens.is_empty() {
            out.push(Cursor::new(tokens, i + 1));
        }
    }
    Ok(out)
}
