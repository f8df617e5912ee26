//! Reading model files: RON parsing, validation, and turning problem sites into lines and columns.

use std::path::Path;

use crate::error::{ModelError, ModelErrorKind, ModelErrors};
use crate::locate::locate;
use crate::model::Model;
use crate::source::{Location, RonText};
use crate::spec::ModelSpec;
use crate::validate::{declaration_site, into_errors, validate};

impl Model {
    /// Validates a model written in code; errors carry no location.
    ///
    /// ```
    /// use qcm_model::{Model, spec::*};
    ///
    /// let spec = ModelSpec {
    ///     name: "heater".into(),
    ///     actions: vec![ActionSpec { name: "power".into(), values: "0+".into(), doc: String::new() }],
    ///     states: vec![StateSpec { name: "temp".into(), min: f64::NEG_INFINITY, max: f64::INFINITY, angle: false,
    ///         unit: "C".into(), bearing: None, says: None, derivative: None, doc: String::new() }],
    ///     relations: vec![RelationSpec {
    ///         target: "d_temp".into(),
    ///         parents: vec!["power".into()],
    ///         regions: vec![RegionSpec {
    ///         when: vec![],
    ///         table: TableSpec(vec![("0".into(), "-".into()), ("+".into(), "+".into())]),
    ///         ..Default::default()
    ///     }],
    ///         ..Default::default()
    ///     }],
    ///     ..Default::default()
    /// };
    /// let model = Model::from_spec(&spec).unwrap();
    /// assert!(model.id("d_temp").is_some());
    /// ```
    pub fn from_spec(spec: &ModelSpec) -> Result<Model, ModelErrors> {
        validate(spec).map_err(|problems| ModelErrors(into_errors(problems, |_| None)))
    }
}

/// Parses and validates a model from RON text; `file` names it in errors.
pub fn load_str(source: &str, file: impl AsRef<Path>) -> Result<Model, ModelErrors> {
    let file = file.as_ref().to_path_buf();
    let spec = parse_spec(source, &file)?;
    validate(&spec).map_err(|problems| {
        let ron = RonText::new(source);
        ModelErrors(into_errors(problems, |site| {
            // A site whose text is not found points at the file's opening bracket.
            let span = locate(&ron, source, site).unwrap_or_else(|| ron.start());
            Some(Location::new(&file, source, span))
        }))
    })
}

/// Parses a model file's text without validating it.
pub fn parse_spec(source: &str, file: &Path) -> Result<ModelSpec, ModelErrors> {
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str::<ModelSpec>(source)
        .map_err(|e| {
            ModelErrors(vec![ModelError {
                location: Some(Location::of_ron_error(file, source, &e)),
                kind: ModelErrorKind::Syntax {
                    message: e.code.to_string(),
                },
            }])
        })
}

/// Reads, parses and validates a model file.
pub fn load_file(path: impl AsRef<Path>) -> Result<Model, ModelErrors> {
    let path = path.as_ref();
    let source = std::fs::read_to_string(path).map_err(|e| {
        ModelErrors(vec![ModelError {
            location: None,
            kind: ModelErrorKind::Io {
                file: path.to_path_buf(),
                message: e.to_string(),
            },
        }])
    })?;
    load_str(&source, path)
}

/// Where a model's text declares the variable `name` (an action, state or discrete variable; a
/// change `d_x` is declared with `x`; a name a template makes, in the template), for errors
/// about a variable that another file finds wrong; `None` when the text does not parse or does
/// not declare it.
pub fn locate_declaration(source: &str, file: &Path, name: &str) -> Option<Location> {
    let spec = parse_spec(source, file).ok()?;
    let site = declaration_site(&spec, name)?;
    let ron = RonText::new(source);
    locate(&ron, source, &site).map(|span| Location::new(file, source, span))
}
