//! The learner on systems other than our robot, with known answers: landmarks must come back
//! within a stated tolerance and truth tables exactly; noise and outliers must not add regions,
//! a proxy must not stand in for the variable it follows, and a small but contiguous region must
//! not be taken for noise.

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

/// A latch pressed with `x` in [0.4, 0.6], rarely (some 15 presses in 3000 samples): at 95% of them it is already on, where no
/// press can change it. Split first on its own value (`events_by_value`), the samples that could
/// show the press are told from those that could not, the press keeps its box on `x`, and each
/// landmark, placed where the presses end, has an uncertainty that covers the true border.
#[test]
fn a_rare_latch_split_on_its_own_value_keeps_its_box() {
    let schema = schema(
        r#"(name: "latch", actions: [(name: "press", values: "0+")],
            states: [(name: "x", min: 0.0, max: 1.0)],
            discretes: [(name: "s")])"#,
    );
    let data = trace(&["press", "x", "s"], 3000, &mut Rng(5), |rng| {
        let press = if rng.next() < 0.5 { 1.0 } else { 0.0 };
        let x = rng.range(0.0, 1.0);
        let on = rng.next() < 0.95;
        let fires = !on && press > 0.0 && (0.4..=0.6).contains(&x);
        let s = if on { 1.0 } else { 0.0 };
        (
            vec![press, x, s],
            vec![press, x, if fires { 1.0 } else { s }],
        )
    });
    let options = LearnOptions {
        events_by_value: true,
        ..LearnOptions::default()
    };
    let learned = learn(&schema, &data, &options).unwrap();
    let d_s = relation(&learned, "d_s");
    assert_eq!(contexts(d_s), ["s", "x"], "{d_s:#?}");
    let mut marks: Vec<(f64, f64)> = d_s.landmarks.iter().map(|l| (l.value, l.error)).collect();
    marks.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(marks.len(), 2, "{marks:?}");
    for ((value, error), truth) in marks.into_iter().zip([0.4, 0.6]) {
        assert!(
            (value - truth).abs() <= error + 1e-9 && error < 0.1,
            "{value} +- {error} for {truth}"
        );
    }
    let read = |x: f64, s: f64| output(&learned, "d_s", &[("x", x), ("s", s)], &[Sign::Plus]);
    assert_eq!(read(0.5, 0.0).as_deref(), Some("+"));
    // Every press there latches it: one event per row of the trace (no `time_s` column, so
    // rates are per row), within the box the landmarks draw.
    let pressing: Vec<_> = d_s
        .regions
        .iter()
        .filter(|r| r.table.0.iter().any(|(_, out)| out == "+"))
        .collect();
    assert_eq!(pressing.len(), 1, "{d_s:#?}");
    let rate = pressing[0].rates["+"];
    assert!(rate.per_s > 0.9 && rate.spread > 0.0, "{rate:?}");
    assert_eq!(read(0.8, 0.0).as_deref(), Some("0"));
    assert_eq!(read(0.5, 1.0).as_deref(), Some("0"));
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

/// The context variables a relation's regions name, sorted.
fn contexts(relation: &qcm_model::spec::RelationSpec) -> Vec<String> {
    let mut names: Vec<String> = relation
        .regions
        .iter()
        .flat_map(|r| r.when.iter().map(|(name, _)| name.clone()))
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The landmark of `relation` on `var` nearest `value`, if it has one there.
fn nearest_landmark<'r>(
    relation: &'r qcm_model::spec::RelationSpec,
    var: &str,
    value: f64,
) -> Option<&'r qcm_model::spec::LandmarkSpec> {
    relation
        .landmarks
        .iter()
        .filter(|l| l.var == var)
        .min_by(|a, b| (a.value - value).abs().total_cmp(&(b.value - value).abs()))
}

/// Asserts that the landmarks of `relation` are exactly `expected` (variable, value), each within
/// its stated error (plus `slack`, where noise may put a contradicting sample next to the border)
/// and that error below `max_error`.
fn assert_landmarks(
    relation: &qcm_model::spec::RelationSpec,
    expected: &[(&str, f64)],
    max_error: f64,
    slack: f64,
) {
    let mut marks: Vec<(String, f64, f64)> = relation
        .landmarks
        .iter()
        .map(|l| (l.var.clone(), l.value, l.error))
        .collect();
    marks.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    assert_eq!(marks.len(), expected.len(), "{marks:?}");
    for ((var, value, error), (evar, evalue)) in marks.iter().zip(expected) {
        assert_eq!(var, evar, "{marks:?}");
        assert!(
            (value - evalue).abs() <= error + slack + 1e-9 && *error < max_error,
            "{var} {value} +- {error}, expected {evalue}"
        );
    }
}

const PROXY: &str = r#"(name: "proxy", actions: [(name: "u")],
    states: [(name: "y", min: -1.5, max: 1.5), (name: "x", min: -1.0, max: 1.0), (name: "z")])"#;

