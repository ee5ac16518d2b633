//! Bad robot descriptions are reported with the file and the element, never panicked on.

use model::{Model, ModelError, ModelOptions};

const LINK: &str = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;

fn load(body: &str) -> Result<Model, ModelError> {
    Model::from_urdf_str(
        &format!(r#"<robot name="r">{body}</robot>"#),
        &ModelOptions::default(),
    )
}

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{LINK}</link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, axis: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn message(r: Result<Model, ModelError>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_valid_tree_loads() {
    let m = load(&format!(
        "{}{}{}{}{}",
        link("base"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "a", "0 0 1"),
        joint("j2", "continuous", "a", "b", "0 2 0"),
    ))
    .expect("loads");
    assert_eq!(m.nj(), 2);
    assert!(
        (m.bodies[2].axis.norm() - 1.0).abs() < 1e-15,
        "axis normalized"
    );
    assert_eq!(m.joint_limits[1], (f64::NEG_INFINITY, f64::INFINITY));
}

#[test]
fn a_world_link_with_a_floating_joint_is_accepted() {
    let m = load(&format!(
        r#"<link name="world"/>{}{}{}<joint name="float" type="floating"><parent link="world"/><child link="base"/></joint>"#,
        link("base"),
        link("a"),
        joint("j1", "revolute", "base", "a", "1 0 0"),
    ))
    .expect("loads");
    assert_eq!(m.bodies[0].name, "base");
    assert_eq!(m.nj(), 1);
}

#[test]
fn malformed_xml() {
    let msg = message(load("<link name="));
    assert!(
        msg.contains("<string>") && msg.contains("cannot read URDF"),
        "{msg}"
    );
}

#[test]
fn a_bad_value_names_the_joint_the_element_and_the_attribute() {
    let msg = message(load(&format!(
        "{}{}{}",
        link("base"),
        link("a"),
        joint("j3", "revolute", "base", "a", "0 1")
    )));
    assert!(
        msg.contains("<string>: joint `j3`: <axis xyz=\"0 1\">: needs 3 numbers, got 2"),
        "{msg}"
    );
    let msg = message(load(&format!(
        "{}{}{}",
        link("base"),
        link("a"),
        joint("j", "hinge", "base", "a", "0 0 1")
    )));
    assert!(
        msg.contains("joint `j`") && msg.contains("unknown joint type"),
        "{msg}"
    );
}

#[test]
fn a_link_defined_twice() {
    let msg = message(load(&format!("{}{}", link("base"), link("base"))));
    assert!(
        msg.contains("`base`") && msg.contains("defined twice"),
        "{msg}"
    );
}

#[test]
fn missing_file_names_the_path() {
    let msg = message(Model::from_urdf_file(
        "/nonexistent/robot.urdf",
        &ModelOptions::default(),
    ));
    assert!(msg.contains("/nonexistent/robot.urdf"), "{msg}");
}

#[test]
fn unknown_link() {
    let msg = message(load(&format!(
        "{}{}",
        link("base"),
        joint("j", "revolute", "base", "ghost", "0 0 1")
    )));
    assert!(msg.contains("`j`") && msg.contains("`ghost`"), "{msg}");
}

#[test]
fn two_roots() {
    let msg = message(load(&format!("{}{}", link("base"), link("other"))));
    assert!(
        msg.contains("more than one root") && msg.contains("other"),
        "{msg}"
    );
}

#[test]
fn two_parents() {
    let msg = message(load(&format!(
        "{}{}{}{}{}",
        link("base"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "b", "0 0 1"),
        joint("j2", "revolute", "a", "b", "0 0 1"),
    )));
    assert!(
        msg.contains("`b`") && msg.contains("more than one joint"),
        "{msg}"
    );
}

#[test]
fn loop_without_root() {
    let msg = message(load(&format!(
        "{}{}{}{}",
        link("a"),
        link("b"),
        joint("j1", "revolute", "a", "b", "0 0 1"),
        joint("j2", "revolute", "b", "a", "0 0 1"),
    )));
    assert!(msg.contains("no root"), "{msg}");
}

#[test]
fn planar_joint_is_unsupported() {
    let msg = message(load(&format!(
        "{}{}{}",
        link("base"),
        link("a"),
        joint("slide", "planar", "base", "a", "0 0 1")
    )));
    assert!(
        msg.contains("`slide`") && msg.contains("type `planar`"),
        "{msg}"
    );
}

#[test]
fn prismatic_joint_loads_with_its_limits_in_metres() {
    let m = load(&format!(
        "{}{}{}",
        link("base"),
        link("a"),
        joint("slide", "prismatic", "base", "a", "0 0 2")
    ))
    .expect("loads");
    assert_eq!(m.bodies[1].kind, model::JointKind::Prismatic);
    assert_eq!(m.bodies[1].axis, nalgebra::Vector3::z());
    assert_eq!(m.joint_limits, [(-1.0, 1.0)]);
}

#[test]
fn prismatic_joint_with_zero_axis_is_named() {
    let msg = message(load(&format!(
        "{}{}{}",
        link("base"),
        link("a"),
        joint("slide", "prismatic", "base", "a", "0 0 0")
    )));
    assert!(msg.contains("`slide`") && msg.contains("axis"), "{msg}");
}

#[test]
fn zero_axis() {
    let msg = message(load(&format!(
        "{}{}{}",
        link("base"),
        link("a"),
        joint("j", "revolute", "base", "a", "0 0 0")
    )));
    assert!(msg.contains("`j`") && msg.contains("axis"), "{msg}");
}

#[test]
fn negative_mass() {
    let msg = message(load(
        r#"<link name="base"><inertial><mass value="-2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    ));
    assert!(msg.contains("`base`") && msg.contains("mass"), "{msg}");
}

#[test]
fn indefinite_inertia() {
    let msg = message(load(
        r#"<link name="base"><inertial><mass value="2"/><inertia ixx="1" ixy="5" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    ));
    assert!(
        msg.contains("`base`") && msg.contains("not positive definite"),
        "{msg}"
    );
}

#[test]
fn massless_base() {
    let msg = message(load(&format!(
        r#"<link name="base"/>{}{}"#,
        link("a"),
        joint("j", "revolute", "base", "a", "0 0 1")
    )));
    assert!(
        msg.contains("`base`") && msg.contains("positive mass"),
        "{msg}"
    );
}

#[test]
fn unknown_and_ambiguous_end_effector() {
    let text = format!(
        r#"<robot name="r">{}{}{}{}{}</robot>"#,
        link("base"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "a", "0 0 1"),
        joint("j2", "revolute", "base", "b", "0 0 1"),
    );
    let msg = message(Model::from_urdf_str(&text, &ModelOptions::default()));
    assert!(
        msg.contains("several leaf links") && msg.contains('a') && msg.contains('b'),
        "{msg}"
    );
    let opts = ModelOptions {
        ee_link: Some("tool".into()),
        ..Default::default()
    };
    let msg = message(Model::from_urdf_str(&text, &opts));
    assert!(msg.contains("`tool`"), "{msg}");
    let opts = ModelOptions {
        ee_link: Some("b".into()),
        ..Default::default()
    };
    assert!(Model::from_urdf_str(&text, &opts).is_ok());
}

#[test]
fn fixed_links_merge_and_move_the_base_frame_to_the_centre_of_mass() {
    // A 1 kg base with a 1 kg block fixed 1 m along x: the base frame moves to x = 0.5.
    let m = load(&format!(
        r#"{}{}<joint name="f" type="fixed"><parent link="base"/><child link="block"/><origin xyz="1 0 0"/></joint>"#,
        link("base"),
        link("block"),
    ))
    .expect("loads");
    assert_eq!(m.nj(), 0);
    assert!((m.bodies[0].inertia.mass - 2.0).abs() < 1e-15);
    assert!(m.bodies[0].inertia.h.norm() < 1e-15);
    let block = &m.frames[m.frame_id("block").expect("frame")];
    assert!((block.placement.translation.x - 0.5).abs() < 1e-15);
}

/// A base and one link of `inertia` (principal moments, kg m^2, mass 1 kg).
fn one_link(ixx: f64, iyy: f64, izz: f64) -> String {
    format!(
        r#"<robot name="r">{}<link name="arm"><inertial><mass value="1"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>{}</robot>"#,
        link("base"),
        joint("j1", "revolute", "base", "arm", "0 0 1"),
    )
}

#[test]
fn an_inertia_no_rigid_body_has_is_refused_naming_the_link() {
    // The paper's Table I, link 4: 0.023 > 0.005 + 0.002.
    let msg = message(Model::from_urdf_str(
        &one_link(0.023, 0.005, 0.002),
        &ModelOptions::default(),
    ));
    assert!(msg.contains("link `arm`"), "{msg}");
    assert!(msg.contains("triangle inequality"), "{msg}");
    assert!(msg.contains("0.023 > 0.002 + 0.005"), "{msg}");
    assert!(msg.contains("accept_nonphysical_inertia"), "{msg}");
    // A rotated inertia is judged by its principal moments: the same body, turned, fails too.
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let (a, b) = (0.023, 0.005);
    let turned = format!(
        r#"<robot name="r">{}<link name="arm"><inertial><mass value="1"/><inertia ixx="{}" ixy="{}" ixz="0" iyy="{}" iyz="0" izz="0.002"/></inertial></link>{}</robot>"#,
        link("base"),
        c * c * (a + b),
        c * c * (a - b),
        c * c * (a + b),
        joint("j1", "revolute", "base", "arm", "0 0 1"),
    );
    let msg = message(Model::from_urdf_str(&turned, &ModelOptions::default()));
    assert!(msg.contains("triangle inequality"), "{msg}");
}

#[test]
fn a_thin_rod_on_the_limit_loads() {
    // A thin rod: I_axis ~ 0, the other two equal, I_1 = I_2 + I_3 to rounding; a flat plate:
    // I_z = I_x + I_y exactly. Both are bodies.
    assert!(Model::from_urdf_str(&one_link(1e-6, 0.5, 0.5), &ModelOptions::default()).is_ok());
    assert!(Model::from_urdf_str(&one_link(0.1, 0.2, 0.3), &ModelOptions::default()).is_ok());
}

#[test]
fn an_inertia_that_is_not_positive_definite_is_refused() {
    for (x, y, z) in [(0.0, 0.1, 0.1), (-0.01, 0.1, 0.1), (0.0, 0.0, 0.0)] {
        let msg = message(Model::from_urdf_str(
            &one_link(x, y, z),
            &ModelOptions::default(),
        ));
        assert!(msg.contains("link `arm`"), "{msg}");
        assert!(msg.contains("not positive definite"), "{msg}");
    }
}

#[test]
fn the_opt_in_loads_the_named_link_and_says_so() {
    let m = Model::from_urdf_str(
        &one_link(0.023, 0.005, 0.002),
        &ModelOptions::accepting(&["arm"]),
    )
    .expect("accepted");
    assert_eq!(m.nonphysical_inertia.len(), 1);
    assert!(m.nonphysical_inertia[0].contains("link `arm`"));
    // The opt-in names links, and only those: another link's bad inertia still fails, and a
    // name the file does not have is an error.
    let msg = message(Model::from_urdf_str(
        &one_link(0.023, 0.005, 0.002),
        &ModelOptions::accepting(&["base"]),
    ));
    assert!(msg.contains("triangle inequality"), "{msg}");
    let msg = message(Model::from_urdf_str(
        &one_link(0.1, 0.1, 0.1),
        &ModelOptions::accepting(&["lwr_link_4"]),
    ));
    assert!(
        msg.contains("`lwr_link_4`") && msg.contains("no such link"),
        "{msg}"
    );
}

#[test]
fn the_paper_robot_needs_the_opt_in_for_link_4_only() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/satellite_lwr.urdf");
    let msg = message(Model::from_urdf_file(&path, &ModelOptions::default()));
    assert!(msg.contains("link `lwr_link_4`"), "{msg}");
    let m = Model::from_urdf_file(&path, &ModelOptions::accepting(&[model::PAPER_LINK_4]))
        .expect("loads with the opt-in");
    assert_eq!(
        m.nonphysical_inertia.len(),
        1,
        "{:?}",
        m.nonphysical_inertia
    );
    // The URDF's limits, for the bridge.
    assert_eq!(
        m.effort_limits,
        [176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0]
    );
    assert_eq!(m.velocity_limits, [1.9; 7]);
}
