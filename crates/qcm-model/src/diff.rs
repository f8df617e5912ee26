//! The structural difference between two models: edges, context variables, landmarks with their
//! distance, and truth-table rows compared over the cells of both models' landmarks.

use std::fmt;

use qcm_algebra::{Condition, Domain, Sign, SignTuples};

use crate::model::{Model, Relation, VarId};

/// A landmark of one model matched to the nearest of the other.
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkMatch {
    /// The relation's target.
    pub relation: String,
    /// The context variable.
    pub var: String,
    /// The landmark in the first model.
    pub a: f64,
    /// The nearest landmark in the second model, if it has any on this variable.
    pub b: Option<f64>,
    /// The uncertainty the first model states for its landmark (a learned model does).
    pub a_error: Option<f64>,
    /// The uncertainty the second model states for the nearest landmark.
    pub b_error: Option<f64>,
}

impl LandmarkMatch {
    /// Whether the two landmarks lie within the uncertainty their models state (summed, as
    /// two estimates of one border): `None` when unmatched or neither model states one.
    pub fn within_error(&self) -> Option<bool> {
        let b = self.b?;
        let tolerance = match (self.a_error, self.b_error) {
            (None, None) => return None,
            (ea, eb) => ea.unwrap_or(0.0) + eb.unwrap_or(0.0),
        };
        Some((self.a - b).abs() <= tolerance)
    }
}

/// What differs between two models, and how much agrees.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelDiff {
    /// One line per difference, in a stable order.
    pub lines: Vec<String>,
    /// Relations (by target name) in both models.
    pub n_common_relations: usize,
    /// Relations of the first model whose parents and context variables are the same in the second.
    pub n_same_structure: usize,
    /// Relations of the first model.
    pub n_relations_a: usize,
    /// Every landmark of the first model, matched.
    pub landmarks: Vec<LandmarkMatch>,
    /// Truth-table rows compared (cells of the common landmark grid times parent rows).
    pub n_rows_compared: usize,
    /// Of those, rows where both give the same sign set (unknown counts as disagreeing).
    pub n_rows_agreeing: usize,
}

impl ModelDiff {
    /// Share of the first model's relations with the same structure in the second.
    pub fn structure_score(&self) -> f64 {
        ratio(self.n_same_structure, self.n_relations_a)
    }

    /// Share of compared rows that agree.
    pub fn row_score(&self) -> f64 {
        ratio(self.n_rows_agreeing, self.n_rows_compared)
    }

    /// The largest distance from a landmark of the first model to the nearest of the second (`None` when one is unmatched).
    pub fn max_landmark_error(&self) -> Option<f64> {
        self.landmarks
            .iter()
            .try_fold(0.0f64, |acc, m| m.b.map(|b| acc.max((m.a - b).abs())))
    }
}

fn ratio(n: usize, d: usize) -> f64 {
    if d == 0 { 1.0 } else { n as f64 / d as f64 }
}

impl fmt::Display for ModelDiff {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for line in &self.lines {
            writeln!(f, "{line}")?;
        }
        let judged: Vec<bool> = self
            .landmarks
            .iter()
            .filter_map(|m| m.within_error())
            .collect();
        if !judged.is_empty() {
            writeln!(
                f,
                "landmarks: {}/{} matched within their stated uncertainty",
                judged.iter().filter(|w| **w).count(),
                judged.len()
            )?;
        }
        writeln!(
            f,
            "structure: {}/{} relations the same; rows: {}/{} agree ({:.1}%)",
            self.n_same_structure,
            self.n_relations_a,
            self.n_rows_agreeing,
            self.n_rows_compared,
            100.0 * self.row_score()
        )
    }
}

