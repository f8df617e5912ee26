//! Scratch (not committed): plan steps for instruction counting.
#![allow(clippy::unwrap_used, missing_docs)]
use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, Target};
fn main() {
    let phase = std::env::args().nth(1).unwrap_or("wall_closed".into());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/pick_and_place.ron");
    let model = qcm_model::load_file(path).unwrap();
    let goal = Goal(vec![Subgoal::new(&model, "dist_obj_green", Target::Approx { value: 0.0, tolerance: 0.02 }).unwrap()]);
    let planner = Planner::with_options(&model, PlanOptions { step_s: Some(1.0 / 60.0), ..PlanOptions::default() });
    let (h, p, w) = match phase.as_str() { "wall_closed" => (0.0, 0.0, 1.0), "fetch_object" => (0.0, 1.0, 0.0), _ => (1.0, 1.0, 0.0) };
    let state = State::from_fn(&model, |var| match var {
        "holding" => Some(h), "red_pressed" => Some(p), "wall_there" => Some(w), "bumper" => Some(0.0),
        v if v.starts_with("or_") => Some(35.0), _ => Some(1.2) });
    let n: usize = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(10000);
    let mut k = 0;
    for _ in 0..n { k += std::hint::black_box(planner.plan(&goal, &state)).proposals.len(); }
    println!("{k}");
}
