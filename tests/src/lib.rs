//! The place for cross-package tests. The integration tests that spawn the real processes live
//! in `launcher/tests/` (`cli.rs`, `multiprocess.rs`): Cargo hands a test the paths of the binaries
//! of its own package only (`CARGO_BIN_EXE_*`), and the node binaries are the launcher's.
