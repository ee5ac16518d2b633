//! The arm controller node: plant state in, joint torques out, every `T_m` (eqs. 2, 7, 15).

fn main() -> anyhow::Result<()> {
    nodes::arm_main()
}
