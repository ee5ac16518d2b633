//! One end of the UDP link: a non-blocking socket to one peer, the gate every received
//! datagram passes (decode, source, kind, sequence) with a counter per rejection, and the
//! optional added delay on what it sends.

use crate::delay_queue::DelayQueue;
use crate::sequence::SeqTracker;
use crate::wire::{self, Header, Kind, MAX_LEN, Packet, Payload, WireError};
use serde::Serialize;
use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};

/// What the gate let through and what it turned away, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct LinkCounts {
    pub sent: u64,
    pub accepted: u64,
    pub short: u64,
    pub oversized: u64,
    pub bad_magic: u64,
    pub bad_version: u64,
    pub bad_checksum: u64,
    pub garbled: u64,
    pub non_finite: u64,
    /// A state or command whose `n_joints` is outside `1..=MAX_JOINTS`.
    pub bad_joint_count: u64,
    pub wrong_kind: u64,
    pub wrong_source: u64,
    pub duplicate: u64,
    pub out_of_order: u64,
    pub replayed: u64,
    /// Sends or receives the operating system refused (other than "would block").
    pub io_errors: u64,
    /// Datagrams dropped because the added-delay queue was full.
    pub delay_drops: u64,
}

impl LinkCounts {
    pub fn count(&mut self, e: &WireError) {
        let c = match e {
            WireError::Short { .. } => &mut self.short,
            WireError::Oversized { .. } => &mut self.oversized,
            WireError::BadMagic { .. } => &mut self.bad_magic,
            WireError::BadVersion { .. } => &mut self.bad_version,
            WireError::BadChecksum => &mut self.bad_checksum,
            WireError::Garbled | WireError::Encode => &mut self.garbled,
            WireError::NonFinite => &mut self.non_finite,
            WireError::BadJointCount { .. } => &mut self.bad_joint_count,
            WireError::WrongKind { .. } => &mut self.wrong_kind,
            WireError::WrongSource => &mut self.wrong_source,
            WireError::Duplicate { .. } => &mut self.duplicate,
            WireError::OutOfOrder { .. } => &mut self.out_of_order,
            WireError::Replayed { .. } => &mut self.replayed,
        };
        *c += 1;
    }

    /// Every datagram turned away.
    pub fn rejected(&self) -> u64 {
        self.short
            + self.oversized
            + self.bad_magic
            + self.bad_version
            + self.bad_checksum
            + self.garbled
            + self.non_finite
            + self.bad_joint_count
            + self.wrong_kind
            + self.wrong_source
            + self.duplicate
            + self.out_of_order
            + self.replayed
    }
}

/// The receiving half without the socket: what decides whether a datagram gets through.
/// Separate so that tests (and fuzzing) can feed it bytes directly.
#[derive(Clone, Debug)]
pub struct Gate {
    expect: Kind,
    peer: SocketAddr,
    seq: SeqTracker,
    pub counts: LinkCounts,
    /// `send_ns` of the newest accepted packet and our clock when it came (for the echo).
    last_send_ns: u64,
    last_recv_ns: u64,
}

impl Gate {
    /// Accepts only `expect` payloads from `peer`.
    pub fn new(expect: Kind, peer: SocketAddr) -> Self {
        Self {
            expect,
            peer,
            seq: SeqTracker::default(),
            counts: LinkCounts::default(),
            last_send_ns: 0,
            last_recv_ns: 0,
        }
    }

    /// One datagram from `from`, received at `now_ns`: the packet if it passes every check,
    /// else the reason (already counted).
    pub fn accept(
        &mut self,
        bytes: &[u8],
        from: SocketAddr,
        now_ns: u64,
    ) -> Result<Packet, WireError> {
        let r = self.check(bytes, from);
        match &r {
            Ok(p) => {
                self.counts.accepted += 1;
                self.last_send_ns = p.header.send_ns;
                self.last_recv_ns = now_ns;
            }
            Err(e) => self.counts.count(e),
        }
        r
    }

    fn check(&mut self, bytes: &[u8], from: SocketAddr) -> Result<Packet, WireError> {
        if from != self.peer {
            return Err(WireError::WrongSource);
        }
        let p = wire::decode(bytes)?;
        if !self.expect.takes(p.payload.kind()) {
            return Err(WireError::WrongKind {
                got: p.payload.kind(),
            });
        }
        self.seq.check(p.header.seq)?;
        Ok(p)
    }
}

/// A UDP socket bound to `local`, talking to one `peer`.
pub struct Link {
    socket: UdpSocket,
    peer: SocketAddr,
    pub gate: Gate,
    tx_seq: u64,
    tx_buf: [u8; MAX_LEN],
    /// One byte longer than any packet: a datagram that fills it is oversized.
    rx_buf: [u8; MAX_LEN + 1],
    delay_ns: u64,
    delayed: DelayQueue,
}

