//! One node's connection to the run: its iceoryx2 node and the ports it opens.

use crate::error::err;
use crate::{Topic, TransportError};
use iceoryx2::prelude::*;
use schedule::NodeId;
use std::time::Duration;

type Ipc = ipc::Service;

/// Most samples a subscriber can queue (every port of a topic must agree on it): the
/// impairment model's bound, two seconds of a 1 kHz topic.
pub use impairment::MAX_BUFFER;

/// The iceoryx2 configuration of one run: every file it creates carries `prefix`, so runs and
/// parallel tests never share a service.
pub fn run_config(prefix: &str) -> Result<Config, TransportError> {
    // iceoryx2 warns that no config file was found; its defaults are what we want.
    set_log_level_from_env_or(LogLevel::Error);
    let mut config = Config::global_config().clone();
    config.global.prefix =
        FileName::new(prefix.as_bytes()).map_err(|e| err(format!("prefix `{prefix}`"), e))?;
    Ok(config)
}

/// Removes the shared-memory resources of nodes that died (SIGKILL, power loss) under this
/// configuration. Returns how many dead nodes were cleaned up.
pub fn cleanup_stale(config: &Config) -> Result<usize, TransportError> {
    let mut removed = 0;
    Node::<Ipc>::list(config, |state| {
        if let NodeState::Dead(view) = state
            && view.try_remove_stale_resources().is_ok()
        {
            removed += 1;
        }
        CallbackProgression::Continue
    })
    .map_err(|e| err("listing nodes", e))?;
    Ok(removed)
}

/// How many nodes of this configuration are alive (another run on the same prefix).
pub fn alive_nodes(config: &Config) -> Result<usize, TransportError> {
    let mut alive = 0;
    Node::<Ipc>::list(config, |state| {
        if let NodeState::Alive(_) = state {
            alive += 1;
        }
        CallbackProgression::Continue
    })
    .map_err(|e| err("listing nodes", e))?;
    Ok(alive)
}

/// Removes every file of the run `prefix` from `/dev/shm` and the iceoryx2 root folder
/// (iceoryx2 keeps a per-prefix management segment after its last node is gone). Call it only
/// when no node of the run is alive. Returns the number of files removed.
pub fn remove_run_files(config: &Config, prefix: &str) -> usize {
    let root = std::path::PathBuf::from(config.global.root_path().to_string());
    let mut removed = 0;
    let mut dirs = vec![std::path::PathBuf::from("/dev/shm"), root];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let path = e.path();
            let is_dir = e.file_type().map(|t| t.is_dir()).unwrap_or(false);
            if is_dir && !dir.starts_with("/dev/shm") {
                dirs.push(path);
            } else if e.file_name().to_string_lossy().starts_with(prefix)
                && std::fs::remove_file(&path).is_ok()
            {
                removed += 1;
            }
        }
    }
    removed
}

/// A node on the bus. Signal handling is left to the process (`ctrlc`), as iceoryx2's own
/// handler would replace it.
pub struct Bus {
    node: Node<Ipc>,
    config: Config,
}

/// Publisher of one topic.
pub struct Publisher<T: Topic> {
    port: iceoryx2::port::publisher::Publisher<Ipc, T, ()>,
    _service: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, ()>,
}

/// Subscriber of one topic: latest value (buffer of one) or a queue ([`Bus::subscriber_buffered`]).
pub struct Subscriber<T: Topic> {
    port: iceoryx2::port::subscriber::Subscriber<Ipc, T, ()>,
    _service: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, ()>,
}

pub struct Notifier {
    port: iceoryx2::port::notifier::Notifier<Ipc>,
    _service: iceoryx2::service::port_factory::event::PortFactory<Ipc>,
}

pub struct Listener {
    port: iceoryx2::port::listener::Listener<Ipc>,
    _service: iceoryx2::service::port_factory::event::PortFactory<Ipc>,
}

