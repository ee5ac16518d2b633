//! `recording.mcap` read back with the `mcap` crate's reader: summary, channels, protobuf
//! schemas, one message per channel per recorded period, times in simulated nanoseconds, every
//! message decoded by the wire format and checked against its channel's descriptor.
#![allow(clippy::unwrap_used)]

use scenario::{DEFAULT_MCAP_MANTISSA_BITS, MCAP_EXACT_BITS, ScenarioFile, Setup};
use sim::recording_channels::{TF_EVERY, messages_for};
use sim::{PRECISION_METADATA, RunFiles, max_relative_error, mcap_topics, round_mantissa};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn short_setup(duration_s: f64, every: u32, mcap: bool) -> Setup {
    setup_with_bits(duration_s, every, mcap, DEFAULT_MCAP_MANTISSA_BITS)
}

/// The printed paper scenario, shortened, with `[record]` set as given.
fn setup_with_bits(duration_s: f64, every: u32, mcap: bool, bits: u32) -> Setup {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity_printed.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let default_bits = format!("\nmcap_mantissa_bits = {DEFAULT_MCAP_MANTISSA_BITS}\n");
    assert!(text.contains("\nevery = 1\n") && text.contains("\nmcap = true\n"));
    assert!(text.contains(&default_bits));
    let text = text
        .replace("duration_s = 60.0", &format!("duration_s = {duration_s:?}"))
        .replace("\nevery = 1\n", &format!("\nevery = {every}\n"))
        .replace("\nmcap = true\n", &format!("\nmcap = {mcap}\n"))
        .replace(&default_bits, &format!("\nmcap_mantissa_bits = {bits}\n"));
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

/// One decoded protobuf field: its number and value (varint, 64-bit, or length-delimited).
#[derive(Debug)]
enum Wire {
    Varint(u64),
    I64(f64),
    Len(Vec<u8>),
}

fn varint(b: &[u8], i: &mut usize) -> u64 {
    let (mut v, mut shift) = (0u64, 0);
    loop {
        let byte = b[*i];
        *i += 1;
        v |= u64::from(byte & 0x7f) << shift;
        if byte < 0x80 {
            return v;
        }
        shift += 7;
    }
}

/// Decodes a flat protobuf message, by the wire format alone.
fn decode(b: &[u8]) -> Vec<(i32, Wire)> {
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let key = varint(b, &mut i);
        let field = (key >> 3) as i32;
        let v = match key & 7 {
            0 => Wire::Varint(varint(b, &mut i)),
            1 => {
                let v = f64::from_le_bytes(b[i..i + 8].try_into().unwrap());
                i += 8;
                Wire::I64(v)
            }
            2 => {
                let n = varint(b, &mut i) as usize;
                i += n;
                Wire::Len(b[i - n..i].to_vec())
            }
            w => panic!("wire type {w}"),
        };
        out.push((field, v));
    }
    out
}

/// Checks a message against its channel's descriptor: every field of the schema present once
/// (an empty repeated field may be absent), with the wire type its type implies, and nothing
/// else. Returns the fields by name.
fn check_against_schema(d: &prost_types::DescriptorProto, msg: &[u8]) -> BTreeMap<String, Wire> {
    use prost_types::field_descriptor_proto::{Label, Type};
    let mut by_name = BTreeMap::new();
    for (number, v) in decode(msg) {
        let f = d
            .field
            .iter()
            .find(|f| f.number() == number)
            .unwrap_or_else(|| panic!("field {number} not in {}", d.name()));
        match (f.label(), f.r#type(), &v) {
            (Label::Repeated, Type::Double, Wire::Len(b)) => assert_eq!(b.len() % 8, 0),
            (Label::Optional, Type::Double, Wire::I64(_)) => {}
            (Label::Optional, Type::Uint64 | Type::Int64, Wire::Varint(_)) => {}
            other => panic!("{}: {other:?}", f.name()),
        }
        assert!(
            by_name.insert(f.name().to_string(), v).is_none(),
            "{} twice",
            f.name()
        );
    }
    for f in &d.field {
        if f.label() != Label::Repeated {
            assert!(
                by_name.contains_key(f.name()),
                "{} missing in {}",
                f.name(),
                d.name()
            );
        }
    }
    by_name
}

fn doubles(w: &Wire) -> Vec<f64> {
    match w {
        Wire::Len(b) => b
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect(),
        Wire::I64(v) => vec![*v],
        Wire::Varint(_) => panic!("not a double"),
    }
}

