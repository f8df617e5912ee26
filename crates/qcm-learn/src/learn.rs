//! The learner: for every observed variable, the qualitative function of its change, with its
//! parents, its operating regions and landmarks, and the evidence behind every row.

use std::collections::BTreeMap;

use qcm_algebra::{Domain, Sign, SignSet};
use qcm_model::spec::{
    ConditionSpec, Evidence, LandmarkSpec, ModelSpec, RateSpec, RegionSpec, RelationSpec, TableSpec,
};
use qcm_model::{Model, VarKind};

use crate::LearnError;
use crate::samples::{Samples, samples};
use crate::trace::Trace;
use crate::tree::{Bound, Leaf, Sorted, Tree, TreeOptions, grow, read_row};

/// Options of the learner; every field documents its default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearnOptions {
    /// A change smaller than this (in the variable's units per step) counts as zero (default 1e-6).
    pub deadband: f64,
    /// Share of contradicting samples a truth-table row tolerates before it is written as
    /// ambiguous (default 0.05); contradicting samples within it earn no region, wherever they
    /// lie (see [`crate::tree`]).
    pub noise: f64,
    /// Share of its samples in which an event (a discrete variable's change) must happen for a
    /// row to read as that event (default 0.25, see [`crate::tree::event_output`]): events hang
    /// on state nobody observes (a sensor that must be cleared before it fires again) and on
    /// zones that are not boxes, so they are less pure than motion.
    pub event_noise: f64,
    /// Each side of a context cut must hold at least this many samples (default 3); whether
    /// the cut is made is for the description-length criterion to say (see [`crate::tree`]).
    pub min_support: u32,
    /// Rows over which a continuous value's change is read (default 1, the next row): more for
    /// sensors noisier than what a value moves in one step (see [`crate::samples()`]).
    pub window: usize,
    /// Deepest context split (default 8).
    pub max_depth: usize,
    /// Whether an event's regions are first split on the event's own value, with each
    /// landmark where the events end rather than midway (default `true`; see
    /// [`crate::tree::TreeOptions::by_value`]). On the robot's guided tour (20 seeds), its
    /// models complete 2.6 times as many layouts from 24,000 steps as without it, and as many
    /// from 48,000 (README, "The learning curve over seeds").
    pub events_by_value: bool,
    /// Values of a continuous variable closer than this (in its units) are one value: no
    /// operating region is narrower (default 1e-6, the precision landmarks are written with).
    pub resolution: f64,
}

impl LearnOptions {
    /// Whether every option is in its range: the shares in [0, 1), the deadband and the
    /// resolution finite and not negative.
    pub fn check(&self) -> Result<(), LearnError> {
        let share = "a share from 0 up to (not including) 1";
        let size = "a finite number, 0 or more";
        let checks = [
            ("noise", self.noise, (0.0..1.0).contains(&self.noise), share),
            (
                "event_noise",
                self.event_noise,
                (0.0..1.0).contains(&self.event_noise),
                share,
            ),
            (
                "deadband",
                self.deadband,
                self.deadband.is_finite() && self.deadband >= 0.0,
                size,
            ),
            (
                "resolution",
                self.resolution,
                self.resolution.is_finite() && self.resolution >= 0.0,
                size,
            ),
        ];
        match checks.into_iter().find(|(_, _, ok, _)| !ok) {
            Some((name, value, _, must)) => Err(LearnError::BadOption { name, value, must }),
            None => Ok(()),
        }
    }
}

impl Default for LearnOptions {
    fn default() -> Self {
        LearnOptions {
            deadband: 1e-6,
            noise: 0.05,
            event_noise: 0.25,
            min_support: 3,
            window: 1,
            max_depth: 8,
            resolution: 1e-6,
            events_by_value: true,
        }
    }
}

