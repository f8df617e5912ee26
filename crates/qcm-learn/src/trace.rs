//! Exploration traces: a strict CSV reader and a deterministic writer.
//!
//! The format is documented on [`Trace`], which the crate exports.

use std::fmt::Write as _;
use std::path::Path;

use qcm_model::source::{Location, Span, Style};

/// Where in a trace file a problem is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TracePosition {
    /// The file, the line (from 1; the header is line 1) and the column in characters of the
    /// field, or of the whole line for a problem of the line.
    pub at: Location,
    /// The column's name, when the problem is in one column.
    pub column: Option<String>,
}

impl std::fmt::Display for TracePosition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.at)?;
        if let Some(column) = &self.column {
            write!(f, ": column `{column}`")?;
        }
        Ok(())
    }
}

/// A problem with a trace file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{position}: {kind}")]
pub struct TraceError {
    /// Where (boxed: the excerpt's line makes it large, and errors travel in every `Result`).
    pub position: Box<TracePosition>,
    /// What.
    pub kind: TraceErrorKind,
}

impl TraceError {
    /// The `file:line:col: message` line, then the line of the trace with carets under the
    /// field.
    pub fn render(&self, style: Style) -> String {
        qcm_model::source::render(&self.to_string(), Some(&self.position.at), style)
    }
}

/// What can be wrong with a trace.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TraceErrorKind {
    /// The file could not be read.
    #[error("cannot read the trace: {message}")]
    Io {
        /// The operating system's message.
        message: String,
    },
    /// The file has no header line.
    #[error("the trace is empty (it needs a header line)")]
    Empty,
    /// A header column the schema does not know.
    #[error("not a variable of the schema (nor `episode` or `time_s`)")]
    UnknownColumn,
    /// A column named twice in the header.
    #[error("named twice in the header")]
    DuplicateColumn,
    /// A schema variable with no column.
    #[error("the schema's variable `{name}` has no column")]
    MissingColumn {
        /// The variable.
        name: String,
    },
    /// A row with the wrong number of fields.
    #[error("{found} fields, the header has {expected}")]
    FieldCount {
        /// Fields in the header.
        expected: usize,
        /// Fields in the row.
        found: usize,
    },
    /// A field that is not a number.
    #[error("`{text}` is not a number")]
    NotANumber {
        /// The field.
        text: String,
    },
    /// NaN or infinity.
    #[error("`{text}` is not finite")]
    NotFinite {
        /// The field.
        text: String,
    },
    /// An action value that is not -1, 0 or 1.
    #[error("`{text}` is not an action sign (-1, 0, 1)")]
    NotASign {
        /// The field.
        text: String,
    },
    /// Time that does not increase within an episode.
    #[error("time goes backwards ({previous} then {now})")]
    TimeBackwards {
        /// The previous row's time.
        previous: f64,
        /// This row's time.
        now: f64,
    },
}

/// A trace: named columns of numbers, cut into episodes; [`read_trace`] reads one from CSV and
/// [`Trace::to_csv`] writes it.
///
/// # Format
///
/// - The first line is a header of column names separated by commas (no quoting: names and
///   values never contain commas).
/// - Every column is a variable of the schema (a model file whose variables the learner keeps
///   and whose relations it replaces, see [`learn`](crate::learn)), except two optional
///   columns: `episode` (rows with different values belong to different episodes) and
///   `time_s` (seconds; must increase within an episode).
/// - One row is one time step. An empty line also ends an episode.
/// - Values are numbers. Action values are signs, written `-1`, `0`, `1` (or `-`, `0`, `+`).
///   Discrete values are signs of their value (`0` and `1` for yes/no). States are any finite
///   number.
///
/// The reader rejects, with the file, the row (1-based line number), the column (in characters)
/// and the column's name:
/// a wrong number of fields, a field that is not a number, NaN or infinity, an action value
/// that is not a sign, time going backwards, a column that the schema does not know, and a
/// schema variable that has no column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Column names, in file order (without `episode` and `time_s`).
    pub columns: Vec<String>,
    /// Episodes, each a list of rows; each row has one value per column.
    pub episodes: Vec<Vec<Vec<f64>>>,
    /// Seconds from one row to the next, when known: read as the median step of a `time_s`
    /// column, and written as one. Learned rates are per second when it is known, per row
    /// otherwise.
    pub step_s: Option<f64>,
}

impl Trace {
    /// An empty trace with these columns.
    pub fn new(columns: Vec<String>) -> Trace {
        Trace {
            columns,
            episodes: Vec::new(),
            step_s: None,
        }
    }

    /// The index of a column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// Rows in all episodes.
    pub fn n_rows(&self) -> usize {
        self.episodes.iter().map(Vec::len).sum()
    }

    /// Starts a new episode.
    pub fn start_episode(&mut self) {
        self.episodes.push(Vec::new());
    }

    /// Appends a row to the last episode (starting one if there is none).
    pub fn push(&mut self, row: Vec<f64>) {
        if self.episodes.is_empty() {
            self.start_episode();
        }
        if let Some(last) = self.episodes.last_mut() {
            last.push(row);
        }
    }

    /// The trace as CSV with an `episode` column (and a `time_s` column when the step is
    /// known); the same trace gives the same bytes.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("episode");
        if self.step_s.is_some() {
            out.push_str(",time_s");
        }
        for c in &self.columns {
            out.push(',');
            out.push_str(c);
        }
        out.push('\n');
        for (episode_idx, episode) in self.episodes.iter().enumerate() {
            for (row_idx, row) in episode.iter().enumerate() {
                let _ = write!(out, "{episode_idx}");
                if let Some(step_s) = self.step_s {
                    let _ = write!(out, ",{}", row_idx as f64 * step_s);
                }
                for v in row {
                    let _ = write!(out, ",{v}");
                }
                out.push('\n');
            }
        }
        out
    }
}

