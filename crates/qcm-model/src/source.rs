//! Positions in text files, and errors shown with their source.
//!
//! [`RonText`] finds the text an error is about in a RON file: a small tokenizer that skips
//! strings' contents and comments, so that a word inside a doc string is never taken for a field,
//! and queries over byte spans (a field, its value, a string literal, an item of a list). The model
//! loader and the scenario loader both position their errors with it.
//!
//! [`Location`] is where a problem is: the file, the line and column, and the text of that line,
//! so that [`Location::excerpt`] can show the line with carets under the offending token, the way
//! rustc does (through `annotate-snippets`, the library rustc renders with).
//!
//! ```
//! use qcm_model::source::{Location, RonText, Style};
//!
//! let text = "(\n    doc: \"the goal: soon\",\n    goal: [],\n)";
//! let ron = RonText::new(text);
//! let goal = ron.field(ron.all(), "goal").unwrap();
//! let at = Location::new("s.ron", text, goal.value);
//! assert_eq!(at.to_string(), "s.ron:3:11");
//! assert_eq!(
//!     at.excerpt(Style::Plain),
//!     "  |\n3 |     goal: [],\n  |           ^^"
//! );
//! ```

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

/// A byte range of a text.
pub type Span = Range<usize>;

/// A position in a text file, 1-based, with the line it is on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file as the caller named it.
    pub file: PathBuf,
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
    /// How many characters from `column` the problem spans on its line (at least 1).
    pub width: usize,
    /// The text of the line, without its line break.
    pub line_text: String,
}

impl Location {
    /// The location of the bytes `span` of `source`; a span over several lines is shown on
    /// its first.
    pub fn new(file: impl Into<PathBuf>, source: &str, span: Span) -> Location {
        let start = floor_char_boundary(source, span.start.min(source.len()));
        let line_start = source[..start].rfind('\n').map_or(0, |k| k + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |k| start + k);
        let line_text = source[line_start..line_end].trim_end_matches('\r');
        // A position on the `\r` of a CRLF line end is shown at the end of the line's text.
        let start = start.min(line_start + line_text.len());
        let (line, column) = line_col(source, start);
        let end =
            floor_char_boundary(source, span.end.min(line_start + line_text.len())).max(start);
        Location {
            file: file.into(),
            line,
            column,
            width: source[start..end].chars().count().max(1),
            line_text: line_text.to_owned(),
        }
    }

    /// Where a RON error is, with the span RON gives for it.
    pub fn of_ron_error(
        file: impl Into<PathBuf>,
        source: &str,
        error: &ron::error::SpannedError,
    ) -> Location {
        let offset = |p: ron::error::Position| offset_of(source, p.line, p.col);
        Location::new(
            file,
            source,
            offset(error.span.start)..offset(error.span.end),
        )
    }

    /// The line with carets under the span, as rustc shows it; plain text unless `style` asks
    /// for a terminal's colours.
    pub fn excerpt(&self, style: Style) -> String {
        let byte_at = |column: usize| {
            self.line_text
                .char_indices()
                .nth(column.saturating_sub(1))
                .map_or(self.line_text.len(), |(k, _)| k)
        };
        let start = byte_at(self.column);
        let end = byte_at(self.column + self.width).max(start);
        let snippet = annotate_snippets::Snippet::source(self.line_text.as_str())
            .line_start(self.line)
            .annotation(annotate_snippets::AnnotationKind::Primary.span(start..end));
        let report = &[
            annotate_snippets::Group::with_level(annotate_snippets::Level::ERROR).element(snippet),
        ];
        match style {
            Style::Plain => annotate_snippets::Renderer::plain(),
            Style::Terminal => annotate_snippets::Renderer::styled(),
        }
        .render(report)
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// How an excerpt is rendered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// Plain text, for files, pipes and snapshots.
    #[default]
    Plain,
    /// With ANSI colours, for a terminal.
    Terminal,
}

/// An error's one-line `message` (which starts with its `file:line:col`), followed by the
/// excerpt of its location when it has one.
pub fn render(message: &str, at: Option<&Location>, style: Style) -> String {
    match at {
        Some(at) => format!("{message}\n{}", at.excerpt(style)),
        None => message.to_owned(),
    }
}

/// Line and column (1-based, columns in characters) of a byte offset in a text.
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let before = &source[..floor_char_boundary(source, offset.min(source.len()))];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The byte offset of a 1-based line and column (in characters), clamped to the text.
pub fn offset_of(source: &str, line: usize, column: usize) -> usize {
    let line_start = source
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum::<usize>();
    let rest = &source[line_start..];
    let line_text = rest.split('\n').next().unwrap_or("");
    line_start
        + line_text
            .char_indices()
            .nth(column.saturating_sub(1))
            .map_or(line_text.len(), |(k, _)| k)
}

fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Tok<'s> {
    Ident(&'s str),
    Str(&'s str),
    Open,
    Close,
    Colon,
    Comma,
    /// A number, or any other character.
    Other,
}

/// A token, its byte span, and the bracket depth it sits at (the outer `(` of the file is depth 1).
#[derive(Debug, Clone)]
pub(crate) struct Token<'s> {
    pub tok: Tok<'s>,
    pub span: Span,
    pub depth: usize,
}

/// A RON text cut into tokens, with queries that return byte spans.
#[derive(Debug, Clone)]
pub struct RonText<'s> {
    source: &'s str,
    pub(crate) toks: Vec<Token<'s>>,
}

