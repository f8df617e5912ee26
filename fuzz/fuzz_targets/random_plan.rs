//! The planner on random models built from the fuzzer's bytes: a few actions, states (plain,
//! bounded, angles, with bearings) and discrete variables; dynamic and instantaneous relations
//! with random parents; operating regions over up to two context variables, cut at random
//! landmarks, sometimes with an `otherwise` table; random truth tables, rates, and now and then
//! a flaw the validator must catch. A model is kept only when it validates, and it must load the
//! same way from its RON text. Then the planner runs from a random state (values on landmarks
//! as often as between them) to a random goal with random options, and its plan must be
//! consistent: the same plan twice, `attained` exactly when every goal state holds, never
//! silent otherwise, every chain starting at a goal state, bounded by the depth limit, with no
//! subgoal twice before its last link, and every proposal a sign its action can take.
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use qcm_algebra::{Interval, Sign, SignSet};
use qcm_model::spec::{
    ActionSpec, ConditionSpec, DiscreteSpec, ModelSpec, RateSpec, RegionSpec, RelationSpec,
    StateSpec, TableSpec,
};
use qcm_model::{Model, VarKind};
use qcm_plan::{Goal, Link, PlanOptions, Planner, State, Subgoal, Target, Via};

const ACTION_SIGNS: [&str; 7] = ["?", "-0+", "0+", "-0", "-+", "+", "0"];
const DISCRETE_SIGNS: [&str; 3] = ["0+", "-0+", "-0"];
const OUTPUTS: [&str; 8] = ["-", "0", "+", "-0", "0+", "-+", "?", "unknown"];
/// Landmarks of a plain or bounded state; an angle's are these times 60 degrees.
const LANDMARKS: [f64; 7] = [-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0];
const SIGNS: [Sign; 3] = [Sign::Minus, Sign::Zero, Sign::Plus];

/// What the recipe knows of a variable while it builds the model.
#[derive(Debug, Clone)]
struct Var {
    name: String,
    /// The signs it can take as a parent (all three for a state or a change).
    signs: Vec<Sign>,
    /// For a continuous variable: its domain's bounds and landmark scale.
    range: Option<(f64, f64, f64)>,
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok(spec) = model_spec(&mut u) else {
        return;
    };
    let model = match Model::from_spec(&spec) {
        Ok(model) => model,
        Err(errors) => {
            let _ = errors.to_string();
            return;
        }
    };
    // The same model written as RON loads the same.
    let text = ron::ser::to_string_pretty(&spec, ron::ser::PrettyConfig::new())
        .unwrap_or_else(|e| panic!("a spec is written as RON: {e}"));
    let loaded = qcm_model::load_str(&text, "random.ron");
    assert!(
        loaded.is_ok(),
        "a valid spec fails to load from RON: {loaded:?}\n{text}"
    );
    let Ok((state, goal, options)) = problem(&mut u, &model) else {
        return;
    };
    if std::env::var_os("QCM_FUZZ_SHOW").is_some() {
        let values: Vec<String> = model
            .observed()
            .map(|id| format!("{} = {:?}", model.name(id), state.get(id)))
            .collect();
        let goals: Vec<String> = goal.0.iter().map(|g| g.render(&model)).collect();
        eprintln!(
            "{text}\nstate: {}\ngoal: {}\n{options:?}",
            values.join(", "),
            goals.join(", ")
        );
    }
    check_plan(&model, &state, &goal, options);
});

