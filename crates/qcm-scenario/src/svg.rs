//! The run drawn from above, like the paper's Fig. 4: entities, wall, and the gripper's trace
//! coloured by the active subgoal.

use std::fmt::Write;

use qcm_sim::World;
use qcm_sim::math::Vec2;

use crate::render::{action_text, goal_text};
use crate::run::Run;

const PX_PER_M: f64 = 250.0;
const MARGIN: f64 = 20.0;
const LEGEND_LINE: f64 = 18.0;
const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// The run as an SVG document (no fonts or libraries needed to write it); for a run outside the
/// robot's world, a one-line document that says there is no drawing.
pub fn svg(run: &Run) -> String {
    let (Some(start), Some(end)) = (&run.start, &run.end) else {
        // Only the robot's world has a picture.
        return r#"<svg xmlns="http://www.w3.org/2000/svg" width="360" height="40"><text x="10" y="25" font-family="Helvetica, Arial, sans-serif" font-size="13">no drawing: this run is not in the robot's world</text></svg>
"#
        .to_owned();
    };
    let params = start.params();
    let arena = params.arena_m;
    let (w, h) = (
        arena.x * PX_PER_M + 2.0 * MARGIN,
        arena.y * PX_PER_M + 2.0 * MARGIN,
    );
    let legend_h = LEGEND_LINE * (run.report.chain.len() as f64 + 2.0);
    let px = |p: Vec2| (MARGIN + p.x * PX_PER_M, MARGIN + (arena.y - p.y) * PX_PER_M);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{:.0}" viewBox="0 0 {w:.0} {:.0}" font-family="Helvetica, Arial, sans-serif" font-size="13">"#,
        h + legend_h,
        h + legend_h
    );
    let _ = writeln!(
        out,
        r##"<rect x="0" y="0" width="{w:.0}" height="{:.0}" fill="#ffffff"/>"##,
        h + legend_h
    );
    let _ = writeln!(
        out,
        r##"<rect x="{MARGIN}" y="{MARGIN}" width="{:.1}" height="{:.1}" fill="#f7f7f2" stroke="#333" stroke-width="1.5"/>"##,
        arena.x * PX_PER_M,
        arena.y * PX_PER_M
    );
    // The wall: solid while it stands at the end, dashed when the run removed it, absent when it never stood.
    let (gx, gy) = px(start.green());
    if start.wall_there() {
        let dash = if end.wall_there() {
            ""
        } else {
            r#" stroke-dasharray="6 5" stroke-opacity="0.5""#
        };
        let _ = writeln!(
            out,
            r##"<circle cx="{gx:.1}" cy="{gy:.1}" r="{:.1}" fill="none" stroke="#555" stroke-width="{:.1}"{dash}/>"##,
            params.wall_radius_m * PX_PER_M,
            (params.wall_thickness_m * PX_PER_M).max(2.0)
        );
    }
    circle(
        &mut out,
        px(start.green()),
        params.green_radius_m,
        "#3cb043",
        "green location",
    );
    circle(
        &mut out,
        px(start.button()),
        params.button_radius_m,
        "#e0281e",
        "red button",
    );
    let (ox, oy) = px(start.object());
    let _ = writeln!(
        out,
        r##"<circle cx="{ox:.1}" cy="{oy:.1}" r="{:.1}" fill="none" stroke="#2a5bd7" stroke-dasharray="3 3"><title>object at the start</title></circle>"##,
        params.object_radius_m * PX_PER_M
    );
    circle(
        &mut out,
        px(end.object()),
        params.object_radius_m,
        "#2a5bd7",
        "object at the end",
    );
    // The gripper trace, one polyline per stretch of constant chain entry.
    let mut stretch: Vec<(f64, f64)> = Vec::new();
    let mut current = run.trace.first().and_then(|t| t.entry);
    let flush = |out: &mut String, points: &[(f64, f64)], entry: Option<usize>| {
        if points.len() < 2 {
            return;
        }
        let colour = entry.map_or("#999999", |e| PALETTE[e % PALETTE.len()]);
        let pts: Vec<String> = points
            .iter()
            .map(|(x, y)| format!("{x:.1},{y:.1}"))
            .collect();
        let _ = writeln!(
            out,
            r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2.5"/>"#,
            pts.join(" ")
        );
    };
    for t in &run.trace {
        if t.entry != current {
            let last = stretch.last().copied();
            flush(&mut out, &stretch, current);
            stretch.clear();
            stretch.extend(last);
            current = t.entry;
        }
        stretch.push(px(t.gripper));
    }
    flush(&mut out, &stretch, current);
    robot(&mut out, start, &px, "#bbbbbb", "robot at the start");
    robot(&mut out, end, &px, "#444444", "robot at the end");
    // Legend: title line, then one line per chain entry.
    let mut y = h + LEGEND_LINE * 0.8;
    let r = &run.report;
    let verdict = if r.success { "succeeded" } else { "failed" };
    let _ = writeln!(
        out,
        r#"<text x="{MARGIN}" y="{y:.1}" font-weight="bold">{} — {verdict}, {} after {} steps ({:.2} s)</text>"#,
        xml(&r.scenario),
        xml(r.outcome.as_str()),
        r.steps,
        r.sim_seconds
    );
    for (idx, e) in r.chain.iter().enumerate() {
        y += LEGEND_LINE;
        let colour = PALETTE[idx % PALETTE.len()];
        let _ = writeln!(
            out,
            r#"<rect x="{MARGIN}" y="{:.1}" width="22" height="5" fill="{colour}"/>"#,
            y - 8.0
        );
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{y:.1}">{}. {}  A: {}</text>"#,
            MARGIN + 30.0,
            idx + 1,
            xml(&goal_text(e)),
            xml(&action_text(e))
        );
    }
    out.push_str("</svg>\n");
    out
}

fn circle(out: &mut String, (x, y): (f64, f64), radius_m: f64, fill: &str, title: &str) {
    let _ = writeln!(
        out,
        r#"<circle cx="{x:.1}" cy="{y:.1}" r="{:.1}" fill="{fill}"><title>{title}</title></circle>"#,
        radius_m * PX_PER_M
    );
}

fn robot(
    out: &mut String,
    world: &World,
    px: &impl Fn(Vec2) -> (f64, f64),
    colour: &str,
    title: &str,
) {
    let (x, y) = px(world.robot());
    let (gx, gy) = px(world.gripper_centre());
    let r = world.params().robot_radius_m * PX_PER_M;
    let _ = writeln!(
        out,
        r#"<g><title>{title}</title><circle cx="{x:.1}" cy="{y:.1}" r="{r:.1}" fill="none" stroke="{colour}" stroke-width="2"/><line x1="{x:.1}" y1="{y:.1}" x2="{gx:.1}" y2="{gy:.1}" stroke="{colour}" stroke-width="3"/></g>"#
    );
}

fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
