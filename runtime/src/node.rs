//! The common shell of a node process.

use anyhow::{Context, Result};
use clap::{Parser, ValueEnum};
use scenario::Setup;
use std::path::PathBuf;
use std::time::Duration;

/// How time passes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    /// The plant drives virtual time; every node sleeps until the node before it in the period
    /// wakes it. Same schedule as `launcher sim`, same numbers.
    Lockstep,
    /// Every node runs on absolute deadlines of the monotonic clock; only time synchronises them.
    Realtime,
}

/// What starts a period of the arm controller and the observer in real time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Trigger {
    /// Their own absolute deadlines, at fixed phases after the plant's: free-running, only
    /// time synchronises them.
    Deadline,
    /// The plant's event as it publishes a state: they answer as soon as the state is there
    /// (two `T_m` without an event count as a miss; with no new state there is nothing to answer).
    State,
}

#[derive(Parser, Debug)]
pub struct NodeArgs {
    /// The scenario file (all four nodes read the same one).
    #[arg(long)]
    pub scenario: PathBuf,
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: Mode,
    /// iceoryx2 resource prefix of the run (keeps runs and tests apart).
    #[arg(long, default_value = "sat_")]
    pub prefix: String,
    /// Output folder (the plant writes the recording there).
    #[arg(long, default_value = "out/run")]
    pub out: PathBuf,
    /// Channel impairments on top of the scenario's (`CHANNEL:key=value,...`), as given to the
    /// launcher.
    #[arg(long)]
    pub impair: Vec<String>,
    /// Real time only: what starts the arm's and the observer's periods.
    #[arg(long, value_enum, default_value = "state")]
    pub trigger: Trigger,
    /// Lock-step only: the CPU every node's loop runs on (the launcher picks one).
    #[arg(long)]
    pub cpu: Option<usize>,
    /// Simulated time (s) in place of the scenario's `duration_s`, as given to the launcher.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Lock-step only (the plant): simulated time paced to wall time by this factor.
    #[arg(long)]
    pub pace: Option<f64>,
    /// The plant: serve the run live to Foxglove on this address (`launcher run --live`).
    #[arg(long, value_name = "ADDR:PORT")]
    pub live: Option<std::net::SocketAddr>,
    /// With `--live`: wait up to this many seconds for a viewer to subscribe before the first
    /// period (`launcher run --live-wait`).
    #[arg(long, value_name = "SECONDS", requires = "live")]
    pub live_wait: Option<f64>,
}

/// A node's start: arguments, logging, the scenario, and the stop flag that SIGINT and SIGTERM
/// raise.
pub struct NodeShell {
    pub args: NodeArgs,
    pub setup: Setup,
    /// Raised to stop this node's loop alone (nodes run as threads of one process, in tests).
    pub stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// The process's SIGINT and SIGTERM stop it too (a node process); not for a node that is a
    /// thread of a test, whose process-wide signal state other tests touch.
    pub signals: bool,
}

/// Phases of the real-time loops on the shared grid of the monotonic clock, in percent of
/// `T_m` after the plant's publication: the arm reads the state 20 % into the period, the base
/// (on its own `T_b` grid) and the observer 40 % in, so each normally sees this period's state
/// and the plant next period sees their commands.
pub const ARM_PHASE: u64 = 20;
pub const BASE_PHASE: u64 = 40;
pub const PASSIVITY_PHASE: u64 = 40;

/// Notices an input that stopped: no fresh message for `limit` of the node's own periods. The
/// node says so once (the plant's watchdog acts on it; here it is only reported).
///
/// Armed by the input's first message: before it the sender has not begun (in real time the
/// plant waits for the next multiple of `T_b` before its first period, up to 0.5 s), and an
/// input that never began is not one that stopped.
pub struct Staleness {
    input: &'static str,
    limit: u64,
    quiet: u64,
    armed: bool,
    pub stale_spells: u64,
}

impl Staleness {
    pub fn new(input: &'static str, limit: u64) -> Self {
        Self {
            input,
            limit: limit.max(1),
            quiet: 0,
            armed: false,
            stale_spells: 0,
        }
    }