#[test]
fn a_correlated_proxy_does_not_stand_in_for_the_variable_it_follows() {
    // z follows u while x is in [-0.3, 0.3] and goes against it outside. y follows x: exactly
    // where x > 0, with noise of up to 0.15 where x < 0. A cut at 0.3 on y is as good as on x,
    // and the schema lists y first, but only x gives the band with pure rows.
    for (seed, schema_text) in [
        (23, PROXY.to_owned()),
        (29, PROXY.replace(r#"(name: "y""#, "(name: \"w\"")),
    ] {
        let proxy = if schema_text.contains("\"w\"") {
            "w"
        } else {
            "y"
        };
        let learned = learn(
            &schema(&schema_text),
            &trace(&["u", proxy, "x", "z"], 3000, &mut Rng(seed), |rng| {
                let (u, x) = (rng.sign(), rng.range(-1.0, 1.0));
                let y = if x < 0.0 {
                    x + rng.range(-0.15, 0.15)
                } else {
                    x
                };
                let gain = if x.abs() < 0.3 { 1.0 } else { -1.0 };
                (vec![u, y, x, 0.0], vec![u, y, x, 0.01 * gain * u])
            }),
            &LearnOptions::default(),
        )
        .unwrap();
        let d_z = relation(&learned, "d_z");
        assert_eq!(contexts(d_z), ["x"], "{proxy}: {d_z:#?}");
        assert_eq!(d_z.regions.len(), 3);
        assert_landmarks(d_z, &[("x", -0.3), ("x", 0.3)], 0.01, 0.0);
    }
}

#[test]
fn a_thin_band_of_mixed_behaviour_near_a_landmark_adds_few_regions() {
    // As `one_d`, but within 0.02 of the landmark the response is a coin toss, and an unrelated
    // variable y is there to be split on.
    let schema = schema(
        r#"(name: "band", actions: [(name: "u")],
            states: [(name: "x", min: -1.0, max: 1.0), (name: "y", min: 0.0, max: 1.0)])"#,
    );
    let learned = learn(
        &schema,
        &trace(&["u", "x", "y"], 4000, &mut Rng(31), |rng| {
            let (u, x, y) = (rng.sign(), rng.range(-1.0, 1.0), rng.range(0.0, 1.0));
            let gain = if (x - 0.3).abs() < 0.02 {
                if rng.next() < 0.5 { 1.0 } else { -1.0 }
            } else if x < 0.3 {
                1.0
            } else {
                -1.0
            };
            (vec![u, x, y], vec![u, x + 0.01 * gain * u, y])
        }),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert_eq!(contexts(d_x), ["x"], "{d_x:#?}");
    assert!(d_x.regions.len() <= 3, "{d_x:#?}");
    assert!(
        d_x.landmarks.iter().all(|l| (l.value - 0.3).abs() < 0.03),
        "{:?}",
        d_x.landmarks
    );
    for (x, expected) in [(-0.5, ["-", "0", "+"]), (0.8, ["+", "0", "-"])] {
        for (sign, out) in Sign::ALL.iter().zip(expected) {
            assert_eq!(
                output(&learned, "d_x", &[("x", x), ("y", 0.5)], &[*sign]).as_deref(),
                Some(out),
                "x={x} u={sign}"
            );
        }
    }
}

#[test]
fn a_contiguous_block_below_the_noise_share_is_a_region_and_scattered_noise_is_not() {
    // 3% of the steps go the wrong way anywhere (scattered noise); above x = 0.97 (1.5% of the
    // samples, about 180 of them, less than the 5% a row tolerates) the response is reversed
    // (a region).
    let learned = learn(
        &schema(ONE_D),
        &trace(&["u", "x"], 12000, &mut Rng(37), |rng| {
            let (u, x) = (rng.sign(), rng.range(-1.0, 1.0));
            let mut gain = if x < 0.97 { 1.0 } else { -1.0 };
            if rng.next() < 0.03 {
                gain = -gain;
            }
            (vec![u, x], vec![u, x + 0.01 * gain * u])
        }),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert_eq!(d_x.regions.len(), 2, "{d_x:#?}");
    assert_landmarks(d_x, &[("x", 0.97)], 0.01, 0.005);
    // The block's rows have about 60 samples each, so 3% noise can put one of them past the
    // tolerated share: the block's behaviour is what the row holds, alone or not.
    assert_eq!(
        output(&learned, "d_x", &[("x", 0.99)], &[Sign::Minus]).as_deref(),
        Some("+"),
        "{d_x:#?}"
    );
    assert!(
        output(&learned, "d_x", &[("x", 0.99)], &[Sign::Plus]).is_some_and(|o| o.starts_with('-')),
        "{d_x:#?}"
    );
    assert_eq!(
        output(&learned, "d_x", &[("x", 0.5)], &[Sign::Plus]).as_deref(),
        Some("+")
    );
}

const SPRING: &str = r#"(name: "spring", actions: [(name: "u")],
    states: [(name: "p", min: -1.0, max: 1.0), (name: "v", min: -1.0, max: 1.0)])"#;

#[test]
fn a_second_order_chain_gives_the_velocity_as_the_context_of_the_position() {
    // A mass on a spring: the position p integrates the velocity v, which integrates a push u
    // against the spring's force -2p. The force flips its sign at p = 0, and beyond |p| = 0.5
    // it is stronger than any push. Episodes are trajectories of 40 steps with the push held
    // for a few steps at a time, as an explorer would record them.
    let dt = 0.01;
    let mut trace = Trace::new(vec!["u".into(), "p".into(), "v".into()]);
    let mut rng = Rng(41);
    for _ in 0..300 {
        trace.start_episode();
        let (mut p, mut v) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let mut u = rng.sign();
        for step in 0..40 {
            if step % 5 == 0 {
                u = rng.sign();
            }
            trace.push(vec![u, p, v]);
            (p, v) = (p + v * dt, v + (u - 2.0 * p) * dt);
        }
        trace.push(vec![u, p, v]);
    }
    let learned = learn(&schema(SPRING), &trace, &LearnOptions::default()).unwrap();
    let d_p = relation(&learned, "d_p");
    assert!(d_p.parents.is_empty(), "{d_p:#?}");
    assert_eq!(contexts(d_p), ["v"], "{d_p:#?}");
    // Within 1e-4 of v = 0 the position moves less than the deadband a step: the border of `-`
    // and `+` is known to that much.
    assert_landmarks(d_p, &[("v", 0.0)], 0.02, 1e-4);
    let d_v = relation(&learned, "d_v");
    assert_eq!(d_v.parents, ["u"], "{d_v:#?}");
    assert_eq!(contexts(d_v), ["p"], "{d_v:#?}");
    assert_landmarks(d_v, &[("p", -0.5), ("p", 0.0), ("p", 0.5)], 0.02, 0.0);
    for (p, expected) in [
        (-0.8, ["+", "+", "+"]),
        (-0.2, ["-", "+", "+"]),
        (0.2, ["-", "-", "+"]),
        (0.8, ["-", "-", "-"]),
    ] {
        for (sign, out) in Sign::ALL.iter().zip(expected) {
            assert_eq!(
                output(&learned, "d_v", &[("p", p), ("v", 0.0)], &[*sign]).as_deref(),
                Some(out),
                "p={p} u={sign}"
            );
        }
    }
}

#[test]
fn a_context_that_matters_for_one_action_only_splits_its_rows_only() {
    // Pushing moves x whatever the gate g; lifting moves x only while g > 0.5, and only when
    // not pushing. h is there to be split on and does not matter.
    let schema = schema(
        r#"(name: "gate", actions: [(name: "push"), (name: "lift")],
            states: [(name: "x"), (name: "g", min: 0.0, max: 1.0), (name: "h", min: 0.0, max: 1.0)])"#,
    );
    let learned = learn(
        &schema,
        &trace(
            &["push", "lift", "x", "g", "h"],
            4000,
            &mut Rng(43),
            |rng| {
                let (push, lift) = (rng.sign(), rng.sign());
                let (g, h) = (rng.range(0.0, 1.0), rng.range(0.0, 1.0));
                let step = if push != 0.0 {
                    push
                } else if g > 0.5 {
                    lift
                } else {
                    0.0
                };
                (
                    vec![push, lift, 0.0, g, h],
                    vec![push, lift, 0.01 * step, g, h],
                )
            },
        ),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert_eq!(d_x.parents, ["push", "lift"], "{d_x:#?}");
    assert_eq!(contexts(d_x), ["g"], "{d_x:#?}");
    assert_eq!(d_x.regions.len(), 2);
    assert_landmarks(d_x, &[("g", 0.5)], 0.01, 0.0);
    use Sign::{Minus, Plus, Zero};
    for (g, row, out) in [
        (0.2, [Plus, Minus], "+"),
        (0.8, [Plus, Minus], "+"),
        (0.2, [Minus, Plus], "-"),
        (0.8, [Minus, Plus], "-"),
        (0.2, [Zero, Plus], "0"),
        (0.8, [Zero, Plus], "+"),
        (0.8, [Zero, Minus], "-"),
    ] {
        assert_eq!(
            output(&learned, "d_x", &[("g", g), ("h", 0.5)], &row).as_deref(),
            Some(out),
            "g={g} row={row:?}"
        );
    }
}

#[test]
fn the_order_of_the_schema_does_not_change_the_model() {
    // a and b are the same reading under two names: whichever the schema lists first, the
    // same one is chosen.
    let learn_with = |order: &str| {
        let schema = schema(&format!(
            r#"(name: "twins", actions: [(name: "u")], states: [{order}, (name: "z")])"#
        ));
        let learned = learn(
            &schema,
            &trace(&["u", "a", "b", "z"], 1000, &mut Rng(47), |rng| {
                let (u, a) = (rng.sign(), rng.range(0.0, 1.0));
                let gain = if a < 0.4 { 1.0 } else { -1.0 };
                (vec![u, a, a, 0.0], vec![u, a, a, 0.01 * gain * u])
            }),
            &LearnOptions::default(),
        )
        .unwrap();
        let d_z = relation(&learned, "d_z").clone();
        (contexts(&d_z), d_z.landmarks)
    };
    let a = r#"(name: "a", min: 0.0, max: 1.0)"#;
    let b = r#"(name: "b", min: 0.0, max: 1.0)"#;
    let first = learn_with(&format!("{a}, {b}"));
    assert_eq!(first.0.len(), 1, "{first:?}");
    assert_eq!(first, learn_with(&format!("{b}, {a}")));
}

const GATED: &str = r#"(name: "gated", actions: [(name: "u")],
    states: [(name: "x", min: 0.0, max: 1.0)],
    discretes: [(name: "g", values: "0+")])"#;

/// A value pushed down stops at 0.5 while a gate `g` is shut, and passes it while it is open
/// (a load stopped by a standing wall): a barrier, with the landmark where the pushes stopped.
/// The rows read the same on both sides of the gate, so only where the samples stop says so.
/// With `turn_back`, the gate never stops anything, but the explorer turns back at 0.5 while it
/// is shut: the stays end where the agent changed its action, not the world.
fn gated_trace(seed: u64, turn_back: bool) -> Trace {
    let mut trace = Trace::new(vec!["u".into(), "x".into(), "g".into()]);
    let mut rng = Rng(seed);
    for _ in 0..120 {
        trace.start_episode();
        let g = if rng.next() < 0.5 { 1.0 } else { 0.0 };
        let mut x: f64 = rng.range(if g > 0.0 { 0.5 } else { 0.0 }, 1.0);
        let mut u = rng.sign();
        for step in 0..60 {
            if step % 20 == 0 {
                u = rng.sign();
            }
            if turn_back && g > 0.0 && u < 0.0 && x - 0.01 < 0.5 {
                u = 1.0;
            }
            trace.push(vec![u, x, g]);
            let floor = if g > 0.0 && !turn_back { 0.5 } else { 0.0 };
            x = (x + 0.01 * u).clamp(floor, 1.0);
        }
        trace.push(vec![u, x, g]);
    }
    trace
}

#[test]
fn a_value_stopped_at_one_place_in_one_context_gets_a_barrier_there() {
    let learned = learn(
        &schema(GATED),
        &gated_trace(43, false),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert!(contexts(d_x).contains(&"g".to_owned()), "{d_x:#?}");
    // The floor at 0 is a landmark too (the pushes stop there in both contexts).
    let barrier = nearest_landmark(d_x, "x", 0.5).expect("a landmark on x");
    assert!(
        (barrier.value - 0.5).abs() <= barrier.error.max(1e-6) && barrier.error <= 0.05,
        "{barrier:?}"
    );
    let down = |x: f64, g: f64| output(&learned, "d_x", &[("x", x), ("g", g)], &[Sign::Minus]);
    // Open: the push carries it down past 0.5. Shut: down to the barrier, and beyond it the
    // push does not go on (it is stuck at the barrier, `0`, where that was seen; unknown where
    // nothing was).
    assert_eq!(down(0.3, 0.0).as_deref(), Some("-"));
    assert_eq!(down(0.8, 1.0).as_deref(), Some("-"));
    assert_ne!(down(0.3, 1.0).as_deref(), Some("-"), "{d_x:#?}");
    // Pushing up is the same in both contexts: no barrier there.
    let up = |x: f64, g: f64| output(&learned, "d_x", &[("x", x), ("g", g)], &[Sign::Plus]);
    assert_eq!(up(0.8, 1.0).as_deref(), Some("+"));
    assert_eq!(up(0.8, 0.0).as_deref(), Some("+"));
}

#[test]
fn an_explorer_that_merely_turns_back_makes_no_barrier() {
    let trace = gated_trace(47, true);
    let learned = learn(&schema(GATED), &trace, &LearnOptions::default()).unwrap();
    let d_x = relation(&learned, "d_x");
    assert!(!contexts(d_x).contains(&"g".to_owned()), "{d_x:#?}");
}

/// Pushes of `x` down, 0.005 a step: under the open gate (`g = 0`) from 0.9 down to 0.1 in
/// six episodes; under the shut gate from 0.9 until the world stops it at each of `floors` (a
/// stay of 30 steps, the push held after the stop), and in as many episodes again only turning
/// back by the agent's choice above 0.6 (which says nothing of where the world stops it).
fn floors_trace(floors: &[f64]) -> Trace {
    let mut trace = Trace::new(vec!["u".into(), "x".into(), "g".into()]);
    let mut push_down = |g: f64, floor: f64, hold: usize| {
        trace.start_episode();
        let mut x: f64 = 0.9;
        while x > floor + 1e-9 {
            trace.push(vec![-1.0, x, g]);
            x = (x - 0.005).max(floor);
        }
        for _ in 0..hold {
            trace.push(vec![-1.0, x, g]);
        }
        // Then up again, for the push the other way.
        for _ in 0..20 {
            trace.push(vec![1.0, x, g]);
            x += 0.005;
        }
        trace.push(vec![0.0, x, g]);
    };
    for _ in 0..6 {
        push_down(0.0, 0.1, 0);
    }
    for &floor in floors {
        push_down(1.0, floor, 30);
    }
    for _ in floors {
        push_down(1.0, 0.6, 0);
    }
    trace
}

#[test]
fn two_stops_at_one_place_make_a_barrier_where_the_world_stops_nothing_else() {
    // Two carries stopped at 0.5 under the shut gate, and no other stop: a barrier of two.
    let learned = learn(
        &schema(GATED),
        &floors_trace(&[0.5, 0.5]),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert!(contexts(d_x).contains(&"g".to_owned()), "{d_x:#?}");
    assert!(
        d_x.landmarks
            .iter()
            .any(|l| l.var == "x" && (l.value - 0.5).abs() <= l.error.max(1e-6)),
        "{:#?}",
        d_x.landmarks
    );
    let down = |x: f64, g: f64| output(&learned, "d_x", &[("x", x), ("g", g)], &[Sign::Minus]);
    assert_eq!(down(0.3, 0.0).as_deref(), Some("-"));
    assert_ne!(down(0.3, 1.0).as_deref(), Some("-"), "{d_x:#?}");
}

#[test]
fn two_stops_together_among_many_elsewhere_make_no_barrier() {
    // The world stops the push at 16 places under the shut gate; the lowest two lie within a
    // step of each other by chance. Two of 16 stops at the far end is no barrier (three would
    // be, as the rule of three stops has it).
    let mut floors = vec![0.3, 0.304];
    floors.extend((0..14).map(|k| 0.35 + 0.035 * f64::from(k)));
    let learned = learn(
        &schema(GATED),
        &floors_trace(&floors),
        &LearnOptions::default(),
    )
    .unwrap();
    let d_x = relation(&learned, "d_x");
    assert!(
        !d_x.landmarks
            .iter()
            .any(|l| l.var == "x" && (l.value - 0.3).abs() <= 0.01),
        "{:#?}",
        d_x.landmarks
    );
}

/// `y` follows `u` against it for `x` within 0.5 of 0 and with it outside, except that while
/// a brake `b` is on nothing moves it; the brake was only ever seen on outside 0.5 (a bumper
/// pressed only at the arena's edges). Grown greedily, the band on `x` comes first and each
/// outer part is split on `b` again, so the middle says nothing of the brake; split on `b`
/// once above them, the same samples take one region fewer and one landmark fewer, and the
/// brake stops `y` everywhere.
#[test]
fn a_discrete_split_made_in_several_subtrees_is_made_once_above_them() {
    let schema = schema(
        r#"(name: "brake", actions: [(name: "u")],
            states: [(name: "x", min: -1.0, max: 1.0), (name: "y", min: -10.0, max: 10.0)],
            discretes: [(name: "b")])"#,
    );
    let data = trace(&["u", "x", "y", "b"], 4000, &mut Rng(17), |rng| {
        let (u, x, y) = (rng.sign(), rng.range(-1.0, 1.0), rng.range(-5.0, 5.0));
        let b = if x.abs() > 0.5 && rng.next() < 0.2 {
            1.0
        } else {
            0.0
        };
        let step = if b > 0.0 {
            0.0
        } else if x.abs() < 0.5 {
            -0.01 * u
        } else {
            0.01 * u
        };
        (vec![u, x, y, b], vec![u, x, y + step, b])
    });
    let learned = learn(&schema, &data, &LearnOptions::default()).unwrap();
    let d_y = relation(&learned, "d_y");
    let braked: Vec<_> = d_y
        .regions
        .iter()
        .filter(|r| {
            r.when
                .iter()
                .any(|(v, c)| v == "b" && *c == ConditionSpec::Is("+".into()))
        })
        .collect();
    assert_eq!(braked.len(), 1, "{d_y:#?}");
    assert_eq!(d_y.regions.len(), 4, "{d_y:#?}");
    let read = |x: f64, b: f64| output(&learned, "d_y", &[("x", x), ("b", b)], &[Sign::Plus]);
    assert_eq!(read(0.0, 1.0).as_deref(), Some("0"), "{d_y:#?}");
    assert_eq!(read(0.9, 1.0).as_deref(), Some("0"));
    assert_eq!(read(0.0, 0.0).as_deref(), Some("-"));
    assert_eq!(read(0.9, 0.0).as_deref(), Some("+"));
    assert_landmarks(d_y, &[("x", -0.5), ("x", 0.5)], 0.05, 0.0);
}

const GATED_PROXY: &str = r#"(name: "gated", actions: [(name: "u")],
    states: [(name: "x", min: 0.0, max: 1.0)], discretes: [(name: "b"), (name: "g")])"#;

#[test]
fn of_two_contexts_that_stop_a_push_at_one_place_the_one_that_stops_it_most_names_the_barrier() {
    // Five carries stopped at 0.5 under the shut gate `g`; in three of them `b` (first by name)
    // was on as well, and it is on nowhere else (a bumper pressed only after the load met the
    // wall). Both contexts stop the push at 0.5 and let it pass otherwise, but `g` explains
    // five stops and `b` three: the barrier is on `g`, and with `b` off the gate still stops it.
    let mut trace = Trace::new(vec!["u".into(), "x".into(), "b".into(), "g".into()]);
    let mut push_down = |b: f64, g: f64, floor: f64, hold: usize| {
        trace.start_episode();
        let mut x: f64 = 0.9;
        while x > floor + 1e-9 {
            trace.push(vec![-1.0, x, b, g]);
            x = (x - 0.005).max(floor);
        }
        for _ in 0..hold {
            trace.push(vec![-1.0, x, b, g]);
        }
        for _ in 0..20 {
            trace.push(vec![1.0, x, b, g]);
            x += 0.005;
        }
        trace.push(vec![0.0, x, b, g]);
    };
    for _ in 0..6 {
        push_down(0.0, 0.0, 0.1, 0);
    }
    for k in 0..5 {
        push_down(if k < 3 { 1.0 } else { 0.0 }, 1.0, 0.5, 30);
    }
    let learned = learn(&schema(GATED_PROXY), &trace, &LearnOptions::default()).unwrap();
    let d_x = relation(&learned, "d_x");
    assert_eq!(contexts(d_x), ["g", "x"], "{d_x:#?}");
    let down = |x: f64, b: f64, g: f64| {
        output(
            &learned,
            "d_x",
            &[("x", x), ("b", b), ("g", g)],
            &[Sign::Minus],
        )
    };
    assert_eq!(down(0.3, 0.0, 0.0).as_deref(), Some("-"));
    assert_ne!(down(0.3, 0.0, 1.0).as_deref(), Some("-"), "{d_x:#?}");
}

const BLURRED: &str = r#"(name: "blurred", actions: [(name: "u")],
    states: [(name: "c", min: -1.0, max: 1.0), (name: "y", min: -100.0, max: 100.0)])"#;

