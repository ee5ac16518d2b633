//! Renders the figures of an existing run directory.
//!
//! `cargo run --release -p report --example render_dir -- DIR [TITLE]`

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = args.next().ok_or("usage: render_dir DIR [TITLE]")?;
    let title = args.next().unwrap_or_default();
    for path in report::render_run_titled(std::path::Path::new(&dir), &title)? {
        println!("{}", path.display());
    }
    Ok(())
}
