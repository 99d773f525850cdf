//! The neighbours of one step, listed once: each listed particle's neighbours in the order the cell search meets them, so that
//! the passes after the first read a list instead of testing every candidate of their rows.

/// Neighbour lists by particle: `list[offset[i]..offset[i + 1]]` (empty: not listed; a listed
/// particle has at least itself).
#[derive(Clone, Debug, Default)]
pub struct PairList {
    offset: Vec<u32>,
    list: Vec<u32>,
    /// Whether the lists describe the positions as they stand.
    valid: bool,
}

impl PairList {
    /// The listed neighbours of particle `i` (empty when it has no list or the lists are
    /// stale).
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        if !self.valid {
            return &[];
        }
        match (self.offset.get(i), self.offset.get(i + 1)) {
            (Some(&a), Some(&b)) => &self.list[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Replaces the lists with per-chunk parts (counts per particle, neighbours), in order.
    pub(super) fn fill(&mut self, parts: Vec<(Vec<u32>, Vec<u32>)>) {
        self.offset.clear();
        self.offset.push(0);
        self.list.clear();
        let mut total = 0u32;
        for (counts, js) in parts {
            for c in counts {
                total += c;
                self.offset.push(total);
            }
            self.list.extend_from_slice(&js);
        }
        self.valid = true;
    }

    /// Marks the lists stale (the particles moved); the buffers are kept for the next step.
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Listed pairs (self pairs included).
    pub fn len(&self) -> usize {
        if self.valid {
            self.list.len()
        } else {
            0
        }
    }

    /// True when nothing is listed.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes held (capacity).
    pub fn heap_bytes(&self) -> usize {
        (self.offset.capacity() + self.list.capacity()) * 4
    }
}
