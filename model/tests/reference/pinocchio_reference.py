#!/usr/bin/env python3
"""Reference dynamics from Pinocchio for the model's parity test (model/tests/pinocchio_parity.rs).

Run from the repository root:  python3 model/tests/reference/pinocchio_reference.py
Needs `pip install pin` (PyPI wheel `pin`, Pinocchio 4.1.0 made the committed files) and numpy.
Writes model/tests/reference/<case>.json, one per robot: the paper's satellite + LWR (one URDF
with a floating root) and the four public arms of robots/public/ mounted on the paper's satellite
base, the Panda twice (its two prismatic fingers as joints, and locked at 0).

How each robot is built, to match the Rust model exactly:
* A mounted arm is composed as model/src/urdf/composition.rs does: a root link `composed_base`
  (150 kg, inertia diag(38, 20, 23) kg m^2 about its centre of mass, at its origin), a fixed
  joint `mount` (xyz 0.25 0 0, rpy 0 pi/2 0) to the arm's root link (the one link that is no
  joint's child), then the arm's links and joints. Pinocchio loads that URDF with a free-flyer
  root joint; fixed joints are merged into their parent body by both.
* Locked joints: pinocchio.buildReducedModel at q = 0 (ModelOptions::locked_joints).
* The free-flyer body is then re-expressed about its centre of mass (the root link and every
  link fixed to it), as model/src/urdf/base_frame.rs does: inertia, child joint placements and
  frames shifted by -c. Pinocchio's free-flyer frame is then the model's base frame (origin at
  the base centre of mass, axes of the root link).

Conventions, ours (model/src/conventions.rs) vs Pinocchio's free flyer, with R the base
rotation (base to world):
* configuration: ours base_pos, quaternion (w, x, y, z); Pinocchio q = [p; x, y, z, w; joints],
  a continuous joint as (cos q, sin q).
* velocity: ours nu = [v (world velocity of the base CoM); omega (world); dq]; Pinocchio's
  v_p = [R^T v; R^T omega; dq] (the body twist, local frame). So v_p = T nu, T = diag(R^T, R^T, I).
* acceleration: d/dt (R^T v) = R^T a - w_l x v_l and d/dt (R^T omega) = R^T alpha, so
  a_p = [R^T a - w_l x v_l; R^T alpha; ddq] and back a = R (a_l + w_l x v_l), alpha = R alpha_l.
* generalized force (power f . nu kept): ours [f; n; tau] in world about the CoM,
  Pinocchio's [R^T f; R^T n; tau]; F = T^T F_p.
* mass matrix: H = T^T M T (M symmetrized from Pinocchio's upper triangle).
* end-effector Jacobian: Pinocchio's frame Jacobian of the end-effector link in
  LOCAL_WORLD_ALIGNED (velocity of the frame origin and angular velocity, world axes) times T:
  ours [J_b J_m], mapping nu to [v_ee; omega_ee] in world (eq. 2).
* gravity: a world vector in both (zero for even samples, (0.3, -0.5, -9.81) m/s^2 for odd).

Every number is written with Python's repr (shortest round-trip), so Rust reads the same f64.
Random states use numpy's default_rng with a fixed seed per case.
"""

import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOTS = os.path.normpath(os.path.join(HERE, "..", "..", "..", "robots"))
SAMPLES = 10
GRAVITY = [0.3, -0.5, -9.81]
BASE = {"mass": 150.0, "inertia": [38.0, 0.0, 0.0, 20.0, 0.0, 23.0], "com": [0.0, 0.0, 0.0]}
MOUNT = {"xyz": [0.25, 0.0, 0.0], "rpy": [0.0, math.pi / 2, 0.0]}

# name, URDF (relative to robots/), end-effector link, mounted on the satellite, locked joints
CASES = [
    ("satellite_lwr", "satellite_lwr.urdf", "lwr_ee", False, []),
    ("ur5", "public/ur5/ur5_robot.urdf", "tool0", True, []),
    ("kinova", "public/kinova/kinova.urdf", "j2s6s200_end_effector", True, []),
    ("xarm7", "public/xarm7/xarm7.urdf", "link_eef", True, []),
    ("panda", "public/panda/panda.urdf", "panda_hand_tcp", True, []),
    (
        "panda_fingers_locked",
        "public/panda/panda.urdf",
        "panda_hand_tcp",
        True,
        ["panda_finger_joint1", "panda_finger_joint2"],
    ),
]