/// A field as written: `name: value`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// The field's name.
    pub name: Span,
    /// Its value, from its first token to its last (`Some(-1.0)`, `[..]`, `"text"`).
    pub value: Span,
}

impl Field {
    /// The value when it is written on one line (what to point at), the name otherwise.
    pub fn shown(&self, source: &str) -> Span {
        match source.get(self.value.clone()) {
            Some(text) if !text.contains('\n') => self.value.clone(),
            _ => self.name.clone(),
        }
    }
}

impl<'s> RonText<'s> {
    /// Cuts `source` into tokens.
    pub fn new(source: &'s str) -> RonText<'s> {
        RonText {
            source,
            toks: tokens(source),
        }
    }

    /// The whole text.
    pub fn all(&self) -> Span {
        0..self.source.len()
    }

    /// The first token, the file's opening bracket: where to point for the file as a whole.
    pub fn start(&self) -> Span {
        self.toks.first().map_or(0..0, |t| t.span.clone())
    }

    /// The first field `name:` inside `within`, at any depth, in file order.
    pub fn field(&self, within: Span, name: &str) -> Option<Field> {
        let range = self.tokens_in(&within);
        let k = self.nth_field(range, name, None, 0)?;
        let last = self.value_end(k + 2).min(self.toks.len().saturating_sub(1));
        let value = match self.toks.get(k + 2) {
            Some(first) => first.span.start..self.toks[last].span.end,
            None => self.toks[k + 1].span.clone(),
        };
        Some(Field {
            name: self.toks[k].span.clone(),
            value,
        })
    }

    /// The first string literal whose content is `text` inside `within`, quotes included.
    pub fn string(&self, within: Span, text: &str) -> Option<Span> {
        self.tokens_in(&within)
            .find(|&k| self.toks[k].tok == Tok::Str(text))
            .map(|k| self.toks[k].span.clone())
    }

    /// The `idx`-th item (from 0) of the list or tuple whose brackets `list` spans.
    pub fn item(&self, list: Span, idx: usize) -> Option<Span> {
        let range = self.tokens_in(&list);
        let open = range.start;
        if self.toks.get(open).is_none_or(|t| t.tok != Tok::Open) {
            return None;
        }
        // The list's own commas sit at its bracket's depth; nested ones deeper.
        let depth = self.toks[open].depth;
        let starts = std::iter::once(open + 1).chain(
            range
                .filter(|&k| self.toks[k].tok == Tok::Comma && self.toks[k].depth == depth)
                .map(|k| k + 1),
        );
        let first = starts
            .filter(|&k| self.toks.get(k).is_some_and(|t| t.tok != Tok::Close))
            .nth(idx)?;
        let last = self.value_end(first);
        Some(self.toks[first].span.start..self.toks[last].span.end)
    }

    /// The indices of the tokens that lie inside `span`.
    pub(crate) fn tokens_in(&self, span: &Span) -> Range<usize> {
        let start = self.toks.partition_point(|t| t.span.start < span.start);
        let end = self.toks.partition_point(|t| t.span.end <= span.end);
        start..end.max(start)
    }

    /// Whether token `k` starts a field `ident:`.
    pub(crate) fn is_field(&self, k: usize, ident: &str) -> bool {
        self.toks[k].tok == Tok::Ident(ident)
            && self.toks.get(k + 1).is_some_and(|t| t.tok == Tok::Colon)
    }

    /// Index of the `nth` token `ident :` in `range`, optionally only at one depth.
    pub(crate) fn nth_field(
        &self,
        range: Range<usize>,
        ident: &str,
        depth: Option<usize>,
        nth: usize,
    ) -> Option<usize> {
        range
            .filter(|&k| self.is_field(k, ident) && depth.is_none_or(|d| self.toks[k].depth == d))
            .nth(nth)
    }

    /// The token range of the value of a top-level field (after its colon, up to its end).
    pub(crate) fn section(&self, name: &str) -> Option<Range<usize>> {
        let k = self.nth_field(0..self.toks.len(), name, Some(1), 0)?;
        let start = k + 2;
        let end = (start..self.toks.len())
            .find(|&j| {
                self.toks[j].depth < 1
                    || (self.toks[j].depth == 1 && self.toks[j].tok == Tok::Close)
            })
            .unwrap_or(self.toks.len());
        Some(start..end)
    }

    /// The token range of the innermost bracketed item that holds token `k`.
    pub(crate) fn enclosing(&self, k: usize) -> Range<usize> {
        let depth = self.toks[k].depth;
        let start = (0..k)
            .rev()
            .find(|&j| self.toks[j].tok == Tok::Open && self.toks[j].depth == depth)
            .unwrap_or(0);
        let end = (k..self.toks.len())
            .find(|&j| self.toks[j].tok == Tok::Close && self.toks[j].depth == depth)
            .unwrap_or(self.toks.len());
        start..end
    }

    /// The last token of the value that starts at token `k`: a bracketed group, a name
    /// followed by one (`Some(..)`, `ApproxGoal(..)`), or one token.
    pub(crate) fn value_end(&self, k: usize) -> usize {
        let Some(first) = self.toks.get(k) else {
            return k.saturating_sub(1);
        };
        let open = match (&first.tok, self.toks.get(k + 1)) {
            (Tok::Open, _) => k,
            (Tok::Ident(_), Some(next)) if next.tok == Tok::Open => k + 1,
            _ => return k,
        };
        let depth = self.toks[open].depth;
        (open + 1..self.toks.len())
            .find(|&j| self.toks[j].tok == Tok::Close && self.toks[j].depth == depth)
            .unwrap_or(self.toks.len() - 1)
    }
}

fn tokens(source: &str) -> Vec<Token<'_>> {
    let bytes = source.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut depth) = (0, 0usize);
    let word = |b: u8| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'.' | b'+' | b'-');
    while i < bytes.len() {
        if let Some(end) = comment_end(bytes, i) {
            i = end;
            continue;
        }
        let start = i;
        let tok = match bytes[i] {
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                let end = i.min(bytes.len());
                i = (i + 1).min(bytes.len());
                Tok::Str(source.get(start + 1..end).unwrap_or(""))
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                i += 1;
                Tok::Open
            }
            b')' | b']' | b'}' => {
                i += 1;
                Tok::Close
            }
            b':' => {
                i += 1;
                Tok::Colon
            }
            b',' => {
                i += 1;
                Tok::Comma
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                Tok::Ident(&source[start..i])
            }
            // A number, with its sign and exponent: `-1.5e-3`.
            c if c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.') => {
                i += 1;
                while i < bytes.len() && word(bytes[i]) {
                    i += 1;
                }
                Tok::Other
            }
            c if c.is_ascii_whitespace() => {
                i += 1;
                continue;
            }
            _ => {
                // Skip the rest of a multi-byte character whole.
                i += source[i..].chars().next().map_or(1, char::len_utf8);
                Tok::Other
            }
        };
        out.push(Token {
            tok,
            span: start..i,
            depth: if tok == Tok::Close {
                let d = depth;
                depth = depth.saturating_sub(1);
                d
            } else {
                depth
            },
        });
    }
    out
}

