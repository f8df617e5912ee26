//! Finding the text a validation problem refers to: a small RON tokenizer that skips strings'
//! contents and comments, so that a word inside a doc string is never taken for a field.

use crate::validate::{Detail, Site};

#[derive(Debug, Clone, PartialEq)]
enum Tok<'s> {
    Ident(&'s str),
    Str(&'s str),
    Open,
    Close,
    Colon,
    Other,
}

/// A token, its byte offset, and the bracket depth it sits at (the outer `(` of the file is depth 1).
struct Token<'s> {
    tok: Tok<'s>,
    at: usize,
    depth: usize,
}

fn tokens(source: &str) -> Vec<Token<'_>> {
    let bytes = source.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut depth) = (0, 0usize);
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < bytes.len() && !(bytes[i] == b'*' && bytes[i + 1] == b'/') {
                    i += 1;
                }
                i += 2;
            }
            b'"' => {
                let start = i;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                let end = i.min(bytes.len());
                out.push(Token {
                    tok: Tok::Str(source.get(start + 1..end).unwrap_or("")),
                    at: start,
                    depth,
                });
                i += 1;
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                out.push(Token {
                    tok: Tok::Open,
                    at: i,
                    depth,
                });
                i += 1;
            }
            b')' | b']' | b'}' => {
                out.push(Token {
                    tok: Tok::Close,
                    at: i,
                    depth,
                });
                depth = depth.saturating_sub(1);
                i += 1;
            }
            b':' => {
                out.push(Token {
                    tok: Tok::Colon,
                    at: i,
                    depth,
                });
                i += 1;
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let start = i;
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                out.push(Token {
                    tok: Tok::Ident(&source[start..i]),
                    at: start,
                    depth,
                });
            }
            c if c.is_ascii_whitespace() => i += 1,
            _ => {
                out.push(Token {
                    tok: Tok::Other,
                    at: i,
                    depth,
                });
                // Skip the rest of a multi-byte character whole.
                i += source[i..].chars().next().map_or(1, char::len_utf8);
            }
        }
    }
    out
}

/// Index of the `nth` token `ident :` in `range`, optionally only at one depth.
fn nth_field(
    toks: &[Token<'_>],
    range: std::ops::Range<usize>,
    ident: &str,
    depth: Option<usize>,
    nth: usize,
) -> Option<usize> {
    range
        .filter(|&k| {
            toks[k].tok == Tok::Ident(ident)
                && toks.get(k + 1).is_some_and(|t| t.tok == Tok::Colon)
                && depth.is_none_or(|d| toks[k].depth == d)
        })
        .nth(nth)
}

/// The token range of the value of a top-level field (after its colon, up to its end).
fn section(toks: &[Token<'_>], name: &str) -> Option<std::ops::Range<usize>> {
    let k = nth_field(toks, 0..toks.len(), name, Some(1), 0)?;
    let start = k + 2;
    let end = (start..toks.len())
        .find(|&j| toks[j].depth < 1 || (toks[j].depth == 1 && toks[j].tok == Tok::Close))
        .unwrap_or(toks.len());
    Some(start..end)
}

/// The token range of the innermost bracketed item that holds token `k`.
fn enclosing(toks: &[Token<'_>], k: usize) -> std::ops::Range<usize> {
    let depth = toks[k].depth;
    let start = (0..k)
        .rev()
        .find(|&j| toks[j].tok == Tok::Open && toks[j].depth == depth)
        .unwrap_or(0);
    let end = (k..toks.len())
        .find(|&j| toks[j].tok == Tok::Close && toks[j].depth == depth)
        .unwrap_or(toks.len());
    start..end
}

/// The byte offset a site points at, or `None` when its text cannot be found.
pub(crate) fn locate(source: &str, site: &Site) -> Option<usize> {
    let toks = tokens(source);
    let range = section(&toks, site.section).unwrap_or(0..toks.len());
    let is_anchor = |k: usize| {
        toks[k].tok == Tok::Ident(site.field)
            && toks.get(k + 1).is_some_and(|t| t.tok == Tok::Colon)
            && toks
                .get(k + 2)
                .is_some_and(|t| t.tok == Tok::Str(site.literal.as_str()))
    };
    let mut anchors = range.clone().filter(|&k| is_anchor(k));
    let first = range.clone().find(|&k| is_anchor(k));
    let anchor = anchors.nth(site.nth).or(first)?;
    let item = enclosing(&toks, anchor);
    let literal_at = toks[anchor + 2].at;
    let str_in = |range: std::ops::Range<usize>, text: &str, nth: usize, key: bool| {
        range
            .filter(|&k| {
                toks[k].tok == Tok::Str(text)
                    && (!key || toks.get(k + 1).is_some_and(|t| t.tok == Tok::Colon))
            })
            .nth(nth)
            .map(|k| toks[k].at)
    };
    let region = |idx: usize| nth_field(&toks, item.clone(), "when", None, idx);
    let found = match &site.detail {
        Detail::None => None,
        Detail::Literal(text) => str_in(item.clone(), text, 0, false),
        Detail::LiteralNth(text, nth) => str_in(item.clone(), text, *nth, false),
        Detail::Region(idx) => region(*idx).map(|k| toks[k].at),
        Detail::RegionLiteral(idx, text, nth) => {
            region(*idx).and_then(|k| str_in(k..item.end, text, *nth, false))
        }
        Detail::Row(idx, text, nth) => {
            region(*idx).and_then(|k| str_in(k..item.end, text, *nth, true))
        }
        Detail::Otherwise(text) => nth_field(&toks, item.clone(), "otherwise", None, 0)
            .map(|k| str_in(k..item.end, text, 0, true).unwrap_or(toks[k].at)),
    };
    Some(found.unwrap_or(literal_at))
}
