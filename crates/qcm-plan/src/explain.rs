//! Explanations: a proposal's chain read as plain language, and why a goal has no plan.

use qcm_model::{Model, RegionIdx};

use crate::goal::{Subgoal, Target};
use crate::plan::{Blocked, Energy, Link, Proposal, Reason, Via};

/// The phrase for reaching one subgoal: the model's `says` for the variable, or the subgoal itself.
pub fn phrase(model: &Model, subgoal: &Subgoal) -> String {
    let sign = match subgoal.target {
        Target::Sign(sign) => Some(sign),
        _ => None,
    };
    model
        .var(subgoal.var)
        .phrase(sign)
        .map(str::to_owned)
        .unwrap_or_else(|| format!("reach {}", subgoal.render(model)))
}

/// The proposal's chain read as plain language, like the paper's "go to the red button to press
/// it and remove the wall": the deepest subgoal on a value, then what it is for, up to (not
/// including) the original goal. A chain with only the goal reads as the goal.
///
/// Phrases come from the model (`says`), so the planner names nothing of any world.
pub fn explain(model: &Model, proposal: &Proposal) -> String {
    let mut phrases: Vec<String> = Vec::new();
    for link in proposal
        .chain
        .iter()
        .filter(|l| l.subgoal.is_on_value(model))
    {
        let p = phrase(model, &link.subgoal);
        if phrases.last() != Some(&p) {
            phrases.push(p);
        }
    }
    match phrases.len() {
        0 => String::new(),
        1 => phrases.remove(0),
        _ => {
            phrases.remove(0);
            phrases.reverse();
            let first = phrases.remove(0);
            if phrases.is_empty() {
                first
            } else {
                format!("{first} to {}", phrases.join(" and "))
            }
        }
    }
}

/// A chain as `goal <- subgoal <- ... <- action`, in the paper's notation.
pub fn render_chain(model: &Model, chain: &[Link]) -> String {
    chain
        .iter()
        .map(|l| l.subgoal.render(model))
        .collect::<Vec<_>>()
        .join(" <- ")
}

/// Why a branch found no action, as a sentence.
pub fn why_not(model: &Model, blocked: &Blocked) -> String {
    let last = blocked.chain.last().map(|l| l.subgoal);
    let name = last.map_or("?", |s| model.name(s.var));
    let reason = match &blocked.reason {
        Reason::NoRelation => format!("nothing in the model changes `{name}`"),
        Reason::NoRegionYields { relation, sign } => {
            let r = &model.relation(*relation);
            format!(
                "no operating region of `{}` makes it {sign}",
                model.name(r.target)
            )
        }
        Reason::OnlyOtherwiseYields { relation, sign } => {
            let r = &model.relation(*relation);
            format!(
                "only the `otherwise` part of `{}` makes it {sign}, and it names no region to aim at",
                model.name(r.target)
            )
        }
        Reason::Conflict {
            relation,
            sign,
            goal,
        } => {
            let r = &model.relation(*relation);
            format!(
                "every operating region that makes `{}` {sign} breaks the goal {}, and nothing in the model restores it",
                model.name(r.target),
                goal.render(model)
            )
        }
        Reason::OnLandmark => format!(
            "`{name}` needs a region whose landmark the state sits on, which an earlier region owns, and nothing moves the state off it"
        ),
        Reason::NoValue { var } => format!("there is no value for `{}`", model.name(*var)),
        Reason::ActionCannot { sign } => format!("action `{name}` cannot take the sign {sign}"),
        Reason::Loop => format!("`{name}` would depend on itself (loop cut)"),
        Reason::TooDeep => "the chain is longer than the planner follows (max_depth)".to_owned(),
        Reason::BeyondSigns => {
            format!(
                "`{name}` is set by an instantaneous relation, which can give it a sign but not this value"
            )
        }
    };
    format!("{}: {reason}", render_chain(model, &blocked.chain))
}

/// A link's justification: the relation and region it went through, for reports.
pub fn render_via(model: &Model, link: &Link) -> String {
    let relation_name = |r: qcm_model::RelId| model.name(model.relation(r).target).to_owned();
    let region_name = |region: RegionIdx| match region {
        RegionIdx::Listed(i) => format!("region {}", i + 1),
        RegionIdx::Otherwise => "otherwise".to_owned(),
    };
    match link.via {
        Via::Goal => "goal".to_owned(),
        Via::Change => "change".to_owned(),
        Via::AntiOrbit => "face first".to_owned(),
        Via::Inverse { relation, region } => {
            format!(
                "inverse of {} {}",
                relation_name(relation),
                region_name(region)
            )
        }
        Via::Context { relation, region } => {
            format!(
                "context of {} {}",
                relation_name(relation),
                region_name(region)
            )
        }
        Via::Ahead {
            relation,
            region,
            at,
        } => format!(
            "ahead: to pass {at}, context of {} {}",
            relation_name(relation),
            region_name(region)
        ),
        Via::Momentum { relation, energy } => format!(
            "momentum of {}: {}",
            relation_name(relation),
            match energy {
                Energy::Short => "not enough energy yet, swing",
                Energy::Enough => "enough energy to get there",
                Energy::TooMuch => "too much energy, brake",
            }
        ),
    }
}
