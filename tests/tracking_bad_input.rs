//! A bad `[tracking]` table through the real launcher: `launcher sim` and `launcher run --mode
//! lockstep` exit non-zero with the file and the key, and leave no node or shared-memory file.
#![allow(clippy::unwrap_used)]

mod support;
use support::*;

#[test]
fn a_non_unit_quaternion_is_refused_by_sim_and_run() {
    let _machine = beside_others();
    let dir = temp_dir("trk-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo().join("scenarios/tracking_slew.toml"))
        .unwrap()
        .replace("../robots/", &format!("{}/robots/", repo().display()));
    let start = text.find("[tracking.base]").unwrap();
    let end = start + text[start..].find("\n[record]").unwrap();
    let table = "[tracking.base]\nkind = \"waypoints\"\n[[tracking.base.waypoints]]\nt_s = 5.0\nposition_m = [0.0, 0.0, 0.0]\nquaternion_wxyz = [1.0, 0.0, 0.0, 0.2]\n";
    let path = dir.join("bad_tracking.toml");
    std::fs::write(&path, format!("{}{table}{}", &text[..start], &text[end..])).unwrap();
    let p = prefix("trkbad");
    let sim = launcher()
        .arg("sim")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("sim"))
        .output()
        .unwrap();
    let mut c = launcher();
    run_args(
        &mut c,
        &path.to_string_lossy(),
        "lockstep",
        &dir.join("run"),
        &p,
    );
    let run = c.output().unwrap();
    for (what, out) in [("sim", sim), ("run", run)] {
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{what} accepted it");
        assert!(
            err.contains("bad_tracking.toml")
                && err.contains("`tracking.base.waypoints[0].quaternion_wxyz`")
                && err.contains("unit quaternion"),
            "{what}: {err}"
        );
    }
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(live_nodes(&p).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}
