//! The hardware emulator's start and end (its binary is `launcher/src/bin/emulator_node.rs`; its loops
//! are `realtime` and `lockstep`, the robot it plays `robot`). The emulator plays the robot on the far side of the bridge's UDP link, with the
//! plant's dynamics and a clock of its own (absolute `T_m` deadlines, like a robot's control
//! cycle), at any phase against the bridge host's grid (`--phase`) and running fast or slow
//! (`--drift-ppm`), as a real robot's crystal does. Each cycle it takes the newest valid command,
//! integrates one `T_m` under it (or applies the safe state when the link watchdog says
//! commands stopped, or a stop packet came) and sends the state that ends the period. It runs
//! until stopped: hardware does not end with the run.

use crate::robot::{robot, robot_link};
use anyhow::{Result, bail};
use runtime::node::{Mode, NodeArgs, NodeShell};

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
            let plan = runtime::rt_sched::Plan {
                priority: Some(p),
                cpus: None,
                mlock: true,
            };
            runtime::node::realtime_with("emulator", &plan)
        }
        None => runtime::node::realtime_setup("emulator"),
    };
    shell.ready("emulator");
    if lockstep {
        shell.pin_lockstep("emulator");
        return crate::lockstep::lockstep_loop(&shell, &mut link, &mut emu);
    }
    let clock = crate::realtime::RobotClock::new(
        setup.t_m_s(),
        args.phase,
        args.drift_ppm,
        args.report_first,
    );
    crate::realtime::realtime_loop(&shell, clock, &mut link, &mut emu)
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
