//! A transport within one process ([`crate::Transport`]): the nodes' ports as queues behind a
//! mutex, for tests of a node's ports and loops without processes or shared memory. Same
//! semantics as the iceoryx2 bus: bounded queues that drop the oldest, coalescing event ids.
//! Not for the real-time path (a send takes a lock and may allocate).

use crate::ports::{Drain, Listen, Notify, Publish, Transport};
use crate::{MAX_BUFFER, Topic, TransportError};
use schedule::NodeId;
use std::any::Any;
use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

type Queue<T> = Arc<Mutex<(VecDeque<T>, usize)>>;

#[derive(Default)]
struct Shared {
    /// Per topic name: the subscribers' queues (each a `Queue<T>` of the topic's type).
    topics: Mutex<HashMap<&'static str, Vec<Arc<dyn Any + Send + Sync>>>>,
    /// Per node: pending event ids as a bit mask.
    events: Mutex<[u64; NodeId::ALL.len()]>,
    woken: Condvar,
}

/// The bus: clones share it (one per node of a test, as processes share a run's prefix).
#[derive(Clone, Default)]
pub struct MemoryBus {
    shared: Arc<Shared>,
}

pub struct MemoryPublisher<T: Topic> {
    shared: Arc<Shared>,
    _t: std::marker::PhantomData<T>,
}

pub struct MemorySubscriber<T: Topic> {
    queue: Queue<T>,
}

pub struct MemoryNotifier {
    shared: Arc<Shared>,
    to: NodeId,
}

pub struct MemoryListener {
    shared: Arc<Shared>,
    me: NodeId,
}

fn poisoned(what: &str) -> TransportError {
    TransportError {
        via: "memory bus",
        what: what.to_string(),
        detail: "a lock was poisoned by a panicking thread".into(),
    }
}

fn lock<'a, T>(m: &'a Mutex<T>, what: &str) -> Result<MutexGuard<'a, T>, TransportError> {
    m.lock().map_err(|_| poisoned(what))
}

impl MemoryBus {
    pub fn new() -> Self {
        Self::default()
    }
}

impl<T: Topic> Publish<T> for MemoryPublisher<T> {
    fn send(&self, value: &T) -> Result<(), TransportError> {
        let topics = lock(&self.shared.topics, T::NAME)?;
        for q in topics.get(T::NAME).into_iter().flatten() {
            if let Some(q) = q.downcast_ref::<Mutex<(VecDeque<T>, usize)>>() {
                let mut q = lock(q, T::NAME)?;
                let depth = q.1;
                if q.0.len() == depth {
                    q.0.pop_front();
                }
                q.0.push_back(*value);
            }
        }
        Ok(())
    }
}

impl<T: Topic> Drain<T> for MemorySubscriber<T> {
    fn drain(&self, mut f: impl FnMut(T)) -> Result<usize, TransportError> {
        let taken: VecDeque<T> = std::mem::take(&mut lock(&self.queue, T::NAME)?.0);
        let n = taken.len();
        taken.into_iter().for_each(&mut f);
        Ok(n)
    }
}

impl Notify for MemoryNotifier {
    fn notify_id(&self, id: usize) -> Result<(), TransportError> {
        lock(&self.shared.events, self.to.wake_event())?[self.to as usize] |= 1 << (id & 63);
        self.shared.woken.notify_all();
        Ok(())
    }
}

impl Listen for MemoryListener {
    fn wait_ids(&self, timeout: Duration) -> Result<u64, TransportError> {
        let until = Instant::now() + timeout;
        let mut events = lock(&self.shared.events, self.me.wake_event())?;
        loop {
            let ids = std::mem::take(&mut events[self.me as usize]);
            let now = Instant::now();
            if ids != 0 || now >= until {
                return Ok(ids);
            }
            events = self
                .shared
                .woken
                .wait_timeout(events, until - now)
                .map_err(|_| poisoned(self.me.wake_event()))?
                .0;
        }
    }
}

impl Transport for MemoryBus {
    type Publisher<T: Topic> = MemoryPublisher<T>;
    type Subscriber<T: Topic> = MemorySubscriber<T>;
    type Notifier = MemoryNotifier;
    type Listener = MemoryListener;

    fn publisher<T: Topic>(&self) -> Result<Self::Publisher<T>, TransportError> {
        Ok(MemoryPublisher {
            shared: self.shared.clone(),
            _t: std::marker::PhantomData,
        })
    }

    fn subscriber_buffered<T: Topic>(
        &self,
        depth: usize,
    ) -> Result<Self::Subscriber<T>, TransportError> {
        let depth = depth.clamp(1, MAX_BUFFER);
        let queue: Queue<T> = Arc::new(Mutex::new((VecDeque::with_capacity(depth), depth)));
        lock(&self.shared.topics, T::NAME)?
            .entry(T::NAME)
            .or_default()
            .push(queue.clone());
        Ok(MemorySubscriber { queue })
    }

    fn notifier(&self, to: NodeId) -> Result<Self::Notifier, TransportError> {
        Ok(MemoryNotifier {
            shared: self.shared.clone(),
            to,
        })
    }

    fn listener(&self, me: NodeId) -> Result<Self::Listener, TransportError> {
        Ok(MemoryListener {
            shared: self.shared.clone(),
            me,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use messages::{ArmCommand, PlantState};

    #[test]
    fn every_subscriber_gets_each_message_up_to_its_depth_oldest_dropped() {
        let bus = MemoryBus::new();
        let deep = bus.subscriber_buffered::<PlantState>(3).unwrap();
        let one = bus.subscriber_buffered::<PlantState>(1).unwrap();
        let other = bus.subscriber_buffered::<ArmCommand>(4).unwrap();
        let p = bus.publisher::<PlantState>().unwrap();
        for tick in 0..5 {
            p.send(&PlantState {
                tick,
                ..Default::default()
            })
            .unwrap();
        }
        let mut got = vec![];
        assert_eq!(deep.drain(|s| got.push(s.tick)).unwrap(), 3);
        assert_eq!(got, [2, 3, 4]);
        let mut newest = vec![];
        one.drain(|s| newest.push(s.tick)).unwrap();
        assert_eq!(newest, [4]);
        assert_eq!(other.drain(|_| {}).unwrap(), 0);
        assert_eq!(deep.drain(|_| {}).unwrap(), 0);
    }

    #[test]
    fn event_ids_coalesce_per_node_and_a_quiet_wait_times_out() {
        let bus = MemoryBus::new();
        let plant = bus.listener(NodeId::Plant).unwrap();
        let arm = bus.listener(NodeId::Arm).unwrap();
        let to_plant = bus.notifier(NodeId::Plant).unwrap();
        to_plant.notify_id(NodeId::Arm.answer_id()).unwrap();
        to_plant.notify_id(NodeId::Passivity.answer_id()).unwrap();
        to_plant.notify_id(NodeId::Arm.answer_id()).unwrap();
        let ids = plant.wait_ids(Duration::from_millis(1)).unwrap();
        assert_eq!(ids, 1 << 1 | 1 << 3);
        assert!(!arm.wait(Duration::from_millis(1)).unwrap());
        assert!(!plant.wait(Duration::from_millis(1)).unwrap());
        // Across threads, as two nodes would be.
        let n = bus.notifier(NodeId::Arm).unwrap();
        let t = std::thread::spawn(move || n.notify());
        assert!(arm.wait(Duration::from_secs(5)).unwrap());
        t.join().unwrap().unwrap();
    }
}
