//! The learner on systems other than our robot, with known answers: landmarks must come back
//! within a stated tolerance and truth tables exactly; noise and outliers must not add regions.

use qcm_algebra::Sign;
use qcm_learn::{LearnOptions, Learned, Trace, learn};
use qcm_model::Model;
use qcm_model::spec::{ConditionSpec, ModelSpec};

/// A small deterministic generator (xorshift), so the tests need no random crate.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn sign(&mut self) -> f64 {
        [-1.0, 0.0, 1.0][(self.next() * 3.0) as usize % 3]
    }
}

fn schema(text: &str) -> ModelSpec {
    qcm_model::parse_spec(text, "schema.ron".as_ref()).expect("schema parses")
}

/// One-step episodes: for each sample, the columns at t and at t+1 from `step`.
fn trace(
    columns: &[&str],
    n: usize,
    rng: &mut Rng,
    mut sample: impl FnMut(&mut Rng) -> (Vec<f64>, Vec<f64>),
) -> Trace {
    let mut trace = Trace::new(columns.iter().map(|c| (*c).to_owned()).collect());
    for _ in 0..n {
        let (now, next) = sample(rng);
        trace.start_episode();
        trace.push(now);
        trace.push(next);
    }
    trace
}

fn relation<'l>(learned: &'l Learned, target: &str) -> &'l qcm_model::spec::RelationSpec {
    learned
        .spec
        .relations
        .iter()
        .find(|r| r.target == target)
        .expect("relation learned")
}

/// The output the learned model gives at a point, for a row.
fn output(learned: &Learned, target: &str, point: &[(&str, f64)], row: &[Sign]) -> Option<String> {
    let model = Model::from_spec(&learned.spec).expect("learned model validates");
    let relation = model.relation_for(model.id(target)?)?;
    let value = |id| {
        point
            .iter()
            .find(|(n, _)| model.id(n) == Some(id))
            .map(|(_, v)| *v)
    };
    let region = relation.active(value)?;
    relation.table(region)?.eval(row).map(|s| s.to_string())
}

const ONE_D: &str =
    r#"(name: "one_d", actions: [(name: "u")], states: [(name: "x", min: -1.0, max: 1.0)])"#;

/// x follows u below 0.3 and goes against it above.
fn one_d(rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let (u, x) = (rng.sign(), rng.range(-1.0, 1.0));
    let step = if x < 0.3 { 0.01 * u } else { -0.01 * u };
    (vec![u, x], vec![u, x + step])
}

