//! What a campaign run costs: runs per second of the paper scenario (`paper_passivity`, with
//! the PC) on 1 and on 2 threads, and one run without recording (`sim::summarize`, what
//! `campaign run` does per run) against the plant's bare integration of the same steps
//! (`PlantUnit::step` with its inputs held at zero: RK4 over ABA and nothing else). It measures
//! and prints, it does not judge: the figures depend on the host and on what else runs on it
//! (issue 26 asks for a 1-to-2-core ratio of at least 1.9 and a run at most 1.1x the bare
//! integration).
//!
//! ```sh
//! cargo bench -p campaign --bench throughput              # 60 s runs, 4 per thread count
//! cargo bench -p campaign --bench throughput -- 8 20      # 8 runs per count, 20 s each
//! ```
#![allow(clippy::print_stdout, clippy::unwrap_used)]

use scenario::Setup;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let nums: Vec<f64> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .filter_map(|a| a.parse().ok())
        .collect();
    let runs = nums.first().map_or(4, |&n| n as usize).max(2);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml");
    let mut setup = Setup::load(&path).expect("paper scenario");
    if let Some(&d) = nums.get(1) {
        let mut f = setup.file().clone();
        f.duration_s = d;
        setup = Setup::new(f, &path).expect("duration");
    }
    let ticks = setup.ticks();
    println!(
        "paper_passivity, {} s simulated ({ticks} periods of {} s), {runs} runs per thread count; host: {} CPUs",
        setup.file().duration_s,
        setup.t_m_s(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );

    // The plant's bare integration of the same steps, and one run without recording, in turn.
    let (mut bare, mut run) = (Vec::new(), Vec::new());
    for _ in 0..3 {
        let t = Instant::now();
        let mut p = setup.plant_unit();
        for _ in 0..ticks {
            p.step();
        }
        std::hint::black_box(p.state());
        bare.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        std::hint::black_box(sim::summarize(&setup));
        run.push(t.elapsed().as_secs_f64());
    }
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "bare plant integration: {:.3} s (min of 3: {:?})",
        min(&bare),
        bare.iter()
            .map(|x| (x * 1e3).round() / 1e3)
            .collect::<Vec<_>>()
    );
    println!(
        "run without recording:  {:.3} s (min of 3: {:?})",
        min(&run),
        run.iter()
            .map(|x| (x * 1e3).round() / 1e3)
            .collect::<Vec<_>>()
    );
    println!("run / bare integration: {:.3}", min(&run) / min(&bare));

    // Runs per second on 1 and on 2 threads (the same runs, taken from a shared counter).
    let mut rates = Vec::new();
    for threads in [1usize, 2] {
        let next = std::sync::atomic::AtomicUsize::new(0);
        let t = Instant::now();
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| {
                    while next.fetch_add(1, std::sync::atomic::Ordering::Relaxed) < runs {
                        std::hint::black_box(sim::summarize(&setup));
                    }
                });
            }
        });
        let rate = runs as f64 / t.elapsed().as_secs_f64();
        println!(
            "{threads} thread(s): {runs} runs in {:.2} s, {rate:.3} runs/s",
            t.elapsed().as_secs_f64()
        );
        rates.push(rate);
    }
    println!("2 threads / 1 thread: {:.3}", rates[1] / rates[0]);
}
