//! Real-time scheduling of the loops of a `--mode realtime` run, the way real-time Linux stacks
//! set it up (ros2_control, cyclictest): SCHED_FIFO, memory locked, a CPU placement.
//!
//! * Priorities are rate-monotonic: the shorter the period, the higher the priority. The 1 kHz
//!   loops (plant, arm, observer) sit above the 2 Hz base controller, so a base update (the
//!   heaviest computation of the stack) never delays a 1 kHz period. Within the 1 kHz band the
//!   order follows a period's data flow: the plant (it stands for the hardware clock and starts
//!   every period), then the arm (its torque is what keeps the arm stable), then the observer.
//!   The launcher's baseline loop, the cyclictest-like reference, runs at the arm's priority and
//!   on the arm's CPUs, so the comparison of their wake-ups is fair. The launcher's supervision
//!   (it tells the plant a node died) runs with the base controller.
//! * The launcher decides and probes once, warns once where the system does not permit it, and
//!   hands each node its plan in the environment ([`PRIORITY_ENV`], [`CPUS_ENV`], [`MLOCK_ENV`]);
//!   a node applies it (`node::realtime_setup`, for the span of its loop) and reports what the kernel says it got
//!   ([`describe`]), so `summary.json` shows what was in force, not what was asked for.
//! * Only real time: a lock-step run is a chain of hand-overs that keeps one CPU busy from start
//!   to end; under SCHED_FIFO it would starve that CPU for the whole run.

use serde_json::json;

/// SCHED_FIFO priority of the node (1-99); absent: the default scheduler.
pub const PRIORITY_ENV: &str = "SATBOT_RT_PRIORITY";
/// The CPUs the node's loop may run on (`1` or `0,1`); absent: any.
pub const CPUS_ENV: &str = "SATBOT_RT_CPUS";
/// `1`: lock the node's memory (mlockall), so that no page fault delays a period.
pub const MLOCK_ENV: &str = "SATBOT_RT_MLOCK";

/// The highest priority the stack asks for: below the kernel's own FIFO 99 threads (migration,
/// watchdog), leaving room above for a user's tools (a test's stopping thread, cyclictest).
pub const TOP_PRIORITY: i32 = 80;

/// How the loops are scheduled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Policy {
    /// SCHED_FIFO, rate-monotonic priorities (the default where permitted).
    RateMonotonic,
    /// SCHED_FIFO at one priority for every loop (what ros2_control's controller manager does
    /// with its default 50); for comparison.
    Uniform(i32),
    /// The default scheduler (`--no-rt`).
    Off,
}

/// Where the loops run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Placement {
    /// The 1 kHz loops (plant, arm, observer, the baseline loop; bridge and emulator) on the
    /// last CPU this process may use, the base controller on the others. CPU 0 takes the
    /// device interrupts on this kind of VM, and the event wake-ups of `--trigger state`
    /// stay on one CPU (a plain context switch instead of an inter-processor interrupt).
    FastLast,
    /// No affinity: the kernel places and migrates the loops.
    Free,
}

/// Whether this process may use real-time scheduling, and if not, what is missing.
#[derive(Clone, Debug)]
pub struct Permission {
    /// The highest SCHED_FIFO priority permitted (0: none).
    pub max_priority: i32,
    /// mlockall of a whole process is permitted (CAP_IPC_LOCK or no memlock limit).
    pub mlock: bool,
    /// What is missing, in words, with how to grant it (empty if nothing is).
    pub missing: Vec<String>,
}

/// The bit of CAP_SYS_NICE and CAP_IPC_LOCK in `/proc/self/status` `CapEff`.
const CAP_SYS_NICE: u32 = 23;
const CAP_IPC_LOCK: u32 = 14;

fn has_capability(bit: u32) -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("CapEff:"))
                .and_then(|v| u64::from_str_radix(v.trim(), 16).ok())
        })
        .is_some_and(|caps| caps & (1 << bit) != 0)
}

fn rlimit(resource: libc::__rlimit_resource_t) -> Option<libc::rlim_t> {
    let mut r = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes into the valid struct `r`.
    (unsafe { libc::getrlimit(resource, &mut r) } == 0).then_some(r.rlim_cur)
}

/// Tries SCHED_FIFO at `priority` on a scratch thread (the caller's scheduling is untouched):
/// the only test that also sees cgroup limits (RT group scheduling with no runtime for the
/// cgroup) and security modules. `Err` carries the error.
fn fifo_works(priority: i32) -> Result<(), std::io::Error> {
    std::thread::spawn(move || {
        let p = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: sched_setscheduler on the calling (scratch) thread with a valid param.
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &p) } == 0 {
            Ok(())
        } else {
            Err(std::io::Error::last_os_error())
        }
    })
    .join()
    .unwrap_or_else(|_| Err(std::io::Error::other("probe thread panicked")))
}