/// A random model spec; most of them validate.
fn model_spec(u: &mut Unstructured) -> Result<ModelSpec> {
    let mut spec = ModelSpec {
        name: "random".to_owned(),
        ..Default::default()
    };
    let mut vars: Vec<Var> = Vec::new();
    for i in 0..u.int_in_range(1..=3)? {
        let values = *u.choose(&ACTION_SIGNS)?;
        spec.actions.push(ActionSpec {
            name: format!("a{i}"),
            values: values.to_owned(),
            doc: String::new(),
        });
        vars.push(Var {
            name: format!("a{i}"),
            signs: signs_of(values),
            range: None,
        });
    }
    let n_actions = vars.len();
    let n_states = u.int_in_range(0..=4)?;
    let n_discretes = u.int_in_range(usize::from(n_states == 0)..=2)?;
    let mut angles = Vec::new();
    for i in 0..n_states {
        let name = format!("s{i}");
        let (min, max, scale, angle) = match u.int_in_range(0..=2)? {
            0 => (f64::NEG_INFINITY, f64::INFINITY, 1.0, false),
            1 => (-3.0, 3.0, 1.0, false),
            _ => (-180.0, 180.0, 60.0, true),
        };
        if angle {
            angles.push(name.clone());
        }
        spec.states.push(StateSpec {
            name: name.clone(),
            min,
            max,
            angle,
            unit: String::new(),
            bearing: None,
            derivative: None,
            says: u.arbitrary::<bool>()?.then(|| format!("reach {name}")),
            doc: String::new(),
        });
        vars.push(Var {
            name,
            signs: SIGNS.to_vec(),
            range: Some((min, max, scale)),
        });
    }
    // A distance may declare an angle as its bearing.
    for state in spec.states.iter_mut().filter(|s| !s.angle) {
        if !angles.is_empty() && u.ratio(1, 3)? {
            state.bearing = Some(u.choose(&angles)?.clone());
        }
    }
    // A state may declare another as its derivative (a second-order chain, for the momentum
    // rule).
    let names: Vec<String> = spec.states.iter().map(|s| s.name.clone()).collect();
    for state in spec.states.iter_mut().filter(|s| !s.angle) {
        if names.len() > 1 && u.ratio(1, 3)? {
            let other = u.choose(&names)?;
            if *other != state.name {
                state.derivative = Some(other.clone());
            }
        }
    }
    for i in 0..n_discretes {
        let values = *u.choose(&DISCRETE_SIGNS)?;
        spec.discretes.push(DiscreteSpec {
            name: format!("k{i}"),
            values: values.to_owned(),
            says: Default::default(),
            doc: String::new(),
        });
        vars.push(Var {
            name: format!("k{i}"),
            signs: signs_of(values),
            range: None,
        });
    }
    let observed: Vec<Var> = vars[n_actions..].to_vec();
    let changes: Vec<Var> = observed
        .iter()
        .map(|v| Var {
            name: format!("d_{}", v.name),
            signs: SIGNS.to_vec(),
            range: None,
        })
        .collect();
    for (x, d_x) in observed.iter().zip(&changes) {
        let target = match u.int_in_range(0..=7)? {
            0 => continue,
            1 => x.name.clone(),
            _ => d_x.name.clone(),
        };
        let relation = relation(u, target, &vars, &observed, &changes)?;
        spec.relations.push(relation);
    }
    Ok(spec)
}

/// One relation on `target`: random parents, regions over up to two context variables.
fn relation(
    u: &mut Unstructured,
    target: String,
    vars: &[Var],
    observed: &[Var],
    changes: &[Var],
) -> Result<RelationSpec> {
    let mut parents: Vec<&Var> = Vec::new();
    for _ in 0..u.int_in_range(0..=3)? {
        // Mostly actions; now and then a value or a change.
        let parent = match u.int_in_range(0..=5)? {
            0 => u.choose(observed)?,
            1 => u.choose(changes)?,
            _ => u.choose(&vars[..vars.len() - observed.len()])?,
        };
        if parent.name != target && !parents.iter().any(|p| p.name == parent.name) {
            parents.push(parent);
        }
    }
    let mut contexts: Vec<&Var> = Vec::new();
    for _ in 0..u.int_in_range(0..=2)? {
        let context = u.choose(observed)?;
        if !contexts.iter().any(|c| c.name == context.name) {
            contexts.push(context);
        }
    }
    // The pieces of each context variable's axis; the regions are their product.
    let mut regions: Vec<Vec<(String, ConditionSpec)>> = vec![Vec::new()];
    for context in contexts {
        let pieces = pieces(u, context)?;
        regions = regions
            .iter()
            .flat_map(|when| {
                pieces.iter().map(move |piece| {
                    let mut when = when.clone();
                    when.push((context.name.clone(), piece.clone()));
                    when
                })
            })
            .collect();
    }
    let parent_signs: Vec<&[Sign]> = parents.iter().map(|p| p.signs.as_slice()).collect();
    let mut region_specs = Vec::new();
    for when in regions {
        region_specs.push(RegionSpec {
            when,
            table: table(u, &parent_signs)?,
            rates: rates(u, &parent_signs)?,
            happened: happened(u, observed)?,
            ..Default::default()
        });
    }
    // Now and then a region is left to the `otherwise` table.
    let otherwise = match region_specs.len() > 1 && u.ratio(1, 4)? {
        true => {
            let dropped = u.choose_index(region_specs.len())?;
            region_specs.remove(dropped);
            Some(table(u, &parent_signs)?)
        }
        false => None,
    };
    Ok(RelationSpec {
        target,
        parents: parents.iter().map(|p| p.name.clone()).collect(),
        regions: region_specs,
        otherwise,
        ..Default::default()
    })
}

