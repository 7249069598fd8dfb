//! Constructors of the elementary functions energy expressions use beyond
//! the trigonometric ones: `exp`, the natural logarithm and `abs` (stored
//! as [`Special`] functions), with their constant folding.

use super::arena::{Ctx, Id, Node, Special};

impl Ctx {
    /// `exp(x)`; `exp(0) = 1`, constants folded.
    pub fn exp(&mut self, x: Id) -> Id {
        if let Some(n) = self.as_num(x) {
            let v = n.to_f64();
            return if v == 0.0 { self.one() } else { self.float(v.exp()) };
        }
        self.intern(Node::Fn(Special::Exp, x))
    }

    /// The natural logarithm `ln(x)`; `ln(1) = 0`, constants folded.
    pub fn ln(&mut self, x: Id) -> Id {
        if let Some(n) = self.as_num(x) {
            let v = n.to_f64();
            return if v == 1.0 { self.zero() } else { self.float(v.ln()) };
        }
        self.intern(Node::Fn(Special::Ln, x))
    }

    /// `|x|`; even: `|-x| = |x|`.
    pub fn abs(&mut self, x: Id) -> Id {
        if let Some(n) = self.as_num(x) {
            let v = n.to_f64().abs();
            return self.float(v);
        }
        if let Some(nx) = self.sign_flipped(x) {
            return self.abs(nx);
        }
        self.intern(Node::Fn(Special::Abs, x))
    }
}

#[cfg(test)]
mod tests {
    use crate::sym::Ctx;

    #[test]
    fn derivatives_and_values() {
        let mut cx = Ctx::new();
        let x = cx.symbol("x");
        let xe = cx.sym_expr(x);
        let e = cx.exp(xe);
        let de = cx.diff(e, x);
        assert_eq!(de, e);
        let l = cx.ln(xe);
        let dl = cx.diff(l, x);
        assert!((cx.eval_named(dl, &[("x", 4.0)]) - 0.25).abs() < 1e-15);
        let a = cx.abs(xe);
        let da = cx.diff(a, x);
        assert_eq!(cx.eval_named(da, &[("x", -3.0)]), -1.0);
        assert_eq!(cx.eval_named(a, &[("x", -3.0)]), 3.0);
        let nx = cx.neg(xe);
        assert_eq!(cx.abs(nx), a);
        let z = cx.zero();
        assert_eq!(cx.exp(z), cx.one());
        assert_eq!(cx.infix(l), "ln(x)");
    }
}