#[test]
fn the_mcap_file_has_every_channel_schema_and_period() {
    use prost::Message;
    let setup = short_setup(0.3, 1, true);
    let dir = temp_dir("full");
    let ticks = record(&setup, &dir);
    assert_eq!(ticks, 300);
    let n_ch = mcap_topics().len() as u64;
    let bytes = std::fs::read(dir.join("recording.mcap")).unwrap();
    let summary = mcap::read::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, messages_for(ticks));
    assert_eq!(stats.channel_count as u64, n_ch);
    assert_eq!(stats.schema_count as u64, n_ch);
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
    // Our own schemas: a FileDescriptorSet with one message each.
    let mut schemas = BTreeMap::new();
    for c in summary.channels.values() {
        assert_eq!(c.message_encoding, "protobuf");
        let s = c.schema.as_ref().expect("schema");
        assert_eq!(s.encoding, "protobuf");
        let set = prost_types::FileDescriptorSet::decode(&s.data[..]).unwrap();
        let every = sim::recording_channels::CHANNELS
            .iter()
            .find(|ch| ch.topic == c.topic)
            .expect("a channel of the table")
            .every;
        assert_eq!(
            stats.channel_message_counts[&c.id],
            ticks.div_ceil(every),
            "{}",
            c.topic
        );
        if s.name.starts_with("satbot.") {
            assert_eq!(set.file.len(), 1);
            let d = set.file[0].message_type[0].clone();
            assert_eq!(format!("satbot.{}", d.name()), s.name);
            schemas.insert(c.id, d);
        } else {
            assert_eq!(s.name, "foxglove.FrameTransforms", "{}", c.topic);
        }
    }
    assert_eq!(schemas.len() as u64, n_ch - 1);
    // The messages, in order, with their times, and a look at the values.
    let mut n = 0u64;
    let mut tf_times = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.log_time, m.publish_time);
        assert!(
            m.log_time <= 299_000_000 && m.log_time % 1_000_000 == 0,
            "message {n}"
        );
        if m.channel.topic == "/tf" {
            tf_times.push(m.log_time);
        }
        if m.channel.topic == "/tf" {
            let tf = foxglove::schemas::FrameTransforms::decode(&m.data[..]).unwrap();
            let t = &tf.transforms[0];
            assert_eq!(
                (t.parent_frame_id.as_str(), t.child_frame_id.as_str()),
                ("world", "satellite")
            );
            assert!(t.rotation.as_ref().unwrap().w.abs() > 0.9);
            // Then the seven moving links, each in its parent link, then the two fixed links.
            assert_eq!(tf.transforms.len(), 10);
            let fixed: Vec<_> = tf.transforms[8..]
                .iter()
                .map(|t| (t.parent_frame_id.as_str(), t.child_frame_id.as_str()))
                .collect();
            assert_eq!(fixed, [("satellite", "lwr_base"), ("lwr_link_7", "lwr_ee")]);
            // The URDF's tree: link 1 hangs from `lwr_base`, fixed to the satellite (the mount).
            assert_eq!(tf.transforms[1].parent_frame_id, "lwr_base");
            assert_eq!(tf.transforms[1].child_frame_id, "lwr_link_1");
            for k in 2..8 {
                let parent = format!("lwr_link_{}", k - 1);
                assert_eq!(tf.transforms[k].parent_frame_id, parent);
            }
            if m.log_time == 0 {
                assert_eq!(tf.transforms[8].child_frame_id, "lwr_base");
                link_1_is_where_the_model_has_it(&setup, &tf.transforms[1], &tf.transforms[8]);
            }
            assert_eq!(tf.transforms[7].parent_frame_id, "lwr_link_6");
            assert_eq!(tf.transforms[7].child_frame_id, "lwr_link_7");
            for t in &tf.transforms {
                let r = t.rotation.as_ref().unwrap();
                // Unit, up to the rounding of each component (relative error e: |n - 1| <= 2e + e^2).
                let n = r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z;
                let e = max_relative_error(DEFAULT_MCAP_MANTISSA_BITS);
                assert!(
                    (n - 1.0).abs() <= 2.0 * e + e * e + 1e-15,
                    "{}: {n}",
                    t.child_frame_id
                );
            }
        } else {
            let v = check_against_schema(&schemas[&m.channel.id], &m.data);
            if m.channel.topic == "/plant/state" {
                let Wire::Varint(k) = v["tick"] else { panic!() };
                assert_eq!(m.log_time, k * 1_000_000);
                assert_eq!(doubles(&v["q"]).len(), 7);
                assert_eq!(doubles(&v["e_true"]).len(), 6);
            }
            if m.channel.topic == "/references" {
                // A regulation scenario: the references are its desired poses, at rest. The
                // time they are sampled at is the message's log time (no field repeats it).
                assert!(!v.contains_key("t_s"));
                let t_s = m.log_time as f64 * 1e-9;
                let (p, q) = setup.ee_reference().pose(t_s);
                let r = |v: &[f64]| -> Vec<f64> {
                    v.iter()
                        .map(|&x| round_mantissa(x, DEFAULT_MCAP_MANTISSA_BITS))
                        .collect()
                };
                assert_eq!(doubles(&v["ee_pos"]), r(p.as_slice()));
                let q = q.quaternion();
                assert_eq!(doubles(&v["ee_quat"]), r(&[q.w, q.i, q.j, q.k]));
                assert_eq!(doubles(&v["base_twist"]), [0.0; 6]);
                assert_eq!(doubles(&v["base_pos"]).len(), 3);
            }
            if m.channel.topic == "/errors" && m.log_time == 0 {
                // The initial error's norm, |(0.1, 0.05, -0.05)| m, kept to 28 mantissa bits.
                let e = doubles(&v["base_pos_norm"])[0];
                let want = 0.015f64.sqrt();
                let bound = max_relative_error(DEFAULT_MCAP_MANTISSA_BITS) * want;
                assert!((e - want).abs() <= bound, "{e}");
                assert_ne!(e, want, "not rounded");
            }
        }
        n += 1;
    }
    assert_eq!(n, stats.message_count);
    // `/tf` at every `TF_EVERY`-th period.
    let want: Vec<u64> = (0..ticks)
        .step_by(TF_EVERY as usize)
        .map(|k| k * 1_000_000)
        .collect();
    assert_eq!(tf_times, want);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn record_every_and_the_off_switch_apply_to_the_mcap_file() {
    let setup = short_setup(0.3, 10, true);
    let dir = temp_dir("every");
    record(&setup, &dir);
    let bytes = std::fs::read(dir.join("recording.mcap")).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().message_count, messages_for(30));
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
    assert_eq!(summary.stats.unwrap().message_count, messages_for(50));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every double of a message, in order, and its other fields' raw values: our own messages by
