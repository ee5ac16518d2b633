//! The bridge node: takes the plant's place on the bus and talks to the robot over UDP. The
//! loops are the launcher library's ([`launcher::bridge_runner`]).

fn main() -> anyhow::Result<()> {
    launcher::bridge_runner::bridge_main()
}