/// What was learned about one relation, for the learning report.
#[derive(Debug, Clone, PartialEq)]
pub struct RelationReport {
    /// The target, `d_x`.
    pub target: String,
    /// Parents kept.
    pub parents: Vec<String>,
    /// Context variables split on.
    pub contexts: Vec<String>,
    /// Operating regions.
    pub n_regions: usize,
    /// Rows never observed, over all regions.
    pub n_unknown_rows: usize,
    /// Rows written as ambiguous (too many contradicting samples).
    pub n_ambiguous_rows: usize,
}

/// A learned model and its report.
#[derive(Debug, Clone, PartialEq)]
pub struct Learned {
    /// The model, in the same format the planner reads.
    pub spec: ModelSpec,
    /// Per relation.
    pub relations: Vec<RelationReport>,
    /// Samples used.
    pub n_samples: usize,
    /// Episodes in the trace.
    pub n_episodes: usize,
}

/// Learns the relations of `schema`'s variables from `trace`.
///
/// The schema is a model whose variables (actions, states with their ranges and annotations,
/// discrete variables) are kept and whose relations, if any, are replaced by the learned ones.
pub fn learn(
    schema: &ModelSpec,
    trace: &Trace,
    options: &LearnOptions,
) -> Result<Learned, LearnError> {
    options.check()?;
    let mut skeleton = schema.without_relations();
    let model = Model::from_spec(&skeleton).map_err(LearnError::Schema)?;
    let data = samples(&model, trace, options.deadband, options.window)?;
    let mut relations = Vec::new();
    let mut reports = Vec::new();
    // Ties between equally good splits go to the variable first by name, so that the model does
    // not depend on the order the schema lists its variables in.
    let mut contexts: Vec<usize> = (0..data.observed.len()).collect();
    contexts.sort_by(|a, b| {
        model
            .name(data.observed[*a])
            .cmp(model.name(data.observed[*b]))
    });
    let sorted = Sorted::new(&data, &contexts);
    let root: Vec<(usize, Bound)> = data
        .observed
        .iter()
        .enumerate()
        .map(|(j, id)| {
            let bound = match model.var(*id).domain {
                Domain::Signs(signs) => Bound::Signs(signs),
                Domain::Continuous(range) => Bound::Range(range.min(), range.max()),
            };
            (j, bound)
        })
        .collect();
    let tree_options = TreeOptions {
        noise: options.noise,
        min_support: options.min_support,
        max_depth: options.max_depth,
        resolution: options.resolution,
        events: false,
        barriers: false,
        by_value: options.events_by_value,
    };
    for target in 0..data.observed.len() {
        let events = model.var(data.observed[target]).kind == VarKind::Discrete;
        let noise = if events {
            options.event_noise
        } else {
            options.noise
        };
        // A quantity's flow is learned away from the steps where an event made it jump; an
        // event's zone from its stays, each counted once.
        let stays = events.then(|| stay_continuations(&data, target, &root));
        let skip = Some(stays.as_deref().unwrap_or(&data.jump[target]));
        let tree = grow(
            &data,
            &sorted,
            target,
            &root,
            skip,
            TreeOptions {
                noise,
                events,
                barriers: !events && !model.var(data.observed[target]).angle,
                ..tree_options
            },
        );
        let (relation, report) = relation(&model, &data, target, &tree, noise, events);
        relations.push(relation);
        reports.push(report);
    }
    skeleton.relations = relations;
    for (x, y) in crate::derivative::derivatives(&model, trace) {
        let declared = skeleton.states.iter_mut().find(|s| s.name == model.name(x));
        if let Some(state) = declared.filter(|s| s.derivative.is_none()) {
            state.derivative = Some(model.name(y).to_owned());
        }
    }
    if skeleton.doc.is_empty() {
        skeleton.doc = format!(
            "learned from {} samples in {} episodes",
            data.len(),
            data.n_episodes
        );
    }
    Ok(Learned {
        spec: skeleton,
        relations: reports,
        n_samples: data.len(),
        n_episodes: data.n_episodes,
    })
}

