//! Planning in a model revised where a surprise was seen: a narrowed copy of a region, listed
//! before it, overlaps it ([`qcm_model::Model::widen_within`]).

use qcm_algebra::{Condition, Interval, OperatingRegion, Sign};
use qcm_model::RegionIdx;
use qcm_plan::{Planner, State, Subgoal, why_not};

/// Inside the revised copy (where the push right may move `x` either way), the region under it
/// holds too but cannot be entered there: the copy wins wherever both hold, and the state sits
/// on no border of it to step off. The way to push `x` right is through the region that does
/// not overlap the copy, by lifting `y` into it; before the planner knew overlaps, it took the
/// region under the copy for one to step into off a landmark, found none, and had no plan.
#[test]
fn a_region_under_a_revised_copy_is_not_entered_where_the_copy_holds() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/revised_copy.ron");
    let mut model = qcm_model::load_file(path).unwrap_or_else(|e| panic!("{e}"));
    let (x, y) = (model.id("x").unwrap(), model.id("y").unwrap());
    let d_x = model.relation_id_for(model.var(x).change.unwrap()).unwrap();
    let near = OperatingRegion {
        conditions: vec![(y, Condition::InRange(Interval::new(4.0, 6.0).unwrap()))],
    };
    let copy = model.widen_within(d_x, RegionIdx::Listed(0), &[Sign::Plus], Sign::Minus, &near);
    assert_eq!(copy, Some(RegionIdx::Listed(0)));
    assert_eq!(model.relation(d_x).regions.len(), 3);

    let goal = qcm_plan::Goal(vec![Subgoal::approx(&model, "x", 8.0, 0.1).unwrap()]);
    let at = |x: f64, y: f64| {
        State::from_fn(&model, |name| {
            [("x", x), ("y", y)]
                .into_iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v)
        })
    };
    let plan = Planner::new(&model).plan(&goal, &at(2.0, 5.0));
    let why: Vec<String> = plan.blocked.iter().map(|b| why_not(&model, b)).collect();
    let first = plan
        .proposals
        .first()
        .unwrap_or_else(|| panic!("no plan: {why:?}"));
    assert_eq!(
        (model.name(first.action), first.sign),
        ("lift", Sign::Plus),
        "{why:?}"
    );
    // Outside the copy the region under it is the active one, and pushes.
    let plan = Planner::new(&model).plan(&goal, &at(2.0, 2.0));
    let first = plan.proposals.first().expect("a plan");
    assert_eq!((model.name(first.action), first.sign), ("push", Sign::Plus));
}
