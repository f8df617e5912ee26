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
    /// Two rows further apart in time than an `f64` holds: their step, which the learner's
    /// rates are per, would be infinite.
    #[error("the step from {previous:e} to {now:e} is more seconds than a number holds")]
    StepTooLong {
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
/// - The time between two rows of an episode must be a finite number of seconds (times from
///   `-1e308` to `1e308` are each finite, but the step between them is not).
/// - Values are numbers. Action values are signs, written `-1`, `0`, `1` (or `-`, `0`, `+`).
///   Discrete values are signs of their value (`0` and `1` for yes/no). States are any finite
///   number.
///
/// The reader rejects, with the file, the row (1-based line number), the column (in characters)
/// and the column's name:
/// a wrong number of fields, a field that is not a number, NaN or infinity, an action value
/// that is not a sign, time going backwards or by a step too long for a number, a column that
/// the schema does not know, and a schema variable that has no column.
///
/// A trace read is written back as it was read: the same columns, episodes and times (each
/// number in the shortest form that reads back as the same `f64`), so it reads again as an
/// equal trace, `step_s` included. A trace built in code has no times of its own; the writer
/// gives its rows `row_idx * step_s`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Column names, in file order (without `episode` and `time_s`).
    pub columns: Vec<String>,
    /// Episodes, each a list of rows; each row has one value per column.
    pub episodes: Vec<Vec<Vec<f64>>>,
    /// Seconds from one row to the next, when known: read as the median step of a `time_s`
    /// column. Learned rates are per second when it is known, per row otherwise.
    pub step_s: Option<f64>,
    /// The `time_s` of every row as read, one list per episode (empty for a trace built in
    /// code). An episode whose rows have changed since is written with times from `step_s`.
    times_s: Vec<Vec<f64>>,
}

impl Trace {
    /// An empty trace with these columns.
    pub fn new(columns: Vec<String>) -> Trace {
        Trace {
            columns,
            episodes: Vec::new(),
            step_s: None,
            times_s: Vec::new(),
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

    /// The trace as CSV with an `episode` column, and a `time_s` column when every episode has
    /// times: those it was read with, or else `row_idx * step_s` when the step is known. The same
    /// trace gives the same bytes.
    pub fn to_csv(&self) -> String {
        let times: Option<Vec<Vec<f64>>> = self
            .episodes
            .iter()
            .enumerate()
            .map(
                |(episode_idx, episode)| match self.times_s.get(episode_idx) {
                    Some(read) if read.len() == episode.len() => Some(read.clone()),
                    _ => self
                        .step_s
                        .map(|step_s| (0..episode.len()).map(|i| i as f64 * step_s).collect()),
                },
            )
            .collect();
        // A trace with no rows has times for none of them: the column is written when the
        // trace says it has a step or was read with times.
        let times = times.filter(|_| self.step_s.is_some() || !self.times_s.is_empty());
        let mut out = String::from("episode");
        if times.is_some() {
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
                if let Some(time_s) = times.as_ref().and_then(|t| t[episode_idx].get(row_idx)) {
                    let _ = write!(out, ",{time_s}");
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
            if time_col.is_some() {
                trace.times_s.push(Vec::new());
            }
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
                let step_s = now - previous;
                if !step_s.is_finite() {
                    return Err(at(
                        field_at(t),
                        Some("time_s"),
                        TraceErrorKind::StepTooLong { previous, now },
                    ));
                }
                steps_s.push(step_s);
            }
            last_time = Some(now);
            if let Some(times) = trace.times_s.last_mut() {
                times.push(now);
            }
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

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Reads `text` against a schema of an action `u` and a state `x`.
    fn read(text: &str) -> Result<Trace, TraceError> {
        let kind_of = |name: &str| match name {
            "u" => Some(ColumnKind::Action),
            "x" => Some(ColumnKind::Value),
            _ => None,
        };
        read_trace(text, Path::new("t.csv"), kind_of, &["u", "x"])
    }

    /// A trace read, written and read again is the same trace, and is written as the same bytes.
    fn check_round_trip(text: &str) -> Trace {
        let trace = read(text).unwrap();
        let written = trace.to_csv();
        let again = read(&written).unwrap_or_else(|e| panic!("{e}\n{written}"));
        assert_eq!(again, trace, "{written}");
        assert_eq!(
            again.step_s.map(f64::to_bits),
            trace.step_s.map(f64::to_bits)
        );
        assert_eq!(again.to_csv(), written);
        trace
    }

    /// A trace of finite times near 1e308 was written with the times `row_idx * step_s` from 0,
    /// the last of them infinite, so the trace it wrote did not read (the fuzz target
    /// `trace_reader` had to leave such traces out of its round trip). The times read are now
    /// written back as they were.
    #[test]
    fn times_near_the_largest_number_are_written_as_read() {
        let text = "episode,time_s,u,x\n\
                    0,-1.7e308,1,0.1\n\
                    0,-0.7e308,1,0.2\n\
                    0,0.3e308,0,0.3\n\
                    0,1.3e308,0,0.4\n";
        let trace = check_round_trip(text);
        assert_eq!(trace.step_s, Some(1e308));
    }

    #[test]
    fn uneven_times_and_episodes_without_steps_are_written_as_read() {
        check_round_trip("episode,time_s,u,x\n0,0.1,1,0\n0,0.2,1,0\n0,0.30000000000000004,1,0\n");
        check_round_trip("time_s,u,x\n5,1,0\n\n-3,0,1\n-2.5,0,2\n\n7,1,1\n");
        check_round_trip("episode,time_s,u,x\n0,1e-320,1,0\n0,2e-320,1,0\n");
        check_round_trip("u,x\n1,0.5\n-1,0.25\n");
    }

    /// Two finite times whose step is not: the step the learner's rates are per would be
    /// infinite, so the reader refuses it at the later time.
    #[test]
    fn a_step_longer_than_a_number_holds_is_refused() {
        let error = read("time_s,u,x\n-1.7e308,1,0\n1.7e308,1,0\n").unwrap_err();
        assert_eq!(
            error.kind,
            TraceErrorKind::StepTooLong {
                previous: -1.7e308,
                now: 1.7e308
            }
        );
        assert_eq!(error.position.column.as_deref(), Some("time_s"));
        assert_eq!((error.position.at.line, error.position.at.column), (3, 1));
    }

    /// A trace built in code has no times of its own: its rows are `row_idx * step_s` apart,
    /// and without a step there is no time column.
    #[test]
    fn a_trace_built_in_code_is_timed_by_its_step() {
        let mut trace = Trace::new(vec!["u".to_owned(), "x".to_owned()]);
        trace.push(vec![1.0, 0.0]);
        trace.push(vec![0.0, 0.5]);
        assert_eq!(trace.to_csv(), "episode,u,x\n0,1,0\n0,0,0.5\n");
        trace.step_s = Some(0.25);
        assert_eq!(
            trace.to_csv(),
            "episode,time_s,u,x\n0,0,1,0\n0,0.25,0,0.5\n"
        );
        // Rows pushed onto a trace read with times: that episode is timed by the step.
        let mut read_back = read(&trace.to_csv()).unwrap();
        read_back.push(vec![-1.0, 1.0]);
        assert_eq!(
            read_back.to_csv(),
            "episode,time_s,u,x\n0,0,1,0\n0,0.25,0,0.5\n0,0.5,-1,1\n"
        );
    }
}
