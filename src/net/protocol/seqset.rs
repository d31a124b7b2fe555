//! Which numbered deltas of one origin a robot holds.

/// A set of sequence numbers `0..`, as a bitset, with the count held
/// without a gap kept up to date (the cumulative acknowledgement).
#[derive(Clone, Debug, Default)]
pub(crate) struct SeqSet {
    bits: Vec<u64>,
    contiguous: u32,
}

impl SeqSet {
    pub(crate) fn contains(&self, seq: u32) -> bool {
        let (w, b) = (seq as usize / 64, seq % 64);
        self.bits.get(w).is_some_and(|x| x >> b & 1 == 1)
    }

    /// Adds `seq`; false if it was already there.
    pub(crate) fn insert(&mut self, seq: u32) -> bool {
        let (w, b) = (seq as usize / 64, seq % 64);
        if self.bits.len() <= w {
            self.bits.resize(w + 1, 0);
        }
        if self.bits[w] >> b & 1 == 1 {
            return false;
        }
        self.bits[w] |= 1 << b;
        while self.contains(self.contiguous) {
            self.contiguous += 1;
        }
        true
    }

    /// How many numbers from 0 are held without a gap.
    pub(crate) fn contiguous(&self) -> u32 {
        self.contiguous
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contiguous_count_follows_the_gaps() {
        let mut s = SeqSet::default();
        assert!(s.insert(1));
        assert!(s.insert(70));
        assert_eq!(s.contiguous(), 0);
        assert!(s.insert(0));
        assert!(!s.insert(0));
        assert_eq!(s.contiguous(), 2);
        assert!(s.contains(70) && !s.contains(69) && !s.contains(2));
    }
}
