//! The MCAP recording and the live view's feed: the periods of the CSV recording again, one
//! channel per entry of [`CHANNELS`], logged through Foxglove's SDK into one
//! [`foxglove::Context`]. Its sinks are the MCAP file and, when a viewer is wanted, the
//! WebSocket server (`launcher --live`): what a viewer sees live is what the file holds.
//!
//! Messages are protobuf (see `recording_channels`). Log and publish times are the simulated
//! time `t_s` in nanoseconds, and the channels are created and first written in table order,
//! so the file depends on the periods only: a lock-step run's file is the simulation's, byte
//! for byte.
//!
//! The file says how its doubles were rounded in a metadata record, [`PRECISION_METADATA`]: a
//! reader must not take them for the exact values, which `recording.csv` holds.

use crate::Tick;
use crate::decimated_channels::{decimated_channels, is_decimated};
use crate::mantissa_rounding::max_relative_error;
use crate::recording_channels::{CHANNELS, ChannelContext, foxglove_schema, sim_nanos};
use crate::watched_writer::{FirstError, WatchedWriter};
use foxglove::{ChannelBuilder, Context, McapWriterHandle, PartialMetadata, RawChannel};
use std::io::{Seek, Write};
use std::sync::Arc;

/// zstd level of the chunks. Measured on the 60 s paper scenario (README, "Speed"): level 3
/// makes the file 5.6 % smaller than level 1 for 0.08 s more CPU on the writer thread (0.38 s
/// in all, still less than the control thread's 0.55 s, so the run is not longer on two free
/// cores); level 5 gains 0.5 % more for 0.3 s more and makes the writer the slower thread.
pub const ZSTD_LEVEL: u32 = 3;

/// Uncompressed bytes of a chunk: 1 and 4 MiB chunks make the file only 0.3 % smaller, and a
/// SIGKILL loses up to a chunk.
pub const CHUNK_BYTES: u64 = 256 * 1024;

/// Name of the metadata record that says how the doubles were rounded: `mantissa_bits`,
/// `max_relative_error` (`2^-(bits + 1)`, 0 when exact), `exact_values` (where they are).
pub const PRECISION_METADATA: &str = "satbot.precision";

/// Why the MCAP recording failed.
#[derive(Debug, thiserror::Error)]
pub enum McapRecordError {
    #[error("{0}")]
    Foxglove(#[from] foxglove::FoxgloveError),
    #[error("{0}")]
    Thread(String),
    /// Writing the file failed (a full disk): the first error, after which nothing more is
    /// logged.
    #[error("{0}")]
    Write(String),
}

/// Logs ticks, every `every`-th period, one message per channel, into a file (optional) and
/// whatever other sink its context gets (the live view).
pub struct McapRecorder<W: Write + Seek + Send + 'static> {
    context: Arc<Context>,
    file: Option<McapWriterHandle<WatchedWriter<W>>>,
    /// The file's first write error.
    failed: FirstError,
    channels: Vec<Arc<RawChannel>>,
    /// Per channel of [`CHANNELS`], its decimated twin for the live view, if it has one
    /// (`crate::decimated_channels`; not in the file).
    decimated: Vec<Option<Arc<RawChannel>>>,
    /// Recorded periods per decimated message.
    decimated_step: u64,
    channel_context: ChannelContext,
    every: u64,
    /// Periods recorded so far (a channel's own `every` counts these).
    recorded: u64,
    buf: Vec<u8>,
}