/// Where the comment that starts at byte `i` ends, if one starts there.
fn comment_end(bytes: &[u8], i: usize) -> Option<usize> {
    match (bytes[i], bytes.get(i + 1)) {
        (b'/', Some(b'/')) => Some(
            (i..bytes.len())
                .find(|&k| bytes[k] == b'\n')
                .unwrap_or(bytes.len()),
        ),
        (b'/', Some(b'*')) => Some(
            (i + 2..bytes.len().saturating_sub(1))
                .find(|&k| bytes[k] == b'*' && bytes[k + 1] == b'/')
                .map_or(bytes.len(), |k| k + 2),
        ),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_in_strings_and_comments_are_not_fields() {
        let text = "(\n  doc: \"layout: none\", // layout: here\n  /* layout: */ control: (anti_orbit_deg: Some(-1.0)),\n)";
        let ron = RonText::new(text);
        assert_eq!(ron.field(ron.all(), "layout"), None);
        let f = ron.field(ron.all(), "anti_orbit_deg").expect("field");
        assert_eq!(&text[f.value.clone()], "Some(-1.0)");
        assert_eq!(&text[f.name], "anti_orbit_deg");
    }

    #[test]
    fn items_of_a_list_and_strings_inside_them() {
        let text = r#"(goal: [A(var: "x", target: 0.0), B(var: "y", min: -1e-3, max: NaN)])"#;
        let ron = RonText::new(text);
        let goal = ron.field(ron.all(), "goal").expect("goal");
        let second = ron.item(goal.value.clone(), 1).expect("second item");
        assert_eq!(
            &text[second.clone()],
            r#"B(var: "y", min: -1e-3, max: NaN)"#
        );
        let min = ron.field(second.clone(), "min").expect("min");
        assert_eq!(&text[min.value], "-1e-3");
        assert_eq!(&text[ron.string(second, "y").expect("y")], r#""y""#);
        assert_eq!(ron.item(goal.value, 2), None);
    }

    #[test]
    fn a_location_spans_one_line_and_counts_characters() {
        let text = "(é: 1,\n  x: \"a\nb\")";
        let at = Location::new("f", text, text.find('"').expect("quote")..text.len());
        assert_eq!((at.line, at.column, at.width), (2, 6, 2));
        assert_eq!(at.line_text, "  x: \"a");
        let at = Location::new("f", text, 1..3);
        assert_eq!((at.line, at.column, at.width), (1, 2, 1));
    }
}
