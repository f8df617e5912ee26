//! The model loader on any text: it loads a model or reports errors, never panics, and every
//! error it reports renders with a position inside the text.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use qcm_model::source::Style;
use qcm_model::{Model, ModelErrors};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new("fuzz.ron");
    let loaded = qcm_model::load_str(text, file);
    // Parsing and validating apart gives the same verdict as loading.
    let via_spec = qcm_model::parse_spec(text, file).and_then(|spec| Model::from_spec(&spec));
    assert_eq!(
        loaded.is_ok(),
        via_spec.is_ok(),
        "load_str and from_spec disagree"
    );
    match loaded {
        Ok(model) => {
            let _ = model.to_dot();
            for var in model.variables() {
                let _ = qcm_model::locate_declaration(text, file, &var.name);
            }
            // A model compared with itself has the same structure and every landmark in place
            // (rows may still differ: an unknown row or one a parent cannot take never agrees).
            let same = qcm_model::diff(&model, &model);
            assert_eq!(same.n_same_structure, same.n_relations_a);
            assert!(same.landmarks.iter().all(|m| m.b == Some(m.a)));
        }
        Err(errors) => check_errors(text, &errors),
    }
});

/// Every error names a line of the text and a column on it, and renders in both styles.
fn check_errors(text: &str, errors: &ModelErrors) {
    assert!(!errors.0.is_empty(), "an error list with no error");
    let lines: Vec<&str> = text.split('\n').collect();
    for error in &errors.0 {
        if let Some(at) = &error.location {
            assert!(
                at.line >= 1 && at.line <= lines.len(),
                "line {} of {}",
                at.line,
                lines.len()
            );
            assert_eq!(at.line_text, lines[at.line - 1].trim_end_matches('\r'));
            assert!(at.column >= 1 && at.column <= at.line_text.chars().count() + 1);
        }
    }
    let _ = errors.render(Style::Plain);
    let _ = errors.render(Style::Terminal);
}
