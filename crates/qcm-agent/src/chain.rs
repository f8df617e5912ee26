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

#[cfg(test)]
mod tests {
    use super::*;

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