/// the wire format, `/tf` through its schema.
fn values(topic: &str, data: &[u8]) -> (Vec<f64>, Vec<String>) {
    use prost::Message as _;
    let (mut nums, mut other) = (Vec::new(), Vec::new());
    if topic == "/tf" {
        let tf = foxglove::schemas::FrameTransforms::decode(data).unwrap();
        for t in tf.transforms {
            let (p, r) = (t.translation.unwrap(), t.rotation.unwrap());
            nums.extend([p.x, p.y, p.z, r.x, r.y, r.z, r.w]);
            other.push(format!(
                "{:?} {} {}",
                t.timestamp, t.parent_frame_id, t.child_frame_id
            ));
        }
    } else {
        for (number, w) in decode(data) {
            match w {
                Wire::Varint(v) => other.push(format!("{number}: {v}")),
                w => nums.extend(doubles(&w)),
            }
        }
    }
    (nums, other)
}

/// The default recording keeps 28 mantissa bits: every double of every channel, `/tf`
/// included, is the exact run's value rounded to nearest, within 2^-29 of it, and nothing
/// else in the file differs; the file says so in its metadata. The exact file (52 bits) has
/// the reference poses as the scenario gives them.
#[test]
fn the_doubles_are_the_exact_ones_rounded_and_the_file_says_so() {
    let bits = DEFAULT_MCAP_MANTISSA_BITS;
    let mut files = Vec::new();
    for (tag, b) in [("exact", MCAP_EXACT_BITS), ("rounded", bits)] {
        let setup = setup_with_bits(0.2, 1, true, b);
        let dir = temp_dir(tag);
        record(&setup, &dir);
        files.push(std::fs::read(dir.join("recording.mcap")).unwrap());
        let _ = std::fs::remove_dir_all(&dir);
    }
    let setup = setup_with_bits(0.2, 1, true, MCAP_EXACT_BITS);
    let exact: Vec<_> = mcap::MessageStream::new(&files[0])
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let rounded: Vec<_> = mcap::MessageStream::new(&files[1])
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(exact.len(), rounded.len());
    let (mut checked, mut changed, mut worst) = (0u64, 0u64, 0f64);
    let mut topics = std::collections::BTreeSet::new();
    for (e, r) in exact.iter().zip(&rounded) {
        assert_eq!(
            (&e.channel.topic, e.log_time, e.sequence),
            (&r.channel.topic, r.log_time, r.sequence)
        );
        let (en, eo) = values(&e.channel.topic, &e.data);
        let (rn, ro) = values(&r.channel.topic, &r.data);
        assert_eq!(eo, ro, "{}", e.channel.topic);
        assert_eq!(en.len(), rn.len(), "{}", e.channel.topic);
        for (&x, &y) in en.iter().zip(&rn) {
            assert_eq!(
                y.to_bits(),
                round_mantissa(x, bits).to_bits(),
                "{}: {x}",
                e.channel.topic
            );
            if x.is_normal() {
                worst = worst.max((y - x).abs() / x.abs());
            }
            if x.to_bits() != y.to_bits() {
                changed += 1;
                topics.insert(e.channel.topic.clone());
            }
            checked += 1;
        }
        if e.channel.topic == "/references" {
            let v = check_against_schema_of(&e.channel, &e.data);
            let (p, _) = setup.ee_reference().pose(e.log_time as f64 * 1e-9);
            assert_eq!(doubles(&v["ee_pos"]), p.as_slice());
        }
    }
    // Most values have bits below the 28th: the rounding did something on every channel that
    // moves (the held base command and a constant reference may not).
    assert!(changed > checked / 2, "{changed} of {checked}");
    for t in [
        "/plant/state",
        "/arm_ctrl/command",
        "/passivity/command",
        "/errors",
        "/tf",
    ] {
        assert!(topics.contains(t), "{t} unchanged");
    }
    assert!(worst > 0.0 && worst <= max_relative_error(bits), "{worst}");
    for (file, b) in [(&files[0], MCAP_EXACT_BITS), (&files[1], bits)] {
        let summary = mcap::read::Summary::read(file).unwrap().unwrap();
        assert_eq!(summary.metadata_indexes.len(), 1);
        let m = mcap::read::metadata(file, &summary.metadata_indexes[0]).unwrap();
        assert_eq!(m.name, PRECISION_METADATA);
        assert_eq!(m.metadata["mantissa_bits"], b.to_string());
        let bound: f64 = m.metadata["max_relative_error"].parse().unwrap();
        assert_eq!(bound, max_relative_error(b));
        assert!(m.metadata["exact_values"].contains("recording.csv"));
    }
}

