//! The subgoal chain of a run: one entry per change of the active subgoal or its actions, and the
//! paper's reading of it, corrections folded in.

use qcm_algebra::Sign;
use qcm_plan::Target;

/// One action variable and the sign chosen for it, such as `drive = -`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ActionSign {
    /// The action variable's name.
    pub action: String,
    /// The sign chosen for it.
    pub sign: Sign,
}

/// One entry of the subgoal chain: a change of the active subgoal or of its action. It holds
/// what happened, typed; the text (`RangedGoal(dist_red -> [0.16, 0.24])`, `drive = 0`) is
/// rendered where it is shown.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainEntry {
    /// The step at which it became active.
    pub step: u64,
    /// The variable of the active subgoal.
    pub var: String,
    /// What the active subgoal asks of `var` (the last one, when a tighter target on the same
    /// variable followed a range with the same actions).
    pub target: Target,
    /// The actions chosen, one per action variable that was given a sign, in the world's order.
    pub actions: Vec<ActionSign>,
    /// The proposal's chain read as plain language.
    pub says: String,
    /// Corrections folded into this entry: short stretches on another subgoal after which
    /// this one came back (see [`fold_corrections`]); 0 in a chain as it happened.
    pub corrections: u32,
}

/// A chain folded for reading ([`fold_corrections`]), and where each entry of the chain as it
/// happened went.
#[derive(Debug, Clone, PartialEq)]
pub struct FoldedChain {
    /// The chain as the paper lists it, corrections folded in.
    pub entries: Vec<ChainEntry>,
    /// For each entry of the chain as it happened, the index of the folded entry that holds it.
    pub entry_of: Vec<usize>,
}

/// The chain as the paper lists it: an entry that comes back right after another one (`A B A`)
/// absorbs the one between when that one is about another variable and held for fewer steps
/// than it did: a correction made while working on it (re-facing a bearing that drifted, freeing
/// a bumper), which it counts. The same variable driven the other way in between (a swing's
/// half-period) is not a correction: it stays an entry.
pub fn fold_corrections(full: &[ChainEntry]) -> FoldedChain {
    // Steps each entry of `full` was active (the last one: until the run ended, unknown here).
    let held: Vec<u64> = (0..full.len())
        .map(|i| {
            full.get(i + 1)
                .map_or(1, |next| next.step.saturating_sub(full[i].step))
        })
        .collect();
    // Each folded entry with the steps it held, corrections included.
    let mut folded: Vec<(ChainEntry, u64)> = Vec::new();
    let mut map = Vec::with_capacity(full.len());
    let same = |a: &ChainEntry, b: &ChainEntry| a.var == b.var && a.actions == b.actions;
    for (entry, &steps) in full.iter().zip(&held) {
        let n = folded.len();
        if n >= 2
            && same(&folded[n - 2].0, entry)
            && folded[n - 1].0.var != entry.var
            && folded[n - 1].1 < folded[n - 2].1
        {
            let Some((between, between_steps)) = folded.pop() else {
                continue;
            };
            let back = &mut folded[n - 2];
            back.0.corrections += between.corrections + 1;
            back.0.target = entry.target;
            back.1 += between_steps + steps;
            // What pointed at the folded entry now points at the one that absorbed it.
            for slot in map.iter_mut().filter(|i| **i == n - 1) {
                *slot = n - 2;
            }
            map.push(n - 2);
        } else {
            map.push(n);
            folded.push((entry.clone(), steps));
        }
    }
    FoldedChain {
        entries: folded.into_iter().map(|(entry, _)| entry).collect(),
        entry_of: map,
    }
}

