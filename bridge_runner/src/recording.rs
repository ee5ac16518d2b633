//! The run's files as the bridge sees the run: what it measured, with the controllers' outputs
//! and the commands it sent for each state (the files of `launcher sim`).

use anyhow::Result;
use messages::PlantState;
use runtime::node::NodeShell;
use runtime::plant_inputs::{PlantInputs, Taken};
use sim::{RunFiles, TickMaker, guard};

pub struct Recording<'a> {
    setup: &'a scenario::Setup,
    pub(crate) files: RunFiles,
    /// `--live`: the WebSocket server on the recording's channels.
    pub(crate) live: Option<runtime::live::view::LiveView>,
    maker: TickMaker<'a>,
    /// Tick of the last state recorded.
    pub(crate) last: Option<u64>,
    pub(crate) trip: Option<sim::GuardTrip>,
}

impl<'a> Recording<'a> {
    pub fn create(shell: &'a NodeShell) -> Result<Self> {
        let setup = &shell.setup;
        let (files, live) = runtime::live::node_hook::create_files(shell)?;
        Ok(Self {
            setup,
            files,
            live,
            maker: TickMaker::new(setup),
            last: None,
            trip: None,
        })
    }

    /// Records `state` with the controllers' outputs and the commands sent for it (`taken`);
    /// `true` when the run is over (its last period, or the divergence guard tripped).
    pub fn record<B: transport::Transport>(
        &mut self,
        state: PlantState,
        inputs: &PlantInputs<B>,
        taken: &Taken,
    ) -> Result<bool> {
        let tick = inputs
            .robot
            .tick_from_message(&mut self.maker, state, taken);
        self.files.add(&tick)?;
        self.last = Some(state.tick);
        self.trip = guard(self.setup, &tick);
        Ok(self.trip.is_some() || state.tick + 1 >= self.setup.ticks())
    }
}
