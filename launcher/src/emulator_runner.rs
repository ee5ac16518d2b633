//! The hardware emulator's start and end (its binary is `src/bin/emulator_node.rs`; its loops
//! are `emulator_realtime` and `emulator_lockstep`). The emulator plays the robot on the far side of the bridge's UDP link, with the
//! plant's dynamics and a clock of its own (absolute `T_m` deadlines, like a robot's control
//! cycle), at any phase against the bridge host's grid (`--phase`) and running fast or slow
//! (`--drift-ppm`), as a real robot's crystal does. Each cycle it takes the newest valid command,
//! integrates one `T_m` under it (or applies the safe state when the link watchdog says
//! commands stopped, or a stop packet came) and sends the state that ends the period. It runs
//! until stopped: hardware does not end with the run.

use crate::node::{Mode, NodeArgs, NodeShell};
use anyhow::{Context, Result, bail};
use bridge::{Emulator, Kind};
use transport::deadline;

/// The emulator's command line.
#[derive(clap::Parser, Debug)]
pub struct EmulatorArgs {
    #[command(flatten)]
    pub node: NodeArgs,
    /// Real time: where the robot's cycle starts on the host's `T_m` grid, as a fraction of
    /// `T_m` in [0, 1) (the bus's period starts at 0, the arm reads at 0.2).
    #[arg(long, default_value_t = bridge::EMULATOR_PHASE as f64 / 100.0)]
    pub phase: f64,
    /// Real time: the robot's clock runs this many parts per million fast (negative: slow)
    /// against the host's: its period is `T_m / (1 + ppm 1e-6)` of host time, and its stamps
    /// count its own periods. Within +-1000.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub drift_ppm: f64,
    /// Real time: play a robot that reports first and acts after, as a physical one does: each
    /// cycle it sends the state the last period ended in, then takes the newest command and
    /// applies it over the coming period (reported a cycle later). The default integrates the
    /// period under the newest command at once and reports its end in the same cycle.
    #[arg(long)]
    pub report_first: bool,
    /// Real time, started by hand as an external robot: run the robot's cycle under SCHED_FIFO
    /// at this priority (1-99) with its memory locked, as a robot's own controller runs. Started
    /// by `launcher run`, the launcher's plan applies and this is not needed.
    #[arg(long)]
    pub rt_priority: Option<i32>,
}

/// The robot's clock at power-up (ns): any epoch will do, the bridge never compares clocks;
/// not 0, which the header reserves for "nothing received yet".
pub(crate) const ROBOT_EPOCH_NS: u64 = 1_000_000_000;

/// The emulator node's `main`.
pub fn emulator_main() -> Result<()> {
    let args = <EmulatorArgs as clap::Parser>::parse();
    check(&args)?;
    let shell = NodeShell::start_with("emulator", args.node)?;
    let span = tracing::info_span!("node", node = "emulator");
    let _g = span.enter();
    let setup = &shell.setup;
    let lockstep = shell.args.mode == Mode::Lockstep;
    let mut link = robot_link(setup.bridge(), setup.t_m_s(), lockstep)?;
    let mut emu = robot(setup);
    let _rt = match args.rt_priority {
        Some(p) => {
            let plan = crate::rt_sched::Plan {
                priority: Some(p),
                cpus: None,
                mlock: true,
            };
            crate::node::realtime_with("emulator", &plan)
        }
        None => crate::node::realtime_setup("emulator"),
    };
    shell.ready("emulator");
    if lockstep {
        shell.pin_lockstep("emulator");
        return crate::emulator_lockstep::lockstep_loop(&shell, &mut link, &mut emu);
    }
    let clock = crate::emulator_realtime::RobotClock::new(
        setup.t_m_s(),
        args.phase,
        args.drift_ppm,
        args.report_first,
    );
    crate::emulator_realtime::realtime_loop(&shell, clock, &mut link, &mut emu)
}

