//! Stage 4: the order passes run in, and the cycle that prevents one. Nodes are indices (the
//! graph's ids in sorted order); `successors[i]` lists the nodes linked from node `i`, once per
//! link.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

/// Kahn's algorithm with the smallest ready index first, so the order is deterministic and
/// follows node ids when nothing else decides. On a cycle, returns the nodes left over: those
/// on a cycle and those downstream of one.
pub(super) fn topological(successors: &[Vec<usize>]) -> Result<Vec<usize>, Vec<usize>> {
    let mut indegree = vec![0usize; successors.len()];
    for &j in successors.iter().flatten() {
        indegree[j] += 1;
    }
    let mut ready: BinaryHeap<Reverse<usize>> = indegree
        .iter()
        .enumerate()
        .filter(|(_, d)| **d == 0)
        .map(|(i, _)| Reverse(i))
        .collect();
    let mut order = Vec::with_capacity(successors.len());
    while let Some(Reverse(i)) = ready.pop() {
        order.push(i);
        for &j in &successors[i] {
            indegree[j] -= 1;
            if indegree[j] == 0 {
                ready.push(Reverse(j));
            }
        }
    }
    if order.len() == successors.len() {
        Ok(order)
    } else {
        Err((0..successors.len()).filter(|i| indegree[*i] > 0).collect())
    }
}

/// One cycle among the nodes Kahn could not order, as a closed walk `a, b, …, a` in the links'
/// direction, starting at its smallest node so the message is stable.
pub(super) fn find_cycle(successors: &[Vec<usize>], remaining: &[usize]) -> Vec<usize> {
    let in_rest: HashSet<usize> = remaining.iter().copied().collect();
    let Some(&start) = remaining.first() else {
        return Vec::new();
    };
    // A remaining node need not have a remaining successor (it may sit downstream of a
    // cycle), but it always has a remaining predecessor: walk predecessors.
    let mut preds: HashMap<usize, usize> = HashMap::new();
    for (i, succ) in successors.iter().enumerate() {
        if !in_rest.contains(&i) {
            continue;
        }
        for &j in succ {
            if in_rest.contains(&j) {
                preds.entry(j).or_insert(i);
            }
        }
    }
    let mut seen: HashMap<usize, usize> = HashMap::new();
    let mut walk = Vec::new();
    let mut at = start;
    while !seen.contains_key(&at) {
        seen.insert(at, walk.len());
        walk.push(at);
        match preds.get(&at) {
            Some(&p) => at = p,
            None => break,
        }
    }
    let from = seen.get(&at).copied().unwrap_or(0);
    let mut cycle: Vec<usize> = walk[from..].to_vec();
    cycle.reverse(); // predecessors were walked: reverse to follow the links' direction
    if let Some(min_pos) = cycle
        .iter()
        .enumerate()
        .min_by_key(|(_, v)| **v)
        .map(|(i, _)| i)
    {
        cycle.rotate_left(min_pos);
    }
    if let Some(&first) = cycle.first() {
        cycle.push(first);
    }
    cycle
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Successor lists of `n` nodes from `(from, to)` links.
    fn links(n: usize, pairs: &[(usize, usize)]) -> Vec<Vec<usize>> {
        let mut successors = vec![Vec::new(); n];
        for &(from, to) in pairs {
            successors[from].push(to);
        }
        successors
    }

    #[test]
    fn every_link_points_forward_in_the_order() {
        // A diamond 0 → {1, 2} → 3 entered backwards: 3 → 1, 3 → 2, 1 → 0, 2 → 0.
        let successors = links(4, &[(3, 1), (3, 2), (1, 0), (2, 0)]);
        let order = topological(&successors).expect("acyclic");
        assert_eq!(order, [3, 1, 2, 0]);
    }

    #[test]
    fn ties_go_to_the_smallest_index() {
        // 2 → 0 and nothing else: 1 and 2 are ready at once, 1 goes first; 0 waits for 2.
        let successors = links(3, &[(2, 0)]);
        assert_eq!(topological(&successors), Ok(vec![1, 2, 0]));
    }

    #[test]
    fn a_link_listed_twice_counts_twice() {
        // Two links 0 → 1 (two inputs of one node fed by one output).
        let successors = links(2, &[(0, 1), (0, 1)]);
        assert_eq!(topological(&successors), Ok(vec![0, 1]));
    }

    #[test]
    fn a_three_node_cycle_is_reported_as_exactly_that_cycle() {
        // 0 = d feeds the cycle a → b → c → a (1 → 2 → 3 → 1); c also feeds e = 4.
        let successors = links(5, &[(0, 1), (1, 2), (2, 3), (3, 1), (3, 4)]);
        let remaining = topological(&successors).expect_err("cyclic");
        // d is ordered; the cycle and e, downstream of it, are left over.
        assert_eq!(remaining, [1, 2, 3, 4]);
        assert_eq!(find_cycle(&successors, &remaining), [1, 2, 3, 1]);
    }

    #[test]
    fn a_node_downstream_of_the_cycle_is_not_part_of_it() {
        // e = 0 sorts first and hangs off the cycle 1 → 3 → 2 → 1.
        let successors = links(4, &[(1, 3), (3, 2), (2, 1), (2, 0)]);
        let remaining = topological(&successors).expect_err("cyclic");
        assert_eq!(remaining, [0, 1, 2, 3]);
        assert_eq!(find_cycle(&successors, &remaining), [1, 3, 2, 1]);
    }

    #[test]
    fn a_node_linked_to_itself_is_a_cycle_of_one() {
        let successors = links(2, &[(0, 1), (1, 1)]);
        let remaining = topological(&successors).expect_err("cyclic");
        assert_eq!(find_cycle(&successors, &remaining), [1, 1]);
    }
}
