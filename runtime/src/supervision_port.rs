//! The launcher's end of the supervision topic: it tells the plant which node died (a bit of
//! [`messages::Supervision`]), so that the plant puts that node's input in its safe state.
//!
//! A type of the library, not generic, behind a trait object: iceoryx2's service code is
//! generic over the message and the service type, and Rust compiles a generic function again
//! in every crate that calls it (release builds share none). Opened in the `launcher` binary
//! itself, the supervision publisher was 60 % of that binary's code (`cargo llvm-lines`), the
//! last unit of a clean build; here it is compiled once, with the nodes' ports.

use messages::Supervision;
use transport::{Bus, Publisher, TransportError};

/// The supervision publisher of a run and the iceoryx2 node it lives on.
pub struct SupervisionPort(Box<dyn Tell>);

/// What the port does, behind the box (so that dropping it runs this library's code).
trait Tell {
    fn tell(&self, message: &Supervision) -> Result<(), TransportError>;
}

/// The publisher dropped before its node (fields drop in this order).
struct Iceoryx {
    publisher: Publisher<Supervision>,
    _bus: Bus,
}

impl Tell for Iceoryx {
    fn tell(&self, message: &Supervision) -> Result<(), TransportError> {
        self.publisher.send(message)
    }
}

impl SupervisionPort {
    /// The launcher's iceoryx2 node on `prefix`, and the supervision topic's publisher on it.
    pub fn open(prefix: &str) -> Result<Self, TransportError> {
        let bus = Bus::open("launcher", prefix)?;
        let publisher = bus.publisher::<Supervision>()?;
        Ok(Self(Box::new(Iceoryx {
            publisher,
            _bus: bus,
        })))
    }

    /// Publishes `message` (the plant reads the newest).
    pub fn send(&self, message: &Supervision) -> Result<(), TransportError> {
        self.0.tell(message)
    }
}
