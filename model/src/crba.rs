//! Composite rigid-body algorithm: the mass matrix `H` of eq. (1).

use crate::kinematics::joint_transform;
use crate::spatial::{Force, Inertia, Se3};
use crate::{AxisKind, Body, Configuration, Data, Model};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Mass matrix `H` (symmetric, `nv x nv`) at `cfg`, into `data.h`, in the world convention
/// of [`crate::conventions`]: `1/2 nu^T H nu` is the kinetic energy.
///
/// Featherstone's CRBA (RBDA, Table 6.2) in body frames, with the floating base as a 6-dof
/// root, in one backward sweep: at each body `j`, its composite inertia `Y_j` is complete, so
/// the composite force `Y_j S_j` of its joint starts there; then every force of `j`'s subtree
/// is carried to the parent's frame together, giving `H_pi = S_p . F_i` (and `H_ip`), and the
/// base rows at the root, where the last transform also rotates to world. Carrying all the
/// columns one transform at a time keeps them independent (no serial chain per column), and a
/// joint with an identity placement rotation and a coordinate axis (every joint of the LWR but
/// the first) moves forces and inertias by a plane rotation and a shift instead of a full
/// transform. (Pinocchio's one-frame variant, with every `H_ij` a dot product, measured slower
/// here: moving every inertia and axis to one frame costs more than these 21 cheap transforms
/// of the 7-joint chain.) Fills `data.li_m` and `data.ycrb`.
pub fn crba<'a>(model: &Model, data: &'a mut Data, cfg: &Configuration) -> &'a DMatrix<f64> {
    let nb = model.bodies.len();
    let nv = model.nv();
    let r = *cfg.base_quat.to_rotation_matrix().matrix();
    let Data {
        li_m,
        ycrb,
        fcrb,
        fcrb_at,
        h,
        ..
    } = data;
    // Column-major `nv x nv`; joint `i` (body `i`) is row and column `5 + i`.
    let hs = h.as_mut_slice();
    ycrb[0] = model.bodies[0].inertia;
    for i in 1..nb {
        let body = &model.bodies[i];
        ycrb[i] = body.inertia;
        fcrb_at[i] = i;
        match plane(body) {
            Some(k) => {
                let (s, c) = (cfg.q[i - 1] * k.sign).sin_cos();
                let m = &mut li_m[i];
                m.translation = body.placement.translation;
                m.rotation = Matrix3::identity();
                m.rotation[(k.a, k.a)] = c;
                m.rotation[(k.b, k.a)] = s;
                m.rotation[(k.a, k.b)] = -s;
                m.rotation[(k.b, k.b)] = c;
            }
            None => li_m[i] = joint_transform(body, cfg.q[i - 1]),
        }
    }
    for j in (1..nb).rev() {
        let body = &model.bodies[j];
        let p = body.parent.unwrap_or(0);
        let (head, tail) = ycrb.split_at_mut(j);
        let (yj, yp) = (&tail[0], &mut head[p]);
        // Y_j S_j for a revolute joint: the first three columns of the spatial inertia times
        // the axis.
        let s = &body.axis;
        let fj = Force::new(yj.io * s, s.cross(&yj.h));
        let cj = 5 + j;
        hs[cj * nv + cj] = s.dot(&fj.angular);
        fcrb[j] = fj;
        let x = &li_m[j];
        if p == 0 {
            *yp += x.act_inertia(yj);
            // Base rows: the forces in base coordinates, rotated to world, in one transform.
            let xw = Se3::new(r * x.rotation, r * x.translation);
            for i in j..nb {
                if fcrb_at[i] != j {
                    continue;
                }
                let f = xw.act_force(&fcrb[i]);
                let ci = 5 + i;
                for k in 0..3 {
                    hs[ci * nv + k] = f.linear[k];
                    hs[ci * nv + 3 + k] = f.angular[k];
                    hs[k * nv + ci] = f.linear[k];
                    hs[(3 + k) * nv + ci] = f.angular[k];
                }
            }
            continue;
        }
        let sp = &model.bodies[p].axis;
        let cols = Columns {
            fcrb: &mut fcrb[j..],
            at: &mut fcrb_at[j..],
            j,
            p,
        };
        let cp = 5 + p;
        let mut put = |i: usize, f: &Force| {
            let v = sp.dot(&f.angular);
            hs[(5 + i) * nv + cp] = v;
            hs[cp * nv + 5 + i] = v;
        };
        match plane(body) {
            Some(k) => {
                let (c, sn) = (x.rotation[(k.a, k.a)], x.rotation[(k.b, k.a)]);
                let t = &x.translation;
                match k.a {
                    0 => plane_step::<2>(c, sn, t, yj, yp, cols, &mut put),
                    1 => plane_step::<0>(c, sn, t, yj, yp, cols, &mut put),
                    _ => plane_step::<1>(c, sn, t, yj, yp, cols, &mut put),
                }
            }
            None => {
                *yp += x.act_inertia(yj);
                cols.for_each(|i, f| {
                    *f = x.act_force(f);
                    put(i, f);
                });
            }
        }
    }
    // Joints on different branches of a tree do not couple: those entries are never written
    // and keep the zeros `Data::new` put there.
    // Base block: the composite inertia of the whole robot about the base centre of mass,
    // rotated to world and reordered to [linear; angular].
    let y0 = &ycrb[0];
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
    h
}

/// A joint whose body-to-parent transform is a rotation in the coordinate plane `(a, b)` (about
/// `e_k`, `k` the third index) followed by a shift: identity placement rotation and a
/// coordinate axis.
struct Plane {
    a: usize,
    b: usize,
    sign: f64,
}

fn plane(body: &Body) -> Option<Plane> {
    match body.axis_kind {
        AxisKind::Coordinate { index, sign } if body.placement_is_translation => Some(Plane {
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

/// One backward step through a plane joint about `e_K`: `Y_p += X Y_j` and `F_i <- X F_i` on
/// the subtree's columns, with `X` the rotation `(c, s)` in the plane `(K + 1, K + 2)` and the
/// shift `t`, written out on the entries it mixes.
#[inline(always)]
fn plane_step<const K: usize>(
    c: f64,
    s: f64,
    t: &Vector3<f64>,
    yj: &Inertia,
    yp: &mut Inertia,
    cols: Columns<'_>,
    put: &mut impl FnMut(usize, &Force),
) {
    let (a, b) = ((K + 1) % 3, (K + 2) % 3);
    let rot = |v: &mut Vector3<f64>| {
        let (x, y) = (v[a], v[b]);
        v[a] = c * x - s * y;
        v[b] = s * x + c * y;
    };
    // Rotated inertia: h and R io R^T; on the (a, b) block by the double angle.
    let m = yj.mass;
    let mut hr = yj.h;
    rot(&mut hr);
    let io = &yj.io;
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
    if std::env::var_os("NOIN").is_none() { add_shifted(m, &hr, &ir, t, yp); }
    if std::env::var_os("NOCOL").is_none() { cols.for_each(|i, f| {
        rot(&mut f.linear);
        rot(&mut f.angular);
        f.angular += t.cross(&f.linear);
        put(i, f);
    }); }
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
