//! The causal graph as Graphviz DOT, drawn like the paper's Figs. 1 and 3.

use std::collections::BTreeMap;
use std::fmt::Write;

use crate::model::{Model, VarKind};

impl Model {
    /// The causal graph in DOT: solid edges for qualitative functions, dashed for contexts, and
    /// bold edges from a change to the variable it integrates into. Variables of one template
    /// instance (one Pole Coordinate Graph) are drawn in one cluster.
    pub fn to_dot(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "digraph \"{}\" {{", escape(&self.name));
        let _ = writeln!(out, "  rankdir=LR;\n  node [fontname=\"Helvetica\"];");
        let mut cluster_of: BTreeMap<usize, &str> = BTreeMap::new();
        for r in &self.relations {
            if let Some(instance) = &r.instance {
                cluster_of.insert(r.target.0, instance);
                if let VarKind::Change { of } = self.var(r.target).kind {
                    cluster_of.insert(of.0, instance);
                }
            }
        }
        let node = |id: usize| {
            let v = &self.variables[id];
            let shape = match v.kind {
                VarKind::Action => "box, style=filled, fillcolor=\"#ffe8b0\"",
                VarKind::State => "ellipse",
                VarKind::Discrete => "octagon",
                VarKind::Change { .. } => "ellipse, style=dotted",
            };
            format!("\"{}\" [shape={shape}];", escape(&v.name))
        };
        let mut clusters: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for id in 0..self.variables.len() {
            match cluster_of.get(&id) {
                Some(c) => clusters.entry(c).or_default().push(id),
                None => {
                    let _ = writeln!(out, "  {}", node(id));
                }
            }
        }
        for (idx, (name, ids)) in clusters.iter().enumerate() {
            let _ = writeln!(
                out,
                "  subgraph cluster_{idx} {{\n    label=\"{}\"; style=rounded;",
                escape(name)
            );
            for id in ids {
                let _ = writeln!(out, "    {}", node(*id));
            }
            let _ = writeln!(out, "  }}");
        }
        for r in &self.relations {
            let target = escape(self.name(r.target));
            for p in &r.parents {
                let _ = writeln!(out, "  \"{}\" -> \"{target}\";", escape(self.name(*p)));
            }
            for c in r.context_vars() {
                let _ = writeln!(
                    out,
                    "  \"{}\" -> \"{target}\" [style=dashed];",
                    escape(self.name(c))
                );
            }
        }
        for v in &self.variables {
            if let VarKind::Change { of } = v.kind
                && self.relation_of[self.by_name[&v.name].0].is_some()
            {
                let _ = writeln!(
                    out,
                    "  \"{}\" -> \"{}\" [style=bold];",
                    escape(&v.name),
                    escape(self.name(of))
                );
            }
        }
        out.push_str("}\n");
        out
    }
}

fn escape(text: &str) -> String {
    text.replace('\\', "\\\\").replace('"', "\\\"")
}