/// What this process may do, found by trying (see [`fifo_works`]) and by reading its
/// capabilities and limits to say what is missing.
pub fn probe() -> Permission {
    let nice = has_capability(CAP_SYS_NICE);
    let rtprio = rlimit(libc::RLIMIT_RTPRIO).unwrap_or(0);
    let mut missing = Vec::new();
    let limit = if nice {
        TOP_PRIORITY
    } else {
        (rtprio.min(TOP_PRIORITY as libc::rlim_t)) as i32
    };
    let max_priority = if limit < 1 {
        // SAFETY: geteuid cannot fail.
        let who = if unsafe { libc::geteuid() } == 0 {
            "root, but without CAP_SYS_NICE (a container or a bounding set dropped it)"
        } else {
            "no CAP_SYS_NICE"
        };
        missing.push(format!(
            "SCHED_FIFO: {who} and an rtprio limit of {rtprio} (grant one: run as root, \
             `setcap cap_sys_nice,cap_ipc_lock+ep` on the launcher and target/release/*_node, \
             an `@realtime - rtprio 99` line in /etc/security/limits.conf for your group, or \
             `docker run --cap-add=sys_nice --ulimit rtprio=99`)"
        ));
        0
    } else {
        match fifo_works(limit) {
            Ok(()) => limit,
            Err(e) => {
                missing.push(format!(
                    "SCHED_FIFO: refused ({e}) although {} (RT group scheduling may give this \
                     cgroup no real-time runtime: raise cpu.rt_runtime_us of the cgroup, or \
                     run outside it)",
                    if nice {
                        "CAP_SYS_NICE is held".to_string()
                    } else {
                        format!("the rtprio limit is {rtprio}")
                    }
                ));
                0
            }
        }
    };
    if max_priority > 0 && max_priority < TOP_PRIORITY {
        tracing::debug!(
            max_priority,
            "rtprio limit below {TOP_PRIORITY}: priorities shifted down"
        );
    }
    let memlock = rlimit(libc::RLIMIT_MEMLOCK);
    let mlock = has_capability(CAP_IPC_LOCK) || memlock == Some(libc::RLIM_INFINITY);
    if !mlock {
        missing.push(format!(
            "mlockall: no CAP_IPC_LOCK and a memlock limit of {} kB (grant one: \
             `setcap cap_ipc_lock+ep`, `@realtime - memlock unlimited` in limits.conf, or \
             `docker run --ulimit memlock=-1`)",
            memlock.map_or("unknown".into(), |m| (m / 1024).to_string())
        ));
    }
    Permission {
        max_priority,
        mlock,
        missing,
    }
}

/// A loop's plan: its priority (None: the default scheduler), its CPUs (None: any), whether
/// it locks its memory.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Plan {
    pub priority: Option<i32>,
    pub cpus: Option<Vec<usize>>,
    pub mlock: bool,
}

/// Rate-monotonic priority of a loop, below `top` (the permitted maximum, at most
/// [`TOP_PRIORITY`]); order kept as long as `top` leaves room, never below 1.
pub fn rate_monotonic(node: &str, top: i32) -> i32 {
    let below = match node {
        // The hardware side of a period: the plant, or the bridge and the emulator.
        "plant" | "bridge" | "emulator" => 0,
        "arm_ctrl" | "baseline" => 1,
        "passivity" => 2,
        // 2 Hz, the longest period, and the launcher's supervision: the lowest.
        _ => 20,
    };
    (top - below).max(1)
}

/// Whether `node` runs at the fast rate (1 kHz): not the base controller, nor the launcher's
/// supervision.
fn fast(node: &str) -> bool {
    matches!(
        node,
        "plant" | "bridge" | "emulator" | "arm_ctrl" | "baseline" | "passivity"
    )
}

/// The CPUs this process may run on.
pub fn allowed_cpus() -> Vec<usize> {
    // SAFETY: a zeroed cpu_set_t is valid; the kernel fills it; CPU_ISSET reads it.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return Vec::new();
        }
        (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect()
    }
}

