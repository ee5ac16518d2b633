//! The channels of the recording and of the live view, as data: one entry per channel (topic,
//! schema, the writer of its message from a [`Tick`]). Adding a channel is adding one entry to
//! [`CHANNELS`].
//!
//! Encoding: protobuf, which Foxglove decodes without a plugin. Our own messages are described
//! by a `FileDescriptorSet` built from the entry's field list (field `i` of the list is protobuf
//! field `i + 1`); the 3D panel's poses use Foxglove's well-known `foxglove.FrameTransforms`.
//!
//! A message's simulated time is its log (and publish) time, `t_s` in nanoseconds: no message
//! repeats it as a field (a double at 1 kHz on two channels was 1.3 MB of the 60 s file).

use crate::Tick;
use crate::mantissa_rounding::round_mantissa;
use crate::protobuf_writer::Pb;
use foxglove::Encode;
use foxglove::schemas::{FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3};
use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};
use trajectory::Reference;

/// What a field of one of our messages is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `uint64`.
    Uint,
    /// `int64`.
    Int,
    /// `double`.
    Num,
    /// `repeated double` of this length (empty: not measured).
    Arr(usize),
    /// `repeated double`, one per actuated joint of the robot (its `n_joints`).
    Joints,
}

/// How a channel's messages are described.
pub enum Schema {
    /// Ours: `satbot.<name>`, fields in wire order (name, kind, what it is).
    Own {
        name: &'static str,
        fields: &'static [(&'static str, Kind, &'static str)],
    },
    /// One of Foxglove's well-known protobuf schemas.
    WellKnown(fn() -> Option<foxglove::Schema>),
}

/// One channel: topic, schema, and the writer of its message for a period.
pub struct Channel {
    pub topic: &'static str,
    pub schema: Schema,
    /// Written every this many recorded periods (1: each one).
    pub every: u64,
    /// Writes the message into the (cleared) buffer.
    pub write: fn(&Tick, &ChannelContext, &mut Vec<u8>),
}

/// What the channels need of the scenario beyond a period's [`Tick`]: for the 3D panel, each
/// moving link (the model's bodies after the base; body `i` moves with `q[i - 1]`); for
/// `/references`, the end effector's and the base's reference (constant ones when the scenario
/// tracks nothing, "Tracking" in README); and the mantissa bits every double keeps (`[record]
/// mcap_mantissa_bits`).
pub struct ChannelContext {
    links: Vec<MovingLink>,
    /// The links fixed to a moving one (`lwr_base` on the satellite, `lwr_ee` on link 7), in
    /// their URDF parent link: `(parent, child, pose)`. In `/tf` too, so that the tree reaches
    /// the arm without the URDF (a file opened without the layout).
    fixed: Vec<(String, String, model::spatial::Se3)>,
    /// `[end effector, base]`.
    references: [Reference; 2],
    mantissa_bits: u32,
    /// The live view's decimated channels, one message every this many recorded periods
    /// (`crate::decimated_channels`); `None`: none (no live view).
    decimated_step: Option<u64>,
}

impl ChannelContext {
    pub fn of(m: &model::Model, ee: Reference, base: Reference, mantissa_bits: u32) -> Self {
        let links = m
            .bodies
            .iter()
            .skip(1)
            .filter_map(|b| MovingLink::of(m, b))
            .collect();
        let fixed = fixed_links(m);
        Self {
            links,
            fixed,
            references: [ee, base],
            mantissa_bits,
            decimated_step: None,
        }
    }

    /// With the live view's decimated channels, every `step`-th recorded period.
    pub fn with_decimated(mut self, step: u64) -> Self {
        self.decimated_step = Some(step.max(1));
        self
    }

    /// The decimated channels' step (recorded periods), if they are logged.
    pub fn decimated_step(&self) -> Option<u64> {
        self.decimated_step
    }