/// The robot's end of the link, at `cfg`'s `hardware_addr`, for a period `t_m_s` (lock-step
/// has its delays in `[channels]`, on virtual time, so none on the link).
pub(crate) fn robot_link(
    cfg: &bridge::BridgeConfig,
    t_m_s: f64,
    lockstep: bool,
) -> Result<bridge::Link> {
    bridge::Link::bind(
        cfg.hardware_addr,
        cfg.bridge_addr,
        Kind::Command,
        if lockstep { 0 } else { cfg.link_delay_ns() },
        cfg.in_flight(t_m_s),
    )
    .with_context(|| format!("binding the hardware address {}", cfg.hardware_addr))
}

/// The flags' ranges, each named.
fn check(args: &EmulatorArgs) -> Result<()> {
    if !(args.phase.is_finite() && (0.0..1.0).contains(&args.phase)) {
        bail!(
            "--phase must be within 0 and 1 (a fraction of T_m), got {}",
            args.phase
        );
    }
    if !(args.drift_ppm.is_finite() && args.drift_ppm.abs() <= 1000.0) {
        bail!(
            "--drift-ppm must be within -1000 and 1000, got {}",
            args.drift_ppm
        );
    }
    if let Some(p) = args.rt_priority
        && !(1..=99).contains(&p)
    {
        bail!("--rt-priority must be within 1 and 99 (SCHED_FIFO), got {p}");
    }
    Ok(())
}

/// The robot the emulator plays: the scenario's, or one whose arm is heavier or lighter than
/// the model the controllers and the bridge's predictor use (`emulator_mass_scale`); its safe
/// state has the scenario's `[watchdog.safe_state]` gains.
pub(crate) fn robot(setup: &scenario::Setup) -> Emulator {
    let cfg = setup.bridge();
    let mut robot = setup.model().clone();
    if cfg.emulator_mass_scale != 1.0 {
        for body in robot.bodies.iter_mut().skip(1) {
            body.inertia.scale(cfg.emulator_mass_scale);
        }
        tracing::warn!(
            scale = cfg.emulator_mass_scale,
            "the emulated arm's masses and inertias differ from the model's"
        );
    }
    Emulator::new(
        robot,
        setup.initial().clone(),
        setup.t_m_s(),
        setup.watchdog().safe_state,
        cfg.command_timeout_periods,
    )
}

/// What the robot saw of the end, for the timing report: the stop obeyed and the largest
/// torques applied.
pub(crate) fn report_end(obj: &mut serde_json::Map<String, serde_json::Value>, emu: &Emulator) {
    obj.insert(
        "stop".into(),
        match emu.stopped() {
            Some((s, tick)) => serde_json::json!({
                "reason": bridge::StopReason::from_code(s.reason),
                "code": s.reason,
                "tick": tick,
            }),
            None => serde_json::Value::Null,
        },
    );
    obj.insert(
        "max_abs_tau_nm".into(),
        serde_json::json!(emu.max_abs_tau()),
    );
}

/// How long the emulator goes on after SIGINT or SIGTERM (ns), waiting for the bridge's stop:
/// a Ctrl-C reaches every process of the terminal at once, and a robot does not end with the
/// bridge host's signal, so it obeys the stop the bridge sends as it ends.
pub(crate) const GRACE_NS: u64 = 500_000_000;

/// The end of the emulator's loop: a signal, then a state that acknowledges the stop sent, or
/// [`GRACE_NS`].
#[derive(Default)]
pub(crate) struct Grace {
    until: Option<u64>,
    /// A state with the stopped bit went out.
    acknowledged: bool,
}

impl Grace {
    pub(crate) fn over(&mut self, shell: &NodeShell) -> bool {
        if !shell.stopped() {
            return false;
        }
        let until = *self.until.get_or_insert(deadline::now_ns() + GRACE_NS);
        self.acknowledged || deadline::now_ns() > until
    }

    /// `emu`'s state just went out.
    pub(crate) fn sent(&mut self, emu: &Emulator) {
        self.acknowledged |= emu.state().status & bridge::wire::STATUS_STOPPED != 0;
    }
}

/// How often a lock-step emulator repeats a state nobody answered.
pub(crate) const REPEAT_NS: u64 = 100_000_000;