    /// One period: `fresh` if a new message of the input arrived.
    pub fn period(&mut self, fresh: bool, node: &str) {
        if fresh {
            self.quiet = 0;
            self.armed = true;
            return;
        }
        if !self.armed {
            return;
        }
        self.quiet += 1;
        if self.quiet == self.limit {
            self.stale_spells += 1;
            tracing::warn!(
                node,
                input = self.input,
                periods = self.limit,
                "input stale: no fresh message"
            );
        }
    }
}

/// How long a lock-step node waits for its wake-up before it checks the stop flag again.
pub const POLL: Duration = Duration::from_millis(100);

impl NodeShell {
    pub fn start(name: &str) -> Result<NodeShell> {
        Self::start_with(name, NodeArgs::parse())
    }

    /// [`NodeShell::start`] with arguments parsed by the node (one with flags of its own, which
    /// flattens [`NodeArgs`] into them).
    pub fn start_with(name: &str, args: NodeArgs) -> Result<NodeShell> {
        crate::logging::init(0);
        crate::signals::install().context("installing the SIGINT/SIGTERM handler")?;
        let overrides = scenario::Overrides {
            impair: args.impair.clone(),
            duration_s: args.duration,
        };
        let setup = Setup::load_with_overrides(&args.scenario, &overrides)?;
        tracing::debug!(node = name, "scenario loaded");
        Ok(NodeShell {
            args,
            setup,
            stop: Default::default(),
            signals: true,
        })
    }

    pub fn stopped(&self) -> bool {
        (self.signals && crate::signals::stopped())
            || self.stop.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// What stopped the run, for its summary: the signal, if one came before the run's last
    /// period (`files` has not recorded it).
    pub fn interruption(&self, files: &sim::RunFiles) -> Option<sim::Interruption> {
        if files.complete() || !self.signals {
            return None;
        }
        crate::signals::received().map(|sig| files.interruption(sig))
    }

    /// The clock the node's channels run on: periods in lock-step, nanoseconds in real time.
    pub fn clock(&self) -> impairment::Clock {
        let t_m_s = self.setup.t_m_s();
        match self.args.mode {
            Mode::Lockstep => impairment::Clock::Virtual { t_m_s },
            Mode::Realtime => impairment::Clock::Wall { t_m_s },
        }
    }

    /// A subscriber for channel `c` deep enough for every message its impairment may hold back,
    /// for a node that reads it every `periods` periods `T_m` (the base controller: `n`).
    pub fn subscriber<T: transport::Topic, B: transport::Transport>(
        &self,
        bus: &B,
        c: scenario::Channel,
        periods: u64,
    ) -> Result<B::Subscriber<T>> {
        Ok(bus.subscriber_buffered(self.setup.queue_depth(c, periods))?)
    }

    /// Lock-step: runs this thread (the node's loop) on the run's one CPU, where given. The
    /// periods hand over from node to node, nearly never in parallel, and a wake-up on the
    /// same CPU is a plain context switch, where a wake-up across CPUs on a VM first brings an
    /// idle virtual CPU back (three times slower end to end, measured). Threads started before
    /// (the MCAP writer) stay free.
    pub fn pin_lockstep(&self, node: &str) {
        if let (Mode::Lockstep, Some(cpu)) = (self.args.mode, self.args.cpu) {
            pin_to_cpu(cpu, node);
        }
    }

    /// Tells the launcher this node's ports are open.
    pub fn ready(&self, name: &str) {
        crate::machine_line::emit(format_args!("ready {name}"));
    }
}

/// Pins the calling thread to `cpu`; a warning where the system does not permit it.
pub fn pin_to_cpu(cpu: usize, node: &str) {
    // SAFETY: a zeroed cpu_set_t is valid; CPU_SET and sched_setaffinity get valid pointers
    // and the set's true size.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            tracing::warn!(
                node,
                cpu,
                "CPU affinity not permitted here ({})",
                std::io::Error::last_os_error()
            );
        }
    }
}

/// The highest CPU this process may run on (where the lock-step run goes: CPU 0 takes most
/// interrupts), or `None` if it cannot be told.
pub fn last_allowed_cpu() -> Option<usize> {
    // SAFETY: as in `pin_to_cpu`; CPU_ISSET reads the set filled in by the kernel.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return None;
        }
        (0..libc::CPU_SETSIZE as usize)
            .rev()
            .find(|&c| libc::CPU_ISSET(c, &set))
    }
}