    /// Mantissa bits every double of the channels keeps (52: all).
    pub fn mantissa_bits(&self) -> u32 {
        self.mantissa_bits
    }
}

/// A moving link for `/tf`: posed in the URDF link its joint hangs from, not in the model's
/// parent body, so that the viewer's frame tree is the URDF's (`satellite` -> `lwr_base`
/// (fixed, the mount) -> `lwr_link_1` -> ...) and `/tf` never re-parents a link the URDF has
/// elsewhere.
struct MovingLink {
    /// The URDF parent link's name.
    parent: String,
    /// The parent link's frame in the parent body's frame, inverted: the body's joint pose
    /// is in the parent body's frame.
    parent_from_body: model::spatial::Se3,
    body: model::Body,
}

impl MovingLink {
    fn of(m: &model::Model, b: &model::Body) -> Option<Self> {
        let parent = b.parent?;
        // The parent link is one of the parent body's frames (itself, or a link merged into
        // it behind fixed joints); a model without the name falls back to the body's frame.
        let frame = m
            .frames
            .iter()
            .find(|f| f.body == parent && f.name == b.parent_link);
        let (name, placement) = match frame {
            Some(f) => (f.name.clone(), f.placement),
            None => (
                m.bodies.get(parent)?.name.clone(),
                model::spatial::Se3::identity(),
            ),
        };
        Some(Self {
            parent: name,
            parent_from_body: placement.inverse(),
            body: b.clone(),
        })
    }
}

/// The links merged into a body behind fixed joints, each in its URDF parent link (a frame of
/// the same body): `X_parent^-1 X_link`, both in the body's frame.
fn fixed_links(m: &model::Model) -> Vec<(String, String, model::spatial::Se3)> {
    m.frames
        .iter()
        .filter(|f| m.bodies.get(f.body).is_some_and(|b| b.name != f.name))
        .filter_map(|f| {
            let parent = m
                .frames
                .iter()
                .find(|p| p.body == f.body && p.name == f.parent_link)?;
            Some((
                parent.name.clone(),
                f.name.clone(),
                parent.placement.inverse() * f.placement,
            ))
        })
        .collect()
}

use Kind::{Arr, Int, Joints, Num, Uint};

/// The frame of the world (inertial) and of the base, for the 3D panel; the base frame is the
/// URDF's root link.
pub const WORLD_FRAME: &str = "world";
pub const BASE_FRAME: &str = "satellite";

/// `/tf` every this many recorded periods.
pub const TF_EVERY: u64 = 10;

