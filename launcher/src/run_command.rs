//! `launcher run`: the four node processes over iceoryx2, supervised.

use anyhow::{Context, Result, anyhow, bail};
use launcher::node::Mode;
use launcher::rt_sched::{self, Permission, Placement, Plan, Policy, plan};
use launcher::signals;
use scenario::{Overrides, Setup};
use serde_json::{Value, json};
use std::io::{BufRead, BufReader};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, ChildStdout, Command, ExitCode, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How long the plant holds the safe state on the record after a node died, before the
/// launcher stops the run.
const SAFE_HOLD: Duration = Duration::from_millis(100);

/// The nodes, in start order: the plant last, once every controller listens.
const NODES: [(&str, &str); 4] = [
    ("arm_ctrl", "arm_node"),
    ("base_ctrl", "base_node"),
    ("passivity", "passivity_node"),
    ("plant", "plant_node"),
];

/// What takes the plant's place in `launcher run`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PlantSide {
    /// The simulated plant node.
    Sim,
    /// The hardware emulator behind the UDP bridge (the path a real robot takes).
    Bridge,
}

/// [`NODES`] for `plant`: with the bridge, the emulator (the robot) starts first and the
/// bridge, which reports ready once the robot answers, stands in as "plant" for the supervisor
/// (its end ends the run, it is stopped first).
/// With `--robot` (an external robot) there is no emulator.
fn node_list(plant: PlantSide, external_robot: bool) -> Vec<(&'static str, &'static str)> {
    let mut v = NODES.to_vec();
    if plant == PlantSide::Bridge {
        v.retain(|(name, _)| *name != "plant");
        if !external_robot {
            v.push(("emulator", "emulator_node"));
        }
        v.push(("plant", "bridge_node"));
    }
    v
}

struct Running {
    /// The node's role for the supervisor (`plant` for whatever plays the robot).
    name: &'static str,
    /// What the node is called in the timing table and the failure: its role, or `bridge`.
    label: &'static str,
    child: Child,
    /// A pidfd of the child: readable the moment it exits, so a death is seen at once.
    pidfd: Option<std::os::fd::OwnedFd>,
}

/// The supervision bit of a node (what the plant replaces when it dies; 0 for the plant).
fn supervision_bit(name: &str) -> u32 {
    schedule::NodeId::from_name(name).map_or(0, schedule::NodeId::supervision_bit)
}

fn pidfd_open(pid: u32) -> Option<std::os::fd::OwnedFd> {
    use std::os::fd::FromRawFd;
    // SAFETY: pidfd_open(2) on our own child's pid; the fd is owned from here on.
    let fd = unsafe { libc::syscall(libc::SYS_pidfd_open, pid as libc::pid_t, 0) };
    // SAFETY: a non-negative return is a new file descriptor nobody else owns.
    (fd >= 0).then(|| unsafe { std::os::fd::OwnedFd::from_raw_fd(fd as i32) })
}

/// Sleeps until a child exits or `timeout` passes (poll(2) on the pidfds; a plain sleep where
/// pidfds are not available).
fn wait_any(nodes: &[Running], timeout: Duration) {
    use std::os::fd::AsRawFd;
    let mut fds: Vec<libc::pollfd> = nodes
        .iter()
        .filter_map(|n| n.pidfd.as_ref())
        .map(|fd| libc::pollfd {
            fd: fd.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        })
        .collect();
    if fds.is_empty() {
        std::thread::sleep(timeout);
        return;
    }
    // SAFETY: fds is a valid array of pollfd for the duration of the call.
    unsafe {
        libc::poll(
            fds.as_mut_ptr(),
            fds.len() as libc::nfds_t,
            timeout.as_millis() as i32,
        )
    };
}

fn node_binary(bin: &str) -> Result<PathBuf> {
    let exe = std::env::current_exe().context("locating the launcher executable")?;
    let p = exe
        .parent()
        .map(|d| d.join(bin))
        .ok_or_else(|| anyhow!("no folder for {}", exe.display()))?;
    if !p.exists() {
        bail!(
            "node binary {} not found (build the launcher package: cargo build -p launcher)",
            p.display()
        );
    }
    Ok(p)
}