/// Real-time settings for a node's loop: 1 ns timer slack, and the scheduling the launcher
/// planned for it ([`crate::rt_sched`]: SCHED_FIFO at a rate-monotonic priority, memory
/// locked, a CPU placement), handed over in the environment. Call it from the thread that runs
/// the loop: priority and CPUs are per thread. They last as long as the returned scope.
#[must_use = "the loop's scheduling ends when the scope is dropped"]
pub fn realtime_setup(node: &str) -> RealtimeScope {
    realtime_with(node, &crate::rt_sched::plan_from_env())
}

/// [`realtime_setup`] with a plan of the caller's (a node with a priority flag of its own).
pub fn realtime_with(node: &str, plan: &crate::rt_sched::Plan) -> RealtimeScope {
    transport::deadline::tighten_timer_slack();
    let cpus = crate::rt_sched::allowed_cpus();
    crate::rt_sched::apply(node, plan);
    LOOP_SCHED.with(|s| *s.borrow_mut() = Some(crate::rt_sched::describe()));
    RealtimeScope { cpus }
}

thread_local! {
    /// What the kernel said this thread's loop got, read while it was in force: the closing
    /// report is written after the loop's scheduling ended.
    static LOOP_SCHED: std::cell::RefCell<Option<serde_json::Value>> =
        const { std::cell::RefCell::new(None) };
}

/// The scheduling this thread's loop ran under (what the kernel says now, if it ran none).
pub fn loop_sched() -> serde_json::Value {
    LOOP_SCHED
        .with(|s| s.borrow().clone())
        .unwrap_or_else(crate::rt_sched::describe)
}

/// The span of a loop's real-time scheduling. Dropped, it puts the thread back on the default
/// scheduler and every CPU, so that what a node does after its loop (its report, the summary,
/// closing the recording) never runs at SCHED_FIFO on the fast loops' CPU: there it would hold
/// up, for as long as it takes, every loop of equal or lower priority, another run's too.
pub struct RealtimeScope {
    /// The thread's CPUs before the loop's placement.
    cpus: Vec<usize>,
}

impl Drop for RealtimeScope {
    fn drop(&mut self) {
        crate::rt_sched::reset_to(&self.cpus);
    }
}

/// A node's closing report (its `timing` line): loop timing, what its input channels did, and
/// how often an input went stale.
pub fn report(
    stats: &transport::LoopStats,
    channels: &[(scenario::Channel, impairment::ChannelCounts)],
    stale: &[&Staleness],
) -> serde_json::Value {
    let mut v = stats.to_json();
    if let Some(obj) = v.as_object_mut() {
        let ch: serde_json::Map<String, serde_json::Value> = channels
            .iter()
            .map(|(c, n)| (c.name().to_string(), serde_json::json!(n)))
            .collect();
        obj.insert("channels".into(), ch.into());
        let spells: serde_json::Map<String, serde_json::Value> = stale
            .iter()
            .map(|s| (s.input.to_string(), s.stale_spells.into()))
            .collect();
        obj.insert("stale_spells".into(), spells.into());
        obj.insert("sched".into(), loop_sched());
    }
    v
}

#[cfg(test)]
mod tests {
    use super::Staleness;

    #[test]
    fn an_input_is_stale_only_after_it_began() {
        let mut s = Staleness::new("plant/state", 3);
        // The plant waits for its grid: 10 quiet periods before the first state are nothing.
        for _ in 0..10 {
            s.period(false, "arm_ctrl");
        }
        assert_eq!(s.stale_spells, 0);
        s.period(true, "arm_ctrl");
        for _ in 0..2 {
            s.period(false, "arm_ctrl");
        }
        assert_eq!(
            s.stale_spells, 0,
            "two quiet periods are within the limit of three"
        );
        s.period(false, "arm_ctrl");
        assert_eq!(s.stale_spells, 1, "the third is the limit");
        for _ in 0..10 {
            s.period(false, "arm_ctrl");
        }
        assert_eq!(s.stale_spells, 1, "one spell is said once");
        s.period(true, "arm_ctrl");
        for _ in 0..3 {
            s.period(false, "arm_ctrl");
        }
        assert_eq!(s.stale_spells, 2, "a new spell after a fresh message");
    }
}
