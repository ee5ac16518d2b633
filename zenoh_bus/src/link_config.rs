//! Where the link listens and connects, who it is and whom it accepts: turned into a Zenoh
//! peer configuration with multicast and gossip scouting off, so the session talks to the
//! configured endpoints and to nobody it found on its own.

use crate::LinkError;
use std::path::PathBuf;

/// The two ends of the link; each publishes on its own key and reads the other's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The host of the plant and the 1 kHz loops (the launcher's gateway).
    Host,
    /// The remote computer of a placed node (the satellite's, for the base controller).
    Remote,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Host => "host",
            Side::Remote => "remote",
        }
    }
    pub fn other(self) -> Side {
        match self {
            Side::Host => Side::Remote,
            Side::Remote => Side::Host,
        }
    }
}

/// Zenoh's user/password authentication: this end's name and password, and the file of the
/// `user:password` lines it accepts from peers. A peer that does not present one of them is
/// refused when the link opens, before any message.
#[derive(Clone, Debug)]
pub struct Credentials {
    pub user: String,
    pub password: String,
    pub dictionary: PathBuf,
}

/// One end's configuration.
#[derive(Clone, Debug)]
pub struct LinkConfig {
    pub side: Side,
    /// `tcp/ADDR:PORT` endpoints this end listens on.
    pub listen: Vec<String>,
    /// `tcp/ADDR:PORT` endpoints this end connects to (retried until they answer).
    pub connect: Vec<String>,
    pub auth: Option<Credentials>,
    /// Lock-step: a send waits while the link's queue is full (nothing may be lost, and a
    /// cut stalls the run). Real time: a send that finds it full for 20 ms is dropped and
    /// counted as lost by the receiver, so no sender waits longer on the link.
    pub lossless: bool,
}

/// Checks an endpoint: `tcp/` and an `ADDR:PORT` that parses (a name is looked up by Zenoh).
pub fn check_endpoint(flag: &str, e: &str) -> Result<(), LinkError> {
    let bad = |why: &str| LinkError::Config(format!("{flag} `{e}`: {why}"));
    let Some(addr) = e.strip_prefix("tcp/") else {
        return Err(bad("only tcp/ADDR:PORT endpoints are supported"));
    };
    let Some((host, port)) = addr.rsplit_once(':') else {
        return Err(bad("no :PORT"));
    };
    if host.is_empty() || port.parse::<u16>().is_err() {
        return Err(bad("expected tcp/ADDR:PORT with a port from 0 to 65535"));
    }
    Ok(())
}

fn json_list(v: &[String]) -> String {
    let items: Vec<String> = v.iter().map(|e| format!("{e:?}")).collect();
    format!("[{}]", items.join(","))
}

impl LinkConfig {
    /// The Zenoh configuration of this end.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, LinkError> {
        for e in &self.listen {
            check_endpoint("listen", e)?;
        }
        for e in &self.connect {
            check_endpoint("connect", e)?;
        }
        let mut c = zenoh::Config::default();
        let mut set = |key: &str, value: String| {
            c.insert_json5(key, &value)
                .map_err(|e| LinkError::Config(format!("zenoh {key}: {e}")))
        };
        set("mode", "\"peer\"".into())?;
        set("listen/endpoints", json_list(&self.listen))?;
        set("connect/endpoints", json_list(&self.connect))?;
        // A lost link is retried every 0.5 s at most (the base runs at 2 Hz).
        set(
            "connect/retry",
            "{period_init_ms: 200, period_max_ms: 500, period_increase_factor: 1.5}".into(),
        )?;
        // A silent peer is declared gone after 1 s (Zenoh's default is 10 s, as long as the
        // base's own watchdog): keep-alives every 250 ms.
        set("transport/link/tx/lease", "1000".into())?;
        set("transport/link/tx/keep_alive", "4".into())?;
        // Real time (frames dropped, not waited for, on a full queue): Zenoh's 1 ms wait for
        // room lost 0.14 % of the 1 kHz frames of a 60 s run to short host stalls; 20 ms
        // bounds what a sender may wait and rides those out.
        set(
            "transport/link/tx/queue/congestion_control/drop/wait_before_drop",
            "20000".into(),
        )?;
        set("scouting/multicast/enabled", "false".into())?;
        set("scouting/gossip/enabled", "false".into())?;
        // Zenoh's own shared-memory and timestamping are not wanted: bytes as they are.
        set(
            "timestamping/enabled",
            "{router: false, peer: false, client: false}".into(),
        )?;
        if let Some(a) = &self.auth {
            if !a.dictionary.is_file() {
                return Err(LinkError::Config(format!(
                    "{}: no such credentials file",
                    a.dictionary.display()
                )));
            }
            set("transport/auth/usrpwd/user", format!("{:?}", a.user))?;
            set(
                "transport/auth/usrpwd/password",
                format!("{:?}", a.password),
            )?;
            set(
                "transport/auth/usrpwd/dictionary_file",
                format!("{:?}", a.dictionary.display().to_string()),
            )?;
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_must_be_tcp_with_a_port() {
        assert!(check_endpoint("--connect", "tcp/127.0.0.1:7447").is_ok());
        assert!(check_endpoint("--connect", "tcp/[::1]:7447").is_ok());
        let e = check_endpoint("--connect", "udp/1.2.3.4:5").unwrap_err();
        assert!(e.to_string().contains("--connect `udp/1.2.3.4:5`"), "{e}");
        assert!(check_endpoint("--connect", "tcp/1.2.3.4").is_err());
        assert!(check_endpoint("--connect", "tcp/1.2.3.4:99999").is_err());
    }

    #[test]
    fn a_missing_credentials_file_is_named() {
        let c = LinkConfig {
            side: Side::Host,
            listen: vec!["tcp/127.0.0.1:7447".into()],
            connect: vec![],
            auth: Some(Credentials {
                user: "a".into(),
                password: "b".into(),
                dictionary: "/nonexistent/peers.txt".into(),
            }),
            lossless: true,
        };
        let e = c.zenoh_config().unwrap_err().to_string();
        assert!(e.contains("/nonexistent/peers.txt"), "{e}");
    }
}