/// The plan of loop `node` under `policy` and `placement`, within what `perm` permits.
pub fn plan(node: &str, policy: Policy, placement: Placement, perm: &Permission) -> Plan {
    let top = perm.max_priority;
    let priority = match policy {
        Policy::Off => None,
        _ if top < 1 => None,
        Policy::RateMonotonic => Some(rate_monotonic(node, top)),
        Policy::Uniform(p) => Some(p.clamp(1, top)),
    };
    // Placed only under SCHED_FIFO: on the default scheduler, a loop pinned to one CPU waits
    // there behind whatever else runs, where the other CPU may be free.
    let cpus = match (priority, placement) {
        (None, _) | (_, Placement::Free) => None,
        (_, Placement::FastLast) => {
            let all = allowed_cpus();
            match all.split_last() {
                Some((last, rest)) if !rest.is_empty() => Some(if fast(node) {
                    vec![*last]
                } else {
                    rest.to_vec()
                }),
                // One CPU (or unknown): nothing to place.
                _ => None,
            }
        }
    };
    Plan {
        priority,
        cpus,
        mlock: policy != Policy::Off && perm.mlock,
    }
}

/// The environment that hands `plan` to a node process (set, or removed).
pub fn env_of(plan: &Plan) -> [(&'static str, Option<String>); 3] {
    [
        (PRIORITY_ENV, plan.priority.map(|p| p.to_string())),
        (
            CPUS_ENV,
            plan.cpus.as_ref().map(|c| {
                c.iter()
                    .map(|c| c.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            }),
        ),
        (MLOCK_ENV, plan.mlock.then(|| "1".to_string())),
    ]
}

/// Reads a node's plan from its environment (what [`env_of`] wrote).
pub fn plan_from_env() -> Plan {
    let priority = std::env::var(PRIORITY_ENV)
        .ok()
        .and_then(|v| v.parse::<i32>().ok())
        .map(|p| p.clamp(1, 99));
    let cpus = std::env::var(CPUS_ENV).ok().map(|v| {
        v.split(',')
            .filter_map(|c| c.trim().parse::<usize>().ok())
            .collect::<Vec<_>>()
    });
    let mlock = std::env::var(MLOCK_ENV).is_ok_and(|v| v == "1");
    Plan {
        priority,
        cpus: cpus.filter(|c| !c.is_empty()),
        mlock,
    }
}

/// Applies `plan` to the calling thread (priority, CPUs) and process (mlockall). The launcher
/// probed the permission before; a failure here is unexpected and is said once per loop.
pub fn apply(node: &str, plan: &Plan) {
    if let Some(cpus) = &plan.cpus
        && let Err(e) = set_cpus(cpus)
    {
        tracing::warn!(node, ?cpus, "CPU placement refused ({e})");
    }
    if plan.mlock {
        // SAFETY: plain syscall; locks the pages mapped now and later.
        if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
            tracing::warn!(
                node,
                "mlockall refused ({})",
                std::io::Error::last_os_error()
            );
        }
    }
    if let Some(priority) = plan.priority {
        let p = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: sched_setscheduler on the calling thread with a valid param.
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &p) } != 0 {
            tracing::warn!(
                node,
                priority,
                "SCHED_FIFO refused ({}); running with the default scheduler",
                std::io::Error::last_os_error()
            );
        }
    }
}

/// Back to the default scheduler and the CPUs `cpus` (those the thread had before
/// [`apply`]: a user's `taskset` stays in force; empty: the CPUs as they are), for the calling
/// thread (memory stays locked).
pub fn reset_to(cpus: &[usize]) {
    let p = libc::sched_param { sched_priority: 0 };
    // SAFETY: sched_setscheduler on the calling thread with a valid param; lowering the
    // policy needs no permission.
    unsafe { libc::sched_setscheduler(0, libc::SCHED_OTHER, &p) };
    if !cpus.is_empty() {
        // Back to CPUs the thread had: nothing to say if the kernel refuses.
        let _ = set_cpus(cpus);
    }
}

/// The calling thread on `cpus`.
pub fn set_cpus(cpus: &[usize]) -> std::io::Result<()> {
    // SAFETY: a zeroed cpu_set_t is valid; CPU_SET and sched_setaffinity get valid pointers
    // and the set's true size.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        for &c in cpus {
            libc::CPU_SET(c, &mut set);
        }
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// What the kernel says the calling thread got: policy, priority, CPUs, locked memory.
pub fn describe() -> serde_json::Value {
    // SAFETY: sched_getscheduler / sched_getparam on the calling thread, into a valid param.
    let (policy, priority) = unsafe {
        let mut p = libc::sched_param { sched_priority: 0 };
        let pol = libc::sched_getscheduler(0);
        libc::sched_getparam(0, &mut p);
        (pol, p.sched_priority)
    };
    let policy = match policy {
        libc::SCHED_FIFO => "fifo",
        libc::SCHED_RR => "rr",
        libc::SCHED_OTHER => "other",
        libc::SCHED_BATCH => "batch",
        libc::SCHED_IDLE => "idle",
        _ => "unknown",
    };
    let locked_kb = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmLck:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        });
    json!({
        "policy": policy,
        "priority": priority,
        "cpus": allowed_cpus(),
        "locked_kb": locked_kb,
    })
}

