//! The bridge node: takes the plant's place on the bus and talks to the robot over UDP. The
//! loops are the `bridge_runner` crate's.

fn main() -> anyhow::Result<()> {
    bridge_runner::bridge_main()
}
