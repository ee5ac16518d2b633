//! Composite rigid-body algorithm: the mass matrix `H` of eq. (1).

use crate::kinematics::joint_transform_into;
use crate::spatial::{Force, Inertia, Se3};
use crate::{AxisKind, Body, Configuration, Data, JointKind, Model};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Mass matrix `H` (symmetric, `nv x nv`) at `cfg`, into `data.h`, in the world convention
/// of [`crate::conventions`]: `1/2 nu^T H nu` is the kinetic energy.
///
/// Featherstone's CRBA (RBDA, Table 6.2) in body frames, with the floating base as a 6-dof
/// root, in one backward sweep. At body `j` the composite inertia `Y_j` is complete, so the
/// column force `F_j = Y_j S_j` starts there; then `Y_j` and every force of `j`'s subtree are
/// carried to the parent's frame together, giving `H_pi = S_p . F_i` (written with its mirror,
/// so no triangle fill), and at the root the base rows, the rotation to world folded into that
/// last transform. Carrying the columns one transform at a time keeps them independent (no
/// serial chain per column). A joint with an identity placement rotation and a coordinate axis
/// (every LWR joint but the first, which carries the arm mount's rotation) moves inertias and
/// forces by a plane rotation and a shift, written out on the entries they mix. (Pinocchio's
/// one-frame variant, with every `H_ij` a dot product, measured slower here even with full
/// transforms: moving every inertia and axis to one frame costs more than the 21 force
/// transforms of this 7-joint chain, and those are now the cheap ones.) Fills `data.li_m` and
/// `data.ycrb`.
// `#[inline]`: compiled in the caller's crate. Left among this crate's four codegen units, its
// size reshuffled them and moved nalgebra's Cholesky and `Inertia::to_matrix` out of ABA's
// unit (not inlined there: ABA 8 % slower).
#[inline]
pub fn crba<'a>(model: &Model, data: &'a mut Data, cfg: &Configuration) -> &'a DMatrix<f64> {
    let r = *cfg.base_quat.to_rotation_matrix().matrix();
    let Data {
        li_m,
        ycrb,
        fcrb,
        fcrb_at,
        h,
        ..
    } = data;
    let mut sweep = Sweep {
        nv: model.nv(),
        r,
        hs: h.as_mut_slice(),
    };
    ycrb[0] = model.bodies[0].inertia;
    // The joint transforms first: libm's sincos saves and restores the rounding mode, which
    // stalls the floating-point work around it, so it stays out of the sweep.
    joint_transforms(model, cfg, li_m, ycrb, fcrb_at);
    for j in (1..model.bodies.len()).rev() {
        let body = &model.bodies[j];
        let p = body.parent.unwrap_or(0);
        let (head, tail) = ycrb.split_at_mut(j);
        let cols = Columns {
            fcrb: &mut fcrb[j..],
            at: &mut fcrb_at[j..],
            j,
            p,
        };
        let step = Step {
            body,
            parent: &model.bodies[p],
            x: &li_m[j],
            yj: &tail[0],
            yp: &mut head[p],
            cols,
        };
        match plane(body).filter(|_| p != 0) {
            Some(k) => sweep.plane_joint(step, &k),
            None => sweep.general_joint(step),
        }
    }
    // Joints on different branches of a tree do not couple: those entries are never written
    // and keep the zeros `Data::new` put there.
    sweep.base_block(&ycrb[0]);
    h
}

/// `X_j` (body `j` to its parent) for every joint at `cfg`, into `li_m`; each composite inertia
/// `Y_j` starts as the body's own, each column force as still in its body's coordinates.
#[inline(always)]
fn joint_transforms(
    model: &Model,
    cfg: &Configuration,
    li_m: &mut [Se3],
    ycrb: &mut [Inertia],
    fcrb_at: &mut [usize],
) {
    for i in 1..model.bodies.len() {
        let body = &model.bodies[i];
        ycrb[i] = body.inertia;
        fcrb_at[i] = i;
        let x = &mut li_m[i];
        match plane(body) {
            Some(k) => {
                let (s, c) = (cfg.q[i - 1] * k.sign).sin_cos();
                x.translation = body.placement.translation;
                x.rotation = Matrix3::identity();
                x.rotation[(k.a, k.a)] = c;
                x.rotation[(k.b, k.a)] = s;
                x.rotation[(k.a, k.b)] = -s;
                x.rotation[(k.b, k.b)] = c;
            }
            None => joint_transform_into(body, cfg.q[i - 1], x),
        }
    }
}

