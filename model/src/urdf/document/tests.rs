use super::*;

fn read(text: &str) -> Result<Robot, ModelError> {
    Robot::read(text, Path::new("t.urdf"))
}

fn robot(body: &str) -> Robot {
    read(&format!(r#"<robot name="r">{body}</robot>"#)).expect("reads")
}

fn error(text: &str) -> String {
    match read(text) {
        Ok(r) => panic!("expected an error, read {r:?}"),
        Err(e) => e.to_string(),
    }
}

/// The error for `<robot>{body}</robot>`.
fn body_error(body: &str) -> String {
    error(&format!(r#"<robot name="r">{body}</robot>"#))
}

/// A joint `j` from `a` to `b` of `kind`, with `inner` elements.
fn joint(kind: &str, inner: &str) -> String {
    format!(
        r#"<link name="a"/><link name="b"/><joint name="j" type="{kind}"><parent link="a"/><child link="b"/>{inner}</joint>"#
    )
}

#[test]
fn a_minimal_robot() {
    let r = read(
        r#"<?xml version="1.0"?>
        <robot name="arm">
          <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
          <link name="base">
            <visual><geometry><box size="1 1 1"/></geometry></visual>
            <inertial>
              <origin xyz="0.1 0 0" rpy="0 0 1.5"/>
              <mass value="2.5"/>
              <inertia ixx="1" ixy="0.1" ixz="0.2" iyy="2" iyz="0.3" izz="3"/>
            </inertial>
          </link>
          <link name="tip"/>
          <joint name="j1" type="revolute">
            <parent link="base"/>
            <child link="tip"/>
            <origin xyz="0 0 0.5" rpy="0.1 0.2 0.3"/>
            <axis xyz="0 -1 0"/>
            <limit lower="-2" upper="2.5" effort="100" velocity="1.9"/>
          </joint>
          <gazebo reference="tip"><link name="not_a_link"/></gazebo>
        </robot>"#,
    )
    .expect("reads");
    assert_eq!(r.name, "arm");
    let names: Vec<_> = r.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["base", "tip"], "only <robot>'s own <link>s");
    assert_eq!(
        r.links[0].inertial,
        Inertial {
            origin: Pose {
                xyz: [0.1, 0.0, 0.0],
                rpy: [0.0, 0.0, 1.5]
            },
            mass: 2.5,
            inertia: InertiaMatrix {
                ixx: 1.0,
                ixy: 0.1,
                ixz: 0.2,
                iyy: 2.0,
                iyz: 0.3,
                izz: 3.0
            },
        }
    );
    let j = &r.joints[0];
    assert_eq!((j.name.as_str(), j.kind), ("j1", JointType::Revolute));
    assert_eq!((j.parent.as_str(), j.child.as_str()), ("base", "tip"));
    assert_eq!(j.origin.xyz, [0.0, 0.0, 0.5]);
    assert_eq!(j.origin.rpy, [0.1, 0.2, 0.3]);
    assert_eq!(j.axis, [0.0, -1.0, 0.0]);
    assert_eq!(
        j.limit,
        Limit {
            lower: -2.0,
            upper: 2.5,
            effort: 100.0,
            velocity: 1.9
        }
    );
}

#[test]
fn every_urdf_joint_type_reads() {
    for t in JointType::ALL {
        let r = robot(&joint(&format!(" {} ", t.as_str()), ""));
        assert_eq!(r.joints[0].kind, t);
    }
}

#[test]
fn defaults() {
    // No <origin>, <axis>, <limit>, <inertial>, robot name.
    let r = read(&format!("<robot>{}</robot>", joint("fixed", ""))).expect("reads");
    assert_eq!(r.name, "");
    assert_eq!(r.links[0].inertial, Inertial::default());
    assert_eq!(r.links[0].inertial.mass, 0.0);
    let j = &r.joints[0];
    assert_eq!(j.origin, Pose::default());
    assert_eq!(j.origin.xyz, [0.0; 3]);
    assert_eq!(j.origin.rpy, [0.0; 3]);
    assert_eq!(j.axis, [1.0, 0.0, 0.0]);
    assert_eq!(j.limit, Limit::default());
    // An <origin> with one of its attributes; a <limit> with only the velocity.
    let r = robot(&joint(
        "revolute",
        r#"<origin rpy="0 0 1"/><limit velocity="2"/>"#,
    ));
    assert_eq!(r.joints[0].origin.xyz, [0.0; 3]);
    assert_eq!(r.joints[0].origin.rpy, [0.0, 0.0, 1.0]);
    assert_eq!(
        r.joints[0].limit,
        Limit {
            velocity: 2.0,
            ..Limit::default()
        }
    );
    // An <inertial> without <origin> is at the link frame.
    let r = robot(
        r#"<link name="l"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    );
    assert_eq!(r.links[0].inertial.origin, Pose::default());
}

#[test]
fn from_urdf_1_2_a_missing_limit_is_no_limit() {
    let r = read(&format!(
        r#"<robot name="r" version="1.2">{}</robot>"#,
        joint("revolute", r#"<limit effort="5"/>"#)
    ))
    .expect("reads");
    assert_eq!(
        r.joints[0].limit,
        Limit {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            effort: 5.0,
            velocity: f64::INFINITY
        }
    );
}

#[test]
fn from_urdf_1_2_limits_are_checked() {
    let v12 = |limit: &str| {
        error(&format!(
            r#"<robot name="r" version="1.2">{}</robot>"#,
            joint("revolute", limit)
        ))
    };
    let msg = v12(r#"<limit effort="-1"/>"#);
    assert!(
        msg.contains("joint `j`: <limit effort=\"-1\">: must be >= 0"),
        "{msg}"
    );
    let msg = v12(r#"<limit velocity="-1"/>"#);
    assert!(
        msg.contains("<limit velocity=\"-1\">: must be >= 0"),
        "{msg}"
    );
    let msg = v12(r#"<limit lower="1" upper="-1"/>"#);
    assert!(msg.contains("upper is below lower"), "{msg}");
    let msg = v12(r#"<limit lower="NaN"/>"#);
    assert!(
        msg.contains("<limit lower>: must be a number, got NaN"),
        "{msg}"
    );
    // Before 1.2 they are the builder's to judge, as urdf-rs left them.
    let r = robot(&joint(
        "revolute",
        r#"<limit lower="1" upper="-1" effort="-1" velocity="1"/>"#,
    ));
    assert_eq!(r.joints[0].limit.effort, -1.0);
}

#[test]
fn numbers_are_f64_parse_so_non_finite_ones_reach_the_builder() {
    let r = robot(&joint(
        "revolute",
        r#"<origin xyz=" 1e-3  +2 inf "/><axis xyz="NaN 0 .5"/><limit velocity=" 3 "/>"#,
    ));
    let j = &r.joints[0];
    assert_eq!(j.origin.xyz, [1e-3, 2.0, f64::INFINITY]);
    assert!(j.axis[0].is_nan());
    assert_eq!(j.axis[2], 0.5);
    assert_eq!(j.limit.velocity, 3.0);
}

#[test]
fn a_missing_attribute_is_named() {
    let msg = body_error(
        r#"<link name="a"/><link name="b"/><joint name="j"><parent link="a"/><child link="b"/></joint>"#,
    );
    assert_eq!(
        msg,
        "t.urdf: joint `j`: <joint> needs a `type` attribute (line 1)"
    );
    let msg = body_error(&joint("fixed", "").replace(r#"<child link="b"/>"#, "<child/>"));
    assert!(
        msg.contains("joint `j`: <child> needs a `link` attribute"),
        "{msg}"
    );
    let msg = body_error(&joint("revolute", "<axis/>"));
    assert!(
        msg.contains("joint `j`: <axis> needs a `xyz` attribute"),
        "{msg}"
    );
    let msg = body_error(&joint("revolute", r#"<limit effort="1"/>"#));
    assert!(
        msg.contains("joint `j`: <limit> needs a `velocity` attribute"),
        "{msg}"
    );
    let msg = body_error(
        r#"<link name="l"><inertial><mass/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    );
    assert!(
        msg.contains("link `l`: <mass> needs a `value` attribute"),
        "{msg}"
    );
    let msg = body_error(
        r#"<link name="l"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0"/></inertial></link>"#,
    );
    assert!(
        msg.contains("link `l`: <inertia> needs a `izz` attribute"),
        "{msg}"
    );
}

#[test]
fn a_missing_element_is_named() {
    let msg =
        body_error(r#"<link name="a"/><joint name="j" type="fixed"><parent link="a"/></joint>"#);
    assert!(
        msg.contains("joint `j`: <joint> needs a <child> element"),
        "{msg}"
    );
    let msg = body_error(r#"<link name="l"><inertial><mass value="1"/></inertial></link>"#);
    assert!(
        msg.contains("link `l`: <inertial> needs a <inertia> element"),
        "{msg}"
    );
}

#[test]
fn a_link_or_joint_without_a_name_gives_its_line() {
    let msg = error("<robot name=\"r\">\n<link name=\"a\"/>\n<link/>\n</robot>");
    assert_eq!(
        msg,
        "t.urdf: cannot read URDF: line 3: <link> needs a `name` attribute"
    );
    let msg = body_error(r#"<joint type="fixed"/>"#);
    assert!(msg.contains("<joint> needs a `name` attribute"), "{msg}");
}

#[test]
fn a_bad_number_is_named() {
    let msg = body_error(
        r#"<link name="l"><inertial><mass value="1 kg"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    );
    assert!(
        msg.contains("link `l`: <mass value=\"1 kg\">: not a number"),
        "{msg}"
    );
    let msg = body_error(&joint("revolute", r#"<origin xyz="1 a 2"/>"#));
    assert!(
        msg.contains("joint `j`: <origin xyz=\"1 a 2\">: `a` is not a number"),
        "{msg}"
    );
    let msg = body_error(&joint("revolute", r#"<limit velocity="fast"/>"#));
    assert!(
        msg.contains("<limit velocity=\"fast\">: not a number"),
        "{msg}"
    );
}

#[test]
fn a_wrong_count_is_named_with_its_line() {
    let msg = error(&format!(
        "<robot name=\"r\">\n{}\n</robot>",
        joint("revolute", "\n<origin xyz=\"1 2\"/>")
    ));
    assert_eq!(
        msg,
        "t.urdf: joint `j`: <origin xyz=\"1 2\">: needs 3 numbers, got 2 (line 3)"
    );
    let msg = body_error(&joint("revolute", r#"<axis xyz="0 0 1 0"/>"#));
    assert!(
        msg.contains("<axis xyz=\"0 0 1 0\">: needs 3 numbers, got 4"),
        "{msg}"
    );
    let msg = body_error(&joint("revolute", r#"<origin rpy=""/>"#));
    assert!(
        msg.contains("<origin rpy=\"\">: needs 3 numbers, got 0"),
        "{msg}"
    );
}

#[test]
fn an_unknown_joint_type_is_named() {
    let msg = body_error(&joint("hinge", ""));
    assert!(
        msg.contains("joint `j`: <joint type=\"hinge\">: unknown joint type (URDF has revolute, continuous, prismatic, fixed, floating, planar, spherical)"),
        "{msg}"
    );
}

#[test]
fn an_element_given_twice_is_an_error() {
    let msg = body_error(&joint(
        "revolute",
        r#"<origin xyz="1 0 0"/><origin xyz="2 0 0"/>"#,
    ));
    assert!(msg.contains("joint `j`: more than one <origin>"), "{msg}");
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let msg = body_error(&format!(r#"<link name="l">{inertial}{inertial}</link>"#));
    assert!(msg.contains("link `l`: more than one <inertial>"), "{msg}");
}

#[test]
fn quat_xyzw_is_refused_from_urdf_1_1_and_ignored_before() {
    let text = |version: &str| {
        format!(
            r#"<robot name="r" {version}>{}</robot>"#,
            joint("revolute", r#"<origin xyz="1 0 0" quat_xyzw="0 0 0 1"/>"#)
        )
    };
    let msg = error(&text(r#"version="1.1""#));
    assert!(
        msg.contains("joint `j`: <origin quat_xyzw>: not supported"),
        "{msg}"
    );
    let r = read(&text("")).expect("1.0 ignores it");
    assert_eq!(r.joints[0].origin.xyz, [1.0, 0.0, 0.0]);
}

#[test]
fn not_a_urdf() {
    let msg = error("<robot name=");
    assert!(msg.starts_with("t.urdf: cannot read URDF: "), "{msg}");
    let msg = error(r#"<sdf version="1.6"/>"#);
    assert!(
        msg.contains("the root element is <sdf>, not <robot>"),
        "{msg}"
    );
    let msg = error(r#"<robot name="r" version="one"/>"#);
    assert!(
        msg.contains("<robot version=\"one\">: not a URDF version"),
        "{msg}"
    );
}