def num(x):
    return repr(float(x))


def composed_urdf(arm_path):
    """The URDF text of the arm on the satellite base, as composition.rs builds it."""
    arm = ET.parse(arm_path).getroot()
    links = [e for e in arm if e.tag == "link"]
    joints = [e for e in arm if e.tag == "joint"]
    children = {j.find("child").get("link") for j in joints}
    roots = [l.get("name") for l in links if l.get("name") not in children]
    assert len(roots) == 1, roots
    robot = ET.Element("robot", {"name": arm.get("name", "")})
    base = ET.SubElement(robot, "link", {"name": "composed_base"})
    inertial = ET.SubElement(base, "inertial")
    ET.SubElement(inertial, "origin", {"xyz": " ".join(map(num, BASE["com"])), "rpy": "0 0 0"})
    ET.SubElement(inertial, "mass", {"value": num(BASE["mass"])})
    names = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
    ET.SubElement(inertial, "inertia", {k: num(v) for k, v in zip(names, BASE["inertia"])})
    mount = ET.SubElement(robot, "joint", {"name": "mount", "type": "fixed"})
    ET.SubElement(mount, "parent", {"link": "composed_base"})
    ET.SubElement(mount, "child", {"link": roots[0]})
    ET.SubElement(
        mount,
        "origin",
        {"xyz": " ".join(map(num, MOUNT["xyz"])), "rpy": " ".join(map(num, MOUNT["rpy"]))},
    )
    for e in links + joints:
        robot.append(e)
    return ET.tostring(robot, encoding="unicode")


def build(urdf, mounted, locked):
    path = os.path.join(ROBOTS, urdf)
    if mounted:
        model = pin.buildModelFromXML(composed_urdf(path), pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    if locked:
        ids = [model.getJointId(n) for n in locked]
        assert all(i < model.njoints for i in ids), locked
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    # The free-flyer body about its centre of mass (base_frame.rs).
    c0 = model.inertias[1].lever.copy()
    shift = pin.SE3(np.eye(3), -c0)
    model.inertias[1] = shift.act(model.inertias[1])
    for j in range(2, model.njoints):
        if model.parents[j] == 1:
            model.jointPlacements[j] = shift * model.jointPlacements[j]
    for f in model.frames:
        if f.parentJoint == 1 and f.name != "root_joint":
            f.placement = shift * f.placement
    assert np.allclose(model.inertias[1].lever, 0.0, atol=1e-15)
    return model


def joints(model):
    """(name, idx_q, nq, lower, upper) of every joint past the free flyer, in model order."""
    out = []
    for j in range(2, model.njoints):
        jm = model.joints[j]
        lo = model.lowerPositionLimit[jm.idx_q]
        hi = model.upperPositionLimit[jm.idx_q]
        out.append((model.names[j], jm.idx_q, jm.nq, jm.idx_v, lo, hi))
    return out


def random_state(rng, model):
    js = joints(model)
    base_pos = rng.uniform(-1, 1, 3)
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)  # (w, x, y, z)
    q = []
    for _, _, nq, _, lo, hi in js:
        if nq == 2 or not (np.isfinite(lo) and np.isfinite(hi)) or hi - lo > 2 * math.pi:
            q.append(rng.uniform(-math.pi, math.pi))
        else:
            q.append(rng.uniform(lo, hi))
    nv = model.nv
    return {
        "base_pos": base_pos.tolist(),
        "base_quat_wxyz": quat.tolist(),
        "q": q,
        "nu": rng.uniform(-1, 1, nv).tolist(),
        "nu_dot": rng.uniform(-1, 1, nv).tolist(),
        "force": rng.uniform(-5, 5, nv).tolist(),
    }