impl Bus {
    /// Joins the run `prefix` as node `name`.
    pub fn open(name: &str, prefix: &str) -> Result<Bus, TransportError> {
        let config = run_config(prefix)?;
        let node_name = NodeName::new(name).map_err(|e| err(format!("node name `{name}`"), e))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(|e| err(format!("creating node `{name}`"), e))?;
        Ok(Bus { node, config })
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    fn service_name(name: &str) -> Result<ServiceName, TransportError> {
        ServiceName::new(name).map_err(|e| err(format!("service name `{name}`"), e))
    }

    fn pubsub<T: Topic>(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, ()>,
        TransportError,
    > {
        self.node
            .service_builder(&Self::service_name(T::NAME)?)
            .publish_subscribe::<T>()
            .subscriber_max_buffer_size(MAX_BUFFER)
            .history_size(0)
            .enable_safe_overflow(true)
            .max_publishers(1)
            .max_subscribers(8)
            .open_or_create()
            .map_err(|e| err(format!("service `{}`", T::NAME), e))
    }

    pub fn publisher<T: Topic>(&self) -> Result<Publisher<T>, TransportError> {
        let service = self.pubsub::<T>()?;
        let port = service
            .publisher_builder()
            .create()
            .map_err(|e| err(format!("publisher on `{}`", T::NAME), e))?;
        Ok(Publisher {
            port,
            _service: service,
        })
    }

    pub fn subscriber<T: Topic>(&self) -> Result<Subscriber<T>, TransportError> {
        self.subscriber_buffered(1)
    }

    /// A subscriber that queues up to `buffer` samples (at most [`MAX_BUFFER`]; oldest dropped
    /// beyond), for a receiver that must see every message, e.g. to delay each one.
    pub fn subscriber_buffered<T: Topic>(
        &self,
        buffer: usize,
    ) -> Result<Subscriber<T>, TransportError> {
        let service = self.pubsub::<T>()?;
        let port = service
            .subscriber_builder()
            .buffer_size(buffer.clamp(1, MAX_BUFFER))
            .create()
            .map_err(|e| err(format!("subscriber on `{}`", T::NAME), e))?;
        Ok(Subscriber {
            port,
            _service: service,
        })
    }

    fn event(
        &self,
        wake: NodeId,
    ) -> Result<iceoryx2::service::port_factory::event::PortFactory<Ipc>, TransportError> {
        self.node
            .service_builder(&Self::service_name(wake.wake_event())?)
            .event()
            .open_or_create()
            .map_err(|e| err(format!("event `{}`", wake.wake_event()), e))
    }

    /// Wakes `wake`'s node.
    pub fn notifier(&self, wake: NodeId) -> Result<Notifier, TransportError> {
        let service = self.event(wake)?;
        let port = service
            .notifier_builder()
            .create()
            .map_err(|e| err(format!("notifier on `{}`", wake.wake_event()), e))?;
        Ok(Notifier {
            port,
            _service: service,
        })
    }

    /// Sleeps until woken as `wake`.
    pub fn listener(&self, wake: NodeId) -> Result<Listener, TransportError> {
        let service = self.event(wake)?;
        let port = service
            .listener_builder()
            .create()
            .map_err(|e| err(format!("listener on `{}`", wake.wake_event()), e))?;
        Ok(Listener {
            port,
            _service: service,
        })
    }
}

impl<T: Topic> Publisher<T> {
    /// Copies `value` into a loaned shared-memory sample and publishes it.
    pub fn send(&self, value: &T) -> Result<(), TransportError> {
        let sample = self
            .port
            .loan_uninit()
            .map_err(|e| err(format!("loan on `{}`", T::NAME), e))?;
        sample
            .write_payload(*value)
            .send()
            .map_err(|e| err(format!("send on `{}`", T::NAME), e))?;
        Ok(())
    }
}

impl<T: Topic> Subscriber<T> {
    /// The newest sample since the last call, if any (older ones are dropped).
    pub fn latest(&self) -> Result<Option<T>, TransportError> {
        let mut out = None;
        while let Some(sample) = self
            .port
            .receive()
            .map_err(|e| err(format!("receive on `{}`", T::NAME), e))?
        {
            out = Some(*sample);
        }
        Ok(out)
    }
}

impl<T: Topic> Subscriber<T> {
    /// Hands every queued sample to `f`, oldest first; returns how many.
    pub fn drain(&self, mut f: impl FnMut(T)) -> Result<usize, TransportError> {
        let mut n = 0;
        while let Some(sample) = self
            .port
            .receive()
            .map_err(|e| err(format!("receive on `{}`", T::NAME), e))?
        {
            f(*sample);
            n += 1;
        }
        Ok(n)
    }
}

impl Notifier {
    pub fn notify(&self) -> Result<(), TransportError> {
        self.port.notify().map(|_| ()).map_err(|e| err("notify", e))
    }

    /// Wakes the listener with event `id` (0 to 63), so that one listener can tell several
    /// senders apart ([`Listener::wait_ids`]).
    pub fn notify_id(&self, id: usize) -> Result<(), TransportError> {
        self.port
            .notify_with_custom_event_id(EventId::new(id))
            .map(|_| ())
            .map_err(|e| err("notify", e))
    }
}

impl Listener {
    /// Waits up to `timeout` for a wake-up; true if woken. Drains every pending wake-up so
    /// that none is left to spin on.
    ///
    /// The timeout is raised to at least 1 ms (the socket-based wait is coarse below that, and a
    /// timeout that rounds to zero would mean "no timeout").
    pub fn wait(&self, timeout: Duration) -> Result<bool, TransportError> {
        Ok(self.wait_ids(timeout)? != 0)
    }

    /// As [`Listener::wait`], returning the set of event ids received as a bit mask (bit `i`
    /// for id `i`; 0 on timeout). Notifications of the same id coalesce.
    pub fn wait_ids(&self, timeout: Duration) -> Result<u64, TransportError> {
        let timeout = timeout.max(Duration::from_millis(1));
        let mut ids = 0u64;
        match self
            .port
            .timed_wait(|a| ids |= 1 << (a.id.as_value() & 63), timeout)
        {
            Ok(_) => Ok(ids),
            // A signal (SIGTERM, SIGINT) interrupted the wait: not a failure, the caller
            // checks its stop flag next.
            Err(iceoryx2::port::listener::ListenerWaitError::InterruptSignal) => Ok(0),
            Err(e) => Err(err("wait", e)),
        }
    }
}