/// Compares `a` (the reference) with `b`, relation by relation, matching variables by name.
pub fn diff(a: &Model, b: &Model) -> ModelDiff {
    let mut d = ModelDiff::default();
    for v in a.variables() {
        if b.id(&v.name).is_none() {
            d.lines
                .push(format!("- variable {} (only in the first)", v.name));
        }
    }
    for v in b.variables() {
        if a.id(&v.name).is_none() {
            d.lines
                .push(format!("+ variable {} (only in the second)", v.name));
        }
    }
    d.n_relations_a = a.relations().len();
    for ra in a.relations() {
        let target = a.name(ra.target);
        let Some(rb) = b.id(target).and_then(|id| b.relation_for(id)) else {
            d.lines
                .push(format!("- relation {target} (only in the first)"));
            continue;
        };
        d.n_common_relations += 1;
        let names = |m: &Model, ids: &[VarId]| {
            ids.iter()
                .map(|id| m.name(*id).to_owned())
                .collect::<Vec<_>>()
        };
        let (pa, pb) = (names(a, &ra.parents), names(b, &rb.parents));
        let (ca, cb) = (names(a, &ra.context_vars()), names(b, &rb.context_vars()));
        let mut same = true;
        for (kind, xa, xb) in [("parent", &pa, &pb), ("context", &ca, &cb)] {
            for x in xa.iter().filter(|x| !xb.contains(x)) {
                d.lines.push(format!("  {target}: - {kind} {x}"));
                same = false;
            }
            for x in xb.iter().filter(|x| !xa.contains(x)) {
                d.lines.push(format!("  {target}: + {kind} {x}"));
                same = false;
            }
        }
        if same {
            d.n_same_structure += 1;
        }
        for var in &ca {
            let (Some(va), Some(vb)) = (a.id(var), b.id(var)) else {
                continue;
            };
            let lb = landmarks(b, rb, vb);
            for x in landmarks(a, ra, va) {
                let nearest = lb
                    .iter()
                    .copied()
                    .min_by(|p, q| (p - x).abs().total_cmp(&(q - x).abs()));
                let (a_error, b_error) = (
                    stated_error(ra, va, x),
                    nearest.and_then(|y| stated_error(rb, vb, y)),
                );
                let stated = |e: Option<f64>| e.map(|e| format!(" +- {e}")).unwrap_or_default();
                match nearest {
                    Some(y) => d.lines.push(format!(
                        "  {target}: landmark {var} {x}{} ~ {y}{} (off by {:.3})",
                        stated(a_error),
                        stated(b_error),
                        (x - y).abs()
                    )),
                    None => d
                        .lines
                        .push(format!("  {target}: landmark {var} {x} has no counterpart")),
                }
                d.landmarks.push(LandmarkMatch {
                    relation: target.to_owned(),
                    var: var.clone(),
                    a: x,
                    b: nearest,
                    a_error,
                    b_error,
                });
            }
        }
        compare_rows(a, ra, b, rb, &mut d);
    }
    d
}

/// The uncertainty a relation states for its learned landmark at `x` on `var` (equal to `x`
/// within a rounding), if it has one there.
fn stated_error(r: &Relation, var: VarId, x: f64) -> Option<f64> {
    r.landmarks
        .iter()
        .filter(|l| l.var == var && (l.value - x).abs() <= 1e-9 * x.abs().max(1.0))
        .map(|l| l.error)
        .next()
}

