//! A line chart over a log x axis and a 0 to 100% y axis, in the house style of the drawings
//! (the learning curve's and the comparison's): its frame, ticks, labels, line styles and legend.

use std::fmt::Write as _;

const W: f64 = 720.0;
const H: f64 = 420.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 540.0;
const TOP: f64 = 50.0;
const BOTTOM: f64 = 350.0;
const COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
];
const DASHES: [&str; 3] = ["", "8 4", "2 3"];

/// A chart whose x axis spans `10^lo` to `10^hi`.
pub(crate) struct LogChart {
    lo: f64,
    hi: f64,
}

impl LogChart {
    /// A chart spanning `lo` to `hi` in log10 of the x values.
    pub(crate) fn new(lo: f64, hi: f64) -> LogChart {
        LogChart { lo, hi }
    }

    /// Where a positive x value goes (values below 1 at 1).
    pub(crate) fn x(&self, value: f64) -> f64 {
        LEFT + (value.max(1.0).log10() - self.lo) / (self.hi - self.lo) * (RIGHT - LEFT)
    }

    /// Where a share (0 to 1) goes.
    pub(crate) fn y(&self, share: f64) -> f64 {
        BOTTOM - share * (BOTTOM - TOP)
    }

    /// The left and right ends of the plot.
    pub(crate) fn x_range(&self) -> (f64, f64) {
        (LEFT, RIGHT)
    }

    /// The header, the background, the title, the y grid in quarters, the frame and both axes'
    /// labels.
    pub(crate) fn begin(&self, title: &str, x_label: &str, y_label: &str) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            r##"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="Helvetica, Arial, sans-serif" font-size="13">"##
        );
        let _ = writeln!(
            out,
            r##"<rect x="0" y="0" width="{W}" height="{H}" fill="#ffffff"/>"##
        );
        let _ = writeln!(
            out,
            r#"<text x="{LEFT}" y="28" font-weight="bold">{title}</text>"#
        );
        for tick in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let _ = writeln!(
                out,
                r##"<line x1="{LEFT}" y1="{0:.1}" x2="{RIGHT}" y2="{0:.1}" stroke="#dddddd"/><text x="{1:.1}" y="{2:.1}" text-anchor="end">{3:.0}%</text>"##,
                self.y(tick),
                LEFT - 6.0,
                self.y(tick) + 4.0,
                100.0 * tick
            );
        }
        let _ = writeln!(
            out,
            r##"<rect x="{LEFT}" y="{TOP}" width="{:.1}" height="{:.1}" fill="none" stroke="#333333"/>"##,
            RIGHT - LEFT,
            BOTTOM - TOP
        );
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{x_label}</text>"#,
            (LEFT + RIGHT) / 2.0,
            BOTTOM + 42.0
        );
        let (label_x, label_y) = (20.0, (TOP + BOTTOM) / 2.0);
        let _ = writeln!(
            out,
            r#"<text x="{label_x}" y="{label_y:.1}" text-anchor="middle" transform="rotate(-90 {label_x} {label_y:.1})">{y_label}</text>"#
        );
        out
    }

    /// A vertical grid line at `value` with its label under the axis.
    pub(crate) fn x_tick(&self, out: &mut String, value: f64, label: &str) {
        let _ = writeln!(
            out,
            r##"<line x1="{0:.1}" y1="{TOP}" x2="{0:.1}" y2="{BOTTOM}" stroke="#eeeeee"/><text x="{0:.1}" y="{1:.1}" text-anchor="middle">{label}</text>"##,
            self.x(value),
            BOTTOM + 18.0
        );
    }

    /// The colour and the dash attribute (empty for a solid line) of line `idx`: every line its
    /// own colour and dash, so lines that coincide stay visible.
    pub(crate) fn style(idx: usize) -> (&'static str, String) {
        let dash = DASHES[idx % DASHES.len()];
        let dash = if dash.is_empty() {
            String::new()
        } else {
            format!(r#" stroke-dasharray="{dash}""#)
        };
        (COLOURS[idx % COLOURS.len()], dash)
    }

    /// A line through `points` (already placed) in the style of line `idx`, and its legend entry.
    pub(crate) fn line(&self, out: &mut String, idx: usize, points: &[(f64, f64)], legend: &str) {
        let (colour, dash) = LogChart::style(idx);
        let line: Vec<String> = points
            .iter()
            .map(|(x, y)| format!("{x:.1},{y:.1}"))
            .collect();
        let _ = writeln!(
            out,
            r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2.5"{dash}/>"#,
            line.join(" ")
        );
        let legend_y = TOP + 10.0 + 22.0 * idx as f64;
        let _ = writeln!(
            out,
            r#"<line x1="{0:.1}" y1="{legend_y:.1}" x2="{1:.1}" y2="{legend_y:.1}" stroke="{colour}" stroke-width="2.5"{dash}/><text x="{2:.1}" y="{3:.1}">{legend}</text>"#,
            RIGHT + 16.0,
            RIGHT + 46.0,
            RIGHT + 54.0,
            legend_y + 4.0,
        );
    }

    /// A point of line `idx` with its tooltip.
    pub(crate) fn point(&self, out: &mut String, idx: usize, (x, y): (f64, f64), title: &str) {
        let (colour, _) = LogChart::style(idx);
        let _ = writeln!(
            out,
            r#"<circle cx="{x:.1}" cy="{y:.1}" r="4" fill="{colour}"><title>{title}</title></circle>"#
        );
    }
}