/// The mass matrix being filled: column-major `nv x nv`, joint `i` (body `i`) is row and
/// column `5 + i`; `r` rotates base coordinates to world.
struct Sweep<'a> {
    nv: usize,
    r: Matrix3<f64>,
    hs: &'a mut [f64],
}

/// One backward step at body `j` (`body`), child of `parent`, `X_j` = `x`: its complete
/// composite inertia `yj`, its parent's `yp`, and the columns of its subtree.
struct Step<'a> {
    body: &'a Body,
    parent: &'a Body,
    x: &'a Se3,
    yj: &'a Inertia,
    yp: &'a mut Inertia,
    cols: Columns<'a>,
}

impl Sweep<'_> {
    /// `H_pi = S_p . F_i` and its mirror, for the column `i` of the joint below `parent`
    /// (body `p`).
    #[inline(always)]
    fn put(hs: &mut [f64], nv: usize, parent: &Body, p: usize, i: usize, f: &Force) {
        let v = match (parent.kind, parent.axis_kind) {
            (JointKind::Revolute, AxisKind::Coordinate { index, sign }) => sign * f.angular[index],
            _ => parent.project(f),
        };
        let cp = 5 + p;
        hs[(5 + i) * nv + cp] = v;
        hs[cp * nv + 5 + i] = v;
    }

    /// A plane joint (not on the base): `S_j = sign e_k`, so `Y_j S_j` is a column of the
    /// inertia (in `plane_step`) and `H_jj = io_kk`.
    #[inline(always)]
    fn plane_joint(&mut self, step: Step<'_>, k: &Plane) {
        let Step {
            body,
            parent,
            x,
            yj,
            yp,
            cols,
        } = step;
        let (nv, cj, p) = (self.nv, 5 + cols.j, cols.p);
        let hs = &mut *self.hs;
        hs[cj * nv + cj] = yj.io[(k.k, k.k)];
        let cs = (x.rotation[(k.a, k.a)], x.rotation[(k.b, k.a)]);
        let t = &body.placement.translation;
        let mut put = |i: usize, f: &Force| Self::put(hs, nv, parent, p, i, f);
        // The shift along one coordinate axis (`T`), or any (`T = 3`).
        let tk = match (t.x != 0.0, t.y != 0.0, t.z != 0.0) {
            (_, false, false) => 0,
            (false, true, false) => 1,
            (false, false, true) => 2,
            _ => 3,
        };
        macro_rules! step {
            ($k:literal) => {
                match tk {
                    0 => plane_step::<$k, 0>(cs, k.sign, t, yj, yp, cols, &mut put),
                    1 => plane_step::<$k, 1>(cs, k.sign, t, yj, yp, cols, &mut put),
                    2 => plane_step::<$k, 2>(cs, k.sign, t, yj, yp, cols, &mut put),
                    _ => plane_step::<$k, 3>(cs, k.sign, t, yj, yp, cols, &mut put),
                }
            };
        }
        match k.k {
            0 => step!(0),
            1 => step!(1),
            _ => step!(2),
        }
    }

    /// Any other joint: `Y_j S_j` is the first (revolute) or last (prismatic) three columns of
    /// the spatial inertia times the axis. Below the base, the forces are carried to the parent; at the base, they
    /// give the base rows, rotated to world in the same transform.
    #[inline(always)]
    fn general_joint(&mut self, step: Step<'_>) {
        let Step {
            body,
            parent,
            x,
            yj,
            yp,
            cols,
        } = step;
        let (nv, cj, p) = (self.nv, 5 + cols.j, cols.p);
        let hs = &mut *self.hs;
        let s = &body.axis;
        // `Y_j S_j`: for a rotation `[io s; s x h]`, for a translation `[h x s; m s]`.
        let fj = match body.kind {
            JointKind::Revolute => Force::new(yj.io * s, s.cross(&yj.h)),
            JointKind::Prismatic => Force::new(yj.h.cross(s), s * yj.mass),
        };
        hs[cj * nv + cj] = body.project(&fj);
        cols.fcrb[0] = fj;
        add_transformed(x, yj, yp);
        if p == 0 {
            let xw = Se3::new(self.r * x.rotation, self.r * x.translation);
            cols.for_each(|i, f| {
                let f = xw.act_force(f);
                let ci = 5 + i;
                for k in 0..3 {
                    hs[ci * nv + k] = f.linear[k];
                    hs[ci * nv + 3 + k] = f.angular[k];
                    hs[k * nv + ci] = f.linear[k];
                    hs[(3 + k) * nv + ci] = f.angular[k];
                }
            });
        } else {
            cols.for_each(|i, f| {
                *f = x.act_force(f);
                Self::put(hs, nv, parent, p, i, f);
            });
        }
    }

    /// Base block: the composite inertia `y0` of the whole robot about the base centre of
    /// mass, rotated to world and reordered to [linear; angular].
    #[inline(always)]
    fn base_block(&mut self, y0: &Inertia) {
        let (nv, r, hs) = (self.nv, self.r, &mut *self.hs);
        let hw = r * y0.h;
        let io = r * y0.io * r.transpose();
        // [r h]x in the lower-left block, its transpose in the upper-right one.
        let hx = [
            (0, 1, -hw.z),
            (0, 2, hw.y),
            (1, 0, hw.z),
            (1, 2, -hw.x),
            (2, 0, -hw.y),
            (2, 1, hw.x),
        ];
        for c in 0..3 {
            for rr in 0..3 {
                hs[c * nv + rr] = if rr == c { y0.mass } else { 0.0 };
                hs[(3 + c) * nv + 3 + rr] = io[(rr, c)];
                hs[c * nv + 3 + rr] = 0.0;
                hs[(3 + c) * nv + rr] = 0.0;
            }
        }
        for (rr, c, v) in hx {
            hs[c * nv + 3 + rr] = v;
            hs[(3 + rr) * nv + c] = v;
        }
    }
}