/// The channels, in the order they are written each period (and of their MCAP ids).
pub const CHANNELS: &[Channel] = &[
    Channel {
        topic: "/plant/state",
        every: 1,
        schema: Schema::Own {
            name: "PlantState",
            fields: &[
                ("tick", Uint, "fast period k"),
                ("base_pos", Arr(3), "base centre of mass in world (m)"),
                (
                    "base_quat",
                    Arr(4),
                    "base orientation [w, x, y, z], base to world",
                ),
                ("q", Joints, "joint angles (rad; m for a prismatic joint)"),
                ("base_vel", Arr(3), "base linear velocity, world (m/s)"),
                ("base_omega", Arr(3), "base angular velocity, world (rad/s)"),
                (
                    "dq",
                    Joints,
                    "joint rates (rad/s; m/s for a prismatic joint)",
                ),
                (
                    "base_wrench",
                    Arr(6),
                    "wrench on the base over the period, PC included [N x3, N m x3]",
                ),
                ("pc_applied", Arr(6), "PC part of base_wrench"),
                (
                    "e_true",
                    Arr(6),
                    "true energy absorbed through the base port since the start, per dof (J); empty: not measured",
                ),
            ],
        },
        write: |t, c, buf| {
            let s = &t.state;
            let mut p = Pb::start(buf, c.mantissa_bits);
            p.uint(s.tick);
            p.arr(&s.base_pos);
            p.arr(&s.base_quat);
            p.arr(s.joint_q());
            p.arr(&s.base_vel);
            p.arr(&s.base_omega);
            p.arr(s.joint_dq());
            p.arr(&t.base_wrench);
            p.arr(&t.pc_applied);
            match &t.e_true {
                Some(e) => p.arr(e),
                None => p.skip(),
            }
        },
    },
    Channel {
        topic: "/arm_ctrl/command",
        every: 1,
        schema: Schema::Own {
            name: "ArmCommand",
            fields: &[
                ("tick", Uint, "period of the command"),
                ("state_tick", Uint, "period of the state it answers"),
                (
                    "tau",
                    Joints,
                    "joint torques (N m; N for a prismatic joint), eq. 7",
                ),
                ("f_m", Arr(6), "end-effector wrench (N, N m), eq. 15"),
                ("ee_pos", Arr(3), "end-effector position in world (m)"),
            ],
        },
        write: |t, c, buf| {
            let mut p = Pb::start(buf, c.mantissa_bits);
            p.uint(t.arm.tick);
            p.uint(t.arm.state_tick);
            p.arr(t.arm.joint_tau());
            p.arr(&t.arm.f_m);
            p.arr(&t.arm.ee_pos);
        },
    },
    Channel {
        topic: "/base_ctrl/command",
        every: 1,
        schema: Schema::Own {
            name: "BaseCommand",
            fields: &[
                ("tick", Uint, "period of the command"),
                ("state_tick", Uint, "period of the state it answers"),
                (
                    "f_b",
                    Arr(6),
                    "base controller wrench F_b (N, N m), eq. 16, held",
                ),
                ("f_pc", Arr(6), "PC wrench added at the slow rate (N, N m)"),
            ],
        },
        write: |t, c, buf| {
            let mut p = Pb::start(buf, c.mantissa_bits);
            p.uint(t.base.tick);
            p.uint(t.base.state_tick);
            p.arr(&t.base.f_b);
            p.arr(&t.base.f_pc);
        },
    },
    Channel {
        topic: "/passivity/command",
        every: 1,
        schema: Schema::Own {
            name: "PcCommand",
            fields: &[
                ("tick", Uint, "period of the command"),
                ("state_tick", Uint, "period of the state it answers"),
                ("f_pc", Arr(6), "PC wrench F_pc (N, N m), eq. 21"),
                ("e_obs", Arr(6), "observed energy per dof (J), eq. 19"),
                (
                    "beta",
                    Arr(6),
                    "variable damping (N s/m x3, N m s/rad x3), eq. 20",
                ),
            ],
        },
        write: |t, c, buf| {
            let mut p = Pb::start(buf, c.mantissa_bits);
            p.uint(t.pc.tick);
            p.uint(t.pc.state_tick);
            p.arr(&t.pc.f_pc);
            p.arr(&t.pc.e_obs);
            p.arr(&t.pc.beta);
        },
    },
    Channel {
        topic: "/errors",
        every: 1,
        schema: Schema::Own {
            name: "Errors",
            fields: &[
                (
                    "base_pos",
                    Arr(3),
                    "desired minus actual base position, world (m)",
                ),
                (
                    "base_ypr",
                    Arr(3),
                    "base orientation error, yaw/pitch/roll of R_d R^T (rad)",
                ),
                ("base_pos_norm", Num, "norm of base_pos (m)"),
                (
                    "ee_pos",
                    Arr(3),
                    "desired minus actual end-effector position, world (m)",
                ),
                ("ee_ypr", Arr(3), "end-effector orientation error (rad)"),
                ("ee_pos_norm", Num, "norm of ee_pos (m)"),
                ("kinetic_energy", Num, "kinetic energy of the robot (J)"),
                (
                    "arm_cmd_age_ticks",
                    Int,
                    "periods since the arm command the plant holds was sent (-1: none yet)",
                ),
                ("base_cmd_age_ticks", Int, "the same for the base command"),
                ("pc_cmd_age_ticks", Int, "the same for the PC command"),
                (
                    "safe_state_mask",
                    Uint,
                    "inputs in the safe state: bit 0 arm, 1 base, 2 passivity",
                ),
            ],
        },
        write: |t, c, buf| {
            let mut p = Pb::start(buf, c.mantissa_bits);
            p.arr(t.base_err.pos.as_slice());
            p.arr(&t.base_err.ypr);
            p.num(t.base_err.pos.norm());
            p.arr(t.ee_err.pos.as_slice());
            p.arr(&t.ee_err.ypr);
            p.num(t.ee_err.pos.norm());
            p.num(t.kinetic_energy);
            p.int(t.cmd_age[0]);
            p.int(t.cmd_age[1]);
            p.int(t.cmd_age[2]);
            p.uint(u64::from(t.safe_mask));
        },
    },
    Channel {
        topic: "/references",
        // The references are smooth (minimum jerk, slews): 100 Hz draws them as well as 1 kHz,
        // and a constant one would otherwise add 14 doubles a period to every regulation run.
        every: TF_EVERY,
        schema: Schema::Own {
            name: "References",
            fields: &[
                (
                    "ee_pos",
                    Arr(3),
                    "end-effector reference position, world (m)",
                ),
                (
                    "ee_quat",
                    Arr(4),
                    "end-effector reference orientation [w, x, y, z], to world",
                ),
                (
                    "ee_twist",
                    Arr(6),
                    "end-effector reference velocity [v (m/s) x3, omega (rad/s) x3], world",
                ),
                ("base_pos", Arr(3), "base reference position, world (m)"),
                (
                    "base_quat",
                    Arr(4),
                    "base reference orientation [w, x, y, z], to world",
                ),
                (
                    "base_twist",
                    Arr(6),
                    "base reference velocity [v (m/s) x3, omega (rad/s) x3], world",
                ),
            ],
        },
        write: |t, c, buf| {
            let t_s = t.state.t_s;
            let mut p = Pb::start(buf, c.mantissa_bits);
            for r in &c.references {
                let r = r.sample(t_s);
                let q = r.orientation.quaternion();
                p.arr(r.position.as_slice());
                p.arr(&[q.w, q.i, q.j, q.k]);
                p.arr(r.twist.as_slice());
            }
        },
    },
    Channel {
        topic: "/tf",
        schema: Schema::WellKnown(FrameTransforms::get_schema),
        // The 3D panel draws at the screen's rate: 100 Hz of poses is plenty, and the pose is
        // in `/plant/state` at every period (a 1 kHz `/tf` added 3 MB to the 60 s file).
        every: TF_EVERY,
        write: |t, c, buf| {
            buf.clear();
            // An encoder into a Vec cannot fail (it grows).
            let _ = Encode::encode(&transforms(t, c), buf);
        },
    },
];