const NEAREST: &str = r#"(name: "nearest", actions: [(name: "u")],
    states: [(name: "c", min: -1.0, max: 1.0), (name: "x", min: -100.0, max: 100.0)])"#;

#[test]
fn a_narrow_band_that_behaves_otherwise_is_no_blur() {
    // A load turned toward its target with exact sensors, `c` the target's bearing: `u = -`
    // and `u = +` turn, `u = 0` drives. Below 0, turning `+` brings the load nearer and `-`
    // takes it away, and driving brings it nearer; above 0.15 the turns are the other way
    // round and driving takes it away. In the band between, where the target is ahead, driving
    // brings it nearer (as below), turning `+` takes it away (as above), and turning `-` either
    // (the nearest point lies in the band). That last row reads as a mixture of the two sides,
    // as a sensor's blur would make it; but handing the band's samples to the sides would
    // change how they read (driving above 0.15, turning `+` below 0): the band is a region.
    let learned = learn(
        &schema(NEAREST),
        &trace(&["u", "c", "x"], 6000, &mut Rng(71), |rng| {
            let (u, c) = (rng.sign(), rng.range(-1.0, 1.0));
            let sign = if c < 0.0 {
                if u > 0.0 {
                    -1.0
                } else if u < 0.0 {
                    1.0
                } else {
                    -1.0
                }
            } else if c < 0.15 {
                let either = if rng.next() < 0.5 { 1.0 } else { -1.0 };
                if u > 0.0 {
                    1.0
                } else if u < 0.0 {
                    either
                } else {
                    -1.0
                }
            } else if u == 0.0 {
                1.0
            } else {
                u
            };
            (vec![u, c, 0.0], vec![u, c, 0.01 * sign])
        }),
        &LearnOptions::default(),
    )
    .expect("learns");
    let d_x = relation(&learned, "d_x");
    let at = |c: f64, u: Sign| output(&learned, "d_x", &[("c", c)], &[u]);
    assert_eq!(at(0.07, Sign::Zero).as_deref(), Some("-"), "{d_x:#?}");
    assert_eq!(at(0.07, Sign::Plus).as_deref(), Some("+"), "{d_x:#?}");
    assert_eq!(at(0.5, Sign::Zero).as_deref(), Some("+"), "{d_x:#?}");
    assert_eq!(at(-0.5, Sign::Plus).as_deref(), Some("-"), "{d_x:#?}");
}

