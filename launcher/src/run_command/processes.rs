//! The node processes of a run: which ones, in which order, how each is started (its command
//! line, its scheduling plan, its death with the launcher), how its output is read, and how
//! they are stopped.

use super::{PlantSide, RunOptions};
use anyhow::{Context, Result, anyhow, bail};
use runtime::node::Mode;
use runtime::rt_sched::{self, Permission, Plan, plan};
use schedule::NodeId;
use std::io::{BufRead, BufReader};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, ChildStdout, Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The nodes, in start order: the plant last, once every controller listens.
const NODES: [(&str, &str); 4] = [
    (NodeId::Arm.name(), "arm_node"),
    (NodeId::Base.name(), "base_node"),
    (NodeId::Passivity.name(), "passivity_node"),
    (NodeId::Plant.name(), "plant_node"),
];

/// [`NODES`] for `plant`: with the bridge, the emulator (the robot) starts first and the
/// bridge, which reports ready once the robot answers, stands in as "plant" for the supervisor
/// (its end ends the run, it is stopped first).
/// With `--robot` (an external robot) there is no emulator. With the base controller on
/// another host (`--host`), the gateway takes its place here.
pub(super) fn node_list(
    plant: PlantSide,
    external_robot: bool,
    remote_base: bool,
) -> Vec<(&'static str, &'static str)> {
    let mut v = NODES.to_vec();
    if remote_base {
        for n in v.iter_mut().filter(|n| n.1 == "base_node") {
            n.1 = "gateway_node";
        }
    }
    if plant == PlantSide::Bridge {
        v.retain(|(name, _)| *name != "plant");
        if !external_robot {
            v.push(("emulator", "emulator_node"));
        }
        v.push(("plant", "bridge_node"));
    }
    v
}

/// A started node.
pub(super) struct Running {
    /// The node's role for the supervisor (`plant` for whatever plays the robot).
    pub(super) name: &'static str,
    /// What the node is called in the timing table and the failure: its role, or `bridge`.
    pub(super) label: &'static str,
    pub(super) child: Child,
    /// A pidfd of the child: readable the moment it exits, so a death is seen at once.
    pidfd: Option<std::os::fd::OwnedFd>,
}

/// The label ([`Running::label`]) of the node in role `name`; the role itself if none has it.
pub(super) fn label_of(nodes: &[Running], name: &str) -> String {
    nodes
        .iter()
        .find(|n| n.name == name)
        .map_or(name.to_string(), |n| n.label.to_string())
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
pub(super) fn wait_any(nodes: &[Running], timeout: Duration) {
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

/// The command line of node binary `bin`: the run's scenario, mode, prefix, folder and
/// overrides, as the launcher was given them.
fn node_command(bin: &str, o: &RunOptions, out: &Path) -> Result<Command> {
    let mut cmd = Command::new(node_binary(bin)?);
    cmd.arg("--scenario")
        .arg(o.scenario)
        .arg("--mode")
        .arg(match o.mode {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
        })
        .arg("--prefix")
        .arg(o.prefix)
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
    if let Some(p) = o.pace {
        cmd.arg("--pace").arg(p.to_string());
    }
    cmd.arg("--trigger").arg(match o.trigger {
        runtime::node::Trigger::Deadline => "deadline",
        runtime::node::Trigger::State => "state",
    });
    if let (Some(live), "plant_node" | "bridge_node") = (o.live, bin) {
        cmd.arg("--live").arg(live.to_string());
        if let Some(w) = o.live_wait {
            cmd.arg("--live-wait").arg(w.to_string());
        }
    }
    if let (Some(robot), "bridge_node") = (o.robot, bin) {
        cmd.arg("--robot").arg(robot.to_string());
    }
    if let (Some(r), "gateway_node") = (&o.remote_base, bin) {
        cmd.arg("--listen").arg(&r.listen);
        cmd.arg("--on-link-loss").arg(r.on_loss.flag());
        cmd.arg("--peer-wait").arg(r.peer_wait_s.to_string());
        if let Some(a) = r.auth {
            cmd.arg("--auth").arg(a);
        }
    }
    Ok(cmd)
}

/// Starts one node; it dies with the launcher (PR_SET_PDEATHSIG), whatever kills the launcher.
pub(super) fn spawn(
    name: &'static str,
    bin: &str,
    o: &RunOptions,
    out: &Path,
    rt: Option<&Permission>,
) -> Result<(Running, ChildStdout, ChildStderr)> {
    let mut cmd = node_command(bin, o, out)?;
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
    let label = match bin {
        "bridge_node" => "bridge",
        "gateway_node" => "base_link",
        _ => name,
    };
    let running = Running {
        name,
        label,
        child,
        pidfd,
    };
    Ok((running, stdout, stderr))
}

/// Copies a node's log lines to stderr, around the progress bar, until the node exits.
pub(super) fn forward_stderr(stderr: ChildStderr) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            runtime::progress::eprint_line(&line);
        }
    })
}

/// The period of the plant's last progress report.
static LAST_REPORT: AtomicU64 = AtomicU64::new(0);

/// The period of the plant's last progress report (every 1000 periods), 0 before the first.
pub(super) fn last_reported_period() -> u64 {
    LAST_REPORT.load(Ordering::Relaxed)
}

/// Reads a node's stdout lines into a channel (ready and done reports); the plant's progress
/// reports move `bar` instead.
pub(super) fn forward(
    name: &'static str,
    stdout: ChildStdout,
    tx: mpsc::Sender<(&'static str, String)>,
    (bar, t_m_s): (indicatif::ProgressBar, f64),
) {
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if runtime::progress::update(&bar, t_m_s, &line) {
                // The bar's position is the plant's last report (periods).
                LAST_REPORT.store(bar.position(), Ordering::Relaxed);
                continue;
            }
            if let Some(addr) = line.strip_prefix("live ") {
                runtime::progress::eprint_line(&format!(
                    "launcher: live at ws://{addr} (Foxglove: Open connection; the 3D panel's URDF: {})",
                    runtime::live::view::URDF_URL
                ));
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
pub(super) fn stop_all(nodes: &mut [Running], grace: Duration) {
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
