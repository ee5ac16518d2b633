//! The nine channels of a run and their impairments (`[channels]` of a scenario, `--impair` on
//! the command line).

use impairment::Impairment;
use serde::{Deserialize, Serialize};

/// Every channel of the schedule, sender to receiver. Table `[channels.<name>]` of a scenario.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Channels {
    /// Seed of every random draw (jitter, losses); the same seed gives the same run.
    pub seed: u64,
    pub state_to_arm: Impairment,
    pub state_to_base: Impairment,
    pub state_to_passivity: Impairment,
    pub arm_to_plant: Impairment,
    pub arm_to_base: Impairment,
    pub base_to_plant: Impairment,
    pub base_to_passivity: Impairment,
    pub pc_to_plant: Impairment,
    pub pc_to_base: Impairment,
}

/// The channels by name, in a fixed order (their index is the channel's number in the draws).
pub const CHANNEL_NAMES: [&str; 9] = [
    "state_to_arm",
    "state_to_base",
    "state_to_passivity",
    "arm_to_plant",
    "arm_to_base",
    "base_to_plant",
    "base_to_passivity",
    "pc_to_plant",
    "pc_to_base",
];

/// `--impair base:...` names every link of the base controller, as when it runs on another
/// computer: its three inputs and its two outputs.
pub const BASE_LINKS: [&str; 5] = [
    "state_to_base",
    "arm_to_base",
    "pc_to_base",
    "base_to_plant",
    "base_to_passivity",
];

/// A channel of the schedule, numbered as in [`CHANNEL_NAMES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    StateToArm = 0,
    StateToBase,
    StateToPassivity,
    ArmToPlant,
    ArmToBase,
    BaseToPlant,
    BaseToPassivity,
    PcToPlant,
    PcToBase,
}

impl Channel {
    pub fn name(self) -> &'static str {
        CHANNEL_NAMES[self as usize]
    }
}

impl Channels {
    pub fn get(&self, c: Channel) -> &Impairment {
        match c {
            Channel::StateToArm => &self.state_to_arm,
            Channel::StateToBase => &self.state_to_base,
            Channel::StateToPassivity => &self.state_to_passivity,
            Channel::ArmToPlant => &self.arm_to_plant,
            Channel::ArmToBase => &self.arm_to_base,
            Channel::BaseToPlant => &self.base_to_plant,
            Channel::BaseToPassivity => &self.base_to_passivity,
            Channel::PcToPlant => &self.pc_to_plant,
            Channel::PcToBase => &self.pc_to_base,
        }
    }

    pub fn by_name_mut(&mut self, name: &str) -> Option<&mut Impairment> {
        Some(match name {
            "state_to_arm" => &mut self.state_to_arm,
            "state_to_base" => &mut self.state_to_base,
            "state_to_passivity" => &mut self.state_to_passivity,
            "arm_to_plant" => &mut self.arm_to_plant,
            "arm_to_base" => &mut self.arm_to_base,
            "base_to_plant" => &mut self.base_to_plant,
            "base_to_passivity" => &mut self.base_to_passivity,
            "pc_to_plant" => &mut self.pc_to_plant,
            "pc_to_base" => &mut self.pc_to_base,
            _ => return None,
        })
    }

    /// Applies one `--impair` argument: `CHANNEL:key=value[,key=value...]`, where `CHANNEL` is
    /// a channel name, `base` (every link of the base controller) or `all`, and the keys are
    /// those of [`Impairment`] (`delay_s`, `jitter_s`, `drop_probability`, `outage_start_s`,
    /// `outage_duration_s`). The error says what is wrong with which part.
    pub fn apply_override(&mut self, arg: &str) -> Result<(), String> {
        let (who, settings) = arg
            .split_once(':')
            .ok_or_else(|| format!("`{arg}`: expected CHANNEL:key=value[,key=value]"))?;
        let names: Vec<&str> = match who {
            "base" => BASE_LINKS.to_vec(),
            "all" => CHANNEL_NAMES.to_vec(),
            n if CHANNEL_NAMES.contains(&n) => vec![n],
            n => {
                return Err(format!(
                    "`{n}` is not a channel; expected one of {}, `base` or `all`",
                    CHANNEL_NAMES.join(", ")
                ));
            }
        };
        for kv in settings.split(',') {
            let (key, value) = kv
                .split_once('=')
                .ok_or_else(|| format!("`{kv}` in `{arg}`: expected key=value"))?;
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| format!("`{key}` in `{arg}`: `{value}` is not a number"))?;
            for n in &names {
                let Some(imp) = self.by_name_mut(n) else {
                    continue;
                };
                match key.trim() {
                    "delay_s" => imp.delay_s = v,
                    "jitter_s" => imp.jitter_s = v,
                    "drop_probability" => imp.drop_probability = v,
                    "outage_start_s" => imp.outage_start_s = v,
                    "outage_duration_s" => imp.outage_duration_s = v,
                    k => {
                        return Err(format!(
                            "`{k}` in `{arg}`: expected delay_s, jitter_s, drop_probability, outage_start_s or outage_duration_s"
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_set_one_channel_or_a_group() {
        let mut c = Channels::default();
        c.apply_override("base:delay_s=0.05,drop_probability=0.01")
            .unwrap();
        for n in BASE_LINKS {
            let imp = *c.by_name_mut(n).unwrap();
            assert_eq!((imp.delay_s, imp.drop_probability), (0.05, 0.01));
        }
        assert_eq!(c.state_to_arm, Impairment::default());
        c.apply_override("pc_to_plant:jitter_s=0.002").unwrap();
        assert_eq!(c.pc_to_plant.jitter_s, 0.002);
        for (bad, says) in [
            ("nowhere:delay_s=1", "not a channel"),
            ("base", "expected CHANNEL"),
            ("base:delay=1", "`delay`"),
            ("base:delay_s=x", "not a number"),
            ("base:delay_s", "key=value"),
        ] {
            let e = c.apply_override(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn names_and_numbers_agree() {
        assert_eq!(Channel::PcToBase.name(), "pc_to_base");
        assert_eq!(Channel::StateToArm.name(), "state_to_arm");
        let mut c = Channels::default();
        for n in CHANNEL_NAMES {
            assert!(c.by_name_mut(n).is_some());
        }
    }
}