def evaluate(model, ee, s, gravity):
    data = model.createData()
    model.gravity = pin.Motion(np.array(gravity), np.zeros(3))
    js = joints(model)
    w, x, y, z = s["base_quat_wxyz"]
    rot = pin.Quaternion(w, x, y, z).toRotationMatrix()
    qp = np.zeros(model.nq)
    qp[0:3] = s["base_pos"]
    qp[3:7] = [x, y, z, w]
    for (_, iq, nq, _, _, _), qi in zip(js, s["q"]):
        if nq == 2:
            qp[iq : iq + 2] = [math.cos(qi), math.sin(qi)]
        else:
            qp[iq] = qi
    nv = model.nv
    t = np.eye(nv)
    t[0:3, 0:3] = rot.T
    t[3:6, 3:6] = rot.T
    nu = np.array(s["nu"])
    nu_dot = np.array(s["nu_dot"])
    force = np.array(s["force"])
    vp = t @ nu
    v_l, w_l = vp[0:3], vp[3:6]
    # Mass matrix.
    m = pin.crba(model, data, qp)
    m = np.triu(m) + np.triu(m, 1).T
    h = t.T @ m @ t
    # Inverse dynamics.
    ap = t @ nu_dot
    ap[0:3] -= np.cross(w_l, v_l)
    fp = pin.rnea(model, data, qp, vp, ap)
    f = t.T @ fp
    # Forward dynamics.
    ddq_p = pin.aba(model, data, qp, vp, _force_to_pin(force, rot))
    ddq = ddq_p.copy()
    ddq[0:3] = rot @ (ddq_p[0:3] + np.cross(w_l, v_l))
    ddq[3:6] = rot @ ddq_p[3:6]
    # End-effector pose and Jacobian.
    fid = model.getFrameId(ee)
    assert fid < len(model.frames), ee
    pin.computeJointJacobians(model, data, qp)
    pin.updateFramePlacements(model, data)
    jp = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    j = jp @ t
    oMf = data.oMf[fid]
    return {
        "mass_matrix": h.reshape(-1).tolist(),
        "rnea": f.tolist(),
        "aba": ddq.tolist(),
        "ee_jacobian": j.reshape(-1).tolist(),
        "ee_pos": oMf.translation.tolist(),
        "ee_rot": oMf.rotation.reshape(-1).tolist(),
    }


def _force_to_pin(force, rot):
    """[f; n; tau] in world about the CoM -> Pinocchio's local [R^T f; R^T n; tau]."""
    out = force.copy()
    out[0:3] = rot.T @ force[0:3]
    out[3:6] = rot.T @ force[3:6]
    return out


def main():
    for k, (name, urdf, ee, mounted, locked) in enumerate(CASES):
        model = build(urdf, mounted, locked)
        rng = np.random.default_rng(20261225 + k)
        samples = []
        for i in range(SAMPLES):
            s = random_state(rng, model)
            s["gravity"] = GRAVITY if i % 2 == 1 else [0.0, 0.0, 0.0]
            s.update(evaluate(model, ee, s, s["gravity"]))
            samples.append(s)
        out = {
            "made_by": "model/tests/reference/pinocchio_reference.py, Pinocchio "
            + pin.__version__,
            "urdf": "robots/" + urdf,
            "mounted_on_satellite": mounted,
            "base": BASE if mounted else None,
            "mount": {"xyz_m": MOUNT["xyz"], "rpy_rad": MOUNT["rpy"]} if mounted else None,
            "locked_joints": locked,
            "ee_link": ee,
            "nv": model.nv,
            "joint_names": [j[0] for j in joints(model)],
            "layout": "matrices row-major; mass_matrix nv x nv, ee_jacobian 6 x nv; "
            "ee_rot 3 x 3 (end-effector frame to world); conventions of model/src/conventions.rs",
            "samples": samples,
        }
        path = os.path.join(HERE, name + ".json")
        with open(path, "w") as fh:
            json.dump(out, fh, indent=None, separators=(",", ":"))
            fh.write("\n")
        print(f"{path}: nv {model.nv}, {SAMPLES} samples", file=sys.stderr)


if __name__ == "__main__":
    main()