const GRIPPER: &str = r#"(name: "gripper", actions: [(name: "u")],
    states: [(name: "d", min: 0.0, max: 3.0), (name: "b", min: -180.0, max: 180.0, angle: true)],
    discretes: [(name: "h")])"#;

#[test]
fn a_stray_sample_where_two_leaves_do_not_meet_moves_no_landmark() {
    // A gripper `d` from an object at bearing `b`: `u = 0` drives, `u = -` and `u = +` turn in
    // place. Held (`h`), the object sits at `d = 0.2` and nothing moves it (but for a few slips).
    // Free, driving brings it nearer when it is ahead and takes it away when it is behind;
    // jammed against the body (`d` below 0.06), driving pushes it off. Dropped at `d = 0.2`,
    // the robot only turns, but once: it drives with the object behind, and the object gets
    // away. That one sample makes the dropped leaf read otherwise than the free leaf ahead, but
    // where the two overlap (ahead, free) no behaviour changes: it says nothing of where the
    // border between them is, and the landmark stays between the held place and the free
    // samples (a leaf from 0.2 to the middle of the arena would read "either way").
    let mut stray = true;
    let trace = trace(&["u", "d", "b", "h"], 6000, &mut Rng(5), |rng| {
        let (u, r) = (rng.sign(), rng.next());
        if r < 0.4 {
            let slip = if u == 0.0 && rng.next() < 0.04 {
                -0.01
            } else {
                0.0
            };
            (vec![u, 0.2, 0.0, 1.0], vec![u, 0.2 + slip, 0.0, 1.0])
        } else if r < 0.42 {
            let turn = if rng.next() < 0.5 { -1.0 } else { 1.0 };
            let (u, b, step) = if stray {
                (0.0, 180.0, 0.01)
            } else {
                (turn, 0.0, 0.0)
            };
            stray = false;
            (vec![u, 0.2, b, 0.0], vec![u, 0.2 + step, b, 0.0])
        } else if r < 0.47 {
            let (d, b) = (rng.range(0.02, 0.06), rng.range(-180.0, 180.0));
            let step = if u == 0.0 { 0.01 } else { 0.0 };
            (vec![u, d, b, 0.0], vec![u, d + step, b, 0.0])
        } else {
            let (d, b) = (rng.range(0.25, 2.4), rng.range(-180.0, 180.0));
            let away = if b.abs() < 90.0 { -0.01 } else { 0.01 };
            let step = if u == 0.0 { away } else { 0.0 };
            (vec![u, d, b, 0.0], vec![u, d + step, b, 0.0])
        }
    });
    let learned = learn(&schema(GRIPPER), &trace, &LearnOptions::default()).expect("learns");
    let d_d = relation(&learned, "d_d");
    let held_or_free = nearest_landmark(d_d, "d", 0.22).expect("a landmark on d");
    assert!(
        (0.2..0.25).contains(&held_or_free.value) && held_or_free.error <= 0.05,
        "{d_d:#?}"
    );
    let drive = |d: f64, b: f64| {
        output(
            &learned,
            "d_d",
            &[("d", d), ("b", b), ("h", 0.0)],
            &[Sign::Zero],
        )
    };
    assert_eq!(drive(1.0, 0.0).as_deref(), Some("-"), "{d_d:#?}");
    assert_eq!(drive(1.0, 180.0).as_deref(), Some("+"), "{d_d:#?}");
}

