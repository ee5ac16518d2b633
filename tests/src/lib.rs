//! Integration tests live in `tests/tests/`; they spawn the real binaries.
