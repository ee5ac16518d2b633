//! The stack's nodes: each control law with its ports, and the nodes' mains.
//!
//! [`arm_ports`] (eqs. 2, 7, 15), [`base_ports`] (eq. 16) and [`observer_ports`] (eqs. 19-21)
//! put a unit of `arm_ctrl`, `base_ctrl` or `passivity` between its subscribers and its
//! publisher; the runtime's runners drive them ([`runtime::controller_main`]). With the `zenoh`
//! feature, the base controller on another host ([`remote_node`]) and the gateway that stands
//! in for it on the plant's host ([`gateway`]). [`threads`] runs the nodes as threads of one
//! process over the in-process transport, for tests.
//!
//! It knows the control laws and the runtime's unit interface; it owns no loop and no clock
//! (the runners do) and no command line but the nodes' own.

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod arm_ports;
pub mod base_ports;
#[cfg(feature = "zenoh")]
pub mod gateway;
#[cfg(feature = "zenoh")]
pub mod handshake_refusals;
pub mod observer_ports;
#[cfg(feature = "zenoh")]
pub mod remote_node;
pub mod threads;

use anyhow::Result;
use runtime::controller_main::controller_main;
use schedule::NodeId;
use transport::Bus;

/// The arm controller node's `main` (eqs. 2, 7, 15), instantiated here once for the iceoryx2
/// bus rather than in each binary.
pub fn arm_main() -> Result<()> {
    controller_main(NodeId::Arm, arm_ports::ArmPorts::<Bus>::open)
}

/// The base controller node's `main` (eq. 16).
pub fn base_main() -> Result<()> {
    controller_main(NodeId::Base, base_ports::BasePorts::<Bus>::open)
}

/// The passivity observer and controller node's `main` (eqs. 19-21).
pub fn passivity_main() -> Result<()> {
    controller_main(
        NodeId::Passivity,
        observer_ports::ObserverPorts::<Bus>::open,
    )
}
