//! The MCAP recorder (and the live view's feed) on a thread of its own. A zstd chunk costs
//! close to a millisecond, a whole period of the real-time plant: on the writer thread it
//! delays no period, and `launcher sim` gets the work done on the second core. A viewer never
//! holds this thread up either: the SDK's WebSocket sink only queues (and drops the oldest of
//! a full client queue). The control thread copies each recorded [`Tick`] into a batch; full batches go to the
//! writer and come back empty, so nothing is allocated after the start and there is one
//! hand-over per [`BATCH`] periods, not one per period.

use crate::{McapRecordError, McapRecorder, Tick};
use foxglove::Context;
use std::io::{Seek, Write};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, sync_channel};
use std::thread::JoinHandle;

/// Periods per hand-over.
const BATCH: usize = 128;
/// Batches in circulation: how far the writer may fall behind (about 1.5 MB of ticks) before
/// the control thread waits for it.
const BATCHES: usize = 16;

/// Handle of the writer thread. Dropped without [`McapThread::finish`] (an error path), it
/// still lets the thread write what it was given and finish the file: summary and indexes.
pub struct McapThread {
    full: Option<SyncSender<Vec<Tick>>>,
    empty: Receiver<Vec<Tick>>,
    batch: Vec<Tick>,
    every: u64,
    /// Hand-overs at which no empty batch was back yet: the control thread waited for the
    /// writer (what a writer held up, e.g. by a viewer, would cost the loop).
    waits: u64,
    context: Arc<Context>,
    writer: Option<JoinHandle<Result<(), McapRecordError>>>,
}

impl McapThread {
    /// Starts the file (header; `None`: no file, the live view only) and the channels on this
    /// thread, so that an error there is reported at once, then hands it to the writer thread.
    pub fn start<W: Write + Seek + Send + 'static>(
        out: Option<W>,
        every: u32,
        channels: crate::recording_channels::ChannelContext,
    ) -> Result<Self, McapRecordError> {
        let mut recorder = McapRecorder::new(out, every, channels)?;
        let context = recorder.context().clone();
        let (full, full_rx) = sync_channel::<Vec<Tick>>(BATCHES);
        let (empty_tx, empty) = sync_channel::<Vec<Tick>>(BATCHES);
        for _ in 1..BATCHES {
            let _ = empty_tx.send(Vec::with_capacity(BATCH));
        }
        let writer = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || {
                for mut batch in full_rx {
                    for tick in &batch {
                        recorder.record(tick);
                    }
                    // A file that cannot be written (a full disk) ends the writer with its
                    // first error, which the control thread's next hand-over returns.
                    if let Some(e) = recorder.write_error() {
                        return Err(McapRecordError::Write(e));
                    }
                    batch.clear();
                    let _ = empty_tx.send(batch);
                }
                recorder.finish().map(|_| ())
            })
            .map_err(|e| McapRecordError::Thread(format!("cannot start the writer thread: {e}")))?;
        Ok(Self {
            full: Some(full),
            empty,
            batch: Vec::with_capacity(BATCH),
            every: u64::from(every.max(1)),
            waits: 0,
            context,
            writer: Some(writer),
        })
    }

    /// The context the channels log into (add the WebSocket server to it for a live view).
    pub fn context(&self) -> &Arc<Context> {
        &self.context
    }

    /// How often the control thread has waited for the writer (see `waits`).
    pub fn waits(&self) -> u64 {
        self.waits
    }

    /// Queues one period (only every `every`-th is kept). Fails only when the writer thread has
    /// stopped on an error, which this returns.
    pub fn record(&mut self, tick: &Tick) -> Result<(), McapRecordError> {
        if !tick.state.tick.is_multiple_of(self.every) {
            return Ok(());
        }
        self.batch.push(*tick);
        if self.batch.len() < BATCH {
            return Ok(());
        }
        let next = match self.empty.try_recv() {
            Ok(b) => b,
            Err(TryRecvError::Empty) => {
                self.waits += 1;
                match self.empty.recv() {
                    Ok(b) => b,
                    Err(_) => return self.join(),
                }
            }
            Err(TryRecvError::Disconnected) => return self.join(),
        };
        let batch = std::mem::replace(&mut self.batch, next);
        self.send(batch)
    }

    fn send(&mut self, batch: Vec<Tick>) -> Result<(), McapRecordError> {
        match &self.full {
            Some(tx) if tx.send(batch).is_ok() => Ok(()),
            _ => self.join(),
        }
    }

    /// Waits until every queued period is written and the file is finished.
    pub fn finish(mut self) -> Result<(), McapRecordError> {
        self.close()
    }

    /// Hands over the last, partial batch and waits for the writer.
    fn close(&mut self) -> Result<(), McapRecordError> {
        if !self.batch.is_empty() {
            let batch = std::mem::take(&mut self.batch);
            self.send(batch)?;
        }
        self.join()
    }

    fn join(&mut self) -> Result<(), McapRecordError> {
        self.full = None;
        match self.writer.take() {
            Some(h) => h.join().unwrap_or_else(|_| {
                Err(McapRecordError::Thread("the writer thread panicked".into()))
            }),
            None => Err(McapRecordError::Thread(
                "the writer thread has stopped".into(),
            )),
        }
    }
}

impl Drop for McapThread {
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = self.close();
        }
    }
}
