//! Loading models: the repository's own models load; every broken fixture gives positioned errors,
//! snapshot per fixture file.

use std::path::Path;

/// Loads a model file and renders the outcome: the variables and relations on success, every
/// error on failure: its `file:line:col: message` line and the line of the file with carets
/// under what it is about.
fn check(path: &Path) -> String {
    let display = path
        .strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap_or(path);
    let source = std::fs::read_to_string(path).expect("fixture is readable");
    match qcm_model::load_str(&source, display) {
        Ok(model) => format!(
            "ok: {} variables, {} relations",
            model.variables().len(),
            model.relations().len()
        ),
        Err(errors) => errors.render(qcm_model::source::Style::Plain),
    }
}

#[test]
fn broken_models_report_positioned_errors() {
    insta::glob!("fixtures/*.ron", |path| {
        let report = check(path);
        assert!(
            !report.starts_with("ok"),
            "a broken fixture loaded: {report}"
        );
        insta::assert_snapshot!(report);
    });
}

#[test]
fn repository_models_load() {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let mut n_models = 0;
    for entry in std::fs::read_dir(&models).expect("models folder") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "ron") {
            let report = check(&path);
            assert!(report.starts_with("ok"), "{}: {report}", path.display());
            n_models += 1;
        }
    }
    assert!(n_models > 0);
}

#[test]
fn pick_and_place_instantiates_the_pole_coordinate_graph_per_entity() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/pick_and_place.ron");
    let model = qcm_model::load_file(&path).expect("model loads");
    // The green location's graph is written out, with its wall; the others are instances.
    for entity in ["red", "obj"] {
        let d_dist = model
            .id(&format!("d_dist_{entity}"))
            .expect("distance change");
        let relation = model.relation_for(d_dist).expect("relation");
        // Front, behind on either side, and blocked by the bumper.
        assert_eq!(relation.regions.len(), 4);
        assert_eq!(
            relation.context_vars(),
            vec![
                model.id("bumper").expect("bumper"),
                model.id(&format!("or_{entity}")).expect("bearing")
            ]
        );
        let dist = model.id(&format!("dist_{entity}")).expect("distance");
        assert_eq!(model.var(dist).bearing, model.id(&format!("or_{entity}")));
    }
    let d_dist_green = model.id("d_dist_green").expect("distance change");
    let green = model.relation_for(d_dist_green).expect("relation");
    assert!(
        green
            .context_vars()
            .contains(&model.id("wall_there").expect("wall"))
    );
    let dot = model.to_dot();
    assert!(
        dot.contains("\"or_red\" -> \"d_dist_red\" [style=dashed];"),
        "{dot}"
    );
    assert!(dot.contains("\"drive\" -> \"d_dist_red\";"), "{dot}");
    assert!(dot.contains("subgraph cluster_"), "{dot}");
}

#[test]
fn unknown_rows_are_accepted_once_and_not_reported_missing() {
    let model = |rows: &str| {
        format!(
            r#"(name: "u", actions: [(name: "push")], states: [(name: "x")],
               relations: [(target: "d_x", parents: ["push"], regions: [(when: [], table: {{{rows}}})])])"#
        )
    };
    let ok = qcm_model::load_str(&model(r#""-": "-", "0": "0", "+": "unknown""#), "u.ron");
    let relation_table = ok.expect("unknown rows load").relations()[0].regions[0]
        .table
        .clone();
    assert_eq!(relation_table.eval(&[qcm_algebra::Sign::Plus]), None);
    let twice = qcm_model::load_str(
        &model(r#""-": "-", "0": "0", "+": "unknown", "+": "+""#),
        "u.ron",
    );
    assert!(twice.unwrap_err().to_string().contains("given twice"));
}

#[test]
fn an_unreadable_file_names_the_file_and_no_made_up_position() {
    let errors = qcm_model::load_file("tests/fixtures/no_such_model.ron").unwrap_err();
    assert_eq!(errors.0.len(), 1);
    assert_eq!(errors.0[0].location, None);
    assert!(
        errors
            .to_string()
            .starts_with("tests/fixtures/no_such_model.ron: cannot read the model file:"),
        "{errors}"
    );
}

#[test]
fn a_declaration_is_found_where_it_is_written_even_through_a_template() {
    let path = Path::new("../../models/pick_and_place.ron");
    let source = std::fs::read_to_string(path).expect("model");
    let at = |name: &str| {
        let at = qcm_model::locate_declaration(&source, path, name).expect("declared");
        at.line_text[..]
            .chars()
            .skip(at.column - 1)
            .take(at.width)
            .collect::<String>()
    };
    // Written out, its change, and made by the template for every entity.
    assert_eq!(at("bumper"), "\"bumper\"");
    assert_eq!(at("d_bumper"), "\"bumper\"");
    assert_eq!(at("dist_red"), "\"dist_{e}\"");
    assert_eq!(qcm_model::locate_declaration(&source, path, "moon"), None);
}

#[test]
fn a_row_widened_within_part_of_its_region_gives_the_new_sign_there_only() {
    use qcm_algebra::{Condition, Interval, OperatingRegion, Sign, SignSet};
    use qcm_model::RegionIdx;
    let source = r#"(name: "w", actions: [(name: "push")],
        states: [(name: "x", min: 0.0, max: 10.0)], discretes: [(name: "k", values: "0+")],
        relations: [(target: "d_k", parents: ["push"], regions: [
            (when: [("k", Is("0"))], table: {"-": "0", "0": "0", "+": "0"}),
            (when: [("k", Is("+"))], table: {"-": "-", "0": "0", "+": "-"}),
        ])])"#;
    let mut model = qcm_model::load_str(source, "w.ron").expect("loads");
    let (x, k) = (model.id("x").unwrap(), model.id("k").unwrap());
    let rel = model.relation_id_for(model.id("d_k").unwrap()).unwrap();
    let near = OperatingRegion {
        conditions: vec![(x, Condition::InRange(Interval::new(2.0, 3.0).unwrap()))],
    };
    let at = RegionIdx::Listed(0);
    assert_eq!(
        model.widen_within(rel, at, &[Sign::Plus], Sign::Plus, &near),
        Some(at)
    );
    let relation = model.relation(rel);
    assert_eq!(relation.regions.len(), 3, "a narrowed copy is listed first");
    let gives = |x_value: f64| {
        let region = relation
            .active(|v| Some(if v == x { x_value } else { 0.0 }))
            .unwrap();
        relation.table(region).unwrap().eval(&[Sign::Plus]).unwrap()
    };
    assert_eq!(gives(2.5), SignSet::from_iter([Sign::Zero, Sign::Plus]));
    assert_eq!(gives(5.0), SignSet::from(Sign::Zero), "the rest as it was");
    assert_eq!(
        relation.regions[0].when.conditions,
        vec![
            (k, Condition::SignIn(SignSet::from(Sign::Zero))),
            (x, Condition::InRange(Interval::new(2.0, 3.0).unwrap()))
        ]
    );
    // Within the narrowed copy again: it is widened in place, nothing more is listed.
    assert_eq!(
        model.widen_within(rel, at, &[Sign::Minus], Sign::Plus, &near),
        Some(at)
    );
    assert_eq!(model.relation(rel).regions.len(), 3);
    // Where the region and the place hold nowhere together, nothing changes.
    let pressed = RegionIdx::Listed(2);
    let free = OperatingRegion {
        conditions: vec![(k, Condition::SignIn(SignSet::from(Sign::Zero)))],
    };
    assert_eq!(
        model.widen_within(rel, pressed, &[Sign::Zero], Sign::Plus, &free),
        None
    );
}
