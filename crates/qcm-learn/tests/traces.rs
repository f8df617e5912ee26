//! The trace reader is strict: every bad file in `tests/traces/` gives an error naming the file,
//! the row and the column, shown with the line; episodes and time are read as documented.

const SCHEMA: &str =
    r#"(name: "one_d", actions: [(name: "u")], states: [(name: "x", min: -1.0, max: 1.0)])"#;

fn schema() -> qcm_model::Model {
    qcm_model::load_str(SCHEMA, "schema.ron").expect("schema loads")
}

#[test]
fn bad_traces_name_file_row_and_column() {
    insta::glob!("traces/*.csv", |path| {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let relative = path.strip_prefix(root).unwrap_or(path);
        let text = std::fs::read_to_string(path).expect("fixture readable");
        let error = match qcm_learn::read_trace_for(&schema(), &text, relative) {
            Ok(trace) => panic!("{} was read: {trace:?}", path.display()),
            Err(e) => e.render(qcm_model::source::Style::Plain),
        };
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(error);
        });
    });
}

#[test]
fn episodes_are_cut_by_the_episode_column_and_by_empty_lines() {
    let text = "episode,time_s,u,x\n0,0.0,1,0.1\n0,0.1,1,0.2\n1,0.0,-,0.2\n\n1,0.5,+,0.3\n";
    let trace = qcm_learn::read_trace_for(&schema(), text, "t.csv".as_ref()).expect("reads");
    assert_eq!(trace.columns, ["u", "x"]);
    assert_eq!(trace.episodes.len(), 3);
    assert_eq!(trace.episodes[1], [vec![-1.0, 0.2]]);
    assert_eq!(trace.episodes[2], [vec![1.0, 0.3]]);
}

#[test]
fn written_traces_read_back_the_same() {
    let text = "episode,u,x\n0,1,0.125\n0,0,0.25\n1,-1,-0.5\n";
    let trace = qcm_learn::read_trace_for(&schema(), text, "t.csv".as_ref()).expect("reads");
    assert_eq!(trace.to_csv(), text);
}

/// Options out of their range are refused before anything is learned, naming the option.
#[test]
fn options_out_of_range_are_refused() {
    let spec = qcm_model::parse_spec(SCHEMA, "schema.ron".as_ref()).expect("schema parses");
    let text = "u,x\n1,0.1\n1,0.2\n";
    let trace = qcm_learn::read_trace_for(&schema(), text, "t.csv".as_ref()).expect("reads");
    let defaults = qcm_learn::LearnOptions::default();
    assert!(qcm_learn::learn(&spec, &trace, &defaults).is_ok());
    for (options, name) in [
        (
            qcm_learn::LearnOptions {
                noise: 1.0,
                ..defaults
            },
            "noise",
        ),
        (
            qcm_learn::LearnOptions {
                event_noise: -0.1,
                ..defaults
            },
            "event_noise",
        ),
        (
            qcm_learn::LearnOptions {
                deadband: f64::NAN,
                ..defaults
            },
            "deadband",
        ),
    ] {
        match qcm_learn::learn(&spec, &trace, &options) {
            Err(qcm_learn::LearnError::BadOption { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}
