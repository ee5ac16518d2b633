//! The link watchdog: counts periods without a valid packet from the peer.
//!
//! A UDP link fails silently: a dead peer, a pulled cable and a crashed bridge all look like
//! nothing arriving. The robot side must then stop obeying the last command it holds (a held
//! torque keeps accelerating the arm), so after `timeout_periods` periods of silence the
//! watchdog reports the link lost and the emulator (or the hardware) applies its safe state. A
//! valid packet makes the link alive again at once: the bridge can be restarted without
//! restarting the robot.

/// The link as the watchdog sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkHealth {
    /// Nothing valid received yet (power-up).
    Waiting,
    Alive,
    /// Silent for at least the timeout.
    Lost,
}

#[derive(Clone, Copy, Debug)]
pub struct LinkWatchdog {
    timeout_periods: u32,
    silent: u32,
    health: LinkHealth,
    trips: u64,
}

impl LinkWatchdog {
    /// `timeout_periods` at least 1.
    pub fn new(timeout_periods: u32) -> Self {
        Self {
            timeout_periods: timeout_periods.max(1),
            silent: 0,
            health: LinkHealth::Waiting,
            trips: 0,
        }
    }

    /// One period: `fresh` if a valid packet came in it. Returns the health for the period.
    pub fn observe(&mut self, fresh: bool) -> LinkHealth {
        if fresh {
            self.silent = 0;
            self.health = LinkHealth::Alive;
        } else if self.health == LinkHealth::Alive {
            self.silent += 1;
            if self.silent >= self.timeout_periods {
                self.health = LinkHealth::Lost;
                self.trips += 1;
            }
        }
        self.health
    }

    pub fn health(&self) -> LinkHealth {
        self.health
    }

    /// How often the link was lost.
    pub fn trips(&self) -> u64 {
        self.trips
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trips_after_exactly_the_timeout_and_recovers_on_a_packet() {
        let mut w = LinkWatchdog::new(3);
        assert_eq!(w.observe(false), LinkHealth::Waiting);
        assert_eq!(w.observe(true), LinkHealth::Alive);
        assert_eq!(w.observe(false), LinkHealth::Alive);
        assert_eq!(w.observe(false), LinkHealth::Alive);
        assert_eq!(w.observe(false), LinkHealth::Lost);
        assert_eq!(w.observe(false), LinkHealth::Lost);
        assert_eq!(w.trips(), 1);
        assert_eq!(w.observe(true), LinkHealth::Alive);
    }
}