/// A joint whose body-to-parent transform is a rotation in the coordinate plane `(a, b)` (about
/// `e_k`, `k` the third index) followed by a shift: identity placement rotation and a
/// coordinate axis.
struct Plane {
    k: usize,
    a: usize,
    b: usize,
    sign: f64,
}

fn plane(body: &Body) -> Option<Plane> {
    if body.kind != JointKind::Revolute {
        return None;
    }
    match body.axis_kind {
        AxisKind::Coordinate { index, sign } if body.placement_is_translation => Some(Plane {
            k: index,
            a: (index + 1) % 3,
            b: (index + 2) % 3,
            sign,
        }),
        _ => None,
    }
}

/// The forces of one subtree, still in the coordinates of its root `j`, to be carried to `p`.
struct Columns<'a> {
    fcrb: &'a mut [Force],
    at: &'a mut [usize],
    j: usize,
    p: usize,
}

impl Columns<'_> {
    /// Calls `f(i, F_i)` for every column `i` of the subtree and marks it as moved to `p`.
    #[inline(always)]
    fn for_each(self, mut f: impl FnMut(usize, &mut Force)) {
        for (n, (force, at)) in self.fcrb.iter_mut().zip(self.at.iter_mut()).enumerate() {
            if *at == self.j {
                *at = self.p;
                f(self.j + n, force);
            }
        }
    }
}