/// The poses for the 3D panel, stamped with the simulated time of the state `x(k)`: world to
/// base frame (`base_pos`, `base_quat` [w, x, y, z], base to world), then each moving link in
/// its URDF parent link (`model::kinematics::joint_transform` at `q`, in the parent link's
/// frame), so that the URDF's links move; then the fixed links (`lwr_base`, `lwr_ee`) in
/// theirs, as the URDF places them.
/// Their doubles are rounded as those of our own messages are.
fn transforms(t: &Tick, c: &ChannelContext) -> FrameTransforms {
    let s = &t.state;
    let stamp = Some(sim_timestamp(s.t_s));
    let r = |v: f64| round_mantissa(v, c.mantissa_bits);
    let [w, x, y, z] = s.base_quat.map(r);
    let base = FrameTransform {
        timestamp: stamp,
        parent_frame_id: WORLD_FRAME.into(),
        child_frame_id: BASE_FRAME.into(),
        translation: Some(Vector3 {
            x: r(s.base_pos[0]),
            y: r(s.base_pos[1]),
            z: r(s.base_pos[2]),
        }),
        rotation: Some(Quaternion { x, y, z, w }),
    };
    let links = c.links.iter().zip(s.joint_q()).map(|(link, &qi)| {
        let m = link.parent_from_body * model::kinematics::joint_transform(&link.body, qi);
        FrameTransform {
            timestamp: stamp,
            parent_frame_id: link.parent.clone(),
            child_frame_id: link.body.name.clone(),
            translation: Some(Vector3 {
                x: r(m.translation.x),
                y: r(m.translation.y),
                z: r(m.translation.z),
            }),
            rotation: Some(quaternion(&m.rotation, r)),
        }
    });
    let fixed = c.fixed.iter().map(|(parent, child, x)| FrameTransform {
        timestamp: stamp,
        parent_frame_id: parent.clone(),
        child_frame_id: child.clone(),
        translation: Some(Vector3 {
            x: r(x.translation.x),
            y: r(x.translation.y),
            z: r(x.translation.z),
        }),
        rotation: Some(quaternion(&x.rotation, r)),
    });
    FrameTransforms {
        transforms: std::iter::once(base).chain(links).chain(fixed).collect(),
    }
}

