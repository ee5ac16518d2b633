//! The files of a run: `recording.csv`, `recording.mcap` (unless the scenario turns it off) and
//! `summary.json` in one folder, the same whichever clock ran it.

use crate::{CsvRecorder, McapThread, RunEnd, Summary, SummaryBuilder, Tick};
use scenario::Setup;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Writes a run's recording as it goes and its summary at the end.
pub struct RunFiles {
    dir: PathBuf,
    recorder: CsvRecorder<BufWriter<File>>,
    /// On its own thread; dropped without `finish` (an error path), it still writes its
    /// summary and index.
    mcap: Option<McapThread>,
    summary: SummaryBuilder,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> std::io::Error + '_ {
    move |e| std::io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

fn mcap_io(path: &Path) -> impl Fn(crate::McapRecordError) -> std::io::Error + '_ {
    move |e| std::io::Error::other(format!("{}: {e}", path.display()))
}

impl RunFiles {
    /// Creates `dir`, its `recording.csv` and, when the scenario records it, `recording.mcap`.
    pub fn create(dir: &Path, setup: &Setup) -> std::io::Result<Self> {
        Self::create_streaming(dir, setup, false)
    }

    /// As [`RunFiles::create`]; with `stream`, the MCAP channels are logged (into
    /// [`RunFiles::stream_context`]) even when the scenario records no MCAP file, for a live view.
    pub fn create_streaming(dir: &Path, setup: &Setup, stream: bool) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let room = dir.join(crate::summary_room::ROOM_FILE);
        crate::summary_room::set_aside(dir).map_err(io(&room))?;
        let csv = dir.join("recording.csv");
        let file = File::create(&csv).map_err(io(&csv))?;
        let recorder = CsvRecorder::new(
            BufWriter::with_capacity(1 << 20, file),
            setup.record().every,
            setup.model().nj(),
        )
        .map_err(io(&csv))?
        .with_references(setup.ee_reference().clone(), setup.base_reference().clone());
        let path = dir.join("recording.mcap");
        let file = if setup.record().mcap {
            let file = File::create(&path).map_err(io(&path))?;
            Some(BufWriter::with_capacity(1 << 20, file))
        } else {
            None
        };
        let mcap = if file.is_some() || stream {
            let channels = crate::recording_channels::ChannelContext::of(
                setup.model(),
                setup.ee_reference().clone(),
                setup.base_reference().clone(),
                setup.record().mcap_mantissa_bits,
            );
            // A live view gets the plot panels' channels decimated too.
            let channels = if stream {
                channels.with_decimated(crate::decimated_channels::decimation_step(
                    setup.t_m_s(),
                    setup.record().every,
                ))
            } else {
                channels
            };
            Some(McapThread::start(file, setup.record().every, channels).map_err(mcap_io(&path))?)
        } else {
            None
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            recorder,
            mcap,
            summary: SummaryBuilder::for_setup(setup),
        })
    }

    /// The context the recording's channels log into, for a WebSocket server to join; `None`
    /// when neither a file nor a stream was asked for.
    pub fn stream_context(&self) -> Option<std::sync::Arc<foxglove::Context>> {
        self.mcap.as_ref().map(|m| m.context().clone())
    }

    pub fn add(&mut self, tick: &Tick) -> std::io::Result<()> {
        self.summary.add(tick);
        if let Some(m) = &mut self.mcap {
            m.record(tick)
                .map_err(mcap_io(&self.dir.join("recording.mcap")))?;
        }
        self.recorder
            .record(tick)
            .map_err(io(&self.dir.join("recording.csv")))
    }

    /// Ends the MCAP file and stream now (every queued period written, the file indexed), so
    /// that a live view has had them all before it stops; [`RunFiles::finish`] does it otherwise.
    pub fn finish_mcap(&mut self) -> std::io::Result<()> {
        match self.mcap.take() {
            Some(m) => m
                .finish()
                .map_err(mcap_io(&self.dir.join("recording.mcap"))),
            None => Ok(()),
        }
    }

    /// How often recording a period waited for the MCAP writer thread so far (`None`: no
    /// MCAP writer, or it has finished).
    pub fn mcap_writer_waits(&self) -> Option<u64> {
        self.mcap.as_ref().map(McapThread::waits)
    }

    /// Whether the periods recorded so far are the whole run.
    pub fn complete(&self) -> bool {
        self.summary.complete()
    }

    /// Periods recorded so far.
    pub fn ticks(&self) -> u64 {
        self.summary.ticks()
    }

    /// What a signal that stops the run now interrupts: `signal` (a number), with the periods
    /// recorded and the simulated time they cover.
    pub fn interruption(&self, signal: i32) -> crate::Interruption {
        crate::Interruption {
            signal: crate::signal_name(signal),
            ticks: self.summary.ticks(),
            t_s: self.summary.simulated_s(),
        }
    }

    /// Flushes the recording and writes `summary.json` (verdict from `end`, see
    /// [`RunEnd::verdict`]), with the `extra` entries (e.g. timing) merged in.
    pub fn finish<'a>(
        self,
        setup: &Setup,
        end: impl Into<RunEnd>,
        wall_s: f64,
        extra: impl IntoIterator<Item = (&'a str, serde_json::Value)>,
    ) -> std::io::Result<(Summary, String)> {
        let csv = self.dir.join("recording.csv");
        // A recording that cannot be finished (a full disk) still gets its summary, which
        // says so; the error follows it.
        let mut recording = self.recorder.finish().map(drop).map_err(io(&csv));
        if let Some(m) = self.mcap {
            let mcap = m
                .finish()
                .map_err(mcap_io(&self.dir.join("recording.mcap")));
            recording = recording.and(mcap);
        }
        let mut end: RunEnd = end.into();
        if let (Err(e), None) = (&recording, &end.failure) {
            end.failure = Some(crate::Failure {
                node: "recorder".into(),
                reason: format!("cannot write the recording: {e}"),
                t_s: None,
                status: None,
                plant_stall_ms: None,
            });
        }
        let summary = self
            .summary
            .finish(setup.name(), setup.verdict(), end, wall_s);
        let mut value = serde_json::to_value(&summary).map_err(std::io::Error::other)?;
        if let Some(obj) = value.as_object_mut() {
            for (key, v) in extra {
                obj.insert(key.to_string(), v);
            }
        }
        let json = serde_json::to_string_pretty(&value).map_err(std::io::Error::other)?;
        let path = self.dir.join("summary.json");
        crate::summary_room::give_back(&self.dir);
        std::fs::write(&path, &json).map_err(io(&path))?;
        recording?;
        Ok((summary, json))
    }
}
