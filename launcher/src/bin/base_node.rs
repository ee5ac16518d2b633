//! The base controller node: every `T_b`, the base wrench of eq. (16), held by its receivers.

fn main() -> anyhow::Result<()> {
    nodes::base_main()
}
