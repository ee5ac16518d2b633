//! The threads that serve a run without being one of its loops: the MCAP writer
//! (`sim::McapThread`) and the live view's server and proxy ([`crate::live::view`]). They run on
//! the default scheduler, never at a SCHED_FIFO priority (a viewer's traffic must never compete
//! with a 1 kHz period), and on the CPUs the 1 kHz loops do not use where [`crate::rt_sched`]
//! placed those loops on one (`--placement fast-last`: the last CPU for the fast loops, the
//! others for the base controller and these). Linux threads inherit their creator's policy and
//! CPUs, so a node places its own thread here before it starts them, then moves to its loop's
//! plan; [`report`] reads back from the kernel what each of them got.

use serde_json::{Value, json};

/// The CPUs this process may use that `fast` does not hold; `None` when `fast` is empty (the
/// loops were not placed) or holds them all (one CPU: nowhere else to go).
pub fn cpus_beside(fast: &[usize]) -> Option<Vec<usize>> {
    if fast.is_empty() {
        return None;
    }
    let rest: Vec<usize> = crate::rt_sched::allowed_cpus()
        .into_iter()
        .filter(|c| !fast.contains(c))
        .collect();
    (!rest.is_empty()).then_some(rest)
}

/// The calling thread on the default scheduler and, given `cpus`, on those CPUs; a warning
/// where the kernel refuses.
pub fn place_calling_thread(cpus: Option<&[usize]>) {
    // The default scheduler; the CPUs below (an empty set leaves them as they are).
    crate::rt_sched::reset_to(&[]);
    if let Some(cpus) = cpus
        && let Err(e) = crate::rt_sched::set_cpus(cpus)
    {
        tracing::warn!(?cpus, "background thread: CPU placement refused ({e})");
    }
}

/// One thread as the kernel sees it: name, policy and priority from `/proc/self/task/TID/stat`
/// (fields 40 and 41), CPUs from its `status`.
fn thread_entry(task: &std::path::Path) -> Option<Value> {
    let name = std::fs::read_to_string(task.join("comm")).ok()?;
    let stat = std::fs::read_to_string(task.join("stat")).ok()?;
    // Fields after the `(comm)` start at field 3 (state).
    let rest: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let priority: i64 = rest.get(40 - 3)?.parse().ok()?;
    let policy = match rest.get(41 - 3)?.parse::<i32>().ok()? {
        libc::SCHED_OTHER => "other",
        libc::SCHED_FIFO => "fifo",
        libc::SCHED_RR => "rr",
        libc::SCHED_BATCH => "batch",
        libc::SCHED_IDLE => "idle",
        _ => "unknown",
    };
    let status = std::fs::read_to_string(task.join("status")).ok()?;
    let cpus = status
        .lines()
        .find_map(|l| l.strip_prefix("Cpus_allowed_list:"))?
        .trim()
        .to_string();
    Some(json!({
        "name": name.trim(),
        "policy": policy,
        "priority": priority,
        "cpus": cpus,
    }))
}

/// The scheduling of this process's threads whose name starts with one of `prefixes`, read
/// from the kernel (for `summary.json`: what was in force, not what was asked for).
pub fn report(prefixes: &[&str]) -> Value {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return Value::Null;
    };
    let mut threads: Vec<Value> = dir
        .filter_map(|e| e.ok())
        .filter_map(|e| thread_entry(&e.path()))
        .filter(|t| {
            t["name"]
                .as_str()
                .is_some_and(|n| prefixes.iter().any(|p| n.starts_with(p)))
        })
        .collect();
    threads.sort_by_key(|t| t["name"].as_str().unwrap_or_default().to_string());
    Value::Array(threads)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_placed_thread_is_read_back_on_the_default_scheduler_and_its_cpus() {
        let cpus = crate::rt_sched::allowed_cpus();
        let one = vec![cpus[0]];
        let r = std::thread::Builder::new()
            .name("bgtest-thread".into())
            .spawn(move || {
                place_calling_thread(Some(&one));
                report(&["bgtest"])
            })
            .unwrap()
            .join()
            .unwrap();
        let t = &r.as_array().unwrap()[0];
        assert_eq!(t["name"], "bgtest-thread");
        assert_eq!(t["policy"], "other");
        assert_eq!(t["cpus"], cpus[0].to_string());
    }

    #[test]
    fn beside_the_fast_cpus_are_the_others_or_none() {
        let all = crate::rt_sched::allowed_cpus();
        assert_eq!(cpus_beside(&[]), None);
        assert_eq!(cpus_beside(&all), None);
        if let Some((last, rest)) = all.split_last()
            && !rest.is_empty()
        {
            assert_eq!(cpus_beside(&[*last]), Some(rest.to_vec()));
        }
    }
}
