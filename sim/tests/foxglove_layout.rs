//! `foxglove/satbot_layout.json` names only what the recording has: every plot path is
//! `/topic.field` or `/topic.field[i]` of a channel of the table, `i` within the field's length,
//! and the 3D panel's URDF is the one the live view serves. Panel titles are under the keys
//! the viewers read (`foxglovePanelTitle`, and Lichtblick's `lichtblickPanelTitle`): a plain
//! `title`, which the layout first had, is read by neither, and every panel showed "Plot".
#![allow(clippy::unwrap_used)]

use sim::recording_channels::{CHANNELS, Kind, Schema};
use std::path::PathBuf;

#[test]
fn every_path_of_the_layout_is_a_field_of_the_recording() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../foxglove/satbot_layout.json");
    let layout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut plots = 0;
    for (id, panel) in layout["configById"].as_object().unwrap() {
        let Some(paths) = panel["paths"].as_array() else {
            continue;
        };
        plots += 1;
        assert!(
            panel.get("title").is_none(),
            "{id}: `title` is read by no viewer"
        );
        let title = panel["foxglovePanelTitle"].as_str().unwrap_or_default();
        assert!(title.starts_with("fig_"), "{id}: title `{title}`");
        assert_eq!(panel["lichtblickPanelTitle"].as_str(), Some(title), "{id}");
        for p in paths {
            let value = p["value"].as_str().unwrap();
            let (topic, field) = value.split_once('.').unwrap();
            let (name, index) = match field.split_once('[') {
                Some((n, i)) => (n, Some(i.trim_end_matches(']').parse::<usize>().unwrap())),
                None => (field, None),
            };
            let c = CHANNELS
                .iter()
                .find(|c| c.topic == topic)
                .unwrap_or_else(|| panic!("{id}: no channel {topic}"));
            let Schema::Own { fields, .. } = &c.schema else {
                panic!("{id}: {topic} is not one of ours");
            };
            let (_, kind, _) = fields
                .iter()
                .find(|f| f.0 == name)
                .unwrap_or_else(|| panic!("{id}: {topic} has no field {name}"));
            match (kind, index) {
                (Kind::Arr(n), Some(i)) => assert!(i < *n, "{id}: {value}"),
                (Kind::Arr(_), None) => panic!("{id}: {value} is an array"),
                (_, Some(_)) => panic!("{id}: {value} is not an array"),
                _ => {}
            }
        }
    }
    assert_eq!(plots, 8, "the paper's figures: 4 + 2 + 2 panels");
    let urdf = &layout["configById"]["3D!robot"]["layers"]["urdf"]["url"];
    assert_eq!(urdf, "package://satbot/robot.urdf");
}

/// `foxglove/satbot_live_layout.json` is the file's layout with every plot path on the live
/// view's decimated twin of its channel (`/decimated/errors.base_pos[0]` for
/// `/errors.base_pos[0]`), and nothing else changed, so the two cannot drift apart.
#[test]
fn the_live_layout_is_the_file_layout_on_the_decimated_channels() {
    let read = |name: &str| -> serde_json::Value {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../foxglove")
            .join(name);
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
    };
    let (file, mut live) = (read("satbot_layout.json"), read("satbot_live_layout.json"));
    let mut paths = 0;
    for (id, panel) in live["configById"].as_object_mut().unwrap() {
        let Some(ps) = panel.get_mut("paths").and_then(|p| p.as_array_mut()) else {
            continue;
        };
        for p in ps {
            let value = p["value"].as_str().unwrap();
            let (topic, _) = value.split_once('.').unwrap();
            assert!(
                sim::decimated_channels::is_decimated(topic),
                "{id}: {value} is not on a decimated channel"
            );
            let full = value
                .strip_prefix(sim::decimated_channels::DECIMATED_PREFIX)
                .unwrap()
                .to_string();
            p["value"] = full.into();
            paths += 1;
        }
    }
    assert!(paths > 0);
    assert_eq!(live, file, "the live layout differs beyond its plot paths");
}
