//! `launcher run`: the four node processes over iceoryx2, supervised.

use anyhow::{Context, Result, anyhow, bail};
use launcher::node::Mode;
use scenario::Setup;
use std::io::{BufRead, BufReader};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, ExitCode, Stdio};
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
    name: &'static str,
    child: Child,
    /// A pidfd of the child: readable the moment it exits, so a death is seen at once.
    pidfd: Option<std::os::fd::OwnedFd>,
}

/// The supervision bit of a node (what the plant replaces when it dies).
fn supervision_bit(name: &str) -> u32 {
    match name {
        "arm_ctrl" => messages::Supervision::ARM,
        "base_ctrl" => messages::Supervision::BASE,
        "passivity" => messages::Supervision::PASSIVITY,
        _ => 0,
    }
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
fn spawn(name: &'static str, bin: &str, o: &RunOptions) -> Result<(Running, ChildStdout)> {
    let RunOptions {
        scenario,
        mode,
        out,
        prefix,
        impair,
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
    for i in impair {
        cmd.arg("--impair").arg(i);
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
    cmd.stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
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
    let pidfd = pidfd_open(child.id());
    Ok((Running { name, child, pidfd }, stdout))
}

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

/// Creates `out` and checks that a file can be written in it (the plant writes the recording
/// there, long after the nodes have started).
fn check_output_folder(out: &Path) -> Result<()> {
    let what = || {
        format!(
            "--out {}: cannot create the output folder or write in it",
            out.display()
        )
    };
    std::fs::create_dir_all(out).with_context(what)?;
    let probe = out.join(".launcher-write-check");
    std::fs::write(&probe, b"").with_context(what)?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// What `launcher run` was asked to do.
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    pub scenario: &'a Path,
    pub mode: Mode,
    pub out: &'a Path,
    pub prefix: &'a str,
    pub figures: bool,
    pub impair: &'a [String],
    pub trigger: launcher::node::Trigger,
    pub plant: PlantSide,
    /// Lock-step: the CPU every node runs on.
    pub cpu: Option<usize>,
    /// `--plant bridge` with an external robot at this address instead of the emulator.
    pub robot: Option<std::net::SocketAddr>,
}

pub fn run(o: &RunOptions) -> Result<ExitCode> {
    let RunOptions {
        scenario,
        mode,
        out,
        prefix,
        figures,
        impair,
        ..
    } = *o;
    let setup = Setup::load_with(scenario, impair)?;
    for w in &setup.model.nonphysical_inertia {
        tracing::warn!(
            "{}: {w}; loaded as `accept_nonphysical_inertia` asks",
            scenario.display()
        );
    }
    // Before any shared memory or process: a run that cannot write its recording is refused.
    check_output_folder(out)?;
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
        bail!(
            "another run is active on the iceoryx2 prefix `{prefix}` ({alive} live nodes); stop it or pass another --prefix"
        );
    }
    if transport::remove_run_files(&config, prefix) > 0 {
        tracing::debug!(node = "launcher", "removed files left by an earlier run");
    }

    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .context("installing the SIGINT/SIGTERM handler")?;

    // A bare loop on absolute 1 ms deadlines beside the nodes, like cyclictest: what the
    // operating system gives, to compare the stack's figures with.
    let baseline_stop = Arc::new(AtomicBool::new(false));
    let baseline = (mode == Mode::Realtime).then(|| {
        let stop = baseline_stop.clone();
        let period = (setup.file.t_m_s * 1e9) as u64;
        std::thread::spawn(move || -> Option<serde_json::Value> {
            let mut stats = transport::LoopStats::new("baseline").ok()?;
            launcher::node::realtime_setup("baseline");
            let mut next = transport::deadline::now_ns() + period;
            while !stop.load(Ordering::Relaxed) {
                transport::deadline::sleep_until(next);
                let woke = transport::deadline::now_ns();
                stats.cycle(next, woke, transport::deadline::now_ns(), period);
                next += period;
            }
            Some(stats.to_json())
        })
    });
    let (tx, rx) = mpsc::channel();
    let bar = launcher::progress::run_bar(setup.ticks, setup.file.t_m_s);
    let mut nodes: Vec<Running> = Vec::new();
    let start = Instant::now();
    let bus = transport::Bus::open("launcher", prefix)?;
    let supervision = bus.publisher::<messages::Supervision>()?;
    let mut failure = None;
    let failure = &mut failure;
    let result = (|| -> Result<()> {
        for (name, bin) in node_list(o.plant, o.robot.is_some()) {
            let (running, stdout) = spawn(name, bin, o)?;
            nodes.push(running);
            forward(name, stdout, tx.clone(), (bar.clone(), setup.file.t_m_s));
            // Wait for this node's ready report before the next (the plant last).
            let t0 = Instant::now();
            loop {
                if stop.load(Ordering::Relaxed) {
                    bail!("interrupted while starting {name}");
                }
                match rx.recv_timeout(Duration::from_millis(20)) {
                    Ok((n, line)) if n == name && line.starts_with("ready") => break,
                    Ok(_) => {}
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(e) => bail!("{name}: {e}"),
                }
                for n in nodes.iter_mut() {
                    if let Ok(Some(status)) = n.child.try_wait() {
                        bail!("node {} exited while starting ({status})", n.name);
                    }
                }
                if t0.elapsed() > Duration::from_secs(20) {
                    bail!("node {name} did not report ready within 20 s");
                }
            }
            tracing::debug!(node = name, "ready");
        }
        tracing::info!(node = "launcher", scenario = %setup.file.name, ?mode, "all nodes ready, running");
        loop {
            if stop.load(Ordering::Relaxed) {
                tracing::warn!(node = "launcher", "interrupted: stopping the nodes");
                return Ok(());
            }
            for n in nodes.iter_mut() {
                if let Ok(Some(status)) = n.child.try_wait() {
                    if n.name == "plant" && status.success() {
                        return Ok(());
                    }
                    let seen_ns = transport::deadline::now_ns();
                    let at = start.elapsed().as_secs_f64();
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
                    *failure = Some(serde_json::json!({
                        "node": n.name,
                        "status": status.to_string(),
                        "t_s": at,
                        "seen_ns": seen_ns,
                    }));
                    bail!("node {} exited ({status}) at {at:.3} s", n.name);
                }
            }
            wait_any(&nodes, Duration::from_millis(50));
        }
    })();
    // The plant stops itself on an interrupt and finishes the recording; give it a moment.
    stop_all(&mut nodes, Duration::from_millis(900));
    bar.finish_and_clear();
    drop(supervision);
    drop(bus);
    let _ = transport::cleanup_stale(&config);
    transport::remove_run_files(&config, prefix);
    baseline_stop.store(true, Ordering::Relaxed);
    let baseline = baseline.and_then(|h| h.join().ok().flatten());
    if let Err(e) = result {
        // The plant finished its files on SIGTERM: say in them what failed.
        if let Some(f) = failure.take() {
            let path = out.join("summary.json");
            if let Ok(text) = std::fs::read_to_string(&path)
                && let Ok(mut v) = serde_json::from_str::<serde_json::Value>(&text)
                && let Some(obj) = v.as_object_mut()
            {
                obj.insert("failure".into(), f);
                let _ = serde_json::to_string_pretty(&v).map(|j| std::fs::write(&path, j));
            }
        }
        return Err(e);
    }
    // The nodes' timing reports, printed as they exited.
    let mut timing = serde_json::Map::new();
    while let Ok((name, line)) = rx.try_recv() {
        if let Some(j) = line.strip_prefix("timing ")
            && let Ok(v) = serde_json::from_str::<serde_json::Value>(j)
        {
            timing.insert(name.to_string(), v);
        }
    }
    if let Some(b) = baseline {
        timing.insert("baseline".to_string(), b);
    }
    let summary_path = out.join("summary.json");
    let text = std::fs::read_to_string(&summary_path)
        .with_context(|| format!("{}: the plant wrote no summary", summary_path.display()))?;
    let mut summary: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not JSON", summary_path.display()))?;
    if let Some(obj) = summary.as_object_mut() {
        obj.insert(
            "mode".into(),
            serde_json::json!(format!("{mode:?}").to_lowercase()),
        );
        obj.insert("timing".into(), serde_json::Value::Object(timing.clone()));
    }
    let json = serde_json::to_string_pretty(&summary)?;
    std::fs::write(&summary_path, &json)
        .with_context(|| format!("{}: cannot write", summary_path.display()))?;
    print_timing(&timing);
    if figures {
        report::render_run(out)
            .with_context(|| format!("{}: drawing the figures", out.display()))?;
    }
    println!("{json}");
    Ok(ExitCode::SUCCESS)
}

/// The timing table on stderr: one row per loop, microseconds.
fn print_timing(timing: &serde_json::Map<String, serde_json::Value>) {
    let f = |v: &serde_json::Value, a: &str, b: &str| {
        v[a][b]
            .as_f64()
            .map(|x| format!("{x:9.1}"))
            .unwrap_or_else(|| "        -".into())
    };
    eprintln!(
        "{:<10} {:>8} {:>7} | wake p50   p99      max | compute p50  p99      max | state->torque p50  p99   max",
        "loop", "cycles", "misses"
    );
    for (name, v) in timing {
        eprintln!(
            "{name:<10} {:>8} {:>7} | {}{}{} | {}{}{} | {}{}{}",
            v["cycles"].as_u64().unwrap_or(0),
            v["deadline_misses"].as_u64().unwrap_or(0),
            f(v, "wake_latency", "p50_us"),
            f(v, "wake_latency", "p99_us"),
            f(v, "wake_latency", "max_us"),
            f(v, "compute", "p50_us"),
            f(v, "compute", "p99_us"),
            f(v, "compute", "max_us"),
            f(v, "state_to_torque_latency", "p50_us"),
            f(v, "state_to_torque_latency", "p99_us"),
            f(v, "state_to_torque_latency", "max_us"),
        );
    }
}