/// Starts one node; it dies with the launcher (PR_SET_PDEATHSIG), whatever kills the launcher.
fn spawn(
    name: &'static str,
    bin: &str,
    o: &RunOptions,
    out: &Path,
    rt: Option<&Permission>,
) -> Result<(Running, ChildStdout, ChildStderr)> {
    let RunOptions {
        scenario,
        mode,
        prefix,
        trigger,
        ..
    } = *o;
    let mut cmd = Command::new(node_binary(bin)?);
    cmd.arg("--scenario")
        .arg(scenario)
        .arg("--mode")
        .arg(match mode {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
        })
        .arg("--prefix")
        .arg(prefix)
        .arg("--out")
        .arg(out);
    for i in &o.overrides.impair {
        cmd.arg("--impair").arg(i);
    }
    if let Some(d) = o.overrides.duration_s {
        cmd.arg("--duration").arg(d.to_string());
    }
    if let Some(cpu) = o.cpu {
        cmd.arg("--cpu").arg(cpu.to_string());
    }
    cmd.arg("--trigger").arg(match trigger {
        launcher::node::Trigger::Deadline => "deadline",
        launcher::node::Trigger::State => "state",
    });
    if let (Some(robot), "bridge_node") = (o.robot, bin) {
        cmd.arg("--robot").arg(robot.to_string());
    }
    // Its scheduling plan (real time only), or none: whatever the launcher's environment says.
    let plan = rt.map_or_else(Plan::default, |perm| plan(name, o.rt, o.placement, perm));
    for (key, value) in rt_sched::env_of(&plan) {
        match value {
            Some(v) => cmd.env(key, v),
            None => cmd.env_remove(key),
        };
    }
    // Stderr through the launcher: its log lines go around the progress bar.
    cmd.stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: prctl is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            Ok(())
        });
    }
    let mut child = cmd.spawn().with_context(|| format!("starting {name}"))?;
    let stdout = child
        .stdout
        .take()
        .ok_or_else(|| anyhow!("{name}: no stdout"))?;
    let stderr = child
        .stderr
        .take()
        .ok_or_else(|| anyhow!("{name}: no stderr"))?;
    let pidfd = pidfd_open(child.id());
    let label = if bin == "bridge_node" { "bridge" } else { name };
    Ok((
        Running {
            name,
            label,
            child,
            pidfd,
        },
        stdout,
        stderr,
    ))
}

/// Copies a node's log lines to stderr, around the progress bar, until the node exits.
fn forward_stderr(stderr: ChildStderr) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            launcher::progress::eprint_line(&line);
        }
    })
}

/// The period of the plant's last progress report.
static LAST_REPORT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Reads a node's stdout lines into a channel (ready and done reports); the plant's progress
/// reports move `bar` instead.
fn forward(
    name: &'static str,
    stdout: ChildStdout,
    tx: mpsc::Sender<(&'static str, String)>,
    (bar, t_m_s): (indicatif::ProgressBar, f64),
) {
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if launcher::progress::update(&bar, t_m_s, &line) {
                // The bar's position is the plant's last report (periods).
                LAST_REPORT.store(bar.position(), Ordering::Relaxed);
                continue;
            }
            if tx.send((name, line)).is_err() {
                break;
            }
        }
    });
}

/// Stops the run: SIGTERM to the plant first while the controllers still answer (in lock-step
/// it needs one more period to notice, then finishes its recording), then SIGTERM to the rest;
/// SIGKILL to anything left after `grace`.
fn stop_all(nodes: &mut [Running], grace: Duration) {
    let t0 = Instant::now();
    let term = |n: &mut Running| {
        if let Ok(None) = n.child.try_wait() {
            // SAFETY: kill(2) on our own child's pid.
            unsafe { libc::kill(n.child.id() as libc::pid_t, libc::SIGTERM) };
        }
    };
    if let Some(plant) = nodes.iter_mut().find(|n| n.name == "plant") {
        term(plant);
        while t0.elapsed() < grace * 2 / 3 && matches!(plant.child.try_wait(), Ok(None)) {
            std::thread::sleep(Duration::from_millis(2));
        }
    }
    nodes.iter_mut().for_each(term);
    while t0.elapsed() < grace
        && nodes
            .iter_mut()
            .any(|n| matches!(n.child.try_wait(), Ok(None)))
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    for n in nodes.iter_mut() {
        if let Ok(None) = n.child.try_wait() {
            tracing::warn!(
                node = n.name,
                "did not stop within {grace:?} of SIGTERM; killed"
            );
            let _ = n.child.kill();
            let _ = n.child.wait();
        }
    }
}

