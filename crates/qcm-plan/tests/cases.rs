//! Data-driven planner cases: each file in `tests/cases/` names a model, a state and a goal; the
//! rendered plan (proposals with their chains and explanations, blocked branches with their
//! reasons) is snapshot per case file.

use std::collections::BTreeMap;
use std::path::Path;

use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, explain, render_via, why_not};
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    /// Model path, relative to the case file.
    model: String,
    goal: Vec<GoalSpec>,
    state: BTreeMap<String, f64>,
    #[serde(default)]
    anti_orbit: Option<f64>,
    /// The traversal's depth limit (default: the planner's).
    #[serde(default)]
    max_depth: Option<usize>,
    /// The control step in seconds (default: the planner's, none).
    #[serde(default)]
    step_s: Option<f64>,
}

#[derive(Deserialize)]
enum GoalSpec {
    Approx(String, f64, f64),
    Range(String, f64, f64),
    Sign(String, String),
}

fn check(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("case readable");
    let case: Case = ron::from_str(&text).expect("case parses");
    let model_path = path.parent().expect("folder").join(&case.model);
    let model = qcm_model::load_file(&model_path).unwrap_or_else(|e| panic!("{e}"));
    let goal = Goal(
        case.goal
            .iter()
            .map(|g| match g {
                GoalSpec::Approx(n, value, tolerance) => {
                    Subgoal::approx(&model, n, *value, *tolerance)
                }
                GoalSpec::Range(n, min, max) => Subgoal::ranged(&model, n, *min, *max),
                GoalSpec::Sign(n, sign) => Subgoal::desired_sign(&model, n, sign),
            })
            .collect::<Result<_, _>>()
            .expect("goal fits the model"),
    );
    let state = State::from_fn(&model, |name| case.state.get(name).copied());
    let options = PlanOptions {
        anti_orbit_tolerance: case.anti_orbit,
        max_depth: case.max_depth.unwrap_or(PlanOptions::default().max_depth),
        step_s: case.step_s,
        ..PlanOptions::default()
    };
    let plan = Planner::with_options(&model, options).plan(&goal, &state);
    let mut out = format!("attained: {}\n", plan.attained);
    for (idx, p) in plan.proposals.iter().enumerate() {
        out += &format!(
            "proposal {}: {} = {}\n",
            idx + 1,
            model.name(p.action),
            p.sign
        );
        out += &format!(
            "  active: {}\n  says: {}\n",
            p.active_subgoal(&model).render(&model),
            explain(&model, p)
        );
        for link in &p.chain {
            out += &format!(
                "  {:<45} ({})\n",
                link.subgoal.render(&model),
                render_via(&model, link)
            );
        }
    }
    for b in &plan.blocked {
        out += &format!("blocked: {}\n", why_not(&model, b));
    }
    for w in &plan.waiting {
        out += &format!("waiting: {}\n", qcm_plan::render_chain(&model, w));
    }
    out
}

#[test]
fn planner_cases() {
    insta::glob!("cases/*.ron", |path| {
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(check(path));
        });
    });
}