impl Link {
    /// Binds `local` (non-blocking). `delay_ns` is added to every datagram sent; the queue for
    /// it holds `in_flight` datagrams.
    pub fn bind(
        local: SocketAddr,
        peer: SocketAddr,
        expect: Kind,
        delay_ns: u64,
        in_flight: usize,
    ) -> std::io::Result<Link> {
        let socket = UdpSocket::bind(local)?;
        socket.set_nonblocking(true)?;
        Ok(Link {
            socket,
            peer,
            gate: Gate::new(expect, peer),
            tx_seq: 0,
            tx_buf: [0; MAX_LEN],
            rx_buf: [0; MAX_LEN + 1],
            delay_ns,
            delayed: DelayQueue::new(if delay_ns > 0 { in_flight } else { 1 }),
        })
    }

    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    pub fn counts(&self) -> &LinkCounts {
        &self.gate.counts
    }

    /// Sends `payload` as the next packet, stamped `now_ns`; with an added delay it leaves at
    /// `now_ns + delay` (on a later [`Link::flush`]). Failures are counted, not returned: a
    /// lost datagram is what the protocol is built to survive.
    pub fn send(&mut self, payload: Payload, now_ns: u64) {
        self.send_stamped(payload, now_ns, now_ns);
    }

    /// [`Link::send`] stamped `stamp_ns` on the sender's own clock (a robot's, of any epoch),
    /// where `now_ns` is the host's monotonic clock that the added delay runs on.
    pub fn send_stamped(&mut self, payload: Payload, stamp_ns: u64, now_ns: u64) {
        self.tx_seq += 1;
        let packet = Packet {
            header: Header {
                magic: wire::MAGIC,
                version: wire::VERSION,
                seq: self.tx_seq,
                send_ns: stamp_ns,
                echo_send_ns: self.gate.last_send_ns,
                echo_recv_ns: self.gate.last_recv_ns,
            },
            payload,
        };
        let Ok(n) = wire::encode(&packet, &mut self.tx_buf) else {
            self.gate.counts.io_errors += 1;
            return;
        };
        self.gate.counts.sent += 1;
        if self.delay_ns == 0 {
            self.send_raw_buf(n);
        } else {
            if !self.delayed.push(now_ns + self.delay_ns, &self.tx_buf[..n]) {
                self.gate.counts.delay_drops += 1;
            }
            self.flush(now_ns);
        }
    }

    fn send_raw_buf(&mut self, n: usize) {
        // A full socket buffer (would block) drops the datagram like any other failure.
        if self.socket.send_to(&self.tx_buf[..n], self.peer).is_err() {
            self.gate.counts.io_errors += 1;
        }
    }

    /// Sends arbitrary bytes to the peer at once (tests: bad packets on a real socket).
    pub fn send_raw(&self, bytes: &[u8]) -> std::io::Result<usize> {
        self.socket.send_to(bytes, self.peer)
    }

    /// Sends every delayed datagram due at `now_ns`.
    pub fn flush(&mut self, now_ns: u64) {
        let (socket, peer, counts) = (&self.socket, self.peer, &mut self.gate.counts);
        while self.delayed.pop_due(now_ns, |b| {
            if socket.send_to(b, peer).is_err() {
                counts.io_errors += 1;
            }
        }) {}
    }

    /// Release time of the next delayed datagram.
    pub fn next_due(&self) -> Option<u64> {
        self.delayed.next_due()
    }