/// The pieces of a context variable's axis: ranges between random landmarks (one of them now
/// and then moved, leaving a gap or an overlap), or one piece per sign.
fn pieces(u: &mut Unstructured, context: &Var) -> Result<Vec<ConditionSpec>> {
    let Some((min, max, scale)) = context.range else {
        return Ok(match u.arbitrary::<bool>()? {
            true => context
                .signs
                .iter()
                .map(|s| ConditionSpec::Is(s.as_char().to_string()))
                .collect(),
            false => vec![ConditionSpec::Is(signs_text(&context.signs))],
        });
    };
    let mut marks: Vec<f64> = Vec::new();
    for _ in 0..u.int_in_range(0..=2)? {
        let mark = u.choose(&LANDMARKS)? * scale;
        if !marks.contains(&mark) {
            marks.push(mark);
        }
    }
    marks.sort_by(f64::total_cmp);
    let mut bounds = vec![min];
    bounds.extend(marks);
    bounds.push(max);
    let mut pieces: Vec<ConditionSpec> = bounds
        .windows(2)
        .map(|w| ConditionSpec::In(w[0], w[1]))
        .collect();
    if u.ratio(1, 16)? {
        let flawed = u.choose_index(pieces.len())?;
        if let ConditionSpec::In(lo, hi) = pieces[flawed] {
            pieces[flawed] = ConditionSpec::In(lo + 0.25 * scale, hi);
        }
    }
    Ok(pieces)
}

/// Every row of a truth table over parents with these signs, each with a random output; now
/// and then a row is left out, which the validator must report.
fn table(u: &mut Unstructured, parent_signs: &[&[Sign]]) -> Result<TableSpec> {
    let mut rows = Vec::new();
    for row in rows_of(parent_signs) {
        if u.ratio(1, 64)? {
            continue;
        }
        rows.push((Sign::format_row(&row), (*u.choose(&OUTPUTS)?).to_owned()));
    }
    Ok(TableSpec(rows))
}

/// Rates for some of the rows.
fn rates(
    u: &mut Unstructured,
    parent_signs: &[&[Sign]],
) -> Result<std::collections::BTreeMap<String, RateSpec>> {
    let mut rates = std::collections::BTreeMap::new();
    for row in rows_of(parent_signs) {
        if u.ratio(1, 4)? {
            let per_s = f64::from(u.int_in_range(0u8..=40)?) / 8.0;
            let spread = f64::from(u.int_in_range(0u8..=8)?) / 8.0;
            rates.insert(Sign::format_row(&row), RateSpec { per_s, spread });
        }
    }
    Ok(rates)
}

/// Now and then, where a learned event happened: a range of bearings, for the reach rule.
fn happened(
    u: &mut Unstructured,
    observed: &[Var],
) -> Result<std::collections::BTreeMap<String, (f64, f64)>> {
    let mut happened = std::collections::BTreeMap::new();
    for var in observed {
        if matches!(var.range, Some((min, max, _)) if min == -180.0 && max == 180.0)
            && u.ratio(1, 3)?
        {
            let lo = -10.0 * f64::from(u.int_in_range(0u8..=18)?);
            let hi = 10.0 * f64::from(u.int_in_range(0u8..=18)?);
            happened.insert(var.name.clone(), (lo, hi));
        }
    }
    Ok(happened)
}

/// Every row over parents with these signs.
fn rows_of(parent_signs: &[&[Sign]]) -> Vec<Vec<Sign>> {
    let mut rows = vec![Vec::new()];
    for signs in parent_signs {
        rows = rows
            .iter()
            .flat_map(|row: &Vec<Sign>| {
                signs.iter().map(move |s| {
                    let mut row = row.clone();
                    row.push(*s);
                    row
                })
            })
            .collect();
    }
    rows
}

/// A random state, goal and options for a model.
fn problem(u: &mut Unstructured, model: &Model) -> Result<(State, Goal, PlanOptions)> {
    let landmarks = landmarks(model);
    let mut values = vec![None; model.variables().len()];
    for id in model.observed() {
        let var = model.var(id);
        let value = match var.kind {
            VarKind::Discrete => {
                let signs: Vec<Sign> = model.signs_of(id).iter().collect();
                Some(f64::from(u.choose(&signs)?.value()))
            }
            _ => match u.int_in_range(0..=7)? {
                0 => None,
                1..=3 if !landmarks[id.index()].is_empty() => {
                    Some(*u.choose(&landmarks[id.index()])?)
                }
                _ => Some(value_in(u, var.angle)?),
            },
        };
        values[id.index()] = value;
    }
    let state = State::from_fn(model, |name| {
        model.id(name).and_then(|id| values[id.index()])
    });
    let ids: Vec<_> = model.ids().collect();
    let mut goal = Vec::new();
    for _ in 0..u.int_in_range(1..=3)? {
        let var = *u.choose(&ids)?;
        let angle = model.var(var).angle;
        let target = match u.int_in_range(0..=2)? {
            0 => Target::Approx {
                value: value_in(u, angle)?,
                tolerance: *u.choose(&[0.0, 0.1, 0.5, 2.0])?,
            },
            1 => {
                let (a, b) = (value_in(u, angle)?, value_in(u, angle)?);
                match Interval::new(a.min(b), a.max(b)) {
                    Ok(range) => Target::Range(range),
                    Err(_) => continue,
                }
            }
            _ => Target::Sign(*u.choose(&SIGNS)?),
        };
        if let Ok(subgoal) = Subgoal::on(model, var, target) {
            goal.push(subgoal);
        }
    }
    let options = PlanOptions {
        anti_orbit_tolerance: *u.choose(&[None, Some(5.0), Some(30.0)])?,
        reach: u.arbitrary()?,
        step_s: *u.choose(&[None, Some(1.0 / 60.0), Some(0.5)])?,
        face_floor_deg: *u.choose(&[0.0, 2.0])?,
        max_depth: u.int_in_range(1..=64)?,
        momentum: u.arbitrary()?,
    };
    Ok((state, Goal(goal), options))
}

