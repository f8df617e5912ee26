//! The trace reader on any text, against the schema of the reader's tests (an action `u`, a
//! state `x`): it reads a trace or gives an error that renders, never a panic; a trace it reads
//! is written back as CSV that reads as the same episodes.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use qcm_model::Model;
use qcm_model::source::Style;

/// The schema of `crates/qcm-learn/tests/traces.rs`, whose bad traces seed the corpus.
const SCHEMA: &str =
    r#"(name: "one_d", actions: [(name: "u")], states: [(name: "x", min: -1.0, max: 1.0)])"#;

fn schema() -> &'static Model {
    static SCHEMA_MODEL: OnceLock<Model> = OnceLock::new();
    SCHEMA_MODEL.get_or_init(|| match qcm_model::load_str(SCHEMA, "schema.ron") {
        Ok(model) => model,
        Err(e) => panic!("the schema loads: {e}"),
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new("fuzz.csv");
    match qcm_learn::read_trace_for(schema(), text, file) {
        // A trace is written back with the times it was read with, so every trace that reads
        // round-trips, times near 1e308 included, and with the same step.
        Ok(trace) => {
            let written = trace.to_csv();
            match qcm_learn::read_trace_for(schema(), &written, file) {
                Ok(again) => {
                    assert_eq!(again.columns, trace.columns);
                    assert_eq!(again.episodes, trace.episodes);
                    assert_eq!(again.step_s, trace.step_s);
                }
                Err(e) => panic!("a written trace does not read back: {e}\n{written}"),
            }
        }
        Err(e) => {
            let _ = e.render(Style::Plain);
            let _ = e.render(Style::Terminal);
        }
    }
});
