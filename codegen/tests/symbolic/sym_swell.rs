//! Expression swell: differentiate a product of 30 factors
//! `(sin(q_i) * a_i + cos(q_i))` with respect to every `q_i`.

use codegen::sym::{Ctx, OpCount, Program};
use std::time::Instant;

#[test]
fn product_of_thirty_factors_stays_small() {
    let n = 30;
    let mut cx = Ctx::new();
    let mut factors = Vec::new();
    let mut qs = Vec::new();
    for i in 0..n {
        let q = cx.var(&format!("q{i}"));
        let a = cx.var(&format!("a{i}"));
        let s = cx.sin(q);
        let c = cx.cos(q);
        let sa = cx.mul(s, a);
        factors.push(cx.add(sa, c));
        qs.push(cx.symbol(&format!("q{i}")));
    }
    let f = cx.product(&factors);
    let nodes_before = cx.len();
    let start = Instant::now();
    let grads: Vec<_> = qs.iter().map(|&q| cx.diff(f, q)).collect();
    let elapsed = start.elapsed();
    let dag = cx.dag_size(&grads);
    let prog = Program::build(&cx, &grads);
    let after = prog.op_count(&cx);
    let before = OpCount::tree(&cx, &grads);
    println!(
        "swell: {n} factors; arena {nodes_before} -> {} nodes; gradient DAG {dag} nodes; \
         ops before CSE {}, after CSE {after}; diff time {elapsed:?}",
        cx.len(),
        before.total()
    );
    // every derivative is one product of 29 original factors and one new
    // factor: linear in n, nothing expanded
    assert!(dag <= 12 * n, "gradient DAG has {dag} nodes");
    assert!(cx.len() <= 20 * n, "arena grew to {} nodes", cx.len());
    assert!(after.total() <= (n * n + 10 * n) as u64, "{after}");
    assert!(after.trig == 2 * n as u64, "sin/cos computed once each: {after}");
    // no sum of the input was expanded: every derivative is a single product
    for &g in &grads {
        assert!(matches!(cx.node(g), codegen::sym::Node::Mul(_)), "{}", cx.sexpr(g));
    }
}
