//! A scenario run in process on virtual time and judged, with no recording: what `launcher
//! sweep` does per cell and what the in-process tests compare.

use crate::{Failure, RunEnd, Summary, SummaryBuilder, run};
use scenario::Setup;

/// Runs `setup` to its end (or its guard trip) and returns its summary; a latched safe state
/// makes it `failed`, as in every other runner.
pub fn summarize(setup: &Setup) -> Summary {
    let mut b = SummaryBuilder::for_setup(setup);
    let outcome = run(setup, |t| {
        b.add(t);
        Ok::<(), std::convert::Infallible>(())
    })
    .unwrap_or_else(|never| match never {});
    let end = RunEnd {
        failure: Failure::from_safe_events(&outcome.safe_events),
        ..RunEnd::from(outcome.trip)
    };
    b.finish(setup.name(), setup.verdict(), end, 0.0)
}
