//! `launcher campaign slurm --submit` against a real Slurm on this host: munged, slurmctld and
//! slurmd started with a configuration of the test's own (its own munge socket, ports, state
//! and spool folders), a campaign submitted as an array of 4 and its merge job, the merged file
//! compared row for row with a local run of the same campaign; the daemons stopped and their
//! files removed at the end, whatever happened.
//!
//! Where Slurm cannot start (not installed, not root, a daemon that does not come up), the test
//! prints `SKIPPED (slurm): <why>` on stderr and returns: counted by the harness as a pass of
//! nothing, never of the comparison (docs/campaigns.md). With `SATBOT_REQUIRE_SLURM=1`, as
//! `.ci/run` sets it after installing Slurm, a Slurm that cannot start fails the test instead.

use campaign::Row;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn skip(why: &str) {
    if std::env::var_os("SATBOT_REQUIRE_SLURM").is_some_and(|v| v == "1") {
        panic!("Slurm is required here (SATBOT_REQUIRE_SLURM=1) but cannot start: {why}");
    }
    eprintln!("SKIPPED (slurm): {why}");
}

fn which(tool: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .chain(["/usr/sbin".into(), "/sbin".into()])
        .map(|d| d.join(tool))
        .find(|p| p.is_file())
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// The daemons and the folder; stopped and removed when dropped (also on a failed assert).
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    munged_pid: Option<i32>,
    slurm_started: bool,
}

