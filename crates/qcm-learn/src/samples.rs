//! From a trace to samples: the context at each step, the actions taken, and the sign of the
//! change of every observed variable to the next step.

use qcm_algebra::{Sign, SignTuples};
use qcm_model::{Model, VarId, VarKind, wrap_deg};

use crate::LearnError;
use crate::trace::Trace;

/// The samples of a trace, column by column.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    /// The observed variables (states and discretes), in model order.
    pub observed: Vec<VarId>,
    /// The action variables, in model order.
    pub actions: Vec<VarId>,
    /// `context[j][i]`: value of observed variable `j` at sample `i`.
    pub context: Vec<Vec<f64>>,
    /// `tuple[i]`: the actions' signs at sample `i`, as a base-3 index (first action most
    /// significant, `-` = 0, `0` = 1, `+` = 2).
    pub tuple: Vec<u32>,
    /// `change[j][i]`: sign of the change of observed variable `j` from sample `i` to the next
    /// step, as 0 (`-`), 1 (`0`), 2 (`+`).
    pub change: Vec<Vec<u8>>,
    /// `rate[j][i]`: magnitude of that change per second (per row when the trace's step is
    /// not known), for the typical rates of learned rows.
    pub rate: Vec<Vec<f32>>,
    /// `repeat[i]`: sample `i` is the previous sample of its episode again (the same context,
    /// actions and change signs, as when the world holds the agent still). A repeat is no new
    /// evidence about where behaviours change: the tree counts it once.
    pub repeat: Vec<bool>,
    /// `jump[j][i]`: observed variable `j` jumps from sample `i` to the next: a discrete
    /// variable changes there (an event: a grip, a press) and `j` changes by more than it ever
    /// does at a step without one. Such a change is the event's doing (a gripped object snaps
    /// into the gripper), not the actions' flow, so `j`'s relation leaves it out; a change the
    /// flow could have made stays (a carried object that the wall stops where it is dropped).
    pub jump: Vec<Vec<bool>>,
    /// `episode[i]`: the episode sample `i` belongs to, counted from 0.
    pub episode: Vec<u32>,
    /// Episodes in the trace.
    pub n_episodes: usize,
    /// `noise[j]`: the standard deviation of observed variable `j`'s sensor noise, estimated
    /// from the spread of its second differences while the actions stay the same (0 for a
    /// discrete variable, and about 0 for an exact sensor). The estimate assumes a value that
    /// moves smoothly from step to step, as a robot's do; a trace of unrelated one-step
    /// episodes has no second differences and reads as exact.
    pub noise: Vec<f64>,
}

impl Samples {
    /// Samples in total.
    pub fn len(&self) -> usize {
        self.tuple.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.tuple.is_empty()
    }

    /// Number of distinct action tuples (3 to the number of actions).
    pub fn n_tuples(&self) -> usize {
        self.tuples().count()
    }

    /// The action tuples, numbered as [`Samples::tuple`] holds them.
    pub fn tuples(&self) -> SignTuples {
        SignTuples::new(self.actions.len())
    }

    /// The signs of a tuple index.
    pub fn tuple_signs(&self, tuple: u32) -> Vec<Sign> {
        self.tuples().tuple(tuple as usize)
    }
}