fn check_against_schema_of(c: &mcap::Channel, data: &[u8]) -> BTreeMap<String, Wire> {
    use prost::Message as _;
    let schema = c.schema.as_ref().unwrap();
    let set = prost_types::FileDescriptorSet::decode(&schema.data[..]).unwrap();
    check_against_schema(&set.file[0].message_type[0], data)
}

/// `/tf`'s pose of link 1 in `lwr_base`, composed with `/tf`'s `lwr_base` in `satellite` (the
/// mount), is the model's pose of body 1 in the base at the initial `q`.
fn link_1_is_where_the_model_has_it(
    setup: &Setup,
    t: &foxglove::schemas::FrameTransform,
    mount: &foxglove::schemas::FrameTransform,
) {
    let model = setup.model();
    let iso = |t: &foxglove::schemas::FrameTransform| {
        let (p, r) = (
            t.translation.as_ref().unwrap(),
            t.rotation.as_ref().unwrap(),
        );
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(p.x, p.y, p.z),
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                r.w, r.x, r.y, r.z,
            )),
        )
    };
    let got = iso(mount) * iso(t);
    let q1 = setup.initial().cfg.q[0];
    let want = model::kinematics::joint_transform(&model.bodies[1], q1);
    let got_r = got.rotation.to_rotation_matrix().into_inner();
    let got_p = got.translation.vector;
    let e = max_relative_error(DEFAULT_MCAP_MANTISSA_BITS);
    assert!(
        (got_p - want.translation).norm() < 10.0 * e,
        "{got_p} {}",
        want.translation
    );
    assert!(
        (got_r - want.rotation).norm() < 10.0 * e,
        "{got_r} {}",
        want.rotation
    );
}