impl<W: Write + Seek + Send + 'static> McapRecorder<W> {
    /// Starts the file (header) when there is one, and the channels. zstd chunks of
    /// [`CHUNK_BYTES`] at [`ZSTD_LEVEL`], compressed on the writing thread (no zstd worker
    /// threads beside the 1 kHz loops). The metadata record [`PRECISION_METADATA`] comes
    /// before the first message.
    pub fn new(
        out: Option<W>,
        every: u32,
        channel_context: ChannelContext,
    ) -> Result<Self, McapRecordError> {
        let context = Context::new();
        let options = foxglove::McapWriteOptions::new()
            .compression(Some(foxglove::McapCompression::Zstd))
            .compression_level(ZSTD_LEVEL)
            .compression_threads(0)
            .chunk_size(Some(CHUNK_BYTES));
        let failed = FirstError::default();
        let file = match out {
            Some(w) => {
                // The live view's decimated channels stay out of the file: it is what it was
                // without them, byte for byte.
                let file = context
                    .mcap_writer_with_options(options)
                    .channel_filter_fn(|c| !is_decimated(c.topic()))
                    .create(WatchedWriter::new(w, failed.clone()))?;
                file.write_metadata(
                    PRECISION_METADATA,
                    precision_metadata(channel_context.mantissa_bits()),
                )?;
                Some(file)
            }
            None => None,
        };
        let channels = CHANNELS
            .iter()
            .map(|c| {
                ChannelBuilder::new(c.topic)
                    .context(&context)
                    .message_encoding("protobuf")
                    .schema(foxglove_schema(c))
                    .build_raw()
            })
            .collect::<Result<Vec<_>, _>>()?;
        // Created after the full-rate channels, so that theirs keep their ids.
        let mut decimated = vec![None; CHANNELS.len()];
        if channel_context.decimated_step().is_some() {
            for (topic, c) in decimated_channels() {
                let raw = ChannelBuilder::new(topic)
                    .context(&context)
                    .message_encoding("protobuf")
                    .schema(foxglove_schema(c))
                    .build_raw()?;
                if let Some(i) = CHANNELS.iter().position(|x| x.topic == c.topic) {
                    decimated[i] = Some(raw);
                }
            }
        }
        let decimated_step = channel_context.decimated_step().unwrap_or(1);
        Ok(Self {
            context,
            file,
            failed,
            channels,
            decimated,
            decimated_step,
            channel_context,
            every: u64::from(every.max(1)),
            recorded: 0,
            buf: Vec::with_capacity(4096),
        })
    }

    /// The context the channels log into: add a sink (the WebSocket server) to it to see them.
    pub fn context(&self) -> &Arc<Context> {
        &self.context
    }

    /// The file's first write error, if writing it failed: nothing is logged after it.
    pub fn write_error(&self) -> Option<String> {
        self.failed.get()
    }

    pub fn record(&mut self, t: &Tick) {
        if !t.state.tick.is_multiple_of(self.every) || self.failed.get().is_some() {
            return;
        }
        let log_time = Some(sim_nanos(t.state.t_s));
        let n = self.recorded;
        self.recorded += 1;
        let decimate = n.is_multiple_of(self.decimated_step);
        for ((c, raw), twin) in CHANNELS.iter().zip(&self.channels).zip(&self.decimated) {
            if !n.is_multiple_of(c.every) {
                continue;
            }
            // After the file's first failure nothing more is logged (see `watched_writer`).
            if self.failed.get().is_some() {
                return;
            }
            (c.write)(t, &self.channel_context, &mut self.buf);
            raw.log_with_meta(&self.buf, PartialMetadata { log_time });
            if let (true, Some(twin)) = (decimate, twin) {
                twin.log_with_meta(&self.buf, PartialMetadata { log_time });
            }
        }
    }

    /// Writes the last chunk, the summary (schemas, channels, statistics) and the chunk and
    /// message indexes, then the footer: the file is complete and seekable.
    ///
    /// The channels are not closed here: they stay in the context until it is dropped, after
    /// the live view's server has stopped. Closing them unadvertises them to the server's
    /// viewers at once, ahead of the last messages still queued for them, which a viewer then
    /// gets on a subscription it no longer has (Lichtblick showed one "unknown subscription
    /// id" alert per message); a viewer now sees the server stop instead.
    pub fn finish(mut self) -> Result<Option<W>, McapRecordError> {
        let Some(file) = self.file.take() else {
            return Ok(None);
        };
        if let Some(e) = self.failed.get() {
            return Err(McapRecordError::Write(e));
        }
        let mut out = file.close()?;
        out.flush().map_err(foxglove::FoxgloveError::from)?;
        Ok(Some(out.into_inner()))
    }
}

/// The entries of [`PRECISION_METADATA`] for doubles kept at `bits` mantissa bits.
fn precision_metadata(bits: u32) -> std::collections::BTreeMap<String, String> {
    [
        ("mantissa_bits", bits.to_string()),
        (
            "max_relative_error",
            format!("{:e}", max_relative_error(bits)),
        ),
        (
            "exact_values",
            "recording.csv, its columns (shortest round-trip decimals)".to_string(),
        ),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}
