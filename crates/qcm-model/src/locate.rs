//! Where in a model file a validation problem sits: the [`Site`] that validation records, and
//! the search that finds its text again with the token-aware [`RonText`].

use std::collections::BTreeMap;

use crate::source::{RonText, Span, Tok};

/// Where in the file a problem sits, as search hints: the locator finds, inside the top-level
/// `section`, the `nth` occurrence of `field: "literal"`, then the detail inside that item.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Site {
    pub section: &'static str,
    pub field: &'static str,
    pub literal: String,
    pub nth: usize,
    pub detail: Detail,
}

/// What inside the item a problem is about; `None` is the item's own literal.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Detail {
    None,
    /// The first writing of a string inside the item.
    Literal(String),
    /// The `nth` writing of a string inside the item.
    LiteralNth(String, usize),
    /// The value of a field of the item (`min`, `args`, `parents`).
    Field(&'static str),
    /// An item of a list field of the item, by index (a relation's `landmarks`).
    FieldItem(&'static str, usize),
    /// The `when` of a region, by index.
    Region(usize),
    /// The `nth` writing of a string after a region's `when`.
    RegionLiteral(usize, String, usize),
    /// The condition after a context's name in a region's `when`: `In(0.5, 0.0)`.
    Condition(usize, String),
    /// The table of a region.
    Table(usize),
    /// An entry `"key": value` of a map field of a region (`rates`, `seen`), or the field when
    /// the key is not written as such (a template's placeholder).
    RegionKey(usize, &'static str, String),
    /// A truth-table row key: the `nth` writing of `"row":` after a region's `when`.
    Row(usize, String, usize),
    /// A row key of the `otherwise` table, or the table itself when the key is empty.
    Otherwise(String),
}

impl Site {
    pub fn new(section: &'static str, field: &'static str, literal: &str, nth: usize) -> Site {
        Site {
            section,
            field,
            literal: literal.to_owned(),
            nth,
            detail: Detail::None,
        }
    }

    /// The same item, with a detail inside it.
    pub fn with(&self, detail: Detail) -> Site {
        Site {
            detail,
            ..self.clone()
        }
    }
}

/// Counts earlier occurrences of each literal within a section, in the section's order, so
/// duplicates point at their own text.
#[derive(Default)]
pub(crate) struct Occurrences(BTreeMap<(&'static str, &'static str, String), usize>);

impl Occurrences {
    pub fn site(&mut self, section: &'static str, field: &'static str, literal: &str) -> Site {
        let n = self
            .0
            .entry((section, field, literal.to_owned()))
            .or_insert(0);
        *n += 1;
        Site::new(section, field, literal, *n - 1)
    }
}

/// The bytes a site points at, or `None` when its text cannot be found.
pub(crate) fn locate(ron: &RonText<'_>, source: &str, site: &Site) -> Option<Span> {
    let toks = &ron.toks;
    let range = ron.section(site.section).unwrap_or(0..toks.len());
    let is_anchor = |k: usize| {
        ron.is_field(k, site.field)
            && toks
                .get(k + 2)
                .is_some_and(|t| t.tok == Tok::Str(site.literal.as_str()))
    };
    let mut anchors = range.clone().filter(|&k| is_anchor(k));
    let first = range.clone().find(|&k| is_anchor(k));
    let anchor = anchors.nth(site.nth).or(first)?;
    let item = ron.enclosing(anchor);
    let literal = toks[anchor + 2].span.clone();
    let span_of = |k: usize| toks[k].span.clone();
    let bytes = |range: std::ops::Range<usize>| {
        let end = toks.get(range.end).map_or(source.len(), |t| t.span.end);
        toks.get(range.start).map_or(0, |t| t.span.start)..end
    };
    // The `nth` string `text` in a token range; with `key`, only one followed by a colon.
    let str_in = |range: std::ops::Range<usize>, text: &str, nth: usize, key: bool| {
        range
            .filter(|&k| {
                toks[k].tok == Tok::Str(text)
                    && (!key || toks.get(k + 1).is_some_and(|t| t.tok == Tok::Colon))
            })
            .nth(nth)
    };
    let region = |idx: usize| ron.nth_field(item.clone(), "when", None, idx);
    // A field of the item, shown by its value when that fits on one line.
    let field_in = |from: usize, name: &str| {
        ron.field(bytes(from..item.end), name)
            .map(|f| f.shown(source))
    };
    let found = match &site.detail {
        Detail::None => None,
        Detail::Literal(text) => str_in(item.clone(), text, 0, false).map(span_of),
        Detail::LiteralNth(text, nth) => str_in(item.clone(), text, *nth, false).map(span_of),
        Detail::Field(name) => field_in(item.start, name),
        Detail::FieldItem(name, idx) => ron
            .field(bytes(item.clone()), name)
            .and_then(|f| ron.item(f.value, *idx)),
        Detail::Region(idx) => region(*idx).and_then(|k| field_in(k, "when")),
        Detail::RegionLiteral(idx, text, nth) => region(*idx)
            .and_then(|k| str_in(k..item.end, text, *nth, false))
            .map(span_of),
        Detail::Condition(idx, text) => region(*idx)
            .and_then(|k| str_in(k..item.end, text, 0, false))
            .and_then(|k| ron.item(bytes(ron.enclosing(k)), 1)),
        Detail::Table(idx) => region(*idx).and_then(|k| field_in(k, "table")),
        Detail::RegionKey(idx, name, key) => region(*idx).and_then(|k| {
            let field = ron.field(bytes(k..item.end), name)?;
            let key_at = ron.tokens_in(&field.value).find(|&j| {
                toks[j].tok == Tok::Str(key) && toks.get(j + 1).is_some_and(|t| t.tok == Tok::Colon)
            });
            // The entry `"key": value`, on one line.
            let entry = key_at.map(|j| toks[j].span.start..toks[ron.value_end(j + 2)].span.end);
            Some(entry.unwrap_or_else(|| field.shown(source)))
        }),
        Detail::Row(idx, text, nth) => region(*idx)
            .and_then(|k| str_in(k..item.end, text, *nth, true))
            .map(span_of),
        Detail::Otherwise(text) => {
            ron.nth_field(item.clone(), "otherwise", None, 0)
                .and_then(|k| match str_in(k..item.end, text, 0, true) {
                    Some(row) if !text.is_empty() => Some(span_of(row)),
                    _ => field_in(k, "otherwise"),
                })
        }
    };
    Some(found.unwrap_or(literal))
}
