//! A bad `[tracking]` table is refused with the file and the key (`tracking.<target>.<key>`):
//! times out of order, a non-unit quaternion, a velocity that would jump, an unknown key.

use scenario::Setup;
use std::path::PathBuf;

/// `tracking_slew.toml` with its `[tracking.base]` table replaced by `table`, loaded beside the
/// original (so the robot path resolves); the error message.
fn error_of(table: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/tracking_slew.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    let start = text
        .find("[tracking.base]")
        .expect("the slew has a base trajectory");
    let end = text[start..]
        .find("\n[record]")
        .map_or(text.len(), |i| start + i);
    let broken = format!("{}{table}\n{}", &text[..start], &text[end..]);
    let p = path.with_file_name(format!(
        ".broken-tracking-{}-{}.toml",
        std::process::id(),
        table.len()
    ));
    std::fs::write(&p, broken).expect("write");
    let r = Setup::load(&p);
    let _ = std::fs::remove_file(&p);
    match r {
        Ok(_) => panic!("accepted:\n{table}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(".broken-tracking-"), "names the file: {msg}");
            msg
        }
    }
}

#[test]
fn bad_trajectories_name_the_file_and_the_key() {
    let waypoint = |t: f64, extra: &str| {
        format!("[[tracking.base.waypoints]]\nt_s = {t:?}\nposition_m = [0.0, 0.0, 0.0]\n{extra}\n")
    };
    let cases = [
        (
            format!(
                "[tracking.base]\nkind = \"waypoints\"\n{}{}",
                waypoint(2.0, ""),
                waypoint(1.0, "")
            ),
            "`tracking.base.waypoints[1].t_s`",
            "out of order",
        ),
        (
            format!(
                "[tracking.base]\nkind = \"waypoints\"\n{}",
                waypoint(1.0, "quaternion_wxyz = [0.9, 0.0, 0.0, 0.1]")
            ),
            "`tracking.base.waypoints[0].quaternion_wxyz`",
            "not a unit quaternion",
        ),
        (
            format!(
                "[tracking.base]\nkind = \"waypoints\"\n{}",
                waypoint(1.0, "velocity_mps = [0.1, 0.0, 0.0]")
            ),
            "`tracking.base.waypoints[0].velocity_mps`",
            "discontinuous",
        ),
        (
            "[tracking.base]\nkind = \"circle\"\nstart_s = 2.0\ncenter_m = [0.0, 0.1, 0.0]\nnormal = [0.0, 0.0, 1.0]\nperiod_s = 10.0".into(),
            "`tracking.base.ramp_s`",
            "discontinuous velocity",
        ),
        (
            "[tracking.base]\nkind = \"slew\"\nduration_s = -1.0\naxis = [0.0, 0.0, 1.0]\nangle_rad = 0.1".into(),
            "`tracking.base.duration_s`",
            "positive",
        ),
    ];
    for (table, key, why) in cases {
        let msg = error_of(&table);
        assert!(msg.contains(key) && msg.contains(why), "{table}\n-> {msg}");
    }
    // Unknown keys and kinds are parse errors that name them.
    let msg = error_of(
        "[tracking.base]\nkind = \"slew\"\nduration_s = 1.0\naxis = [0.0, 0.0, 1.0]\nangle_rad = 0.1\nspeed = 2.0",
    );
    assert!(msg.contains("speed"), "{msg}");
    let msg = error_of("[tracking.base]\nkind = \"spiral\"");
    assert!(msg.contains("spiral"), "{msg}");
}