/// A value on a grid of eighths: in [-4, 4], or in (-180, 180] for an angle.
fn value_in(u: &mut Unstructured, angle: bool) -> Result<f64> {
    let eighths = f64::from(u.int_in_range(-32i8..=32)?) / 8.0;
    Ok(match angle {
        true => (eighths * 45.0).clamp(-179.0, 180.0),
        false => eighths,
    })
}

/// The finite landmarks of every relation's regions, per variable.
fn landmarks(model: &Model) -> Vec<Vec<f64>> {
    let mut marks = vec![Vec::new(); model.variables().len()];
    for relation in model.relations() {
        for (var, condition) in relation.regions.iter().flat_map(|r| &r.when.conditions) {
            if let qcm_algebra::Condition::InRange(range) = condition {
                for x in [range.min(), range.max()] {
                    let slot: &mut Vec<f64> = &mut marks[var.index()];
                    if x.is_finite() && !slot.contains(&x) {
                        slot.push(x);
                    }
                }
            }
        }
    }
    marks
}

/// Plans and checks that the plan is consistent with the model, the state and the goal.
fn check_plan(model: &Model, state: &State, goal: &Goal, options: PlanOptions) {
    let planner = Planner::with_options(model, options);
    let plan = planner.plan(goal, state);
    assert_eq!(
        plan,
        planner.plan(goal, state),
        "the same problem, another plan"
    );
    let all_hold = goal.0.iter().all(|g| planner.holds(g, state));
    assert_eq!(
        plan.attained, all_hold,
        "attained is not whether the goal holds"
    );
    if plan.attained {
        assert!(plan.proposals.is_empty() && plan.blocked.is_empty() && plan.waiting.is_empty());
    } else {
        assert!(
            !(plan.proposals.is_empty() && plan.blocked.is_empty() && plan.waiting.is_empty()),
            "a plan that is neither attained nor anything else"
        );
    }
    for proposal in &plan.proposals {
        assert_eq!(model.var(proposal.action).kind, VarKind::Action);
        assert!(
            model.signs_of(proposal.action).contains(proposal.sign),
            "a proposal of a sign the action cannot take"
        );
        check_chain(goal, &proposal.chain, options);
        let _ = qcm_plan::explain(model, proposal);
        let _ = proposal.active_subgoal(model).render(model);
    }
    for blocked in &plan.blocked {
        check_chain(goal, &blocked.chain, options);
        let _ = qcm_plan::why_not(model, blocked);
    }
    for chain in &plan.waiting {
        check_chain(goal, chain, options);
        let _ = qcm_plan::render_chain(model, chain);
    }
}

/// A chain starts at a goal state, is no longer than the depth limit allows, holds no subgoal
/// twice before its last link (a loop is cut at the repeat), and asks only for finite values.
fn check_chain(goal: &Goal, chain: &[Link], options: PlanOptions) {
    let first = chain.first().expect("a chain has a link");
    assert!(matches!(first.via, Via::Goal) && goal.0.contains(&first.subgoal));
    assert!(
        chain.len() <= options.max_depth + 1,
        "a chain of {}",
        chain.len()
    );
    let body = &chain[..chain.len() - 1];
    for (i, a) in body.iter().enumerate() {
        assert!(
            !body[i + 1..].iter().any(|b| b.subgoal == a.subgoal),
            "a subgoal twice"
        );
    }
    for link in chain {
        match link.subgoal.target() {
            Target::Approx { value, tolerance } => {
                assert!(value.is_finite() && tolerance.is_finite() && tolerance >= 0.0)
            }
            Target::Range(range) => assert!(!range.min().is_nan() && !range.max().is_nan()),
            Target::Sign(_) => {}
        }
    }
}

/// The signs of a sign set as written.
fn signs_of(text: &str) -> Vec<Sign> {
    text.parse::<SignSet>()
        .map(|set| set.iter().collect())
        .unwrap_or_default()
}

/// A sign set written out.
fn signs_text(signs: &[Sign]) -> String {
    signs.iter().map(|s| s.as_char()).collect()
}