impl Cluster {
    fn tool(&self, tool: &str) -> Command {
        let mut c = Command::new(which(tool).unwrap_or_else(|| tool.into()));
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn log_tail(&self) -> String {
        let mut s = String::new();
        for f in ["log/slurmctld.log", "log/slurmd.log", "munged.log"] {
            if let Ok(t) = std::fs::read_to_string(self.dir.join(f)) {
                let lines: Vec<&str> = t.lines().collect();
                s += &format!(
                    "--- {f}:\n{}\n",
                    lines[lines.len().saturating_sub(8)..].join("\n")
                );
            }
        }
        s
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if self.slurm_started {
            // The pids first: the daemons remove their pid files as they exit.
            let pids: Vec<i32> = ["slurmctld.pid", "slurmd.pid"]
                .iter()
                .filter_map(|f| read_pid(&self.dir.join(f)))
                .collect();
            let _ = self.tool("scontrol").arg("shutdown").output();
            // Both daemons end after `scontrol shutdown`; wait for them, then make sure.
            for pid in pids {
                {
                    let t = Instant::now();
                    // SAFETY: signal 0 only probes whether our daemon still runs.
                    while unsafe { libc::kill(pid, 0) } == 0
                        && t.elapsed() < Duration::from_secs(10)
                    {
                        std::thread::sleep(Duration::from_millis(100));
                    }
                    // SAFETY: the daemon this test started, by its pid.
                    unsafe { libc::kill(pid, libc::SIGKILL) };
                    wait_gone(pid);
                }
            }
        }
        if let Some(pid) = self.munged_pid {
            // SAFETY: the munged this test started, by its pid.
            unsafe { libc::kill(pid, libc::SIGTERM) };
            wait_gone(pid);
        }
        // The daemons write their state and seed files as they exit: removed after that.
        for _ in 0..20 {
            let _ = std::fs::remove_dir_all(&self.dir);
            if !self.dir.exists() {
                break;
            }
            std::thread::sleep(Duration::from_millis(250));
        }
    }
}

/// Waits (at most 10 s) until process `pid` is gone.
fn wait_gone(pid: i32) {
    let t = Instant::now();
    // SAFETY: signal 0 only probes whether the process still exists.
    while unsafe { libc::kill(pid, 0) } == 0 && t.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn read_pid(p: &Path) -> Option<i32> {
    std::fs::read_to_string(p).ok()?.trim().parse().ok()
}

/// Starts munged and the two Slurm daemons; `Err(why)` when they cannot start here.
fn start() -> Result<Cluster, String> {
    for t in [
        "munged",
        "slurmctld",
        "slurmd",
        "sbatch",
        "scontrol",
        "sinfo",
    ] {
        if which(t).is_none() {
            return Err(format!(
                "`{t}` not found (apt-get install -y slurm-wlm munge)"
            ));
        }
    }
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        return Err("not root: this single-host Slurm runs its daemons as root".into());
    }
    let key = Path::new("/etc/munge/munge.key");
    if !key.exists() {
        return Err(format!(
            "{} missing (the munge package makes it)",
            key.display()
        ));
    }
    let dir = std::env::temp_dir().join(format!("campaign-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for d in ["state", "spool", "log", "munge"] {
        std::fs::create_dir_all(dir.join(d)).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let mut c = Cluster {
        conf: dir.join("slurm.conf"),
        dir: dir.clone(),
        munged_pid: None,
        slurm_started: false,
    };
    let socket = dir.join("munge/munge.socket");
    let o = Command::new(which("munged").expect("checked"))
        .arg("--force")
        .arg(format!("--socket={}", socket.display()))
        .arg(format!(
            "--pid-file={}",
            dir.join("munge/munged.pid").display()
        ))
        .arg(format!("--log-file={}", dir.join("munged.log").display()))
        .arg(format!(
            "--seed-file={}",
            dir.join("munge/munged.seed").display()
        ))
        .output()
        .map_err(|e| format!("munged: {e}"))?;
    if !o.status.success() {
        return Err(format!(
            "munged did not start: {}",
            String::from_utf8_lossy(&o.stderr).trim()
        ));
    }
    c.munged_pid = read_pid(&dir.join("munge/munged.pid"));
    let host = Command::new("hostname")
        .arg("-s")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .map_err(|e| format!("hostname: {e}"))?;
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mem_mb = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("MemTotal:"))
                .and_then(|l| {
                    l.split_whitespace()
                        .nth(1)
                        .and_then(|k| k.parse::<u64>().ok())
                })
        })
        .map_or(1024, |kb| kb / 1024 * 9 / 10);
    let d = dir.display();
    let conf = format!(
        "ClusterName=campaigntest\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\n\
         AuthType=auth/munge\nAuthInfo=socket={sock}\nCredType=cred/munge\n\
         StateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
         SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
         SlurmctldLogFile={d}/log/slurmctld.log\nSlurmdLogFile={d}/log/slurmd.log\n\
         ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n\
         SelectTypeParameters=CR_Core\nSchedulerType=sched/backfill\n\
         SchedulerParameters=bf_interval=1,sched_interval=2\nReturnToService=2\nMpiDefault=none\n\
         JobAcctGatherType=jobacct_gather/none\nSlurmctldPort={p1}\nSlurmdPort={p2}\n\
         NodeName={host} CPUs={cpus} RealMemory={mem_mb} State=UNKNOWN\n\
         PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
        sock = socket.display(),
        p1 = free_port(),
        p2 = free_port(),
    );
    std::fs::write(&c.conf, conf).map_err(|e| format!("{}: {e}", c.conf.display()))?;
    for daemon in ["slurmctld", "slurmd"] {
        let o = c
            .tool(daemon)
            .arg("-f")
            .arg(&c.conf)
            .output()
            .map_err(|e| format!("{daemon}: {e}"))?;
        c.slurm_started = true;
        if !o.status.success() {
            return Err(format!(
                "{daemon} did not start: {}\n{}",
                String::from_utf8_lossy(&o.stderr).trim(),
                c.log_tail()
            ));
        }
    }
    let t = Instant::now();
    loop {
        let o = c.tool("sinfo").args(["-h", "-o", "%T"]).output();
        if let Ok(o) = &o
            && String::from_utf8_lossy(&o.stdout).trim() == "idle"
        {
            return Ok(c);
        }
        if t.elapsed() > Duration::from_secs(30) {
            return Err(format!(
                "the node is not idle after 30 s (sinfo: {:?})\n{}",
                o.map(|o| String::from_utf8_lossy(&o.stdout).to_string()),
                c.log_tail()
            ));
        }
        std::thread::sleep(Duration::from_millis(300));
    }
}