/// How the reader checks one column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// Values must be -1, 0 or 1.
    Action,
    /// Any finite number.
    Value,
}

/// Reads a trace; `kind_of` gives the kind of each schema variable (`None`: not in the schema),
/// and `required` lists the variables that must have a column.
pub fn read_trace(
    text: &str,
    file: &Path,
    kind_of: impl Fn(&str) -> Option<ColumnKind>,
    required: &[&str],
) -> Result<Trace, TraceError> {
    // `span` is a byte range of `text`: a field, or a whole line.
    let at = |span: Span, column: Option<&str>, kind: TraceErrorKind| TraceError {
        position: Box::new(TracePosition {
            at: Location::new(file, text, span),
            column: column.map(str::to_owned),
        }),
        kind,
    };
    let mut lines = text.split_inclusive('\n').scan(0, |start, l| {
        let line = (*start, l.trim_end_matches(['\n', '\r']));
        *start += l.len();
        Some(line)
    });
    let Some((header_at, header)) = lines.next() else {
        return Err(at(0..0, None, TraceErrorKind::Empty));
    };
    let header_span = header_at..header_at + header.len();
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut columns = Vec::new();
    let (mut episode_col, mut time_col) = (None, None);
    let mut kinds = Vec::new();
    for (idx, name) in names.iter().enumerate() {
        let span = field_span(header_at, header, idx);
        if names[..idx].contains(name) {
            return Err(at(span, Some(name), TraceErrorKind::DuplicateColumn));
        }
        match *name {
            "episode" => episode_col = Some(idx),
            "time_s" => time_col = Some(idx),
            _ => match kind_of(name) {
                Some(kind) => {
                    columns.push((*name).to_owned());
                    kinds.push((idx, kind));
                }
                None => return Err(at(span, Some(name), TraceErrorKind::UnknownColumn)),
            },
        }
    }
    if let Some(missing) = required.iter().find(|r| !names.contains(r)) {
        return Err(at(
            header_span,
            None,
            TraceErrorKind::MissingColumn {
                name: (*missing).to_owned(),
            },
        ));
    }
    let mut trace = Trace::new(columns);
    let mut last_episode: Option<String> = None;
    let mut last_time: Option<f64> = None;
    let mut steps_s: Vec<f64> = Vec::new();
    let mut new_episode = true;
    for (line_at, line) in lines {
        if line.trim().is_empty() {
            new_episode = true;
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let field_at = |idx: usize| field_span(line_at, line, idx);
        if fields.len() != names.len() {
            return Err(at(
                line_at..line_at + line.len(),
                None,
                TraceErrorKind::FieldCount {
                    expected: names.len(),
                    found: fields.len(),
                },
            ));
        }
        if let Some(e) = episode_col
            && last_episode.as_deref() != Some(fields[e])
        {
            new_episode = true;
            last_episode = Some(fields[e].to_owned());
        }
        if new_episode {
            trace.start_episode();
            last_time = None;
            new_episode = false;
        }
        if let Some(t) = time_col {
            let now = number(fields[t]).map_err(|k| at(field_at(t), Some("time_s"), k))?;
            if let Some(previous) = last_time.filter(|p| now <= *p) {
                return Err(at(
                    field_at(t),
                    Some("time_s"),
                    TraceErrorKind::TimeBackwards { previous, now },
                ));
            }
            if let Some(previous) = last_time {
                steps_s.push(now - previous);
            }
            last_time = Some(now);
        }
        let mut row = Vec::with_capacity(kinds.len());
        for &(idx, kind) in &kinds {
            let field = fields[idx];
            let value = match kind {
                ColumnKind::Action => action(field),
                ColumnKind::Value => number(field),
            }
            .map_err(|k| at(field_at(idx), Some(names[idx]), k))?;
            row.push(value);
        }
        trace.push(row);
    }
    if !steps_s.is_empty() {
        steps_s.sort_by(f64::total_cmp);
        trace.step_s = Some(steps_s[steps_s.len() / 2]);
    }
    Ok(trace)
}

/// The bytes of field `idx` of a line that starts at byte `line_at`, without its padding.
fn field_span(line_at: usize, line: &str, idx: usize) -> Span {
    let start: usize = line.split(',').take(idx).map(|f| f.len() + 1).sum();
    let raw = line.split(',').nth(idx).unwrap_or("");
    let padding = raw.len() - raw.trim_start().len();
    let from = line_at + start + padding;
    from..from + raw.trim().len()
}

fn number(text: &str) -> Result<f64, TraceErrorKind> {
    let value: f64 = text.parse().map_err(|_| TraceErrorKind::NotANumber {
        text: text.to_owned(),
    })?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(TraceErrorKind::NotFinite {
            text: text.to_owned(),
        })
    }
}

fn action(text: &str) -> Result<f64, TraceErrorKind> {
    match text {
        "+" | "1" | "+1" | "1.0" => Ok(1.0),
        "0" | "0.0" | "-0" => Ok(0.0),
        "-" | "-1" | "-1.0" => Ok(-1.0),
        _ => Err(TraceErrorKind::NotASign {
            text: text.to_owned(),
        }),
    }
}
