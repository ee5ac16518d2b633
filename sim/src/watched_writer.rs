//! A writer that remembers its first failure. The Foxglove SDK's MCAP sink logs a warning for
//! every message it cannot write and goes on being called: on a full disk that was hundreds
//! of warnings a second and no end to the run. With this writer under the file, the recorder
//! sees the failure after the first one, stops logging and ends with that one error.

use std::io::{Seek, SeekFrom, Write};
use std::sync::{Arc, Mutex};

/// The first I/O error of a [`WatchedWriter`], shared with whoever watches it.
#[derive(Clone, Default)]
pub struct FirstError(Arc<Mutex<Option<String>>>);

impl FirstError {
    /// The first failure's text, if there was one.
    pub fn get(&self) -> Option<String> {
        self.0.lock().ok().and_then(|e| e.clone())
    }

    fn note(&self, e: &std::io::Error) {
        if let Ok(mut first) = self.0.lock()
            && first.is_none()
        {
            *first = Some(e.to_string());
        }
    }
}

/// `W`, its first error noted in a [`FirstError`].
pub struct WatchedWriter<W> {
    inner: W,
    first: FirstError,
}

impl<W> WatchedWriter<W> {
    pub fn new(inner: W, first: FirstError) -> Self {
        Self { inner, first }
    }

    pub fn into_inner(self) -> W {
        self.inner
    }
}

impl<W: Write> Write for WatchedWriter<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.inner.write(buf).inspect_err(|e| self.first.note(e))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush().inspect_err(|e| self.first.note(e))
    }
}

impl<W: Seek> Seek for WatchedWriter<W> {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.inner.seek(pos).inspect_err(|e| self.first.note(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Full;

    impl Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::new(
                std::io::ErrorKind::StorageFull,
                "No space left on device",
            ))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn the_first_error_is_kept() {
        let first = FirstError::default();
        let mut w = WatchedWriter::new(Full, first.clone());
        assert_eq!(first.get(), None);
        assert!(w.write(b"x").is_err());
        assert!(w.write(b"y").is_err());
        assert_eq!(first.get().as_deref(), Some("No space left on device"));
    }
}
