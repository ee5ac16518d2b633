//! Bad usage (a flag, a value, an output folder that cannot be used): exit status 2, as for
//! clap's own errors, where a failure of the run itself exits with 1.

/// An error in what the user asked for, found before anything ran.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// The exit status of an error that ended the program: 2 for bad usage (a [`UsageError`] or a
/// scenario that cannot be run), 1 for anything else.
pub fn error_status(e: &anyhow::Error) -> u8 {
    let usage = e.chain().any(|c| {
        c.downcast_ref::<UsageError>().is_some()
            || c.downcast_ref::<scenario::ScenarioError>().is_some()
    });
    if usage { 2 } else { 1 }
}

/// The end of a node binary's `main`: an error said in one line, `NODE: error: CAUSE: ...`
/// (the chain, as the launcher says its own), exit status 1. Not `main` returning the error,
/// which prints its `Debug` form, with a backtrace when `RUST_BACKTRACE` is set: for an
/// expected error (a missing file, a refused start) that is noise, not help.
pub fn node_exit(node: &str, r: anyhow::Result<()>) -> std::process::ExitCode {
    match r {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            crate::progress::eprint_line(&format!("{node}: error: {e:#}"));
            std::process::ExitCode::FAILURE
        }
    }
}
