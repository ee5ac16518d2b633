//! Runs scenarios in process (no recording) and prints each one's summary as JSON with its
//! wall time: the numbers of README's tables.
//!
//! `cargo run --release -p sim --example pc_numbers -- [--beta-limit X] [--impair SPEC]...
//! scenarios/NAME.toml...` (`--beta-limit inf`: eq. (20) as printed).

use anyhow::{Context, Result, bail};
use std::time::Instant;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let (mut limit, mut impair, mut files) = (None, Vec::new(), Vec::new());
    while let Some(a) = args.next() {
        match a.as_str() {
            "--beta-limit" => {
                let v = args.next().context("--beta-limit needs a value")?;
                limit = Some(v.parse::<f64>().context("--beta-limit")?);
            }
            "--impair" => impair.push(args.next().context("--impair needs a value")?),
            _ => files.push(a),
        }
    }
    if files.is_empty() {
        bail!("usage: pc_numbers [--beta-limit X] [--impair SPEC]... SCENARIO.toml...");
    }
    for f in files {
        let text = std::fs::read_to_string(&f).with_context(|| f.clone())?;
        let mut file = scenario::ScenarioFile::parse(&text, f.as_ref())?;
        if let Some(c) = limit {
            file.passivity.beta_limit = c;
        }
        for spec in &impair {
            file.channels
                .apply_override(spec)
                .map_err(|m| anyhow::anyhow!("--impair: {m}"))?;
        }
        let setup = scenario::Setup::new(file, f.as_ref())?;
        let start = Instant::now();
        let s = sim::summarize(&setup);
        let wall = start.elapsed().as_secs_f64();
        println!("{f} wall_s={wall:.2} {}", serde_json::to_string(&s)?);
    }
    Ok(())
}