fn campaign_file(dir: &Path) -> PathBuf {
    let p = dir.join("c.toml");
    let text = format!(
        r#"name = "slurmtest"
scenario = {:?}
runs = 8
seed = 5
duration_s = 6.0
[[disperse]]
key = "model.link.satellite.mass_kg"
dist = "uniform"
apply = "scale"
low = 0.9
high = 1.1
[[disperse]]
key = "t_b_s"
dist = "uniform"
low = 0.4
high = 0.6
step = 0.001
[[disperse]]
key = "channels.base_to_plant.drop_probability"
dist = "uniform"
low = 0.0
high = 0.01
"#,
        repo()
            .join("scenarios/paper_passivity.toml")
            .display()
            .to_string()
    );
    std::fs::write(&p, text).expect("write campaign");
    p
}

fn rows(path: &Path) -> Vec<Row> {
    let mut r = campaign::results_file::read(path).expect("results").rows;
    r.sort_by_key(|r| r.run);
    r.iter().map(Row::without_wall).collect()
}

#[test]
fn slurm_array_of_4_and_its_merge_job_equal_a_local_run() {
    let cluster = match start() {
        Ok(c) => c,
        Err(why) => return skip(&why),
    };
    let work = cluster.dir.join("work");
    std::fs::create_dir_all(&work).expect("work dir");
    let file = campaign_file(&work);
    let out = work.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_launcher"))
        .args(["campaign", "slurm"])
        .arg(&file)
        .args(["--tasks", "4", "--submit", "--out"])
        .arg(&out)
        .env("SLURM_CONF", &cluster.conf)
        .current_dir(repo())
        .output()
        .expect("launcher");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let merge_id = stdout
        .lines()
        .find_map(|l| l.strip_prefix("merge job "))
        .expect("merge job id")
        .to_string();
    // Wait for the merge job to end (it runs after the array).
    let t = Instant::now();
    let state = loop {
        let o = cluster
            .tool("scontrol")
            .args(["show", "job", &merge_id])
            .output()
            .expect("scontrol");
        let text = String::from_utf8_lossy(&o.stdout).to_string();
        let state = text
            .split_whitespace()
            .find_map(|w| w.strip_prefix("JobState="))
            .unwrap_or("")
            .to_string();
        if ["COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL"].contains(&state.as_str()) {
            break state;
        }
        assert!(
            t.elapsed() < Duration::from_secs(300),
            "merge job {merge_id} not done after 300 s: {text}\n{}",
            cluster.log_tail()
        );
        std::thread::sleep(Duration::from_millis(500));
    };
    let logs: Vec<String> = std::fs::read_dir(&out)
        .expect("out")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "out"))
        .map(|p| {
            format!(
                "{}: {}",
                p.display(),
                std::fs::read_to_string(&p).unwrap_or_default()
            )
        })
        .collect();
    assert_eq!(
        state,
        "COMPLETED",
        "merge job: {state}\n{}",
        logs.join("\n")
    );
    for k in 0..4 {
        assert!(
            out.join(format!("results-{k}-of-4.jsonl")).exists(),
            "shard {k}"
        );
    }
    assert!(out.join("report.md").exists(), "the merge job's report");
    let merged = rows(&out.join("results.jsonl"));
    let local = work.join("local");
    let o = Command::new(env!("CARGO_BIN_EXE_launcher"))
        .args(["campaign", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&local)
        .current_dir(repo())
        .stdout(Stdio::null())
        .output()
        .expect("launcher");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(merged.len(), 8);
    assert_eq!(merged, rows(&local.join("results.jsonl")));
    eprintln!(
        "slurm: array of 4 and merge job {merge_id} completed in {:.0} s; merged = local",
        t.elapsed().as_secs_f64()
    );
    drop(cluster);
}
