//! The mass matrix by the composite-rigid-body algorithm (Walker & Orin
//! 1982; Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 6),
//! run once over the expression DAG and staged like the Newton-Euler pass.

use super::linalg::{self, Mat3, Vec3};
use super::lower::Lowering;
use super::tree::{columns, Binder, Column, Spatial, Tree};
use crate::kernel::Staged;
use crate::sym::{Ctx, Id};

/// The mass matrix by the composite-rigid-body algorithm (Walker & Orin;
/// Featherstone's CRBA), staged like the Newton-Euler pass.
///
/// Spatial inertias are held as `(m, h, I_o)`: mass, first moment `h = m c`
/// and rotational inertia about the frame origin
/// `I_o = I_c + m (|c|^2 1 - c c^T)`, in frame coordinates. A child's
/// composite inertia moves into its parent (child pose `(R, r)`) as
/// `h' = R h + m r`,
/// `I_o' = R I_o R^T + (2 r.(R h) + m |r|^2) 1 - ((R h) r^T + r (R h)^T + m r r^T)`,
/// each bound once per frame. For each column `S` of frame `i` the force
/// `F = I^c_i S` (`n = I_o w + h x v`, `f = m v - h x w`) gives `D` entries
/// `S_b . F` with the columns of frame `i`, and then, carried to the root by
/// `X^* (n, f) = (R n + r x R f, R f)`, with the columns of every ancestor.
///
/// The congruence `R I_o R^T` is formed in two ways, and the form with
/// fewer operations after CSE is returned: expanded (the entries become
/// sums of `cos^2`, `cos sin`, `sin^2` terms, which is cheap when the
/// twist angles are multiples of 90 degrees and the rotation entries are
/// single terms), or with `R I_o` bound first (two plain 3x3 products,
/// cheaper for general twist angles).
pub(crate) fn crba(cx: &mut Ctx, low: &Lowering, tree: &Tree, rotor: &[Id]) -> Staged {
    let expanded = crba_with(cx, low, tree, rotor, false);
    let bound = crba_with(cx, low, tree, rotor, true);
    if bound.op_count(cx).cost_in(cx) < expanded.op_count(cx).cost_in(cx) {
        bound
    } else {
        expanded
    }
}

