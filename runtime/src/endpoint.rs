//! A link endpoint as the command line gives it, `tcp/ADDR:PORT`: whether it is on the
//! loopback (then reachable from this machine only, and credentials are not required).

/// Whether `tcp/ADDR:PORT` is on the loopback.
pub fn is_loopback(ep: &str) -> bool {
    let host = ep
        .strip_prefix("tcp/")
        .and_then(|a| a.rsplit_once(':'))
        .map_or("", |(h, _)| h);
    host == "localhost" || host == "[::1]" || host.starts_with("127.")
}

#[cfg(test)]
mod tests {
    #[test]
    fn loopback_addresses() {
        for ep in [
            "tcp/127.0.0.1:1",
            "tcp/127.1.2.3:1",
            "tcp/[::1]:1",
            "tcp/localhost:1",
        ] {
            assert!(super::is_loopback(ep), "{ep}");
        }
        for ep in [
            "tcp/10.0.0.1:1",
            "tcp/0.0.0.0:1",
            "tcp/[::]:1",
            "tcp/127.0.0.1",
        ] {
            assert!(!super::is_loopback(ep), "{ep}");
        }
    }
}