/// For an event (a change of discrete `target`): the samples that only continue a stay without
/// it (the same actions as the sample before them in their episode, which had no event either)
/// and lie within [`STAY_MOVE`] of its range on every continuous variable from the stay's last
/// counted sample. The evidence about where an event happens is the stays (the agent came with
/// these actions, and the event did or did not come), not their steps: a long stay where the
/// event could not come for a reason the sensors do not show (an object dropped against a wall
/// will not be gripped again) would otherwise outweigh the many short stays that ended with it.
/// A stay that travels is counted again every so far, so that it still says where along its way
/// nothing happened.
fn stay_continuations(data: &Samples, target: usize, root: &[(usize, Bound)]) -> Vec<bool> {
    let change = &data.change[target];
    let step: Vec<(usize, f64)> = root
        .iter()
        .filter_map(|(j, b)| match b {
            Bound::Range(min, max) if (max - min).is_finite() => {
                Some((*j, STAY_MOVE * (max - min)))
            }
            _ => None,
        })
        .collect();
    let mut kept = 0;
    (0..data.len())
        .map(|i| {
            let continues = i > 0
                && data.episode[i] == data.episode[i - 1]
                && data.tuple[i] == data.tuple[i - 1]
                && change[i] == 1
                && change[i - 1] == 1
                && step
                    .iter()
                    .all(|&(j, d)| (data.context[j][i] - data.context[j][kept]).abs() < d);
            if !continues {
                kept = i;
            }
            continues
        })
        .collect()
}

/// A stay's samples count again once some value has moved this share of its declared range
/// (6 cm of a 3 m arena, 7 degrees of a bearing). On 20 seeds, 0.01 and 0.005 kept more of the
/// guided tours' models and less of the curious explorer's.
const STAY_MOVE: f64 = 0.02;

/// How often a discrete variable leaves a set of signs: of the samples where its sign is in
/// `signs`, the share whose change takes it out.
fn exit_rate(data: &Samples, j: usize, signs: SignSet) -> f64 {
    let (mut inside, mut left) = (0u32, 0u32);
    for (x, c) in data.context[j].iter().zip(&data.change[j]) {
        let now = Sign::of(*x);
        if !signs.contains(now) {
            continue;
        }
        inside += 1;
        let next = Sign::of(f64::from(now.value() + Sign::ALL[usize::from(*c)].value()));
        if !signs.contains(next) {
            left += 1;
        }
    }
    if inside == 0 {
        0.0
    } else {
        f64::from(left) / f64::from(inside)
    }
}

/// Whether sample `i` lies in a leaf's bounds (both ends included).
fn in_leaf(data: &Samples, leaf: &Leaf, i: usize) -> bool {
    leaf.bounds.iter().all(|(j, bound)| {
        let x = data.context[*j][i];
        match bound {
            Bound::Range(min, max) => *min <= x && x <= *max,
            Bound::Signs(signs) => signs.contains(Sign::of(x)),
        }
    })
}

/// The range of each of `vars` over a leaf's samples where the event (a change of the discrete
/// `target`) happened; none when it never happened there.
fn happened(data: &Samples, target: usize, leaf: &Leaf, vars: &[usize]) -> Vec<(usize, f64, f64)> {
    let mut ranges: Vec<(usize, f64, f64)> = vars
        .iter()
        .map(|&j| (j, f64::INFINITY, f64::NEG_INFINITY))
        .collect();
    for i in (0..data.len()).filter(|&i| data.change[target][i] != 1 && in_leaf(data, leaf, i)) {
        for (j, min, max) in &mut ranges {
            let x = data.context[*j][i];
            (*min, *max) = (min.min(x), max.max(x));
        }
    }
    ranges.retain(|(_, min, max)| min <= max);
    ranges
}

