//! Stage 5: pooling. Targets with disjoint lifetimes and equal descriptions share one pooled
//! texture (wgpu has no memory aliasing, so the unit of reuse is the whole texture).

use super::plan::{Resource, Slot};
use crate::registry::TargetFormat;
use std::collections::BTreeMap;

/// Linear scan over `pass_count` passes: a resource takes a free slot of its description when
/// one is free, else a new one; it frees its slot after its last read. Outputs of a pass are
/// placed before that pass's inputs are freed, so a pass never writes what it reads. A
/// resource whose `last_pass` is `pass_count` (a requested output) is never freed. Sets each
/// resource's `slot` and returns the slots.
pub(super) fn assign(resources: &mut [Resource], pass_count: usize) -> Vec<Slot> {
    let mut slots: Vec<Slot> = Vec::new();
    let mut free: BTreeMap<(TargetFormat, u32, u32), Vec<usize>> = BTreeMap::new();
    let mut by_first: Vec<Vec<usize>> = vec![Vec::new(); pass_count + 1];
    let mut by_last: Vec<Vec<usize>> = vec![Vec::new(); pass_count + 1];
    for (r, res) in resources.iter().enumerate() {
        by_first[res.first_pass].push(r);
        by_last[res.last_pass.min(pass_count)].push(r);
    }
    for p in 0..=pass_count {
        for &r in &by_first[p] {
            let res = &resources[r];
            let key = (res.format, res.width, res.height);
            let slot = match free.get_mut(&key).and_then(|v| v.pop()) {
                Some(s) => s,
                None => {
                    slots.push(Slot {
                        format: res.format,
                        width: res.width,
                        height: res.height,
                        bytes: res.bytes(),
                    });
                    slots.len() - 1
                }
            };
            resources[r].slot = slot;
        }
        if p == pass_count {
            break;
        }
        for &r in &by_last[p] {
            let res = &resources[r];
            free.entry((res.format, res.width, res.height))
                .or_default()
                .push(res.slot);
        }
    }
    slots
}

/// One slot per resource: nothing shares a texture, so every target still holds its last
/// contents after the frame (what the executor's pass cache keeps between renders).
pub(super) fn own(resources: &mut [Resource]) -> Vec<Slot> {
    resources
        .iter_mut()
        .enumerate()
        .map(|(i, res)| {
            res.slot = i;
            Slot {
                format: res.format,
                width: res.width,
                height: res.height,
                bytes: res.bytes(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registry::SocketType;

    /// A 4x4 colour target written by pass `first` and last read by pass `last`.
    fn target(first: usize, last: usize) -> Resource {
        Resource {
            name: format!("t{first}_{last}"),
            socket_type: SocketType::Color,
            format: TargetFormat::Rgba16Float,
            width: 4,
            height: 4,
            slot: usize::MAX,
            first_pass: first,
            last_pass: last,
        }
    }

    fn slots_of(resources: &[Resource]) -> Vec<usize> {
        resources.iter().map(|r| r.slot).collect()
    }

    #[test]
    fn disjoint_lifetimes_share_a_slot() {
        // Written by pass 0, read by pass 1; the second is written by pass 2.
        let mut resources = vec![target(0, 1), target(2, 3)];
        let slots = assign(&mut resources, 4);
        assert_eq!(slots_of(&resources), [0, 0]);
        // One 4x4 texture of 8 bytes per pixel.
        assert_eq!(slots.len(), 1);
        assert_eq!(slots[0].bytes, 4 * 4 * 8);
    }

    #[test]
    fn overlapping_lifetimes_do_not() {
        let mut resources = vec![target(0, 2), target(1, 3)];
        let slots = assign(&mut resources, 4);
        assert_eq!(slots_of(&resources), [0, 1]);
        assert_eq!(slots.len(), 2);
    }

    #[test]
    fn a_pass_never_writes_the_texture_it_reads() {
        // Pass 1 reads the first target for the last time and writes the second.
        let mut resources = vec![target(0, 1), target(1, 2)];
        assign(&mut resources, 3);
        assert_ne!(resources[0].slot, resources[1].slot);
    }

    #[test]
    fn different_descriptions_never_share() {
        let mut depth = target(2, 3);
        depth.format = TargetFormat::R32Float;
        let mut half = target(4, 5);
        half.width = 2;
        let mut resources = vec![target(0, 1), depth, half];
        let slots = assign(&mut resources, 6);
        assert_eq!(slots_of(&resources), [0, 1, 2]);
        assert_eq!(slots[1].bytes, 4 * 4 * 4);
        assert_eq!(slots[2].bytes, 2 * 4 * 8);
    }

    #[test]
    fn a_requested_output_outlives_the_frame() {
        // Two passes; the first target is an output (last use = the pass count), so the
        // target written by pass 1 cannot take its slot.
        let mut resources = vec![target(0, 2), target(1, 1)];
        assign(&mut resources, 2);
        assert_ne!(resources[0].slot, resources[1].slot);
    }

    #[test]
    fn own_slots_share_nothing() {
        let mut resources = vec![target(0, 0), target(1, 1), target(2, 2)];
        let slots = own(&mut resources);
        assert_eq!(slots_of(&resources), [0, 1, 2]);
        assert_eq!(slots.len(), 3);
    }

    #[test]
    fn a_freed_slot_is_reused_by_every_later_target_in_turn() {
        // Three short lives in a row: one texture serves them all.
        let mut resources = vec![target(0, 0), target(1, 1), target(2, 2)];
        let slots = assign(&mut resources, 3);
        assert_eq!(slots_of(&resources), [0, 0, 0]);
        assert_eq!(slots.len(), 1);
    }
}
