//! `launcher run --host NODE=ENDPOINT`: which node runs on another computer, and the endpoint
//! this host listens on for it. Only the base controller can be placed (the 2 Hz loop; the
//! 1 kHz loops stay with the plant).

use runtime::usage::UsageError;
use schedule::NodeId;
use std::path::Path;

/// What the run does when the link to the remote node is lost.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LinkLoss {
    /// The run stops, the base controller named lost (the plant in its safe state first).
    Stop,
    /// The run goes on: the plant's watchdog holds the base's input safe until it is back.
    Resume,
}

impl LinkLoss {
    pub fn flag(self) -> &'static str {
        match self {
            LinkLoss::Stop => "stop",
            LinkLoss::Resume => "resume",
        }
    }
}

/// The base controller on another host.
#[derive(Clone, Debug)]
pub struct RemoteBase<'a> {
    /// `tcp/ADDR:PORT` this host listens on.
    pub listen: String,
    pub auth: Option<&'a Path>,
    pub on_loss: LinkLoss,
    /// How long the run waits for the remote node (s).
    pub peer_wait_s: f64,
}

/// The credentials a link on `ep` needs: required unless it is on the loopback (anyone who
/// reaches the port could otherwise take the base controller's place); the file must exist.
pub fn check_auth(ep: &str, auth: Option<&Path>, flag: &str) -> anyhow::Result<()> {
    match auth {
        None if !runtime::endpoint::is_loopback(ep) => Err(usage(format!(
            "{ep}: a link off the loopback needs {flag} FILE (`user:password` lines, README \
             \"Several hosts\"): without it anyone who reaches the port could command the base"
        ))),
        Some(f) if !f.is_file() => Err(usage(format!("{flag} {}: no such file", f.display()))),
        _ => Ok(()),
    }
}

fn usage(m: String) -> anyhow::Error {
    UsageError(m).into()
}

/// The endpoint of `--host base_ctrl=ENDPOINT`, checked; `None` without `--host`.
pub fn parse(hosts: &[String]) -> anyhow::Result<Option<String>> {
    let mut base = None;
    for h in hosts {
        let Some((node, ep)) = h.split_once('=') else {
            return Err(usage(format!(
                "--host {h}: expected NODE=tcp/ADDR:PORT (e.g. base_ctrl=tcp/0.0.0.0:7447)"
            )));
        };
        if node != NodeId::Base.name() {
            return Err(usage(format!(
                "--host {h}: only base_ctrl can run on another host (the 1 kHz loops stay with the plant)"
            )));
        }
        let port_ok = ep
            .strip_prefix("tcp/")
            .and_then(|a| a.rsplit_once(':'))
            .is_some_and(|(host, port)| !host.is_empty() && port.parse::<u16>().is_ok());
        if !port_ok {
            return Err(usage(format!(
                "--host {h}: the endpoint must be tcp/ADDR:PORT (the address this host listens on)"
            )));
        }
        if base.replace(ep.to_string()).is_some() {
            return Err(usage(format!("--host {h}: base_ctrl placed twice")));
        }
    }
    if base.is_some() && !cfg!(feature = "zenoh") {
        return Err(usage(
            "--host: this launcher was built without the Zenoh link; build it with \
             `cargo build --release -p launcher --features zenoh`"
                .into(),
        ));
    }
    Ok(base)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn only_the_base_controller_on_a_tcp_endpoint() {
        let p = |s: &str| parse(&[s.to_string()]);
        if cfg!(feature = "zenoh") {
            assert_eq!(
                p("base_ctrl=tcp/0.0.0.0:7447").unwrap().as_deref(),
                Some("tcp/0.0.0.0:7447")
            );
        } else {
            assert!(
                p("base_ctrl=tcp/0.0.0.0:7447")
                    .unwrap_err()
                    .to_string()
                    .contains("--features zenoh")
            );
        }
        for bad in [
            "arm_ctrl=tcp/1.2.3.4:5",
            "base_ctrl",
            "base_ctrl=udp/1.2.3.4:5",
            "base_ctrl=tcp/1.2.3.4",
        ] {
            let e = p(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("--host {bad}")), "{e}");
        }
        assert_eq!(parse(&[]).unwrap(), None);
    }

    #[test]
    fn credentials_are_required_off_the_loopback_and_must_exist() {
        assert!(check_auth("tcp/127.0.0.1:7447", None, "--link-auth").is_ok());
        assert!(check_auth("tcp/[::1]:7447", None, "--link-auth").is_ok());
        let e = check_auth("tcp/10.0.0.1:7447", None, "--link-auth").unwrap_err();
        assert!(e.to_string().contains("needs --link-auth FILE"), "{e}");
        let e = check_auth("tcp/10.0.0.1:7447", Some(Path::new("/no/such")), "--auth");
        assert!(
            e.unwrap_err()
                .to_string()
                .contains("--auth /no/such: no such file")
        );
    }
}