/// The finite landmarks a relation uses on one variable, excluding the variable's domain bounds.
fn landmarks(m: &Model, r: &Relation, var: VarId) -> Vec<f64> {
    let domain = match m.var(var).domain {
        Domain::Continuous(range) => Some(range),
        Domain::Signs(_) => None,
    };
    let mut out: Vec<f64> = Vec::new();
    for (k, c) in r.regions.iter().flat_map(|reg| &reg.when.conditions) {
        if let (true, Condition::InRange(i)) = (*k == var, c) {
            for x in [i.min(), i.max()] {
                let bound = domain.is_some_and(|d| x == d.min() || x == d.max());
                if x.is_finite() && !bound && !out.contains(&x) {
                    out.push(x);
                }
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// Compares the rows of two relations at one point inside every cell of the common grid.
fn compare_rows(a: &Model, ra: &Relation, b: &Model, rb: &Relation, d: &mut ModelDiff) {
    let target = a.name(ra.target).to_owned();
    let pa: Vec<&str> = ra.parents.iter().map(|p| a.name(*p)).collect();
    let pb: Vec<&str> = rb.parents.iter().map(|p| b.name(*p)).collect();
    let mut vars: Vec<String> = Vec::new();
    for v in ra
        .context_vars()
        .iter()
        .map(|v| a.name(*v))
        .chain(rb.context_vars().iter().map(|v| b.name(*v)))
    {
        if !vars.iter().any(|x| x == v) {
            vars.push(v.to_owned());
        }
    }
    // Cell representatives per variable, from both models' landmarks and the first's domain.
    let mut axes: Vec<Vec<f64>> = Vec::new();
    for v in &vars {
        let Some(id) = a.id(v).or_else(|| b.id(v)) else {
            return;
        };
        let owner = if a.id(v).is_some() { a } else { b };
        let points = match owner.var(id).domain {
            Domain::Signs(signs) => signs.iter().map(|s| f64::from(s.value())).collect(),
            Domain::Continuous(range) => {
                let mut marks = vec![range.min(), range.max()];
                if let Some(x) = a.id(v) {
                    marks.extend(landmarks(a, ra, x));
                }
                if let Some(x) = b.id(v) {
                    marks.extend(landmarks(b, rb, x));
                }
                marks.retain(|m| range.contains(*m));
                marks.sort_by(f64::total_cmp);
                marks.dedup();
                marks
                    .windows(2)
                    .map(|w| qcm_algebra::cell_point(w[0], w[1]))
                    .collect::<Vec<f64>>()
            }
        };
        axes.push(points);
    }
    let n_cells: usize = axes.iter().map(Vec::len).product();
    if n_cells > 4096 || axes.iter().any(Vec::is_empty) {
        return;
    }
    // Rows over the union of parents, by name; a parent one model lacks does not matter to it.
    let mut parents: Vec<&str> = pa.clone();
    for p in &pb {
        if !parents.contains(p) {
            parents.push(p);
        }
    }
    let mut disagreements = 0;
    for cell in 0..n_cells {
        let mut rest = cell;
        let point: Vec<f64> = axes
            .iter()
            .rev()
            .map(|axis| {
                let x = axis[rest % axis.len()];
                rest /= axis.len();
                x
            })
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        let lookup =
            |m: &Model, k: VarId| vars.iter().position(|v| v == m.name(k)).map(|i| point[i]);
        let (Some(ga), Some(gb)) = (ra.active(|k| lookup(a, k)), rb.active(|k| lookup(b, k)))
        else {
            continue;
        };
        let (Some(ta), Some(tb)) = (ra.table(ga), rb.table(gb)) else {
            continue;
        };
        for signs in SignTuples::new(parents.len()).iter() {
            let pick = |ps: &[&str]| {
                ps.iter()
                    .map(|p| signs[parents.iter().position(|q| q == p).unwrap_or(0)])
                    .collect::<Vec<_>>()
            };
            let (oa, ob) = (ta.eval(&pick(&pa)), tb.eval(&pick(&pb)));
            d.n_rows_compared += 1;
            if oa.is_some() && oa == ob {
                d.n_rows_agreeing += 1;
            } else if disagreements < 6 {
                disagreements += 1;
                let at: Vec<String> = vars
                    .iter()
                    .zip(&point)
                    .map(|(v, x)| format!("{v}={x}"))
                    .collect();
                let show = |o: Option<qcm_algebra::SignSet>| {
                    o.map_or("unknown".to_owned(), |s| s.to_string())
                };
                d.lines.push(format!(
                    "  {target}: at {} row `{}`: {} vs {}",
                    at.join(" "),
                    Sign::format_row(&signs),
                    show(oa),
                    show(ob)
                ));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-variable model whose relation turns at `at`, stating `error` when given.
    fn turning_at(at: f64, error: Option<f64>) -> Model {
        let landmarks = error
            .map(|e| format!("landmarks: [(var: \"x\", value: {at}, error: {e})],"))
            .unwrap_or_default();
        let text = format!(
            r#"(name: "m", actions: [(name: "u")], states: [(name: "x", min: -1.0, max: 1.0)],
            relations: [(target: "d_x", parents: ["u"], {landmarks} regions: [
                (when: [("x", In(-1.0, {at}))], table: {{"-": "-", "0": "0", "+": "+"}}),
                (when: [("x", In({at}, 1.0))], table: {{"-": "+", "0": "0", "+": "-"}}),
            ])])"#
        );
        crate::load_str(&text, "m.ron").expect("model loads")
    }

    #[test]
    fn landmarks_are_judged_against_the_uncertainty_both_models_state() {
        let reference = turning_at(0.30, None);
        let close = turning_at(0.33, Some(0.05));
        let far = turning_at(0.39, Some(0.05));
        let d = diff(&reference, &close);
        let [m] = &d.landmarks[..] else {
            panic!("one landmark: {d}")
        };
        assert_eq!(
            (m.a_error, m.b_error, m.within_error()),
            (None, Some(0.05), Some(true))
        );
        let d = diff(&reference, &far);
        assert_eq!(d.landmarks[0].within_error(), Some(false));
        assert!(
            d.to_string()
                .contains("landmarks: 0/1 matched within their stated uncertainty"),
            "{d}"
        );
        // Two estimates of one border: their uncertainties add up (0.09 apart, 0.05 each).
        let learned = turning_at(0.30, Some(0.05));
        assert_eq!(diff(&learned, &far).landmarks[0].within_error(), Some(true));
        // Neither states one: not judged, and no summary line.
        let d = diff(&reference, &turning_at(0.4, None));
        assert_eq!(d.landmarks[0].within_error(), None);
        assert!(!d.to_string().contains("stated uncertainty"), "{d}");
    }
}