/// Gaussian noise by the Box-Muller transform.
fn gauss(rng: &mut Rng, sigma: f64) -> f64 {
    let (a, b) = (rng.next().max(1e-12), rng.next());
    sigma * (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

#[test]
fn a_landmark_blurred_by_sensor_noise_is_one_landmark_whose_uncertainty_covers_its_error() {
    // y follows u where c < 0.3 and goes against it above; the sensor reads c with noise
    // (sigma 0.03), which blurs the border, and 2% of y's changes come out with a random sign.
    let sigma = 0.03;
    for seed in [53, 59, 61, 67] {
        blurred_landmark(sigma, seed);
    }
}

fn blurred_landmark(sigma: f64, seed: u64) {
    let mut rng = Rng(seed);
    let learned = learn(
        &schema(BLURRED),
        &trace(&["u", "c", "y"], 4000, &mut rng, |rng| {
            let (u, c) = (rng.sign(), rng.range(-1.0, 1.0));
            let mut step = if c < 0.3 { 0.01 * u } else { -0.01 * u };
            if rng.next() < 0.02 {
                step = 0.01 * rng.sign();
            }
            let seen = (c + gauss(rng, sigma)).clamp(-1.0, 1.0);
            (vec![u, seen, 0.0], vec![u, seen, step])
        }),
        &LearnOptions::default(),
    )
    .expect("learns");
    let d_y = relation(&learned, "d_y");
    let marks: Vec<_> = d_y.landmarks.iter().filter(|l| l.var == "c").collect();
    assert_eq!(marks.len(), 1, "seed {seed}: {:#?}", d_y.landmarks);
    let mark = marks[0];
    assert!(
        (mark.value - 0.3).abs() <= mark.error,
        "seed {seed}: the stated uncertainty {} does not cover the error {}",
        mark.error,
        (mark.value - 0.3).abs()
    );
    // Honest, not vacuous: no wider than a few standard deviations of the noise.
    assert!(mark.error <= 4.0 * sigma, "{mark:?}");
}

#[test]
fn a_window_reads_the_sign_of_a_motion_smaller_than_the_sensor_noise() {
    // x follows u by 0.004 a step, read by a sensor with noise 0.01: step by step the change's
    // sign is mostly noise; over a window of 12 steps the motion shows, and holding still
    // reads as no change.
    let mut trace = Trace::new(vec!["u".into(), "x".into()]);
    let mut rng = Rng(71);
    for _ in 0..60 {
        trace.start_episode();
        let mut x: f64 = rng.range(-0.5, 0.5);
        let mut u = rng.sign();
        for step in 0..200 {
            if step % 40 == 0 {
                u = rng.sign();
            }
            trace.push(vec![u, x + gauss(&mut rng, 0.01)]);
            x = (x + 0.004 * u).clamp(-1.0, 1.0);
        }
    }
    let table = |window: usize| {
        let options = LearnOptions {
            window,
            ..LearnOptions::default()
        };
        let learned = learn(&schema(ONE_D), &trace, &options).expect("learns");
        Sign::ALL.map(|s| output(&learned, "d_x", &[("x", 0.0)], &[s]))
    };
    let step_by_step = table(1);
    assert!(
        step_by_step
            .iter()
            .any(|out| out.as_deref().is_none_or(|o| o.len() > 1)),
        "{step_by_step:?}"
    );
    assert_eq!(
        table(12).map(|out| out.unwrap_or_default()),
        ["-", "0", "+"].map(str::to_owned)
    );
}

const DRIVEN_BLUR: &str = r#"(name: "driven_blur", actions: [(name: "u"), (name: "v")],
    states: [(name: "c", min: -1.0, max: 1.0), (name: "y", min: -100.0, max: 100.0)])"#;

#[test]
fn a_landmark_crossed_along_a_noisy_trajectory_states_at_least_the_sensor_noise() {
    // The agent moves c with v (0.003 a step) and pushes y with u: y follows u where c < 0.3
    // and goes against it above. The sensor reads c with noise (sigma 0.02). Unlike i.i.d.
    // samples, the steps of a trajectory come in runs that cross the border slowly, so the
    // border looks sharper than the sensor can tell; the stated uncertainty must still cover
    // the error, and the learner must have estimated the noise it covers it with.
    let sigma = 0.02;
    for seed in [3, 5, 7, 11] {
        let mut rng = Rng(seed);
        let mut trace = Trace::new(vec!["u".into(), "v".into(), "c".into(), "y".into()]);
        for _ in 0..40 {
            trace.start_episode();
            let (mut c, mut y) = (rng.range(-1.0, 1.0), 0.0);
            let (mut u, mut v) = (0.0, 0.0);
            for step in 0..600 {
                if step % 30 == 0 {
                    (u, v) = (rng.sign(), rng.sign());
                }
                trace.push(vec![u, v, (c + gauss(&mut rng, sigma)).clamp(-1.0, 1.0), y]);
                y += if c < 0.3 { 0.01 * u } else { -0.01 * u };
                c = (c + 0.003 * v).clamp(-1.0, 1.0);
            }
        }
        let learned =
            learn(&schema(DRIVEN_BLUR), &trace, &LearnOptions::default()).expect("learns");
        let d_y = relation(&learned, "d_y");
        let mark = nearest_landmark(d_y, "c", 0.3)
            .unwrap_or_else(|| panic!("seed {seed}: no landmark on c: {:#?}", d_y.landmarks));
        assert!(
            (mark.value - 0.3).abs() <= mark.error,
            "seed {seed}: the stated uncertainty {} does not cover the error {}",
            mark.error,
            (mark.value - 0.3).abs()
        );
        assert!(
            (1.5 * sigma..=4.0 * sigma).contains(&mark.error),
            "seed {seed}: {mark:?}"
        );
    }
}

/// A rare event in a corner of two variables: a switch `s` that comes on only with `x` under
/// 0.2 and `y` in [0.46, 0.54], eight times in 700 samples. Neither border pays for itself alone
/// (the strip under 0.2 holds a fifth of the samples, most with no event), but the two levels
/// together do, and the box comes back.
#[test]
fn a_rare_event_in_a_corner_of_two_variables_keeps_its_box() {
    let schema = schema(
        r#"(name: "corner", actions: [(name: "u")],
            states: [(name: "x", min: 0.0, max: 1.0), (name: "y", min: 0.0, max: 1.0)],
            discretes: [(name: "s")])"#,
    );
    let data = trace(&["u", "x", "y", "s"], 700, &mut Rng(3), |rng| {
        let (u, x, y) = (rng.sign(), rng.range(0.0, 1.0), rng.range(0.0, 1.0));
        let fires = x < 0.2 && (0.46..=0.54).contains(&y);
        (
            vec![u, x, y, 0.0],
            vec![u, x, y, if fires { 1.0 } else { 0.0 }],
        )
    });
    let learned = learn(&schema, &data, &LearnOptions::default()).unwrap();
    let d_s = relation(&learned, "d_s");
    assert_landmarks(d_s, &[("x", 0.2), ("y", 0.46), ("y", 0.54)], 0.05, 0.0);
    let read = |x: f64, y: f64| output(&learned, "d_s", &[("x", x), ("y", y), ("s", 0.0)], &[]);
    assert_eq!(read(0.05, 0.5).as_deref(), Some("+"), "{d_s:#?}");
    assert_eq!(read(0.05, 0.8).as_deref(), Some("0"));
    assert_eq!(read(0.5, 0.5).as_deref(), Some("0"));
}
