/// A channel that delivers, each period, the value its sender published `delay` periods
/// before (latest-value semantics, like a subscriber with a one-sample buffer). Before anything
/// has come through, the receiver sees `None` and holds its default.
#[derive(Clone, Debug)]
pub struct DelayLine<T: Copy> {
    ring: Vec<Option<T>>,
    head: usize,
}

impl<T: Copy> DelayLine<T> {
    /// Allocates the ring once; `push` and `get` never allocate.
    pub fn new(delay: u32) -> Self {
        Self {
            ring: vec![None; delay as usize + 1],
            head: 0,
        }
    }

    /// The sender's value for this period.
    pub fn push(&mut self, value: T) {
        self.head = (self.head + 1) % self.ring.len();
        self.ring[self.head] = Some(value);
    }

    /// What the receiver sees now: the value pushed `delay` pushes ago.
    pub fn get(&self) -> Option<T> {
        self.ring[(self.head + 1) % self.ring.len()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delivers_after_the_delay() {
        let mut d = DelayLine::new(2);
        d.push(1);
        assert_eq!(d.get(), None);
        d.push(2);
        assert_eq!(d.get(), None);
        d.push(3);
        assert_eq!(d.get(), Some(1));
        d.push(4);
        assert_eq!(d.get(), Some(2));
        let mut z = DelayLine::new(0);
        z.push(7);
        assert_eq!(z.get(), Some(7));
    }
}