/// The rows of a table that read one non-zero sign, each with that sign as a change label
/// (`0` for `-`, `2` for `+`, as [`Samples::change`] holds it).
fn moving_rows(table: &[(String, String)]) -> BTreeMap<&str, u8> {
    table
        .iter()
        .filter_map(|(row, out)| {
            let sign = out.parse::<SignSet>().ok()?.single()?;
            (sign != Sign::Zero).then_some((row.as_str(), (sign.value() + 1) as u8))
        })
        .collect()
}

/// The row (over the `kept` parents) that sample `i`'s actions take, as a table writes it.
fn row_of(data: &Samples, kept: &[usize], i: usize) -> String {
    let signs = data.tuple_signs(data.tuple[i]);
    let key: Vec<Sign> = kept.iter().map(|a| signs[*a]).collect();
    Sign::format_row(&key)
}

/// For an event, how often per second it happens under each row of a leaf that reads as one
/// event (one non-zero sign): the row's events over the time its samples span (the convention
/// of a hand-written model's event rates), with the rate's standard error (the rate over the
/// square root of the number of events) as its spread. Turning away from a wall may free the
/// bumper within a second where turning toward it takes several; both rows read "frees it".
fn event_rates(
    data: &Samples,
    target: usize,
    leaf: &Leaf,
    kept: &[usize],
    table: &[(String, String)],
) -> BTreeMap<String, RateSpec> {
    let wanted = moving_rows(table);
    // Per row: (samples, events, the sum of the event's rate, which is 1 / step at a step
    // with it).
    let mut by_row: BTreeMap<String, (u32, u32, f64)> = BTreeMap::new();
    for i in (0..data.len()).filter(|&i| in_leaf(data, leaf, i)) {
        let row = row_of(data, kept, i);
        let Some(&sign) = wanted.get(row.as_str()) else {
            continue;
        };
        let entry = by_row.entry(row).or_default();
        entry.0 += 1;
        if data.change[target][i] == sign {
            entry.1 += 1;
            entry.2 += f64::from(data.rate[target][i]);
        }
    }
    by_row
        .into_iter()
        .filter(|(_, (_, events, _))| *events > 0)
        .map(|(row, (n, events, sum))| {
            let per_s = sum / f64::from(n);
            let spec = RateSpec {
                per_s: round6(per_s),
                spread: round6(per_s / f64::from(events).sqrt()),
            };
            (row, spec)
        })
        .collect()
}

/// The typical rate of each row of a leaf that gives one non-zero sign: the median magnitude per
/// second of the changes with that sign among the leaf's samples in the row, and the median
/// absolute deviation from it as the spread.
fn rates(
    data: &Samples,
    target: usize,
    leaf: &Leaf,
    kept: &[usize],
    table: &[(String, String)],
) -> BTreeMap<String, RateSpec> {
    let mut by_row: BTreeMap<String, Vec<f32>> = BTreeMap::new();
    let wanted = moving_rows(table);
    if wanted.is_empty() {
        return BTreeMap::new();
    }
    for i in 0..data.len() {
        if !in_leaf(data, leaf, i) || data.jump[target][i] {
            continue;
        }
        let row = row_of(data, kept, i);
        if wanted.get(row.as_str()) == Some(&data.change[target][i]) {
            by_row.entry(row).or_default().push(data.rate[target][i]);
        }
    }
    by_row
        .into_iter()
        .map(|(row, mut values)| {
            let median = median_of(&mut values);
            let mut deviations: Vec<f32> = values.iter().map(|v| (v - median).abs()).collect();
            let spread = median_of(&mut deviations);
            (
                row,
                RateSpec {
                    per_s: round6(f64::from(median)),
                    spread: round6(f64::from(spread)),
                },
            )
        })
        .collect()
}

fn median_of(values: &mut [f32]) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f32::total_cmp);
    values[values.len() / 2]
}

