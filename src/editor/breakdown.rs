//! The rows of the operation breakdown, kept in place across renders: a pass whose node gets
//! muted keeps its row (shown muted) instead of jumping to the bottom, so the next click lands
//! where the eye expects.

use crate::compile::Plan;

#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub node: String,
    /// The pass label (`node` or `node/pass`).
    pub label: String,
    /// Index into the plan's passes; `None` for a muted node's row.
    pub pass: Option<usize>,
}

/// The rows for `plan`: its passes in order, with every muted node's rows from `previous`
/// put back after the row that preceded them there (muted nodes never seen before go last).
pub fn rows(previous: &[Row], plan: &Plan) -> Vec<Row> {
    let mut rows: Vec<Row> = plan
        .passes
        .iter()
        .enumerate()
        .map(|(i, p)| Row {
            node: p.node.clone(),
            label: p.label(),
            pass: Some(i),
        })
        .collect();
    let muted: Vec<&str> = plan
        .elided
        .iter()
        .filter(|e| e.reason == "muted")
        .map(|e| e.node.as_str())
        .collect();
    let mut placed = std::collections::BTreeSet::new();
    for (i, old) in previous.iter().enumerate() {
        if !muted.contains(&old.node.as_str()) {
            continue;
        }
        // After the nearest earlier row that is still shown.
        let at = previous[..i]
            .iter()
            .rev()
            .find_map(|before| rows.iter().position(|r| r.label == before.label))
            .map_or(0, |p| p + 1);
        rows.insert(
            at,
            Row {
                node: old.node.clone(),
                label: old.label.clone(),
                pass: None,
            },
        );
        placed.insert(old.node.clone());
    }
    for node in muted {
        if !placed.contains(node) {
            rows.push(Row {
                node: node.to_string(),
                label: node.to_string(),
                pass: None,
            });
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::{Elided, PassOp, PlanPass};

    fn plan(passes: &[&str], muted: &[&str]) -> Plan {
        Plan {
            passes: passes
                .iter()
                .map(|n| PlanPass {
                    node: n.to_string(),
                    kind: "k".into(),
                    pass: "main".into(),
                    op: PassOp::Image,
                    reads: Vec::new(),
                    writes: Vec::new(),
                    uniform: Vec::new(),
                    params: Default::default(),
                })
                .collect(),
            elided: muted
                .iter()
                .map(|n| Elided {
                    node: n.to_string(),
                    reason: "muted".into(),
                })
                .collect(),
            ..Plan::default()
        }
    }

    fn labels(rows: &[Row]) -> Vec<String> {
        rows.iter()
            .map(|r| match r.pass {
                Some(_) => r.label.clone(),
                None => format!("({})", r.label),
            })
            .collect()
    }

    #[test]
    fn a_muted_pass_keeps_its_row() {
        let first = rows(&[], &plan(&["a", "b", "c", "d"], &[]));
        let muted = rows(&first, &plan(&["a", "b", "d"], &["c"]));
        assert_eq!(labels(&muted), ["a", "b", "(c)", "d"]);
        // Muting the first one too, then unmuting both.
        let both = rows(&muted, &plan(&["b", "d"], &["a", "c"]));
        assert_eq!(labels(&both), ["(a)", "b", "(c)", "d"]);
        let back = rows(&both, &plan(&["a", "b", "c", "d"], &[]));
        assert_eq!(labels(&back), ["a", "b", "c", "d"]);
    }

    #[test]
    fn a_node_muted_in_the_file_goes_last() {
        let opened = rows(&[], &plan(&["a", "b"], &["z"]));
        assert_eq!(labels(&opened), ["a", "b", "(z)"]);
    }
}