fn crba_with(cx: &mut Ctx, low: &Lowering, tree: &Tree, rotor: &[Id], bind_ri: bool) -> Staged {
    let n = low.n();
    let nf = tree.len();
    let mut bx = Binder {
        prefix: "cr_".into(),
        stages: Vec::new(),
        current: Vec::new(),
    };
    let zeros = vec![cx.zero(); n];
    let z = cx.zero();
    // composite inertias, leaves first
    let mut comp: Vec<Option<(Id, Vec3, Mat3)>> = vec![None; nf];
    for f in (0..nf).rev() {
        if let Some(b) = &tree.body[f] {
            let cc = linalg::dot(cx, &b.com, &b.com);
            let mcc = cx.mul(b.mass, cc);
            let h = linalg::scale3(cx, b.mass, &b.com);
            let mut io = b.inertia;
            for r in 0..3 {
                for c in 0..3 {
                    let outer = cx.mul(h[r], b.com[c]);
                    let diag = if r == c { mcc } else { z };
                    let t = cx.sub(diag, outer);
                    io[r][c] = cx.add(io[r][c], t);
                }
            }
            comp[f] = Some(add_inertia(cx, comp[f], (b.mass, h, io)));
        }
        let Some((m, h, io)) = comp[f] else { continue };
        // bind this frame's composite inertia (upper triangle of I_o)
        let name = &tree.names[f];
        let m = bx.bind(cx, &format!("{name}_m"), m);
        let mut hb = h;
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            hb[i] = bx.bind(cx, &format!("{name}_h{axis}"), h[i]);
        }
        let mut ib = io;
        let ax = ["x", "y", "z"];
        for r in 0..3 {
            for c in r..3 {
                let v = bx.bind(cx, &format!("{name}_i{}{}", ax[r], ax[c]), io[r][c]);
                ib[r][c] = v;
                ib[c][r] = v;
            }
        }
        bx.close_stage();
        comp[f] = Some((m, hb, ib));
        if let Some(p) = tree.parent[f] {
            let x = &tree.local[f];
            let rh = linalg::mat_vec(cx, &x.r, &hb);
            let mr = linalg::scale3(cx, m, &x.p);
            let h_up = linalg::add3(cx, &rh, &mr);
            let rt = linalg::transpose(&x.r);
            let mut ri = linalg::mat_mul(cx, &x.r, &ib);
            if bind_ri {
                for (r, row) in ri.iter_mut().enumerate() {
                    for (c, e) in row.iter_mut().enumerate() {
                        *e = bx.bind(cx, &format!("{name}_ri{r}{c}"), *e);
                    }
                }
                bx.close_stage();
            }
            let rir = linalg::mat_mul(cx, &ri, &rt);
            let rrh = linalg::dot(cx, &x.p, &rh);
            let two = cx.int(2);
            let t1 = cx.mul(two, rrh);
            let rr = linalg::dot(cx, &x.p, &x.p);
            let mrr = cx.mul(m, rr);
            let diag = cx.add(t1, mrr);
            let mut i_up = rir;
            for r in 0..3 {
                for c in 0..3 {
                    let a = cx.mul(rh[r], x.p[c]);
                    let b2 = cx.mul(x.p[r], rh[c]);
                    let mp = cx.mul(mr[r], x.p[c]);
                    let off = cx.sum(&[a, b2, mp]);
                    let d = if r == c { diag } else { z };
                    let t = cx.sub(d, off);
                    i_up[r][c] = cx.add(i_up[r][c], t);
                }
            }
            comp[p] = Some(add_inertia(cx, comp[p], (m, h_up, i_up)));
        }
    }
    let cols: Vec<Vec<Column>> = (0..nf)
        .map(|f| {
            if comp[f].is_some() {
                columns(cx, low, tree, f, &zeros)
            } else {
                Vec::new()
            }
        })
        .collect();
    let mut d = vec![vec![Vec::<Id>::new(); n]; n];
    for f in 0..nf {
        let Some((m, h, io)) = comp[f] else { continue };
        for (ci, col) in cols[f].iter().enumerate() {
            // F = I^c S
            let iw = linalg::mat_vec(cx, &io, &col.s.ang);
            let hv = linalg::cross(cx, &h, &col.s.lin);
            let mv = linalg::scale3(cx, m, &col.s.lin);
            let hw = linalg::cross(cx, &h, &col.s.ang);
            let mut force = Spatial {
                ang: linalg::add3(cx, &iw, &hv),
                lin: linalg::sub3(cx, &mv, &hw),
            };
            if force.is_zero(cx) {
                continue;
            }
            let tag = format!("{}_{ci}", tree.names[f]);
            force = bx.bind_spatial(cx, &tag, &force, "n", "f");
            bx.close_stage();
            for other in &cols[f] {
                let v = other.s.dot(cx, &force);
                d[col.coord][other.coord].push(v);
            }
            let mut at = f;
            while let Some(p) = tree.parent[at] {
                let x = &tree.local[at];
                let rf = linalg::mat_vec(cx, &x.r, &force.lin);
                let rn = linalg::mat_vec(cx, &x.r, &force.ang);
                let prf = linalg::cross(cx, &x.p, &rf);
                let up = Spatial {
                    ang: linalg::add3(cx, &rn, &prf),
                    lin: rf,
                };
                at = p;
                if cols[p].is_empty() && tree.parent[p].is_none() {
                    break;
                }
                force = bx.bind_spatial(cx, &format!("{tag}_{}", tree.names[p]), &up, "n", "f");
                bx.close_stage();
                for other in &cols[p] {
                    let v = other.s.dot(cx, &force);
                    d[col.coord][other.coord].push(v);
                    d[other.coord][col.coord].push(v);
                }
            }
        }
    }
    bx.close_stage();
    let mut out = vec![cx.zero(); n * n];
    for i in 0..n {
        for j in i..n {
            let mut v = cx.sum(&d[i][j]);
            if i == j {
                v = cx.add(v, rotor[i]);
            }
            out[i * n + j] = v;
            out[j * n + i] = v;
        }
    }
    Staged {
        stages: bx.stages,
        values: out,
    }
}

/// `(m, h, I_o)` of two bodies in one frame: the sum of each part.
fn add_inertia(cx: &mut Ctx, acc: Option<(Id, Vec3, Mat3)>, b: (Id, Vec3, Mat3)) -> (Id, Vec3, Mat3) {
    let Some((m0, h0, i0)) = acc else { return b };
    let mut ii = i0;
    for (r, row) in ii.iter_mut().enumerate() {
        for (c, e) in row.iter_mut().enumerate() {
            *e = cx.add(i0[r][c], b.2[r][c]);
        }
    }
    (cx.add(m0, b.0), linalg::add3(cx, &h0, &b.1), ii)
}
