//! Second-order chains in a trace: a state whose rate of change is another state's value (a
//! position and its velocity), which the model declares as the first one's `derivative`.
//!
//! For every ordered pair of continuous states `(x, y)` (no angles), over the consecutive rows of
//! every episode, the learner compares the change of `x` per second with the mean of `y` over
//! the step. `y` is `x`'s derivative when the squared differences sum to less than
//! [`MAX_RESIDUAL`] of the squared changes of `x` (the rate explains more than 99% of them) over
//! at least [`MIN_STEPS`] steps where `x` moves. Of several such `y` the closest wins. A trace
//! without times (no `time_s` column) has no seconds to compare with, and declares none.

use qcm_model::{Model, VarId, VarKind};

use crate::trace::Trace;

/// The largest share of `x`'s squared change per second that the derivative may leave
/// unexplained.
pub const MAX_RESIDUAL: f64 = 0.01;

/// The fewest steps, where `x` moves, that a derivative is judged on.
pub const MIN_STEPS: usize = 100;

/// For each continuous state of `model` with a column in `trace`, the state whose value its
/// rate of change is, when the trace shows one (see the module's criterion).
pub(crate) fn derivatives(model: &Model, trace: &Trace) -> Vec<(VarId, VarId)> {
    let Some(step_s) = trace.step_s.filter(|s| s.is_finite() && *s > 0.0) else {
        return Vec::new();
    };
    let states: Vec<(VarId, usize)> = model
        .observed()
        .filter(|id| {
            let var = model.var(*id);
            var.kind == VarKind::State && !var.angle
        })
        .filter_map(|id| trace.column(model.name(id)).map(|c| (id, c)))
        .collect();
    let mut found = Vec::new();
    for &(x, cx) in &states {
        // The steps where `x` moves, with its change per second: read once for every `y`.
        let moving: Vec<(f64, &[Vec<f64>])> = trace
            .episodes
            .iter()
            .flat_map(|e| e.windows(2))
            .map(|rows| ((rows[1][cx] - rows[0][cx]) / step_s, rows))
            .filter(|(rate, _)| *rate != 0.0)
            .collect();
        if moving.len() < MIN_STEPS {
            continue;
        }
        let moved: f64 = moving.iter().map(|(rate, _)| rate * rate).sum();
        let best = states
            .iter()
            .filter(|(y, _)| *y != x)
            .filter_map(|&(y, cy)| {
                let residual: f64 = moving
                    .iter()
                    .map(|(rate, rows)| rate - (rows[0][cy] + rows[1][cy]) / 2.0)
                    .map(|miss| miss * miss)
                    .sum();
                let share = residual / moved;
                (share < MAX_RESIDUAL).then_some((y, share))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((y, _)) = best {
            found.push((x, y));
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        let text = r#"(name: "cart", actions: [(name: "push")],
            states: [(name: "pos"), (name: "vel"), (name: "other")])"#;
        match qcm_model::load_str(text, "cart.ron") {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        }
    }

    /// A cart pushed back and forth, recorded every 0.1 s, with a third value that merely
    /// correlates with its velocity (twice it).
    fn trace(noise: f64) -> Trace {
        let mut trace = Trace::new(vec![
            "push".into(),
            "pos".into(),
            "vel".into(),
            "other".into(),
        ]);
        trace.step_s = Some(0.1);
        let (mut pos, mut vel) = (0.0f64, 0.0f64);
        for k in 0..400u32 {
            if k % 100 == 0 {
                trace.start_episode();
            }
            let push = if (k / 15) % 2 == 0 { 1.0 } else { -1.0 };
            let wobble = noise * f64::from(k % 7) / 7.0;
            trace.push(vec![push, pos + wobble, vel, 2.0 * vel]);
            vel += 0.1 * push;
            pos += vel * 0.1;
        }
        trace
    }

    #[test]
    fn a_position_declares_its_velocity_and_nothing_else_is_declared() {
        let m = model();
        let found = derivatives(&m, &trace(0.0));
        let id = |n| m.id(n).unwrap_or_else(|| panic!("{n}"));
        assert_eq!(found, vec![(id("pos"), id("vel"))]);
    }

    #[test]
    fn a_position_too_noisy_for_its_velocity_declares_none() {
        let m = model();
        assert_eq!(derivatives(&m, &trace(0.05)), vec![]);
    }

    #[test]
    fn a_trace_without_times_declares_none() {
        let m = model();
        let mut t = trace(0.0);
        t.step_s = None;
        assert_eq!(derivatives(&m, &t), vec![]);
    }
}