/// Whether action `a` (index into the tuple) changes any leaf's output, ignoring unseen rows.
/// An action is dropped from the parents only when, in every leaf, the rows that differ only in
/// it read the same. A row never observed beside one that was keeps the action: nothing says
/// it does not matter there.
fn action_matters(
    data: &Samples,
    leaves: &[Leaf],
    a: usize,
    domain: SignSet,
    noise: f64,
    events: bool,
) -> bool {
    let tuples = data.tuples();
    leaves.iter().any(|leaf| {
        (0..tuples.count()).any(|t| {
            let outputs: Vec<Option<SignSet>> = Sign::ALL
                .into_iter()
                .filter(|s| domain.contains(*s))
                .map(|s| read_row(&leaf.visits[tuples.with_sign(t, a, s)], noise, events))
                .collect();
            let seen: Vec<SignSet> = outputs.iter().flatten().copied().collect();
            seen.windows(2).any(|w| w[0] != w[1])
                || (!seen.is_empty() && seen.len() < outputs.len())
        })
    })
}

fn relation(
    model: &Model,
    data: &Samples,
    target: usize,
    tree: &Tree,
    noise: f64,
    events: bool,
) -> (RelationSpec, RelationReport) {
    let name = |j: usize| model.name(data.observed[j]).to_owned();
    let kept: Vec<usize> = (0..data.actions.len())
        .filter(|a| {
            action_matters(
                data,
                &tree.leaves,
                *a,
                model.signs_of(data.actions[*a]),
                noise,
                events,
            )
        })
        .collect();
    let parents: Vec<String> = kept
        .iter()
        .map(|a| model.name(data.actions[*a]).to_owned())
        .collect();
    let mut n_unknown = 0;
    let mut n_ambiguous = 0;
    let mut regions = Vec::new();
    for leaf in &tree.leaves {
        // Rows over the kept parents: counts (and an event's stays) summed over the dropped
        // actions.
        let mut rows: BTreeMap<Vec<Sign>, ([u32; 3], [u32; 3])> = BTreeMap::new();
        for t in 0..data.n_tuples() as u32 {
            let signs = data.tuple_signs(t);
            // Only the signs each action can take make rows.
            if signs
                .iter()
                .zip(&data.actions)
                .any(|(s, a)| !model.signs_of(*a).contains(*s))
            {
                continue;
            }
            let key: Vec<Sign> = kept.iter().map(|a| signs[*a]).collect();
            let (counts, visits) = rows.entry(key).or_insert(([0; 3], [0; 3]));
            for y in 0..3 {
                counts[y] += leaf.counts[t as usize][y];
                visits[y] += leaf.visits[t as usize][y];
            }
        }
        let mut table = Vec::new();
        let mut evidence = BTreeMap::new();
        for (key, (counts, visits)) in &rows {
            let row = Sign::format_row(key);
            let total: u32 = counts.iter().sum();
            match read_row(visits, noise, events) {
                None => {
                    n_unknown += 1;
                    table.push((row, qcm_model::UNKNOWN.to_owned()));
                }
                Some(out) => {
                    if out.single().is_none() {
                        n_ambiguous += 1;
                    }
                    // Purity: the share of what the row was read from (samples, or an event's
                    // stays) that shows its sign.
                    let read: u32 = visits.iter().sum();
                    let agree: u32 = Sign::ALL
                        .iter()
                        .zip(visits)
                        .filter(|(s, _)| out.contains(**s))
                        .map(|(_, c)| *c)
                        .max()
                        .unwrap_or(0);
                    evidence.insert(
                        row.clone(),
                        Evidence {
                            support: u64::from(total),
                            purity: round3(f64::from(agree) / f64::from(read.max(1))),
                        },
                    );
                    table.push((row, out.to_string()));
                }
            }
        }
        // Conditions in the order a planner should pursue them: discrete ones first, those the
        // samples show are least often undone first (a latch before a grip that can slip), then
        // ranges on continuous values, which every motion moves, in the order of the splits.
        let mut bounds = leaf.bounds.clone();
        bounds.sort_by(|(a, x), (b, y)| {
            let rank = |j: usize, bound: &Bound| match bound {
                Bound::Signs(signs) => (0, exit_rate(data, j, *signs)),
                Bound::Range(..) => (1, 0.0),
            };
            let (ra, rb) = (rank(*a, x), rank(*b, y));
            ra.0.cmp(&rb.0).then(ra.1.total_cmp(&rb.1))
        });
        let when = bounds
            .iter()
            .map(|(j, bound)| {
                let condition = match bound {
                    Bound::Range(min, max) => ConditionSpec::In(round6(*min), round6(*max)),
                    Bound::Signs(signs) => ConditionSpec::Is(signs.to_string()),
                };
                (name(*j), condition)
            })
            .collect();
        // Where the table was seen, on the continuous variables the relation has landmarks on.
        let seen = leaf
            .seen
            .iter()
            .filter(|(j, _, _)| {
                model.var(data.observed[*j]).kind != VarKind::Discrete
                    && tree.landmarks.iter().any(|l| l.var == *j)
            })
            .map(|(j, min, max)| (name(*j), (round6(*min), round6(*max))))
            .collect();
        let rates = match model.var(data.observed[target]).kind {
            VarKind::State => rates(data, target, leaf, &kept, &table),
            VarKind::Discrete => event_rates(data, target, leaf, &kept, &table),
            _ => BTreeMap::new(),
        };
        // Where an event happened, on the same variables and the bearings they declare.
        let happened = if events {
            let mut vars: Vec<usize> = Vec::new();
            for l in &tree.landmarks {
                let id = data.observed[l.var];
                if model.var(id).kind == VarKind::Discrete {
                    continue;
                }
                let bearing = model
                    .var(id)
                    .bearing
                    .and_then(|b| data.observed.iter().position(|o| *o == b));
                for j in std::iter::once(l.var).chain(bearing) {
                    if !vars.contains(&j) {
                        vars.push(j);
                    }
                }
            }
            happened(data, target, leaf, &vars)
                .into_iter()
                .map(|(j, min, max)| (name(j), (round6(min), round6(max))))
                .collect()
        } else {
            BTreeMap::new()
        };
        regions.push(RegionSpec {
            when,
            table: TableSpec(table),
            evidence,
            seen,
            happened,
            rates,
        });
    }
    let mut contexts: Vec<String> = Vec::new();
    for l in &tree.landmarks {
        if !contexts.contains(&name(l.var)) {
            contexts.push(name(l.var));
        }
    }
    let landmarks = tree
        .landmarks
        .iter()
        .filter(|l| model.var(data.observed[l.var]).kind != VarKind::Discrete)
        .map(|l| LandmarkSpec {
            var: name(l.var),
            value: round6(l.value),
            // A border read through a noisy sensor is known no better than the noise: samples
            // within about twice its deviation of the border land on either side.
            error: round6(l.error.max(LANDMARK_NOISE_SIGMAS * data.noise[l.var])),
        })
        .collect();
    let target_name = format!("d_{}", name(target));
    let relation = RelationSpec {
        target: target_name.clone(),
        parents: parents.clone(),
        regions,
        otherwise: None,
        landmarks,
        doc: String::new(),
    };
    let report = RelationReport {
        target: target_name,
        parents,
        contexts,
        n_regions: tree.leaves.len(),
        n_unknown_rows: n_unknown,
        n_ambiguous_rows: n_ambiguous,
    };
    (relation, report)
}

/// A landmark's stated uncertainty is at least this many standard deviations of its variable's
/// sensor noise.
const LANDMARK_NOISE_SIGMAS: f64 = 2.0;

/// Rounds for a readable, stable file: landmarks to 1e-6.
fn round6(x: f64) -> f64 {
    if x.is_finite() {
        (x * 1e6).round() / 1e6
    } else {
        x
    }
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}
