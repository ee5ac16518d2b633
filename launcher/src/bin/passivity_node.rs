//! The passivity observer and controller node, every `T_m` (eqs. 19-21).

fn main() -> anyhow::Result<()> {
    nodes::passivity_main()
}