/// What the last `share` of a run's steps worked on: each distinct subgoal variable of the chain
/// as it happened (`full`, of a run of `steps` steps), with the share of those steps it was
/// active and the actions it was worked on with (`action = sign`, each once, in the order they
/// came), most first (ties by name). A run that ends in a loop between a few subgoals (turning
/// to face, pressing the bumper, turning free) shows them all.
pub fn worked_on(full: &[ChainEntry], steps: u64, share: f64) -> Vec<(String, f64, Vec<String>)> {
    let from = steps.saturating_sub((steps as f64 * share.clamp(0.0, 1.0)).round() as u64);
    let tail = steps.saturating_sub(from).max(1) as f64;
    let mut out: Vec<(String, f64, Vec<String>)> = Vec::new();
    for (i, entry) in full.iter().enumerate() {
        let end = full.get(i + 1).map_or(steps, |next| next.step).min(steps);
        let held = end.saturating_sub(entry.step.max(from));
        if held == 0 {
            continue;
        }
        let actions = entry
            .actions
            .iter()
            .map(|a| format!("{} = {}", a.action, a.sign));
        let at = match out.iter().position(|(var, _, _)| *var == entry.var) {
            Some(at) => at,
            None => {
                out.push((entry.var.clone(), 0.0, Vec::new()));
                out.len() - 1
            }
        };
        let (_, s, seen) = &mut out[at];
        *s += held as f64 / tail;
        for action in actions {
            if !seen.contains(&action) {
                seen.push(action);
            }
        }
    }
    out.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_ending_in_a_loop_worked_on_both_of_its_subgoals() {
        let full = [
            entry(0, "dist", Sign::Zero),
            entry(60, "bumper", Sign::Minus),
            entry(61, "bearing", Sign::Plus),
            entry(62, "bumper", Sign::Minus),
            entry(63, "bearing", Sign::Plus),
            entry(64, "bumper", Sign::Minus),
            entry(65, "bearing", Sign::Plus),
        ];
        let tail = worked_on(&full, 66, 0.09);
        let actions = |a: &str| vec![a.to_owned()];
        assert_eq!(
            tail,
            vec![
                ("bearing".to_owned(), 0.5, actions("a = +")),
                ("bumper".to_owned(), 0.5, actions("a = -")),
            ]
        );
        let all = worked_on(&full, 66, 1.0);
        assert_eq!((all[0].0.as_str(), &all[0].2), ("dist", &actions("a = 0")));
        assert!((all[0].1 - 60.0 / 66.0).abs() < 1e-12);
        assert!(worked_on(&[], 0, 0.3).is_empty());
        // The same variable driven both ways is one subgoal worked on both ways.
        let both = [entry(0, "vel", Sign::Plus), entry(5, "vel", Sign::Minus)];
        assert_eq!(
            worked_on(&both, 10, 1.0),
            vec![(
                "vel".to_owned(),
                1.0,
                vec!["a = +".to_owned(), "a = -".to_owned()]
            )]
        );
    }

    fn entry(step: u64, var: &str, sign: Sign) -> ChainEntry {
        ChainEntry {
            step,
            var: var.to_owned(),
            target: Target::Sign(sign),
            actions: vec![ActionSign {
                action: "a".to_owned(),
                sign,
            }],
            says: String::new(),
            corrections: 0,
        }
    }

    #[test]
    fn a_short_stretch_on_another_variable_is_a_correction() {
        let full = [
            entry(0, "dist", Sign::Zero),
            entry(50, "bearing", Sign::Minus),
            entry(53, "dist", Sign::Zero),
        ];
        let folded = fold_corrections(&full);
        assert_eq!(folded.entries.len(), 1);
        assert_eq!(folded.entries[0].corrections, 1);
        assert_eq!(folded.entry_of, vec![0, 0, 0]);
    }

    #[test]
    fn the_same_variable_driven_the_other_way_between_stays_an_entry() {
        let full = [
            entry(0, "vel", Sign::Plus),
            entry(40, "vel", Sign::Minus),
            entry(62, "vel", Sign::Plus),
        ];
        let folded = fold_corrections(&full);
        assert_eq!(folded.entries.len(), 3);
        assert_eq!(folded.entry_of, vec![0, 1, 2]);
    }
}
