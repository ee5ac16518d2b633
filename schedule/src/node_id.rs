/// A unit of the paper's loop, one name for each: what a process is called, what its wake-up
/// event and its supervision bit are, which input of the plant it feeds.
///
/// `Plant` is the robot side: the simulated plant, or the hardware bridge in its place.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum NodeId {
    Plant,
    Arm,
    Base,
    Passivity,
}

impl NodeId {
    /// Every unit, the plant first and the controllers in the order of the paper's period.
    pub const ALL: [NodeId; 4] = [NodeId::Plant, NodeId::Arm, NodeId::Base, NodeId::Passivity];
    /// The controllers: the plant's inputs, in the order of its safe-state bits.
    pub const CONTROLLERS: [NodeId; 3] = [NodeId::Arm, NodeId::Base, NodeId::Passivity];

    /// The node's name: its process, its tracing span, its topics' prefix (`arm_ctrl/command`).
    pub const fn name(self) -> &'static str {
        match self {
            NodeId::Plant => "plant",
            NodeId::Arm => "arm_ctrl",
            NodeId::Base => "base_ctrl",
            NodeId::Passivity => "passivity",
        }
    }

    /// The node by its name (`None` for any other).
    pub fn from_name(name: &str) -> Option<NodeId> {
        Self::ALL.into_iter().find(|n| n.name() == name)
    }

    /// The event the node sleeps on in lock-step (`<run>/<name>/wake`).
    pub fn wake_event(self) -> &'static str {
        match self {
            NodeId::Plant => "plant/wake",
            NodeId::Arm => "arm_ctrl/wake",
            NodeId::Base => "base_ctrl/wake",
            NodeId::Passivity => "passivity/wake",
        }
    }

    /// A controller's index among the plant's inputs (0 arm, 1 base, 2 passivity): its bit in
    /// the supervision word and in the recorded safe-state mask. `None` for the plant.
    pub fn input_index(self) -> Option<usize> {
        Self::CONTROLLERS.iter().position(|&c| c == self)
    }

    /// A controller's bit in the supervision word and the safe-state mask (0 for the plant).
    pub fn supervision_bit(self) -> u32 {
        self.input_index().map_or(0, |i| 1 << i)
    }

    /// The event id a controller answers the plant's wake-up with (its input index plus one;
    /// id 0 is the plain notify). 0 for the plant.
    pub fn answer_id(self) -> usize {
        self.input_index().map_or(0, |i| i + 1)
    }
}

impl std::fmt::Display for NodeId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_bits_and_ids_are_one_to_one() {
        for n in NodeId::ALL {
            assert_eq!(NodeId::from_name(n.name()), Some(n));
            assert!(n.wake_event().starts_with(n.name()));
        }
        let bits: Vec<u32> = NodeId::CONTROLLERS.map(NodeId::supervision_bit).to_vec();
        assert_eq!(bits, [1, 2, 4]);
        let ids: Vec<usize> = NodeId::CONTROLLERS.map(NodeId::answer_id).to_vec();
        assert_eq!(ids, [1, 2, 3]);
        assert_eq!(NodeId::Plant.supervision_bit(), 0);
        assert_eq!(NodeId::from_name("bridge"), None);
    }
}
