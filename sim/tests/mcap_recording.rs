//! `recording.mcap` read back with the `mcap` crate's reader: summary, channels, schemas, one
//! message per channel per recorded period, times in simulated nanoseconds, every message valid
//! against its channel's schema.
#![allow(clippy::unwrap_used)]

use scenario::{ScenarioFile, Setup};
use sim::{RunFiles, mcap_topics};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn short_setup(duration_s: f64, every: u32, mcap: bool) -> Setup {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity_printed.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\nevery = 1\n") && text.contains("\nmcap = true\n"));
    let text = text
        .replace("duration_s = 60.0", &format!("duration_s = {duration_s:?}"))
        .replace("\nevery = 1\n", &format!("\nevery = {every}\n"))
        .replace("\nmcap = true\n", &format!("\nmcap = {mcap}\n"));
    Setup::new(ScenarioFile::parse(&text, &path).unwrap(), &path).unwrap()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sim-mcap-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn record(setup: &Setup, dir: &Path) -> u64 {
    let mut files = RunFiles::create(dir, setup).unwrap();
    let outcome = sim::run(setup, |t| files.add(t)).unwrap();
    files.finish(setup, outcome.trip, 0.0, None).unwrap();
    outcome.ticks
}

/// Checks a message against the (simple) schemas the recorder writes: object, exactly the
/// required keys, integers, numbers or null, arrays of the stated length.
fn check_against_schema(schema: &serde_json::Value, msg: &serde_json::Value) {
    let props = schema["properties"].as_object().unwrap();
    let obj = msg.as_object().unwrap();
    let mut keys: Vec<&String> = obj.keys().collect();
    let mut want: Vec<&String> = props.keys().collect();
    keys.sort();
    want.sort();
    assert_eq!(keys, want, "{msg}");
    for (k, p) in props {
        let v = &obj[k];
        match p["type"].as_str() {
            Some("integer") => assert!(v.is_u64(), "{k}: {v}"),
            Some("array") => {
                let a = v.as_array().unwrap();
                assert_eq!(Some(a.len() as u64), p["minItems"].as_u64(), "{k}");
                assert!(a.iter().all(|x| x.is_number() || x.is_null()), "{k}");
            }
            _ => assert!(v.is_number() || v.is_null(), "{k}: {v}"),
        }
    }
}

#[test]
fn the_mcap_file_has_every_channel_schema_and_period() {
    let setup = short_setup(0.3, 1, true);
    let dir = temp_dir("full");
    let ticks = record(&setup, &dir);
    assert_eq!(ticks, 300);
    let bytes = std::fs::read(dir.join("recording.mcap")).unwrap();
    let summary = mcap::read::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, 5 * ticks);
    assert_eq!(stats.channel_count, 5);
    assert_eq!(stats.schema_count, 5);
    assert!(!summary.chunk_indexes.is_empty(), "chunk index");
    assert_eq!(stats.message_start_time, 0);
    assert_eq!(stats.message_end_time, 299_000_000);
    let mut topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    topics.sort();
    let mut want = mcap_topics().to_vec();
    want.sort();
    assert_eq!(topics, want);
    let mut schemas = BTreeMap::new();
    for c in summary.channels.values() {
        assert_eq!(c.message_encoding, "json");
        let s = c.schema.as_ref().expect("schema");
        assert_eq!(s.encoding, "jsonschema");
        let schema: serde_json::Value = serde_json::from_slice(&s.data).unwrap();
        assert_eq!(schema["type"], "object");
        assert_eq!(stats.channel_message_counts[&c.id], ticks, "{}", c.topic);
        schemas.insert(c.id, schema);
    }
    // The messages, in order, with their times, and a look at the values.
    let mut n = 0u64;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.log_time, m.publish_time);
        assert_eq!(m.log_time, (n / 5) * 1_000_000, "message {n}");
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        check_against_schema(&schemas[&m.channel.id], &v);
        if m.channel.topic == "/plant/state" {
            assert_eq!(v["tick"].as_u64(), Some(n / 5));
        }
        if m.channel.topic == "/errors" && n == 4 {
            let e = v["base_pos_norm"].as_f64().unwrap();
            assert!((e - 0.1224744871391589).abs() < 1e-12, "{e}");
        }
        n += 1;
    }
    assert_eq!(n, 5 * ticks);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn record_every_and_the_off_switch_apply_to_the_mcap_file() {
    let setup = short_setup(0.3, 10, true);
    let dir = temp_dir("every");
    record(&setup, &dir);
    let bytes = std::fs::read(dir.join("recording.mcap")).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().message_count, 5 * 30);
    let _ = std::fs::remove_dir_all(&dir);

    let setup = short_setup(0.3, 1, false);
    assert!(!setup.record().mcap);
    let dir = temp_dir("off");
    record(&setup, &dir);
    assert!(dir.join("recording.csv").exists());
    assert!(!dir.join("recording.mcap").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run that ends with an error (the recorder dropped without `finish`) still leaves a file
/// with its summary: the writer completes it when dropped.
#[test]
fn a_dropped_recorder_still_leaves_an_indexed_file() {
    let setup = short_setup(0.05, 1, true);
    let dir = temp_dir("drop");
    {
        let mut files = RunFiles::create(&dir, &setup).unwrap();
        sim::run(&setup, |t| files.add(t)).unwrap();
    }
    let bytes = std::fs::read(dir.join("recording.mcap")).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().message_count, 5 * 50);
    let _ = std::fs::remove_dir_all(&dir);
}