/// A rotation matrix as Foxglove's quaternion, each component through `r` (the rounding).
fn quaternion(m: &nalgebra::Matrix3<f64>, r: impl Fn(f64) -> f64) -> Quaternion {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*m),
    );
    Quaternion {
        x: r(q.i),
        y: r(q.j),
        z: r(q.k),
        w: r(q.w),
    }
}

/// Simulated time as a protobuf timestamp (0 for a negative or non-finite time).
fn sim_timestamp(t_s: f64) -> Timestamp {
    let ns = sim_nanos(t_s);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// Simulated time in nanoseconds: the log and publish time of every message, so that sim,
/// lock-step and real-time runs of a scenario share one time axis.
pub fn sim_nanos(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e9).round() as u64
    } else {
        0
    }
}

/// Messages the recording holds for `periods` recorded periods (each channel every its own
/// `every`-th, from the first).
pub fn messages_for(periods: u64) -> u64 {
    CHANNELS.iter().map(|c| periods.div_ceil(c.every)).sum()
}

/// The topics, in channel order.
pub fn recording_topics() -> Vec<&'static str> {
    CHANNELS.iter().map(|c| c.topic).collect()
}

/// The schema of channel `c` for Foxglove: name, `protobuf`, a serialized `FileDescriptorSet`.
pub fn foxglove_schema(c: &Channel) -> Option<foxglove::Schema> {
    match &c.schema {
        Schema::WellKnown(f) => f(),
        Schema::Own { name, fields } => Some(foxglove::Schema::new(
            format!("satbot.{name}"),
            "protobuf",
            descriptor_set(name, fields).encode_to_vec(),
        )),
    }
}

/// One file, package `satbot`, one message with `fields` numbered from 1.
fn descriptor_set(name: &str, fields: &[(&str, Kind, &str)]) -> FileDescriptorSet {
    let field = fields
        .iter()
        .zip(1..)
        .map(|(&(fname, kind, _), number)| {
            let (label, ty) = match kind {
                Uint => (Label::Optional, Type::Uint64),
                Int => (Label::Optional, Type::Int64),
                Num => (Label::Optional, Type::Double),
                Arr(_) | Joints => (Label::Repeated, Type::Double),
            };
            FieldDescriptorProto {
                name: Some(fname.into()),
                number: Some(number),
                label: Some(label as i32),
                r#type: Some(ty as i32),
                ..Default::default()
            }
        })
        .collect();
    FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some(format!("satbot/{name}.proto")),
            package: Some("satbot".into()),
            message_type: vec![DescriptorProto {
                name: Some(name.into()),
                field,
                ..Default::default()
            }],
            syntax: Some("proto3".into()),
            ..Default::default()
        }],
    }
}