fn read_number(path: &str) -> Option<i64> {
    std::fs::read_to_string(path).ok()?.trim().parse().ok()
}

/// The host's side: RT throttling (`sched_rt_runtime_us` of `sched_rt_period_us`: how much of
/// each period real-time tasks may take before ordinary ones get the CPU; -1 = no limit), the
/// kernel, the CPUs. Written into `summary.json` so that a timing table says where it came from.
pub fn host() -> serde_json::Value {
    let kernel = std::fs::read_to_string("/proc/sys/kernel/version")
        .ok()
        .map(|s| s.trim().to_string());
    json!({
        "sched_rt_runtime_us": read_number("/proc/sys/kernel/sched_rt_runtime_us"),
        "sched_rt_period_us": read_number("/proc/sys/kernel/sched_rt_period_us"),
        "kernel_version": kernel,
        "preempt_rt": std::path::Path::new("/sys/kernel/realtime").exists(),
        "cpus_allowed": allowed_cpus(),
    })
}

/// The `"scheduling"` entry of a run's `summary.json`: what was asked (`realtime`: a run on
/// deadlines; lock-step schedules nothing), what was permitted, the host.
pub fn report(
    realtime: bool,
    policy: Policy,
    placement: Placement,
    perm: Option<&Permission>,
) -> serde_json::Value {
    let policy = match (realtime, policy) {
        (false, _) | (_, Policy::Off) => "off".to_string(),
        (_, Policy::RateMonotonic) => "rate_monotonic".to_string(),
        (_, Policy::Uniform(p)) => format!("uniform_{p}"),
    };
    serde_json::json!({
        "policy": policy,
        "placement": match placement {
            Placement::FastLast => "fast_last",
            Placement::Free => "free",
        },
        "max_priority": perm.map(|p| p.max_priority),
        "mlock_permitted": perm.map(|p| p.mlock),
        "missing": perm.map(|p| p.missing.clone()).unwrap_or_default(),
        "host": host(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn permitted(max: i32) -> Permission {
        Permission {
            max_priority: max,
            mlock: true,
            missing: Vec::new(),
        }
    }

    #[test]
    fn rate_monotonic_puts_the_fast_loops_above_the_base_and_the_baseline_with_the_arm() {
        let p = |n| rate_monotonic(n, TOP_PRIORITY);
        assert!(p("plant") > p("arm_ctrl") && p("arm_ctrl") > p("passivity"));
        assert!(p("passivity") > p("base_ctrl"));
        assert_eq!(p("baseline"), p("arm_ctrl"));
        // A low rtprio limit shifts everything down, never to 0.
        assert_eq!(rate_monotonic("base_ctrl", 5), 1);
        assert_eq!(rate_monotonic("plant", 5), 5);
    }

    #[test]
    fn plans_follow_the_policy_and_the_permission() {
        let rm = plan(
            "arm_ctrl",
            Policy::RateMonotonic,
            Placement::Free,
            &permitted(80),
        );
        assert_eq!(
            rm,
            Plan {
                priority: Some(79),
                cpus: None,
                mlock: true
            }
        );
        let u = plan(
            "base_ctrl",
            Policy::Uniform(50),
            Placement::Free,
            &permitted(40),
        );
        assert_eq!(u.priority, Some(40), "clamped to what is permitted");
        let none = plan(
            "plant",
            Policy::RateMonotonic,
            Placement::FastLast,
            &Permission {
                max_priority: 0,
                mlock: false,
                missing: vec!["x".into()],
            },
        );
        assert_eq!(
            none,
            Plan::default(),
            "not permitted: the default scheduler"
        );
        assert_eq!(
            plan("plant", Policy::Off, Placement::FastLast, &permitted(80)),
            Plan::default()
        );
    }

    #[test]
    fn the_plan_travels_through_the_environment_intact() {
        let p = Plan {
            priority: Some(79),
            cpus: Some(vec![0, 3]),
            mlock: true,
        };
        let env = env_of(&p);
        assert_eq!(env[0], (PRIORITY_ENV, Some("79".into())));
        assert_eq!(env[1], (CPUS_ENV, Some("0,3".into())));
        assert_eq!(env[2], (MLOCK_ENV, Some("1".into())));
        assert!(env_of(&Plan::default()).iter().all(|(_, v)| v.is_none()));
    }

    #[test]
    fn describe_reads_the_kernel_state_back() {
        let d = describe();
        assert_eq!(d["policy"], "other");
        assert!(d["cpus"].as_array().is_some_and(|c| !c.is_empty()));
    }
}
