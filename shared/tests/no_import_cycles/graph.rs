//! The module graph of the crate targets, and its elementary cycles.
use crate::parse::parse;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// Stop listing after this many cycles (a badly tangled graph has
/// exponentially many).
pub(crate) const MAX_CYCLES: usize = 500;

/// One crate target: its label and its module files.
pub(crate) struct Target {
    /// `agv_shared`, `agv (bin)`.
    pub(crate) label: String,
    pub(crate) files: Vec<SourceFile>,
}

pub(crate) struct SourceFile {
    /// Module path within the crate; empty for the crate root.
    pub(crate) module: Vec<String>,
    /// Where it is, for messages.
    pub(crate) display: String,
    pub(crate) text: String,
}

/// Module graph over every target's files: node `label::module`.
#[derive(Debug, Default)]
pub(crate) struct Graph {
    pub(crate) nodes: BTreeSet<String>,
    /// Edge -> where it is made (the first place).
    pub(crate) edges: BTreeMap<(String, String), String>,
}

fn node_name(label: &str, module: &[String]) -> String {
    if module.is_empty() {
        label.to_owned()
    } else {
        format!("{label}::{}", module.join("::"))
    }
}

/// The file module a path written in `file` (inside inline `scope`) names,
/// if it is one of `modules`.
pub(crate) fn resolve(
    modules: &BTreeSet<Vec<String>>,
    file: &[String],
    scope: &[String],
    path: &[String],
) -> Option<Vec<String>> {
    let mut here: Vec<String> = file.iter().chain(scope).cloned().collect();
    let mut rest = path;
    let absolute = match rest.first().map(String::as_str) {
        Some("crate") => {
            rest = &rest[1..];
            Vec::new()
        }
        Some("super") => {
            while rest.first().is_some_and(|s| s == "super") {
                here.pop()?;
                rest = &rest[1..];
            }
            here
        }
        Some("self") => {
            rest = &rest[1..];
            here
        }
        Some(first) => {
            // A bare name: a child module of where it is written, else
            // another crate or an item in scope.
            let mut child = here.clone();
            child.push(first.to_owned());
            if !modules.contains(&child) {
                return None;
            }
            here
        }
        None => return None,
    };
    let mut full = absolute;
    full.extend(rest.iter().cloned());
    (0..=full.len())
        .rev()
        .map(|n| full[..n].to_vec())
        .find(|m| modules.contains(m))
}

pub(crate) fn build_graph(targets: &[Target]) -> Graph {
    let mut graph = Graph::default();
    for target in targets {
        let modules: BTreeSet<Vec<String>> =
            target.files.iter().map(|f| f.module.clone()).collect();
        for file in &target.files {
            let from = node_name(&target.label, &file.module);
            graph.nodes.insert(from.clone());
            for r in parse(&file.text).refs {
                let Some(to) = resolve(&modules, &file.module, &r.scope, &r.path) else {
                    continue;
                };
                if to == file.module {
                    continue;
                }
                let to = node_name(&target.label, &to);
                graph.edges.entry((from.clone(), to)).or_insert_with(|| {
                    format!("{}:{}: {}", file.display, r.line, r.path.join("::"))
                });
            }
        }
    }
    graph
}

/// Every elementary cycle (Johnson's algorithm), each starting at its least
/// node, at most `max` of them; and whether there were more.
pub(crate) fn find_cycles(graph: &Graph, max: usize) -> (Vec<Vec<String>>, bool) {
    let names: Vec<&String> = graph.nodes.iter().collect();
    let index: BTreeMap<&String, usize> = names.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let n = names.len();
    let mut adj = vec![Vec::new(); n];
    for (a, b) in graph.edges.keys() {
        if let (Some(&a), Some(&b)) = (index.get(a), index.get(b)) {
            adj[a].push(b);
        }
    }
    let mut johnson = Johnson {
        adj: &adj,
        allowed: vec![false; n],
        blocked: vec![false; n],
        blocked_by: vec![BTreeSet::new(); n],
        stack: Vec::new(),
        start: 0,
        found: Vec::new(),
        max,
    };
    for s in 0..n {
        let component = component_of(&adj, s);
        if component.len() < 2 {
            continue;
        }
        for v in 0..n {
            johnson.allowed[v] = component.contains(&v);
            johnson.blocked[v] = false;
            johnson.blocked_by[v].clear();
        }
        johnson.start = s;
        johnson.circuit(s);
        if johnson.found.len() >= max {
            break;
        }
    }
    let more = johnson.found.len() >= max;
    let cycles = johnson
        .found
        .into_iter()
        .map(|c| c.into_iter().map(|i| names[i].clone()).collect())
        .collect();
    (cycles, more)
}

/// The strongly connected component of `s` among the nodes `>= s`.
fn component_of(adj: &[Vec<usize>], s: usize) -> BTreeSet<usize> {
    let reach = |forward: bool| {
        let mut seen = BTreeSet::from([s]);
        let mut todo = vec![s];
        while let Some(v) = todo.pop() {
            let next: Vec<usize> = if forward {
                adj[v].clone()
            } else {
                (0..adj.len()).filter(|&u| adj[u].contains(&v)).collect()
            };
            for w in next {
                if w >= s && seen.insert(w) {
                    todo.push(w);
                }
            }
        }
        seen
    };
    let forward = reach(true);
    reach(false).intersection(&forward).copied().collect()
}

struct Johnson<'a> {
    adj: &'a [Vec<usize>],
    allowed: Vec<bool>,
    blocked: Vec<bool>,
    blocked_by: Vec<BTreeSet<usize>>,
    stack: Vec<usize>,
    start: usize,
    found: Vec<Vec<usize>>,
    max: usize,
}

impl Johnson<'_> {
    fn circuit(&mut self, v: usize) -> bool {
        let mut closed = false;
        self.stack.push(v);
        self.blocked[v] = true;
        for &w in &self.adj[v] {
            if !self.allowed[w] || self.found.len() >= self.max {
                continue;
            }
            if w == self.start {
                let mut cycle = self.stack.clone();
                cycle.push(self.start);
                self.found.push(cycle);
                closed = true;
            } else if !self.blocked[w] && self.circuit(w) {
                closed = true;
            }
        }
        if closed {
            self.unblock(v);
        } else {
            for &w in &self.adj[v] {
                if self.allowed[w] {
                    self.blocked_by[w].insert(v);
                }
            }
        }
        self.stack.pop();
        closed
    }

    fn unblock(&mut self, u: usize) {
        self.blocked[u] = false;
        for w in std::mem::take(&mut self.blocked_by[u]) {
            if self.blocked[w] {
                self.unblock(w);
            }
        }
    }
}

/// The cycles and the edges on them, for the failure message.
pub(crate) fn report(graph: &Graph, cycles: &[Vec<String>], more: bool) -> String {
    let mut out = format!(
        "{}{} import cycle(s) among module files:\n",
        cycles.len(),
        if more { "+" } else { "" }
    );
    let mut on_cycles = BTreeSet::new();
    for cycle in cycles {
        let _ = writeln!(out, "  {}", cycle.join(" -> "));
        for pair in cycle.windows(2) {
            on_cycles.insert((pair[0].clone(), pair[1].clone()));
        }
    }
    if more {
        let _ = writeln!(out, "  ... listing stopped at {MAX_CYCLES}");
    }
    out.push_str("edges on these cycles, each with the first place that makes it:\n");
    for edge in &on_cycles {
        let at = graph.edges.get(edge).map_or("?", String::as_str);
        let _ = writeln!(out, "  {} -> {}  ({at})", edge.0, edge.1);
    }
    out
}