/// Builds samples: one per pair of consecutive rows of an episode.
///
/// A change within `deadband` (in the variable's units per step) counts as zero; an angle's
/// change is taken the short way round. Discrete variables change by whole signs, so their
/// deadband is one half.
///
/// `window` is for noisy sensors: with `window > 1`, the change of a continuous value at a row
/// is the least-squares slope of its readings (per step) over up to `window` steps around it (as
/// centred as can be), as far as the actions stay the same and the episode lasts (at least the
/// next row). A sensor whose noise is larger than what the value moves in one step gives changes
/// of random sign step by step; over a window the motion adds up and the noise averages out (the
/// slope's error falls as `window^-1.5`). A slope within twice its standard error counts as zero,
/// the sensor's noise estimated from the data (the spread of second differences while the
/// actions stay the same). With `window = 1` (or 0) it is the plain difference to the next row.
/// Discrete values (events) are always read step by step.
pub fn samples(
    model: &Model,
    trace: &Trace,
    deadband: f64,
    window: usize,
) -> Result<Samples, LearnError> {
    let column = |id: VarId| {
        trace
            .column(model.name(id))
            .ok_or_else(|| LearnError::MissingColumn {
                name: model.name(id).to_owned(),
            })
    };
    let observed: Vec<VarId> = model.observed().collect();
    let actions: Vec<VarId> = model.actions().collect();
    let obs_cols: Vec<usize> = observed
        .iter()
        .map(|id| column(*id))
        .collect::<Result<_, _>>()?;
    let act_cols: Vec<usize> = actions
        .iter()
        .map(|id| column(*id))
        .collect::<Result<_, _>>()?;
    let mut out = Samples {
        context: vec![Vec::new(); observed.len()],
        change: vec![Vec::new(); observed.len()],
        rate: vec![Vec::new(); observed.len()],
        tuple: Vec::new(),
        repeat: Vec::new(),
        jump: Vec::new(),
        episode: Vec::new(),
        noise: Vec::new(),
        observed,
        actions,
        n_episodes: trace.episodes.len(),
    };
    let step_s = trace.step_s.filter(|s| *s > 0.0).unwrap_or(1.0);
    let tuple_of = |row: &[f64]| SignTuples::number(act_cols.iter().map(|&c| Sign::of(row[c])));
    // Each continuous value's sensor noise: the band within which a slope is zero, and the
    // least uncertainty of a landmark on it.
    out.noise = obs_cols
        .iter()
        .zip(&out.observed)
        .map(|(&c, &id)| {
            let var = model.var(id);
            if var.kind == VarKind::Discrete {
                0.0
            } else {
                noise_sigma(trace, c, var.angle, &tuple_of)
            }
        })
        .collect();
    for (e, episode) in trace.episodes.iter().enumerate() {
        let first = out.tuple.len();
        for (k, pair) in episode.windows(2).enumerate() {
            let (now, next) = (&pair[0], &pair[1]);
            let tuple = tuple_of(now);
            // The rows the change is read over: up to `window` steps around this one, as
            // centred as the actions allow (while they stay the same).
            let (back, span) = if window > 1 {
                let end = (k + window).min(episode.len() - 1);
                let ahead = 1
                    + (k + 1..end)
                        .take_while(|&r| tuple_of(&episode[r]) == tuple)
                        .count();
                let behind = (k.saturating_sub(window)..k)
                    .rev()
                    .take_while(|&r| tuple_of(&episode[r]) == tuple)
                    .count();
                let forward = ahead.min((window / 2).max(window - behind.min(window)));
                let back = behind.min(window - forward);
                (back, back + forward)
            } else {
                (0, 1)
            };
            out.tuple.push(tuple as u32);
            for (j, (&c, &id)) in obs_cols.iter().zip(&out.observed).enumerate() {
                let var = model.var(id);
                let mut delta = next[c] - now[c];
                if var.angle {
                    delta = wrap_deg(delta);
                }
                if span > 1 && var.kind != VarKind::Discrete {
                    delta = slope(&episode[k - back..=k - back + span], c, var.angle);
                }
                let band = if var.kind == VarKind::Discrete {
                    0.5
                } else if span > 1 {
                    // A slope within twice its standard error is no change.
                    deadband.max(2.0 * out.noise[j] * slope_error(span))
                } else {
                    deadband
                };
                out.context[j].push(now[c]);
                out.change[j].push((Sign::of_with_deadband(delta, band).value() + 1) as u8);
                out.rate[j].push((delta.abs() / step_s) as f32);
            }
            let i = out.tuple.len() - 1;
            let repeat = i > first
                && out.tuple[i] == out.tuple[i - 1]
                && (0..out.observed.len()).all(|j| {
                    out.context[j][i] == out.context[j][i - 1]
                        && out.change[j][i] == out.change[j][i - 1]
                });
            out.repeat.push(repeat);
            out.episode.push(e as u32);
        }
    }
    let event: Vec<bool> = (0..out.len())
        .map(|i| {
            out.observed
                .iter()
                .enumerate()
                .any(|(j, id)| model.var(*id).kind == VarKind::Discrete && out.change[j][i] != 1)
        })
        .collect();
    out.jump = out
        .rate
        .iter()
        .map(|rates| {
            let flow_max = rates
                .iter()
                .zip(&event)
                .filter(|(_, e)| !**e)
                .fold(0.0f32, |m, (r, _)| m.max(*r));
            rates
                .iter()
                .zip(&event)
                .map(|(r, e)| *e && *r > flow_max)
                .collect()
        })
        .collect();
    Ok(out)
}

/// The least-squares slope per row of column `c` over `rows` (an angle unwrapped along the way).
fn slope(rows: &[Vec<f64>], c: usize, angle: bool) -> f64 {
    let mut value = rows[0][c];
    let mut values = Vec::with_capacity(rows.len());
    values.push(value);
    for pair in rows.windows(2) {
        let mut step = pair[1][c] - pair[0][c];
        if angle {
            step = wrap_deg(step);
        }
        value += step;
        values.push(value);
    }
    let n = values.len() as f64;
    let mean_t = (n - 1.0) / 2.0;
    let mean_x = values.iter().sum::<f64>() / n;
    let (mut num, mut den) = (0.0, 0.0);
    for (t, x) in values.iter().enumerate() {
        let dt = t as f64 - mean_t;
        num += dt * (x - mean_x);
        den += dt * dt;
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// The standard error of a least-squares slope over `span + 1` equally spaced readings, per unit
/// of the readings' noise: `1 / sqrt(Σ (t - t̄)²)`.
fn slope_error(span: usize) -> f64 {
    let n = span as f64 + 1.0;
    (12.0 / (n * (n * n - 1.0))).sqrt()
}

/// A robust estimate of a column's sensor noise: the median absolute second difference over
/// rows whose actions stay the same (a smooth motion has almost none), scaled to a standard
/// deviation (`1.4826 / sqrt(6)` for independent Gaussian noise).
fn noise_sigma(trace: &Trace, c: usize, angle: bool, tuple_of: &impl Fn(&[f64]) -> usize) -> f64 {
    let step = |a: f64, b: f64| if angle { wrap_deg(b - a) } else { b - a };
    let mut second: Vec<f64> = trace
        .episodes
        .iter()
        .flat_map(|episode| episode.windows(3))
        .filter(|w| tuple_of(&w[0]) == tuple_of(&w[1]))
        .map(|w| (step(w[1][c], w[2][c]) - step(w[0][c], w[1][c])).abs())
        .collect();
    if second.is_empty() {
        return 0.0;
    }
    let mid = second.len() / 2;
    let (_, median, _) = second.select_nth_unstable_by(mid, f64::total_cmp);
    1.4826 * *median / 6f64.sqrt()
}