/// What `launcher run` was asked to do.
pub struct RunOptions<'a> {
    pub scenario: &'a Path,
    pub mode: Mode,
    /// `None`: a fresh folder under `out/`.
    pub out: Option<&'a Path>,
    pub force: bool,
    pub prefix: &'a str,
    pub figures: bool,
    pub overrides: Overrides,
    pub trigger: launcher::node::Trigger,
    pub plant: PlantSide,
    pub link_delay_ms: Option<f64>,
    /// Lock-step: the CPU every node runs on.
    pub cpu: Option<usize>,
    /// Real time: how the loops are scheduled, and where they run.
    pub rt: Policy,
    pub placement: Placement,
    /// `--plant bridge` with an external robot at this address instead of the emulator.
    pub robot: Option<std::net::SocketAddr>,
}

/// How the supervision of a run ended.
enum Supervised {
    /// The plant (or the bridge) finished and exited cleanly.
    Finished,
    /// SIGINT or SIGTERM reached the launcher.
    Interrupted,
    /// A node exited while the run was on.
    Died {
        name: &'static str,
        label: &'static str,
        status: String,
        wall_s: f64,
    },
}

/// A node's lines, as `(node, line)`.
type Lines = (&'static str, String);

/// What the supervision of a run holds: the nodes, their log forwarders, their stdout lines,
/// the progress bar and the supervision topic.
struct Watch {
    nodes: Vec<Running>,
    logs: Vec<std::thread::JoinHandle<()>>,
    tx: mpsc::Sender<Lines>,
    rx: mpsc::Receiver<Lines>,
    bar: indicatif::ProgressBar,
    supervision: transport::Publisher<messages::Supervision>,
    start: Instant,
}

/// `sim::Verdict` of a summary's `verdict` string.
fn verdict_of(summary: &Value) -> sim::Verdict {
    match summary["verdict"].as_str() {
        Some("converged") => sim::Verdict::Converged,
        Some("bounded") => sim::Verdict::Bounded,
        Some("diverged") => sim::Verdict::Diverged,
        Some("interrupted") => sim::Verdict::Interrupted,
        _ => sim::Verdict::Failed,
    }
}

/// The supervised part of a run: the nodes started (the plant last, each once the one before
/// reported ready) and watched until the plant finishes, a node dies or a signal comes.
fn supervise(
    o: &RunOptions,
    out: &Path,
    setup: &Setup,
    w: &mut Watch,
    perm: Option<&Permission>,
) -> Result<Supervised> {
    let Watch {
        nodes,
        logs,
        tx,
        rx,
        bar,
        supervision,
        start,
    } = w;
    let start = *start;
    for (name, bin) in node_list(o.plant, o.robot.is_some()) {
        let (running, stdout, stderr) = spawn(name, bin, o, out, perm)?;
        nodes.push(running);
        forward(name, stdout, tx.clone(), (bar.clone(), setup.t_m_s()));
        logs.push(forward_stderr(stderr));
        // Wait for this node's ready report before the next (the plant last).
        let t0 = Instant::now();
        loop {
            if signals::stopped() {
                tracing::warn!(node = "launcher", "interrupted while starting {name}");
                return Ok(Supervised::Interrupted);
            }
            match rx.recv_timeout(Duration::from_millis(20)) {
                Ok((n, line)) if n == name && line.starts_with("ready") => break,
                Ok(_) => {}
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(e) => bail!("{name}: {e}"),
            }
            for n in nodes.iter_mut() {
                if let Ok(Some(status)) = n.child.try_wait() {
                    bail!("node {} exited while starting ({status})", n.label);
                }
            }
            if t0.elapsed() > Duration::from_secs(20) {
                bail!("node {name} did not report ready within 20 s");
            }
        }
        tracing::debug!(node = name, "ready");
    }
    tracing::info!(node = "launcher", scenario = %setup.name(), mode = ?o.mode, "all nodes ready, running");
    // The supervision below is on the dead-node path (the plant's safe state waits for it):
    // under SCHED_FIFO, at the base controller's priority and on its CPUs, for as long as it
    // runs (threads started before keep their scheduling; the figures after are drawn on the
    // default scheduler).
    if let Some(p) = perm {
        rt_sched::apply("launcher", &plan("launcher", o.rt, o.placement, p));
    }
    loop {
        if signals::stopped() {
            tracing::warn!(node = "launcher", "interrupted: stopping the nodes");
            return Ok(Supervised::Interrupted);
        }
        for n in nodes.iter_mut() {
            if let Ok(Some(status)) = n.child.try_wait() {
                if n.name == "plant" && status.success() {
                    return Ok(Supervised::Finished);
                }
                // A node that a terminal's Ctrl-C reached with the launcher stops with it.
                if signals::stopped() {
                    return Ok(Supervised::Interrupted);
                }
                let seen_ns = transport::deadline::now_ns();
                // Tell the plant at once, so it replaces that node's input by the safe
                // state, and let it hold the safe state for a few periods on the record.
                let bit = supervision_bit(n.name);
                if bit != 0 {
                    supervision.send(&messages::Supervision {
                        dead: bit,
                        stamp_ns: seen_ns,
                    })?;
                    std::thread::sleep(SAFE_HOLD);
                }
                return Ok(Supervised::Died {
                    name: n.name,
                    label: n.label,
                    status: status.to_string(),
                    wall_s: start.elapsed().as_secs_f64(),
                });
            }
        }
        wait_any(nodes, Duration::from_millis(50));
    }
}

/// Real time with scheduling on: what the system permits, found once; one warning naming what
/// is missing and how to grant it, then the run goes on with what is permitted.
fn probe_realtime(o: &RunOptions) -> Option<Permission> {
    if o.mode != Mode::Realtime || o.rt == Policy::Off {
        return None;
    }
    let perm = rt_sched::probe();
    if !perm.missing.is_empty() {
        tracing::warn!(
            node = "launcher",
            "real-time scheduling not fully permitted here, running without what is missing \
             (--no-rt silences this): {}",
            perm.missing.join("; ")
        );
    }
    Some(perm)
}

/// The `"scheduling"` entry of `summary.json`: what was asked, what was permitted, the host.
fn scheduling_report(o: &RunOptions, perm: Option<&Permission>) -> Value {
    let policy = match (o.mode, o.rt) {
        (Mode::Lockstep, _) | (_, Policy::Off) => "off".to_string(),
        (_, Policy::RateMonotonic) => "rate_monotonic".to_string(),
        (_, Policy::Uniform(p)) => format!("uniform_{p}"),
    };
    json!({
        "policy": policy,
        "placement": match o.placement {
            Placement::FastLast => "fast_last",
            Placement::Free => "free",
        },
        "max_priority": perm.map(|p| p.max_priority),
        "mlock_permitted": perm.map(|p| p.mlock),
        "missing": perm.map(|p| p.missing.clone()).unwrap_or_default(),
        "host": rt_sched::host(),
    })
}

pub fn run(o: &RunOptions) -> Result<ExitCode> {
    let setup = Setup::load_with_overrides(o.scenario, &o.overrides)?;
    for w in &setup.model().nonphysical_inertia {
        tracing::warn!(
            "{}: {w}; loaded as `accept_nonphysical_inertia` asks",
            o.scenario.display()
        );
    }
    let prefix = o.prefix;
    // Before any shared memory or process: a run that cannot write its recording, or would
    // mix its files with an earlier run's, is refused.
    let out =
        launcher::out_dir::prepare(o.out, setup.name(), o.force, &launcher::out_dir::RUN_FILES)?;
    let out = out.as_path();
    let config = transport::run_config(prefix)?;
    let removed = transport::cleanup_stale(&config)?;
    if removed > 0 {
        tracing::warn!(
            node = "launcher",
            removed,
            "removed the resources of nodes of an earlier run that died"
        );
    }
    let alive = transport::alive_nodes(&config)?;
    if alive > 0 {
        return Err(launcher::usage::UsageError(format!(
            "--prefix {prefix}: another run is active on this iceoryx2 prefix ({alive} live nodes); stop it or pass another --prefix"
        ))
        .into());
    }
    if transport::remove_run_files(&config, prefix) > 0 {
        tracing::debug!(node = "launcher", "removed files left by an earlier run");
    }
    signals::install().context("installing the SIGINT/SIGTERM handler")?;
    tracing::info!(node = "launcher", out = %out.display(), "writing the run");

    // A bare loop on absolute 1 ms deadlines beside the nodes, like cyclictest: what the
    // operating system gives, to compare the stack's figures with.
    let baseline_stop = Arc::new(AtomicBool::new(false));
    let perm = probe_realtime(o);
    let baseline = (o.mode == Mode::Realtime).then(|| {
        let stop = baseline_stop.clone();
        let period = (setup.t_m_s() * 1e9) as u64;
        let plan = perm
            .as_ref()
            .map_or_else(Plan::default, |p| plan("baseline", o.rt, o.placement, p));
        std::thread::spawn(move || -> Option<serde_json::Value> {
            let mut stats = transport::LoopStats::new("baseline").ok()?;
            transport::deadline::tighten_timer_slack();
            rt_sched::apply("baseline", &plan);
            let sched = rt_sched::describe();
            let mut next = transport::deadline::now_ns() + period;
            while !stop.load(Ordering::Relaxed) {
                transport::deadline::sleep_until(next);
                let woke = transport::deadline::now_ns();
                let done = transport::deadline::now_ns();
                stats.cycle(next, woke, done, period);
                let skipped;
                (next, skipped) = transport::deadline::skip_missed(next + period, period, done);
                stats.skip(skipped);
            }
            let mut v = stats.to_json();
            if let Some(obj) = v.as_object_mut() {
                obj.insert("sched".into(), sched);
            }
            Some(v)
        })
    });
    let (tx, rx) = mpsc::channel();
    let bus = transport::Bus::open("launcher", prefix)?;
    let mut w = Watch {
        nodes: Vec::new(),
        logs: Vec::new(),
        tx,
        rx,
        bar: launcher::progress::run_bar(setup.ticks(), setup.t_m_s()),
        supervision: bus.publisher::<messages::Supervision>()?,
        start: Instant::now(),
    };
    let result = supervise(o, out, &setup, &mut w, perm.as_ref());
    rt_sched::reset();
    let Watch {
        mut nodes,
        logs,
        rx,
        bar,
        supervision,
        ..
    } = w;
    // The plant stops itself on an interrupt and finishes the recording; give it a moment.
    stop_all(&mut nodes, Duration::from_millis(900));
    // Every node has exited: their last log lines are in the pipes.
    for h in logs {
        let _ = h.join();
    }
    launcher::progress::clear(&bar);
    drop(supervision);
    drop(bus);
    let _ = transport::cleanup_stale(&config);
    transport::remove_run_files(&config, prefix);
    baseline_stop.store(true, Ordering::Relaxed);
    let baseline = baseline.and_then(|h| h.join().ok().flatten());
    let labels: Vec<(&str, &str)> = nodes.iter().map(|n| (n.name, n.label)).collect();
    let label_of = |name: &str| {
        labels
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(name.to_string(), |(_, l)| l.to_string())
    };
    // The nodes' timing reports, printed as they exited.
    let mut timing = serde_json::Map::new();
    while let Ok((name, line)) = rx.try_recv() {
        if let Some(j) = line.strip_prefix("timing ")
            && let Ok(v) = serde_json::from_str::<Value>(j)
        {
            timing.insert(label_of(name), v);
        }
    }
    if let Some(b) = baseline {
        timing.insert("baseline".to_string(), b);
    }

    // The plant's summary (it finishes its files on SIGTERM too), completed with what only
    // the launcher knows; or, where the plant wrote none (killed, or never started), one
    // written here from what is known.
    let summary_path = out.join("summary.json");
    let written = std::fs::read_to_string(&summary_path)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .filter(Value::is_object);
    let plant_wrote = written.is_some();
    let mut summary = written.unwrap_or_else(|| {
        json!({
            "scenario": setup.name(),
            "verdict": "failed",
            "stopped": null,
            "interrupted": null,
            "failure": null,
            "simulated_s": null,
            "ticks": null,
        })
    });
    let supervised = match result {
        Ok(s) => s,
        Err(e) => {
            // A node that could not start: on the record, then the error.
            summary["verdict"] = json!("failed");
            summary["failure"] = json!({
                "node": "launcher", "reason": format!("{e:#}"), "t_s": null, "status": null,
            });
            let _ =
                serde_json::to_string_pretty(&summary).map(|j| std::fs::write(&summary_path, j));
            return Err(e);
        }
    };
    let signal = signals::received();
    match &supervised {
        Supervised::Died {
            name,
            label,
            status,
            wall_s,
        } => {
            // Simulated time: when the plant replaced the dead node's input (its record).
            let input = match *name {
                "arm_ctrl" => Some("arm"),
                "base_ctrl" => Some("base"),
                "passivity" => Some("passivity"),
                _ => None,
            };
            let t_s = input.and_then(|i| {
                summary["inputs"]["safe_state"]
                    .as_array()?
                    .iter()
                    .find(|e| e["input"] == i)?["t_s"]
                    .as_f64()
            });
            let own = *name == "plant" && summary["failure"].is_object();
            if own {
                // The plant side said what failed (e.g. the hardware went silent).
                summary["failure"]["status"] = json!(status);
            } else {
                summary["failure"] = json!({
                    "node": label,
                    "reason": "exited",
                    "status": status,
                    "t_s": t_s,
                    "wall_s": wall_s,
                    // Where the plant had got to by its last progress report (every 1000
                    // periods): a lower bound of the simulated time when no input records it.
                    "last_reported_t_s": LAST_REPORT.load(Ordering::Relaxed) as f64 * setup.t_m_s(),
                });
            }
            summary["verdict"] = json!("failed");
        }
        Supervised::Interrupted => {
            if !plant_wrote {
                summary["verdict"] = json!("interrupted");
                summary["interrupted"] = json!({ "signal": null, "ticks": 0, "t_s": 0.0 });
            }
            // The plant saw the launcher's SIGTERM; the run was stopped by the user's signal.
            if summary["verdict"] == "interrupted"
                && let Some(sig) = signal
            {
                summary["interrupted"]["signal"] = json!(sim::signal_name(sig));
            }
        }
        Supervised::Finished => {
            if !plant_wrote {
                summary["failure"] = json!({
                    "node": label_of("plant"), "reason": "wrote no summary", "t_s": null, "status": null,
                });
            }
        }
    }
    if !plant_wrote {
        tracing::warn!(
            node = "launcher",
            "{}: the plant wrote no summary; recording.csv may end in a partial line and \
             recording.mcap has no summary section (`mcap recover` repairs it)",
            out.display()
        );
        summary["recording_unfinished"] = json!(true);
    }
    if let Some(obj) = summary.as_object_mut() {
        obj.insert("mode".into(), json!(format!("{:?}", o.mode).to_lowercase()));
        obj.insert("timing".into(), Value::Object(timing.clone()));
        obj.insert("scheduling".into(), scheduling_report(o, perm.as_ref()));
        obj.insert(
            "invocation".into(),
            launcher::provenance::invocation(
                o.scenario,
                json!({
                    "mode": format!("{:?}", o.mode).to_lowercase(),
                    "plant": format!("{:?}", o.plant).to_lowercase(),
                    "trigger": format!("{:?}", o.trigger).to_lowercase(),
                    "impair": o.overrides.impair,
                    "duration_s": o.overrides.duration_s,
                    "link_delay_ms": o.link_delay_ms,
                    "cpu": o.cpu,
                    "prefix": o.prefix,
                    "out": o.out.map(|p| p.display().to_string()),
                    "force": o.force,
                }),
            ),
        );
    }
    let json = serde_json::to_string_pretty(&summary)?;
    std::fs::write(&summary_path, &json)
        .with_context(|| format!("{}: cannot write", summary_path.display()))?;
    for line in timing_table(&timing) {
        launcher::progress::eprint_line(&line);
    }
    if o.figures && summary["ticks"].as_u64().is_some_and(|t| t > 0) && plant_wrote {
        let title = launcher::verdict_text::figure_title(&summary);
        report::render_run_titled(out, &title)
            .with_context(|| format!("{}: drawing the figures", out.display()))?;
    }
    println!("{json}");
    let text = launcher::verdict_text::verdict_text(&summary);
    launcher::progress::eprint_line(&format!(
        "launcher: {}: {text}; files in {}",
        setup.name(),
        out.display()
    ));
    Ok(ExitCode::from(sim::exit_status(
        verdict_of(&summary),
        signal,
    )))
}

/// The timing table (stderr): one row per loop, microseconds, at most 100 columns. Only the
/// column groups that some loop measured are printed: in lock-step there are no deadlines, so
/// no wake-up latency and no misses, only cycles and compute time.
fn timing_table(timing: &serde_json::Map<String, Value>) -> Vec<String> {
    const GROUPS: [(&str, &str); 3] = [
        ("wake_latency", "wake"),
        ("compute", "compute"),
        ("state_to_torque_latency", "state->torque"),
    ];
    let has = |key: &str| timing.values().any(|v| v[key]["p50_us"].is_f64());
    let groups: Vec<(&str, &str)> = GROUPS.into_iter().filter(|(k, _)| has(k)).collect();
    if timing.is_empty() {
        return Vec::new();
    }
    let deadlines = has("wake_latency");
    let mut head = format!("{:<10} {:>8}", "loop", "cycles");
    let mut sub = format!("{:<10} {:>8}", "", "");
    if deadlines {
        head.push_str(&format!(" {:>7}", "misses"));
        sub.push_str(&format!(" {:>7}", ""));
    }
    for (_, title) in &groups {
        head.push_str(&format!(" | {:<20}", format!("{title} (us)")));
        sub.push_str(&format!(" | {:>6} {:>6} {:>6}", "p50", "p99", "max"));
    }
    let mut lines = vec![head.trim_end().to_string(), sub.trim_end().to_string()];
    let num = |v: &Value| {
        v.as_f64()
            .map(|x| {
                if x >= 999_999.5 {
                    format!("{x:>6.0e}")
                } else {
                    format!("{x:>6.0}")
                }
            })
            .unwrap_or_else(|| format!("{:>6}", "-"))
    };
    for (name, v) in timing {
        let mut row = format!("{name:<10} {:>8}", v["cycles"].as_u64().unwrap_or(0));
        if deadlines {
            row.push_str(&format!(
                " {:>7}",
                v["deadline_misses"].as_u64().unwrap_or(0)
            ));
        }
        for (key, _) in &groups {
            row.push_str(&format!(
                " | {} {} {}",
                num(&v[*key]["p50_us"]),
                num(&v[*key]["p99_us"]),
                num(&v[*key]["max_us"])
            ));
        }
        lines.push(row);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(wake: bool, s2t: bool) -> Value {
        let h = json!({"p50_us": 33.2, "p99_us": 104.0, "p999_us": 900.0, "max_us": 9576.4});
        json!({
            "cycles": 60000, "deadline_misses": 12,
            "wake_latency": if wake { h.clone() } else { Value::Null },
            "compute": h,
            "state_to_torque_latency": if s2t { json!({"p50_us": 186.0, "p99_us": 560.0, "max_us": 123456.0}) } else { Value::Null },
        })
    }

    #[test]
    fn the_timing_table_fits_100_columns_and_shows_only_what_was_measured() {
        let mut rt = serde_json::Map::new();
        for (n, s2t) in [
            ("plant", true),
            ("arm_ctrl", false),
            ("passivity", false),
            ("baseline", false),
        ] {
            rt.insert(n.into(), stats(true, s2t));
        }
        let lines = timing_table(&rt);
        assert_eq!(lines.len(), 6);
        assert!(lines.iter().all(|l| l.chars().count() <= 100), "{lines:#?}");
        assert!(lines[0].contains("misses") && lines[0].contains("state->torque"));
        // Lock-step: no deadlines, so neither wake-up latency nor misses.
        let mut ls = serde_json::Map::new();
        ls.insert("plant".into(), stats(false, false));
        ls.insert("arm_ctrl".into(), stats(false, false));
        let lines = timing_table(&ls);
        assert!(
            !lines[0].contains("wake") && !lines[0].contains("misses"),
            "{lines:#?}"
        );
        assert!(!lines[0].contains("state->torque"));
        let plant = lines
            .iter()
            .find(|l| l.starts_with("plant"))
            .expect("plant row");
        assert!(!plant.contains(" - "), "{lines:#?}");
    }
}