/// One backward step through a plane joint about `e_K` (axis `sign e_K`): starts the column
/// `F_j = Y_j S_j`, then `Y_p += X Y_j` and `F_i <- X F_i` on the subtree's columns, with `X`
/// the rotation `(c, s)` in the plane `(K + 1, K + 2)` and the shift `t` (along `e_T`, or any
/// for `T = 3`), written out on the entries they mix.
#[inline(always)]
fn plane_step<const K: usize, const T: usize>(
    (c, s): (f64, f64),
    sign: f64,
    t: &Vector3<f64>,
    yj: &Inertia,
    yp: &mut Inertia,
    cols: Columns<'_>,
    put: &mut impl FnMut(usize, &Force),
) {
    let (a, b) = ((K + 1) % 3, (K + 2) % 3);
    let io = &yj.io;
    let f = &mut cols.fcrb[0];
    for l in 0..3 {
        f.angular[l] = sign * io[(l, K)];
    }
    f.linear[a] = -sign * yj.h[b];
    f.linear[b] = sign * yj.h[a];
    f.linear[K] = 0.0;
    let rot = |v: &mut Vector3<f64>| {
        let (x, y) = (v[a], v[b]);
        v[a] = c * x - s * y;
        v[b] = s * x + c * y;
    };
    // Rotated inertia: h and R io R^T; on the (a, b) block by the double angle.
    let m = yj.mass;
    let mut hr = yj.h;
    rot(&mut hr);
    let (c2, s2) = (c * c - s * s, 2.0 * c * s);
    let (mean, half, iab) = (
        0.5 * (io[(a, a)] + io[(b, b)]),
        0.5 * (io[(a, a)] - io[(b, b)]),
        io[(a, b)],
    );
    let (iak, ibk) = (io[(a, K)], io[(b, K)]);
    let mut ir = Matrix3::zeros();
    ir[(a, a)] = mean + half * c2 - iab * s2;
    ir[(b, b)] = mean - half * c2 + iab * s2;
    ir[(K, K)] = io[(K, K)];
    for (x, y, v) in [
        (a, b, half * s2 + iab * c2),
        (a, K, c * iak - s * ibk),
        (b, K, s * iak + c * ibk),
    ] {
        ir[(x, y)] = v;
        ir[(y, x)] = v;
    }
    if T < 3 {
        add_shifted_along::<T>(m, &hr, &ir, t[T], yp);
    } else {
        add_shifted(m, &hr, &ir, t, yp);
    }
    cols.for_each(|i, f| {
        rot(&mut f.linear);
        rot(&mut f.angular);
        if T < 3 {
            let (t1, t2) = ((T + 1) % 3, (T + 2) % 3);
            f.angular[t1] -= t[T] * f.linear[t2];
            f.angular[t2] += t[T] * f.linear[t1];
        } else {
            f.angular += t.cross(&f.linear);
        }
        put(i, f);
    });
}

/// `out += X Y` for any transform `X`: the rotated `h` and `R io R^T` (upper triangle), shifted.
#[inline(always)]
fn add_transformed(x: &Se3, y: &Inertia, out: &mut Inertia) {
    let r = &x.rotation;
    let hr = r * y.h;
    let rm = r * y.io;
    let mut ir = Matrix3::zeros();
    for a in 0..3 {
        for b in a..3 {
            ir[(a, b)] = rm.row(a).dot(&r.row(b));
        }
    }
    add_shifted(y.mass, &hr, &ir, &x.translation, out);
}

/// [`add_shifted`] for a shift `tau e_T`: most of the terms vanish.
#[inline(always)]
fn add_shifted_along<const T: usize>(
    m: f64,
    h: &Vector3<f64>,
    io: &Matrix3<f64>,
    tau: f64,
    out: &mut Inertia,
) {
    let d = tau * (m * tau + 2.0 * h[T]);
    out.mass += m;
    for k in 0..3 {
        out.h[k] += if k == T { h[k] + tau * m } else { h[k] };
        out.io[(k, k)] += if k == T { io[(k, k)] } else { io[(k, k)] + d };
    }
    for (x, y) in [(0, 1), (0, 2), (1, 2)] {
        let v = if x == T {
            io[(x, y)] - tau * h[y]
        } else if y == T {
            io[(x, y)] - tau * h[x]
        } else {
            io[(x, y)]
        };
        out.io[(x, y)] += v;
        out.io[(y, x)] += v;
    }
}

