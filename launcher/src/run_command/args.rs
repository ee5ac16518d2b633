//! `launcher run`'s command line: its flags, the checks of how they combine (usage errors, exit
//! status 2) and the [`RunOptions`] they make.

use crate::run_command::{PlantSide, RunOptions};
use crate::scenario_args::ScenarioArgs;
use anyhow::Result;
use runtime::node::{Mode, Trigger};
use runtime::rt_sched::{Placement, Policy};
use runtime::usage::UsageError;

#[derive(clap::Args)]
pub struct RunArgs {
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: Mode,
    #[command(flatten)]
    pub common: ScenarioArgs,
    /// iceoryx2 resource prefix; runs with the same prefix share (and clean up) resources.
    #[arg(long, default_value = "sat_")]
    pub prefix: String,
    /// Real time only: what starts the arm's and the observer's periods, the plant's event
    /// as it publishes a state (the default: measured to meet the latency targets, README
    /// "The multi-process stack"), or their own deadlines (free-running).
    #[arg(long, value_enum)]
    pub trigger: Option<Trigger>,
    /// Lock-step only: the CPU all nodes run on (default: the last one this process may
    /// use; their periods hand over one to the next, and same-CPU wake-ups are the cheap
    /// ones).
    #[arg(long)]
    pub cpu: Option<usize>,
    /// What plays the robot: the simulated plant node, or the hardware emulator behind the
    /// UDP bridge (in lock-step the emulator steps once per command).
    #[arg(long, value_enum, default_value = "sim")]
    pub plant: PlantSide,
    /// With --plant bridge: delay added to every datagram on the link, each way (ms);
    /// overrides the scenario's `bridge.link_delay_s`.
    #[arg(long, allow_negative_numbers = true)]
    pub link_delay_ms: Option<f64>,
    /// Real time: no real-time scheduling (the default scheduler, no memory locking, no
    /// CPU placement). By default every loop gets SCHED_FIFO at a rate-monotonic priority
    /// and mlockall where permitted (README, "Real-time scheduling").
    #[arg(long, conflicts_with = "rt_priority")]
    pub no_rt: bool,
    /// Real time: SCHED_FIFO at this one priority (1-99) for every loop instead of the
    /// rate-monotonic ones (ros2_control's default is 50); for comparison.
    #[arg(long, value_parser = clap::value_parser!(i32).range(1..=99), allow_negative_numbers = true)]
    pub rt_priority: Option<i32>,
    /// Real time: where the loops run (with real-time scheduling on); default fast-last.
    #[arg(long, value_enum)]
    pub placement: Option<Placement>,
    /// With --plant bridge: an external robot at this address (it receives the commands
    /// there and sends its states from there) instead of the emulator; overrides the
    /// scenario's `bridge.hardware_addr`.
    #[arg(long, value_name = "ADDR:PORT")]
    pub robot: Option<std::net::SocketAddr>,
    /// Lock-step with the simulated plant: pace simulated time to wall time so a person can
    /// watch (1.0 real time, 0.5 half speed); the plant waits for each period's deadline.
    #[arg(long, value_name = "FACTOR", allow_negative_numbers = true)]
    pub pace: Option<f64>,
    /// Serve the run live to Foxglove over WebSocket (Foxglove: "Open connection",
    /// ws://ADDR:PORT); default 127.0.0.1:8765, the loopback only; port 0 picks a free port.
    /// The plant (or bridge) node serves it on threads of its own, off the 1 kHz loops' CPU;
    /// a slow viewer loses messages (counted in summary.json), never slows the run.
    #[arg(long, value_name = "ADDR:PORT", num_args = 0..=1,
          default_missing_value = runtime::live::view::DEFAULT_ADDR)]
    pub live: Option<String>,
    #[command(flatten)]
    pub live_wait: crate::view_args::LiveWaitArg,
    /// A node on another computer, over the Zenoh link, and the endpoint this host listens on
    /// for it: `base_ctrl=tcp/ADDR:PORT` (README, "Several hosts"; needs `--features zenoh`).
    #[arg(long, value_name = "NODE=ENDPOINT")]
    pub host: Vec<String>,
    /// With --host: the link's credentials file (`user:password` lines; this host is the first).
    #[arg(long, value_name = "FILE")]
    pub link_auth: Option<std::path::PathBuf>,
    /// With --host: what a lost link does to the run.
    #[arg(long, value_enum, default_value = "stop")]
    pub on_link_loss: super::remote_hosts::LinkLoss,
    /// With --host: how long to wait for the remote node to connect (s).
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
    pub peer_wait: f64,
}

fn trigger_name(t: Trigger) -> &'static str {
    match t {
        Trigger::Deadline => "deadline",
        Trigger::State => "state",
    }
}

fn placement_name(p: Placement) -> &'static str {
    match p {
        Placement::FastLast => "fast-last",
        Placement::Free => "free",
    }
}

fn usage(message: impl Into<String>) -> anyhow::Error {
    UsageError(message.into()).into()
}