#[test]
fn a_response_that_flips_at_a_threshold_gives_one_landmark_and_exact_tables() {
    let learned = learn(
        &schema(ONE_D),
        &trace(&["u", "x"], 400, &mut Rng(7), one_d),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert_eq!(d_x.parents, ["u"]);
    assert_eq!(d_x.regions.len(), 2, "{d_x:#?}");
    assert_eq!(d_x.landmarks.len(), 1);
    let landmark = &d_x.landmarks[0];
    // With 400 samples over [-1, 1] the gap between neighbours is about 0.005.
    assert!(
        (landmark.value - 0.3).abs() <= landmark.error + 1e-9,
        "{landmark:?}"
    );
    assert!(landmark.error < 0.02, "{landmark:?}");
    for (x, expected) in [(-0.5, ["-", "0", "+"]), (0.8, ["+", "0", "-"])] {
        for (sign, out) in Sign::ALL.iter().zip(expected) {
            assert_eq!(
                output(&learned, "d_x", &[("x", x)], &[*sign]).as_deref(),
                Some(out),
                "x={x} u={sign}"
            );
        }
    }
}

#[test]
fn a_relation_with_no_context_has_one_region() {
    let learned = learn(
        &schema(ONE_D),
        &trace(&["u", "x"], 300, &mut Rng(3), |rng| {
            let (u, x) = (rng.sign(), rng.range(-1.0, 1.0));
            (vec![u, x], vec![u, x + 0.01 * u])
        }),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert_eq!(d_x.regions.len(), 1);
    assert!(d_x.regions[0].when.is_empty());
    assert_eq!(
        d_x.regions[0].table.0,
        [
            ("-".into(), "-".into()),
            ("0".into(), "0".into()),
            ("+".into(), "+".into())
        ]
    );
    assert!(
        d_x.regions[0]
            .evidence
            .values()
            .all(|e| e.purity == 1.0 && e.support > 50)
    );
}

#[test]
fn two_context_variables_close_a_box_around_a_rare_event() {
    // A switch s flips on (an event) only when pressed with x in [0.4, 0.6] and y above 0.5.
    let schema = schema(
        r#"(name: "box", actions: [(name: "press", values: "0+")],
            states: [(name: "x", min: 0.0, max: 1.0), (name: "y", min: 0.0, max: 1.0)],
            discretes: [(name: "s")])"#,
    );
    let learned = learn(
        &schema,
        &trace(&["press", "x", "y", "s"], 3000, &mut Rng(11), |rng| {
            let press = if rng.next() < 0.5 { 1.0 } else { 0.0 };
            let (x, y) = (rng.range(0.0, 1.0), rng.range(0.0, 1.0));
            let fires = press > 0.0 && (0.4..=0.6).contains(&x) && y > 0.5;
            (
                vec![press, x, y, 0.0],
                vec![press, x, y, if fires { 1.0 } else { 0.0 }],
            )
        }),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_s = relation(&learned, "d_s");
    assert_eq!(d_s.parents, ["press"], "{d_s:#?}");
    let mut marks: Vec<(String, f64, f64)> = d_s
        .landmarks
        .iter()
        .map(|l| (l.var.clone(), l.value, l.error))
        .collect();
    marks.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let expected = [("x", 0.4), ("x", 0.6), ("y", 0.5)];
    assert_eq!(marks.len(), expected.len(), "{marks:?}");
    for ((var, value, error), (evar, evalue)) in marks.iter().zip(expected) {
        assert_eq!(var, evar);
        assert!(
            (value - evalue).abs() <= error + 1e-9 && *error < 0.02,
            "{var} {value} +- {error}"
        );
    }
    assert_eq!(
        output(
            &learned,
            "d_s",
            &[("x", 0.5), ("y", 0.8), ("s", 0.0)],
            &[Sign::Plus]
        )
        .as_deref(),
        Some("+")
    );
    assert_eq!(
        output(
            &learned,
            "d_s",
            &[("x", 0.5), ("y", 0.2), ("s", 0.0)],
            &[Sign::Plus]
        )
        .as_deref(),
        Some("0")
    );
    assert_eq!(
        output(
            &learned,
            "d_s",
            &[("x", 0.9), ("y", 0.8), ("s", 0.0)],
            &[Sign::Plus]
        )
        .as_deref(),
        Some("0")
    );
}

#[test]
fn two_context_variables_each_with_a_landmark() {
    // d_z follows u where x > 0.1; where x < 0.1 it follows u only while y > -0.2.
    let schema = schema(
        r#"(name: "quadrants", actions: [(name: "u")],
            states: [(name: "x", min: -1.0, max: 1.0), (name: "y", min: -1.0, max: 1.0), (name: "z")])"#,
    );
    let learned = learn(
        &schema,
        &trace(&["u", "x", "y", "z"], 2000, &mut Rng(5), |rng| {
            let (u, x, y) = (rng.sign(), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let gain = if x > 0.1 || y > -0.2 { 1.0 } else { -1.0 };
            (vec![u, x, y, 0.0], vec![u, x, y, 0.01 * gain * u])
        }),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_z = relation(&learned, "d_z");
    for l in &d_z.landmarks {
        let truth = if l.var == "x" { 0.1 } else { -0.2 };
        assert!(
            (l.value - truth).abs() <= l.error + 1e-9 && l.error < 0.05,
            "{l:?}"
        );
    }
    assert_eq!(d_z.landmarks.len(), 2, "{:?}", d_z.landmarks);
    assert_eq!(d_z.regions.len(), 3);
    assert_eq!(
        output(&learned, "d_z", &[("x", 0.5), ("y", -0.5)], &[Sign::Plus]).as_deref(),
        Some("+")
    );
    assert_eq!(
        output(&learned, "d_z", &[("x", -0.5), ("y", 0.5)], &[Sign::Plus]).as_deref(),
        Some("+")
    );
    assert_eq!(
        output(&learned, "d_z", &[("x", -0.5), ("y", -0.5)], &[Sign::Plus]).as_deref(),
        Some("-")
    );
}

#[test]
fn sensor_noise_within_the_tolerated_share_adds_no_region_and_lowers_purity() {
    let mut n_flipped = 0;
    let learned = learn(
        &schema(ONE_D),
        &trace(&["u", "x"], 1000, &mut Rng(13), |rng| {
            let (now, mut next) = one_d(rng);
            // 2% of the steps go the wrong way.
            if rng.next() < 0.02 {
                next[1] = now[1] - (next[1] - now[1]) - 0.001;
                n_flipped += 1;
            }
            (now, next)
        }),
        &LearnOptions::default(),
    )
    .unwrap();
    assert!(n_flipped > 5);
    let d_x = relation(&learned, "d_x");
    assert_eq!(d_x.regions.len(), 2, "{d_x:#?}");
    assert!(
        (d_x.landmarks[0].value - 0.3).abs() < 0.05,
        "{:?}",
        d_x.landmarks
    );
    let min_purity = d_x
        .regions
        .iter()
        .flat_map(|r| r.evidence.values())
        .map(|e| e.purity)
        .fold(1.0, f64::min);
    assert!(min_purity < 1.0 && min_purity > 0.9, "{min_purity}");
}

#[test]
fn a_few_outliers_do_not_earn_a_region() {
    let mut k = 0;
    let learned = learn(
        &schema(ONE_D),
        &trace(&["u", "x"], 600, &mut Rng(17), |rng| {
            let (now, mut next) = one_d(rng);
            k += 1;
            if k % 300 == 0 {
                next[1] = now[1] + 0.5; // a wild reading
            }
            (now, next)
        }),
        &LearnOptions::default(),
    )
    .unwrap();
    assert_eq!(relation(&learned, "d_x").regions.len(), 2);
}

#[test]
fn rows_never_observed_are_unknown_not_guessed() {
    let learned = learn(
        &schema(ONE_D),
        &trace(&["u", "x"], 200, &mut Rng(19), |rng| {
            let x = rng.range(-1.0, 1.0);
            let u = if rng.next() < 0.5 { 1.0 } else { 0.0 }; // never -1
            (vec![u, x], vec![u, x + 0.01 * u])
        }),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert!(
        d_x.regions[0]
            .table
            .0
            .contains(&("-".into(), "unknown".into())),
        "{d_x:#?}"
    );
    assert!(!d_x.regions[0].evidence.contains_key("-"));
    // The condition list is empty: no context was invented for the missing row.
    assert!(d_x.regions.iter().all(|r| {
        r.when
            .iter()
            .all(|(_, c)| !matches!(c, ConditionSpec::Is(_)))
    }));
}