    /// The next valid packet waiting on the socket, skipping (and counting) rejected ones;
    /// `None` when nothing valid is waiting. Never blocks.
    pub fn recv(&mut self, now_ns: u64) -> Option<Packet> {
        loop {
            match self.socket.recv_from(&mut self.rx_buf) {
                Ok((n, from)) => {
                    if let Ok(p) = self.gate.accept(&self.rx_buf[..n], from, now_ns) {
                        return Some(p);
                    }
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => return None,
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                // ECONNREFUSED and the like report an earlier send; the socket still works.
                Err(_) => {
                    self.gate.counts.io_errors += 1;
                    return None;
                }
            }
        }
    }

    /// The newest valid packet waiting (older valid ones are superseded), or `None`.
    pub fn recv_newest(&mut self, now_ns: u64) -> Option<Packet> {
        let mut newest = None;
        while let Some(p) = self.recv(now_ns) {
            newest = Some(p);
        }
        newest
    }

    /// Waits until a datagram is readable or `timeout_ns` passed; `true` if readable.
    pub fn wait_readable(&self, timeout_ns: u64) -> bool {
        use std::os::fd::AsRawFd;
        let mut fd = libc::pollfd {
            fd: self.socket.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        let ts = libc::timespec {
            tv_sec: (timeout_ns / 1_000_000_000) as libc::time_t,
            tv_nsec: (timeout_ns % 1_000_000_000) as libc::c_long,
        };
        // SAFETY: one valid pollfd, a valid timespec, no signal mask.
        let r = unsafe { libc::ppoll(&mut fd, 1, &ts, std::ptr::null()) };
        r > 0 && fd.revents & libc::POLLIN != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::{CommandMsg, StateMsg};

    fn loopback() -> SocketAddr {
        SocketAddr::from(([127, 0, 0, 1], 0))
    }

    fn pair(delay_ns: u64) -> (Link, Link) {
        let mut a = Link::bind(loopback(), loopback(), Kind::State, delay_ns, 16).unwrap();
        let b = Link::bind(
            loopback(),
            a.local_addr().unwrap(),
            Kind::Command,
            delay_ns,
            16,
        )
        .unwrap();
        a.peer = b.local_addr().unwrap();
        a.gate.peer = a.peer;
        let mut b = b;
        b.gate.peer = a.local_addr().unwrap();
        (a, b)
    }

    fn wait_for(l: &mut Link) -> Option<Packet> {
        for _ in 0..100 {
            l.wait_readable(10_000_000);
            if let Some(p) = l.recv(1) {
                return Some(p);
            }
        }
        None
    }

    #[test]
    fn packets_cross_and_echo_stamps_follow() {
        let (mut bridge, mut hw) = pair(0);
        hw.send(
            Payload::State(StateMsg {
                n_joints: 7,
                ..StateMsg::default()
            }),
            100,
        );
        let p = wait_for(&mut bridge).unwrap();
        assert_eq!(p.header.seq, 1);
        assert_eq!(p.header.send_ns, 100);
        bridge.send(
            Payload::Command(CommandMsg {
                n_joints: 7,
                ..CommandMsg::default()
            }),
            200,
        );
        let c = wait_for(&mut hw).unwrap();
        assert_eq!(c.header.echo_send_ns, 100);
        assert_eq!(bridge.counts().accepted, 1);
    }

    #[test]
    fn wrong_kind_and_wrong_source_are_rejected() {
        let (mut bridge, mut hw) = pair(0);
        // The hardware sending a command: wrong kind at the bridge.
        hw.send(
            Payload::Command(CommandMsg {
                n_joints: 7,
                ..CommandMsg::default()
            }),
            1,
        );
        // A stranger sending a valid state.
        let mut stranger = Link::bind(
            loopback(),
            bridge.local_addr().unwrap(),
            Kind::Command,
            0,
            1,
        )
        .unwrap();
        stranger.send(
            Payload::State(StateMsg {
                n_joints: 7,
                ..StateMsg::default()
            }),
            1,
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert_eq!(bridge.recv(1), None);
        assert_eq!(bridge.counts().wrong_kind, 1);
        assert_eq!(bridge.counts().wrong_source, 1);
        assert_eq!(bridge.counts().accepted, 0);
    }

    #[test]
    fn the_hardware_takes_commands_and_stops_and_the_bridge_only_states() {
        let (mut bridge, mut hw) = pair(0);
        bridge.send(Payload::Stop(crate::wire::StopMsg::default()), 5);
        let p = wait_for(&mut hw).unwrap();
        assert_eq!(p.payload.kind(), Kind::Stop);
        // A stop sent to the bridge is the wrong kind there.
        hw.send(Payload::Stop(crate::wire::StopMsg::default()), 6);
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert_eq!(bridge.recv(1), None);
        assert_eq!(bridge.counts().wrong_kind, 1);
    }

    #[test]
    fn oversized_datagrams_on_the_socket_are_rejected() {
        let (mut bridge, hw) = pair(0);
        hw.send_raw(&[0u8; 2000]).unwrap();
        hw.send_raw(&[0u8; 3]).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert_eq!(bridge.recv(1), None);
        assert_eq!(bridge.counts().oversized, 1);
        assert_eq!(bridge.counts().short, 1);
    }

    #[test]
    fn added_delay_holds_packets_until_due() {
        let (mut bridge, mut hw) = pair(5_000_000);
        hw.send(
            Payload::State(StateMsg {
                n_joints: 7,
                ..StateMsg::default()
            }),
            1_000,
        );
        hw.flush(5_000_999);
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert_eq!(bridge.recv(1), None);
        assert_eq!(hw.next_due(), Some(5_001_000));
        hw.flush(5_001_000);
        assert!(wait_for(&mut bridge).is_some());
    }
}