impl RunArgs {
    /// The flags that only go with another one, or with one mode, refused with the flag named.
    /// `--link-delay-ms` is handed to the bridge node through its environment.
    pub fn check(&self) -> Result<()> {
        if let Some(p) = self.pace {
            if self.mode != Mode::Lockstep || self.plant != PlantSide::Sim {
                return Err(usage(
                    "--pace: lock-step with --plant sim only (real time runs on the clock already)",
                ));
            }
            if !(p.is_finite() && p > 0.0) {
                return Err(usage(format!(
                    "--pace {p}: the factor must be a positive number (1.0: real time)"
                )));
            }
        }
        self.live_wait.check(self.live.is_some())?;
        self.live_addr()?;
        let remote = super::remote_hosts::parse(&self.host)?;
        if remote.is_some() && self.plant == PlantSide::Bridge {
            return Err(usage("--host: only with --plant sim"));
        }
        if remote.is_none() && self.link_auth.is_some() {
            return Err(usage("--link-auth: only with --host"));
        }
        if let Some(ep) = &remote {
            super::remote_hosts::check_auth(ep, self.link_auth.as_deref(), "--link-auth")?;
        }
        if !(self.peer_wait.is_finite() && self.peer_wait >= 0.0) {
            return Err(usage(format!(
                "--peer-wait must be a number of seconds, got {}",
                self.peer_wait
            )));
        }
        if self.robot.is_some() && self.plant != PlantSide::Bridge {
            return Err(usage(
                "--robot needs --plant bridge (the robot takes the plant's place behind the bridge)",
            ));
        }
        if let Some(ms) = self.link_delay_ms {
            if self.plant != PlantSide::Bridge {
                return Err(usage(
                    "--link-delay-ms: delays the hardware bridge's link; only with --plant bridge",
                ));
            }
            if !(ms.is_finite() && (0.0..=1000.0).contains(&ms)) {
                return Err(usage(format!(
                    "--link-delay-ms must be within 0 and 1000, got {ms}"
                )));
            }
            // SAFETY: set before the run starts any thread; the nodes inherit it.
            unsafe { std::env::set_var(bridge::LINK_DELAY_ENV, ms.to_string()) };
        }
        if self.mode == Mode::Lockstep {
            // Lock-step has no clock to schedule against: the plant wakes every node, one
            // after the other, so none of the real-time flags would change anything.
            let value = |v: Option<String>, flag: &str| v.map(|v| format!("{flag} {v}"));
            let given = [
                value(self.trigger.map(|t| trigger_name(t).into()), "--trigger"),
                self.no_rt.then(|| "--no-rt".to_string()),
                value(self.rt_priority.map(|p| p.to_string()), "--rt-priority"),
                value(
                    self.placement.map(|p| placement_name(p).into()),
                    "--placement",
                ),
            ];
            if let Some(flag) = given.into_iter().flatten().next() {
                return Err(usage(format!(
                    "{flag}: real time only (in lock-step the plant wakes every node in turn, \
                     with no clock and no real-time scheduling); use --mode realtime, or leave \
                     it out"
                )));
            }
        }
        if let Some(c) = self.cpu {
            if self.mode != Mode::Lockstep {
                return Err(usage(
                    "--cpu: lock-step only (real-time nodes run where the system puts them)",
                ));
            }
            if !runtime::rt_sched::allowed_cpus().contains(&c) {
                return Err(usage(format!(
                    "--cpu {c}: not a CPU this process may run on (allowed: {})",
                    runtime::rt_sched::allowed_cpus()
                        .iter()
                        .map(|c| c.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        Ok(())
    }

    /// The `--live` address, checked (see [`crate::view_args::parse_live`]).
    fn live_addr(&self) -> Result<Option<std::net::SocketAddr>, UsageError> {
        self.live
            .as_deref()
            .map(crate::view_args::parse_live)
            .transpose()
    }

    /// What the run is asked to do, the defaults that depend on the mode filled in.
    pub fn options(&self) -> RunOptions<'_> {
        let c = &self.common;
        RunOptions {
            scenario: &c.scenario,
            mode: self.mode,
            out: c.out.as_deref(),
            force: c.force,
            prefix: &self.prefix,
            figures: !c.no_figures,
            overrides: c.overrides(),
            trigger: self.trigger.unwrap_or(Trigger::State),
            plant: self.plant,
            link_delay_ms: self.link_delay_ms,
            rt: match (self.no_rt, self.rt_priority) {
                (true, _) => Policy::Off,
                (false, Some(p)) => Policy::Uniform(p),
                (false, None) => Policy::RateMonotonic,
            },
            placement: self.placement.unwrap_or(Placement::FastLast),
            robot: self.robot,
            pace: self.pace,
            live: self.live_addr().ok().flatten(),
            live_wait: self.live_wait.check(self.live.is_some()).ok().flatten(),
            remote_base: super::remote_hosts::parse(&self.host)
                .ok()
                .flatten()
                .map(|listen| super::remote_hosts::RemoteBase {
                    listen,
                    auth: self.link_auth.as_deref(),
                    on_loss: self.on_link_loss,
                    peer_wait_s: self.peer_wait,
                }),
            cpu: match self.mode {
                Mode::Lockstep => self.cpu.or_else(runtime::node::last_allowed_cpu),
                Mode::Realtime => None,
            },
        }
    }
}