/// `out += ` the inertia `(m, h, io)` shifted by `t` (parallel-axis theorem as in
/// [`Se3::act_inertia`]); reads only the upper triangle of `io`.
#[inline(always)]
fn add_shifted(m: f64, h: &Vector3<f64>, io: &Matrix3<f64>, t: &Vector3<f64>, out: &mut Inertia) {
    let hp2 = 2.0 * h.dot(t);
    let pp = t.norm_squared();
    let diag = |a: usize| io[(a, a)] + m * (pp - t[a] * t[a]) + hp2 - 2.0 * h[a] * t[a];
    let off = |a: usize, b: usize| io[(a, b)] - m * t[a] * t[b] - h[a] * t[b] - t[a] * h[b];
    let (xy, xz, yz) = (off(0, 1), off(0, 2), off(1, 2));
    out.mass += m;
    for k in 0..3 {
        out.h[k] += h[k] + t[k] * m;
        out.io[(k, k)] += diag(k);
    }
    let o = &mut out.io;
    o[(0, 1)] += xy;
    o[(1, 0)] += xy;
    o[(0, 2)] += xz;
    o[(2, 0)] += xz;
    o[(1, 2)] += yz;
    o[(2, 1)] += yz;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ModelOptions, rnea};
    use nalgebra::{DVector, UnitQuaternion};

    /// A branched tree that takes every path: joints on the base (identity and rotated
    /// placements), general and coordinate axes, shifts along one axis or any, a fixed joint
    /// with a rotation in between, and siblings with subtrees of their own.
    const TREE: &str = r#"<robot name="tree">
      <link name="base"><inertial><origin xyz="0.1 0 -0.05"/><mass value="20"/>
        <inertia ixx="2" ixy="0.1" ixz="0" iyy="3" iyz="0.2" izz="4"/></inertial></link>
      <link name="a"><inertial><origin xyz="0 0.05 0.1" rpy="0.3 0 0.2"/><mass value="2"/>
        <inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.03" iyz="0" izz="0.01"/></inertial></link>
      <link name="b"><inertial><origin xyz="0.02 0 0.1"/><mass value="1.5"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
      <link name="c"><inertial><origin xyz="0 0 0.1"/><mass value="1"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial></link>
      <link name="d"><inertial><origin xyz="0.05 0.01 0"/><mass value="0.8"/>
        <inertia ixx="0.004" ixy="0.0005" ixz="0" iyy="0.006" iyz="0" izz="0.005"/></inertial></link>
      <link name="e"/>
      <link name="f"><inertial><origin xyz="0 0 0.05"/><mass value="0.5"/>
        <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial></link>
      <link name="h"><inertial><origin xyz="0 0 0.1"/><mass value="0.6"/>
        <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.001"/></inertial></link>
      <link name="g"><inertial><origin xyz="0 0.03 0.02"/><mass value="0.7"/>
        <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/></inertial></link>
      <joint name="ja" type="revolute"><parent link="base"/><child link="a"/>
        <origin xyz="0.2 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="jb" type="continuous"><parent link="base"/><child link="b"/>
        <origin xyz="-0.2 0.1 0" rpy="0.4 -0.3 0.2"/><axis xyz="0.3 0.4 0.866"/></joint>
      <joint name="jh" type="revolute"><parent link="b"/><child link="h"/>
        <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="jc" type="revolute"><parent link="a"/><child link="c"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 -1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="jd" type="revolute"><parent link="a"/><child link="d"/>
        <origin xyz="0.1 -0.2 0.3"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="je" type="fixed"><parent link="c"/><child link="e"/>
        <origin xyz="0 0 0.2" rpy="0 1.2 0"/></joint>
      <joint name="jf" type="revolute"><parent link="e"/><child link="f"/>
        <origin xyz="0 0.1 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="jg" type="revolute"><parent link="d"/><child link="g"/>
        <origin xyz="0.15 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;

    #[test]
    fn every_path_matches_rnea_columns() {
        let opts = ModelOptions {
            ee_link: Some("f".into()),
            ..Default::default()
        };
        let model = Model::from_urdf_str(TREE, &opts).expect("tree loads");
        let parents: Vec<_> = model.bodies.iter().map(|b| b.parent.unwrap_or(0)).collect();

        // Depth-first preorder, children in file order: a c f d g b h.
        assert_eq!(parents, [0, 0, 1, 2, 1, 4, 0, 6]);
        let flags: Vec<_> = model
            .bodies
            .iter()
            .map(|b| b.placement_is_translation)
            .collect();
        assert_eq!(flags, [true, true, true, false, true, true, false, true]);
        let nv = model.nv();
        let mut data = Data::new(&model);
        for k in 0..5 {
            let x = k as f64;
            let cfg = Configuration {
                base_pos: Vector3::new(0.1 * x, -0.2, 0.3),
                base_quat: UnitQuaternion::from_euler_angles(0.3 + x, -0.2, 0.5 * x),
                q: DVector::from_fn(model.nj(), |i, _| 0.7 * x - 0.9 * i as f64),
            };
            let h = crba(&model, &mut data, &cfg).clone();
            let zero = DVector::zeros(nv);
            let bias = rnea(&model, &mut data, &cfg, &zero, &zero).clone();
            for i in 0..nv {
                let e = DVector::from_fn(nv, |r, _| if r == i { 1.0 } else { 0.0 });
                let col = rnea(&model, &mut data, &cfg, &zero, &e) - &bias;
                let err = (&col - h.column(i)).norm() / h.norm();
                assert!(err < 1e-13, "column {i}: {err:e}");
            }
        }
    }
}
