//! Instantaneous dependencies: a value may be determined one way only, and instantaneous
//! relations must not form a cycle.

use crate::error::ModelErrorKind;
use crate::locate::Site;
use crate::model::{RelId, Relation, Variable};

use super::Problem;

/// A value set instantaneously cannot also be integrated from its own change: one problem per
/// such relation, at its site.
pub(super) fn determined_twice(
    variables: &[Variable],
    relations: &[Relation],
    sites: &[Site],
    relation_of: &[Option<RelId>],
) -> Vec<Problem> {
    relations
        .iter()
        .zip(sites)
        .filter_map(|(r, site)| {
            let var = &variables[r.target.0];
            let integrated = var.change.is_some_and(|c| relation_of[c.0].is_some());
            (var.is_observed() && integrated).then(|| {
                (
                    ModelErrorKind::DeterminedTwice {
                        name: var.name.clone(),
                    },
                    site.clone(),
                )
            })
        })
        .collect()
}

/// Finds a cycle among instantaneous dependencies: parent -> target and context -> target edges.
/// The integration of a change into its state is delayed, so `d_x -> x` is not an edge.
pub(super) fn find_cycle(
    variables: &[Variable],
    relations: &[Relation],
    sites: &[Site],
) -> Option<(String, Site)> {
    let n = variables.len();
    let mut edges: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (rel_idx, r) in relations.iter().enumerate() {
        for from in r.parents.iter().chain(r.context_vars().iter()) {
            edges[from.0].push((r.target.0, rel_idx));
        }
    }
    // 0 = unvisited, 1 = on the stack, 2 = done.
    let mut state = vec![0u8; n];
    let mut stack: Vec<usize> = Vec::new();
    fn dfs(
        v: usize,
        edges: &[Vec<(usize, usize)>],
        state: &mut [u8],
        stack: &mut Vec<usize>,
    ) -> Option<(Vec<usize>, usize)> {
        state[v] = 1;
        stack.push(v);
        for &(w, rel) in &edges[v] {
            if state[w] == 1 {
                let start = stack.iter().position(|&x| x == w).unwrap_or(0);
                let mut cycle = stack[start..].to_vec();
                cycle.push(w);
                return Some((cycle, rel));
            }
            if state[w] == 0
                && let Some(found) = dfs(w, edges, state, stack)
            {
                return Some(found);
            }
        }
        stack.pop();
        state[v] = 2;
        None
    }
    for v in 0..n {
        if state[v] == 0
            && let Some((cycle, rel)) = dfs(v, &edges, &mut state, &mut stack)
        {
            let path = cycle
                .iter()
                .map(|&i| variables[i].name.as_str())
                .collect::<Vec<_>>()
                .join(" -> ");
            return Some((path, sites[rel].clone()));
        }
    }
    None
}
