//! Physics of the compiled `generated` f64 forward dynamics: integrated with
//! classic RK4 (step 1e-4 s, 2 s) from seeded random states,
//!
//! * without friction and with tau = 0 the total energy `E = T + V`
//!   (generated `kinetic_energy` + `potential_energy`) is conserved: drift
//!   below 1e-6 of the energy scale, or below 1e-5 and falling at RK4's
//!   fourth order when the step is halved (then it is the integrator's);
//! * with the model's viscous friction and tau = 0 the energy never
//!   increases (passivity), and `E(t) + W(t) = E(0)` with `W` the work done
//!   by friction, `int qd^T B qd dt`, integrated alongside.
//!
//! Figures: `cargo test -p tests --test dynamics dynamics_physics:: -- --nocapture`.

use crate::common_dyn::{all, coordinate_scales, friction, model, norm_inf, sample_q, Dyn, Rng};
use nalgebra::DVector;
use std::time::Instant;
use tests::dynamics::sign;

/// RK4 step. 2.5e-5 s since the pneumatic finger joined: its light distal
/// section (16 g against E I = 1.7e-2 N m^2) bends at several hundred
/// rad/s. RK4's own energy error is O(DT^4): for that model it was 2.9e-6 of
/// max T at 1e-4 s and 1.1e-6 at 5e-5 s (after a stiffer, corrected section
/// geometry); at 2.5e-5 s it is a sixteenth of that.
const DT: f64 = 2.5e-5;
const DURATION: f64 = 2.0;
/// Initial states per model.
const STARTS: usize = 2;

/// The state `x = [q, qd, w]` (w: accumulated friction work, J).
type Rhs<'a> = dyn Fn(&DVector<f64>) -> DVector<f64> + 'a;

fn rk4_step(f: &Rhs, x: &DVector<f64>, h: f64) -> DVector<f64> {
    let k1 = f(x);
    let k2 = f(&(x + &k1 * (h / 2.0)));
    let k3 = f(&(x + &k2 * (h / 2.0)));
    let k4 = f(&(x + &k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// `xd = [qd, FD(q, qd, tau(qd)), qd^T B qd + c |qd|]` with the torque law
/// `tau` and the friction power computed from (viscous, coulomb).
fn rhs<'a>(
    k: &'a Dyn,
    tau: impl Fn(&DVector<f64>) -> DVector<f64> + 'a,
    fr: (DVector<f64>, DVector<f64>),
) -> Box<Rhs<'a>> {
    let n = k.n;
    Box::new(move |x: &DVector<f64>| {
        let q = x.rows(0, n).into_owned();
        let qd = x.rows(n, n).into_owned();
        let t = tau(&qd);
        let qdd = (k.forward_dynamics)(q.as_slice(), qd.as_slice(), t.as_slice());
        let power = qd.dot(&fr.0.component_mul(&qd)) + qd.abs().dot(&fr.1);
        let mut xd = DVector::zeros(2 * n + 1);
        xd.rows_mut(0, n).copy_from(&qd);
        xd.rows_mut(n, n).copy_from(&qdd);
        xd[2 * n] = power;
        xd
    })
}

/// `max_k |E_k - E_0| / max_k T_k`.
fn drift_of(r: &Run) -> f64 {
    let e0 = r.energy[0];
    r.energy.iter().map(|e| (e - e0).abs()).fold(0.0, f64::max) / r.max_t
}

struct Run {
    /// `E_k = T_k + V_k` at every step (including the start).
    energy: Vec<f64>,
    /// `|T_k| + |V_k|`, for the rounding floor.
    magnitude: Vec<f64>,
    max_t: f64,
    work: Vec<f64>,
}

fn run(k: &Dyn, f: &Rhs, q0: &DVector<f64>, qd0: &DVector<f64>) -> Run {
    run_at(k, f, q0, qd0, DT)
}

/// [`run`] with step `dt`.
fn run_at(k: &Dyn, f: &Rhs, q0: &DVector<f64>, qd0: &DVector<f64>, dt: f64) -> Run {
    let n = k.n;
    let mut x = DVector::zeros(2 * n + 1);
    x.rows_mut(0, n).copy_from(q0);
    x.rows_mut(n, n).copy_from(qd0);
    let steps = (DURATION / dt).round() as usize;
    let mut r = Run {
        energy: Vec::with_capacity(steps + 1),
        magnitude: Vec::with_capacity(steps + 1),
        max_t: 0.0,
        work: Vec::with_capacity(steps + 1),
    };
    for step in 0..=steps {
        let q = x.rows(0, n).into_owned();
        let qd = x.rows(n, n).into_owned();
        let t = (k.kinetic_energy)(q.as_slice(), qd.as_slice());
        let v = (k.potential_energy)(q.as_slice());
        assert!(
            t.is_finite() && v.is_finite(),
            "{}: non-finite energy at step {step}",
            k.module
        );
        r.energy.push(t + v);
        r.magnitude.push(t.abs() + v.abs());
        r.max_t = r.max_t.max(t);
        r.work.push(x[2 * n]);
        if step < steps {
            x = rk4_step(f, &x, dt);
        }
    }
    r
}

fn initial_state(k: &Dyn, rng: &mut Rng) -> (DVector<f64>, DVector<f64>) {
    let m = model(k.module);
    // velocities uniform in [-1, 1] s_i / 6 per s (s_i the coordinate's scale:
    // [-1, 1] rad/s for a joint without limits)
    let rate = coordinate_scales(&m) / 6.0;
    (sample_q(&m, rng), rng.vector(k.n, -1.0, 1.0).component_mul(&rate))
}

#[test]
fn energy_is_conserved_without_friction() {
    // Friction is switched off by cancelling it exactly: the generated forward
    // dynamics subtracts `viscous qd` (and, for a model with Coulomb friction,
    // `coulomb sign(qd)`, as the reference of tests/src defines it); passing
    // tau = viscous qd + coulomb sign(qd), with the coefficients read from the
    // model IR, makes the applied generalized force zero. For friction-free
    // models this is tau = 0.
    //
    // Drift = max_k |E_k - E_0| / scale, scale = max_k T_k: the largest kinetic
    // energy along the run, i.e. the energy the integrator exchanges between T
    // and V. (E_0 itself is no scale: V is zero at the base origin, so E_0 can
    // be anything, even 0.) RK4's energy error per unit time is O(DT^4 w^5 T)
    // for a motion of frequency w: ~2e-11 T per second for w ~ 20 rad/s (the
    // rigid models), ~1e-7 T per second for the pneumatic finger's several
    // hundred rad/s at DT = 2.5e-5 s: below 1e-6. A start of the pneumatic
    // finger that excites its stiff mode more can exceed that; such a drift
    // is accepted only if it is below 1e-5 and the integrator's: the run at
    // 2 DT drifts at least 8 times more (RK4's energy error scales as DT^4,
    // 16 times; 8 leaves room for the higher-order terms), while an error
    // in the dynamics drifts by the same amount at any step.
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for k in all() {
        let m = model(k.module);
        let (viscous, coulomb) = friction(&m);
        let started = Instant::now();
        let mut worst = 0.0f64;
        for _ in 0..STARTS {
            let (q0, qd0) = initial_state(&k, &mut rng);
            let (v, c) = (viscous.clone(), coulomb.clone());
            let cancel = move |qd: &DVector<f64>| v.component_mul(qd) + c.component_mul(&qd.map(sign));
            // friction power is irrelevant here (cancelled): count none
            let f = rhs(&k, cancel, (DVector::zeros(k.n), DVector::zeros(k.n)));
            let r = run(&k, &*f, &q0, &qd0);
            let drift = drift_of(&r);
            let coarse = if drift < 1e-6 {
                None
            } else {
                Some(drift_of(&run_at(&k, &*f, &q0, &qd0, 2.0 * DT)))
            };
            assert!(
                drift < 1e-6 || (drift < 1e-5 && coarse.is_some_and(|c| c > 8.0 * drift)),
                "{}: energy drift {drift:.3e} of max T = {:.3e} J (at 2 DT: {coarse:?}) from q0 = {:?}, qd0 = {:?}",
                k.module,
                r.max_t,
                q0.as_slice(),
                qd0.as_slice()
            );
            worst = worst.max(drift);
        }
        eprintln!(
            "{:24} RK4 {STARTS} x {DURATION} s at {DT} s, friction cancelled: max |E - E0| / max T = {worst:.3e} ({:.2} s)",
            k.module,
            started.elapsed().as_secs_f64()
        );
    }
}

#[test]
fn friction_dissipates_energy() {
    // With the model's friction and tau = 0:
    // (a) passivity: E_{k+1} <= E_k + allowance for every step. The allowance
    //     is the integrator's own energy error, bounded by the conservation
    //     test above (1e-6 scale over the run, spread over its steps), plus
    //     the rounding of E itself, 64 eps (|T| + |V|);
    // (b) balance: |E_k + W_k - E_0| <= 1e-6 scale, W the friction work, with
    //     scale = max T + W_end.
    let mut rng = Rng(0x6a09_e667_f3bc_c909);
    let mut tested = 0;
    for k in all() {
        let m = model(k.module);
        let (viscous, coulomb) = friction(&m);
        if norm_inf(&viscous) == 0.0 && norm_inf(&coulomb) == 0.0 {
            continue;
        }
        tested += 1;
        let started = Instant::now();
        let steps = (DURATION / DT).round();
        for _ in 0..STARTS {
            let (q0, qd0) = initial_state(&k, &mut rng);
            let n = k.n;
            let f = rhs(&k, move |_| DVector::zeros(n), (viscous.clone(), coulomb.clone()));
            let r = run(&k, &*f, &q0, &qd0);
            let scale = r.max_t + r.work.last().copied().unwrap_or(0.0);
            let mut max_rise = f64::NEG_INFINITY;
            for i in 1..r.energy.len() {
                let rise = r.energy[i] - r.energy[i - 1];
                let allowance = 1e-6 * scale / steps + 64.0 * f64::EPSILON * r.magnitude[i];
                assert!(
                    rise <= allowance,
                    "{}: energy rises by {rise:.3e} J (allowance {allowance:.3e}) at step {i} from q0 = {:?}, qd0 = {:?}",
                    k.module,
                    q0.as_slice(),
                    qd0.as_slice()
                );
                max_rise = max_rise.max(rise);
            }
            let e0 = r.energy[0];
            let balance = r
                .energy
                .iter()
                .zip(&r.work)
                .map(|(e, w)| (e + w - e0).abs())
                .fold(0.0, f64::max)
                / scale;
            assert!(
                balance <= 1e-6,
                "{}: E + W - E0 = {balance:.3e} of scale {scale:.3e} J",
                k.module
            );
            let lost = e0 - r.energy.last().copied().unwrap_or(e0);
            eprintln!(
                "{:24} friction, tau = 0: E {e0:.4e} -> {:.4e} J (lost {lost:.4e} J, W = {:.4e} J), largest step change {max_rise:.3e} J, |E + W - E0| / scale = {balance:.3e}",
                k.module,
                e0 - lost,
                r.work.last().copied().unwrap_or(0.0)
            );
        }
        eprintln!("{:24} ({:.2} s)", k.module, started.elapsed().as_secs_f64());
    }
    assert!(tested > 0, "no model with friction: the passivity test checked nothing");
}

#[test]
fn energy_check_detects_a_small_error_in_the_coriolis_terms() {
    // Not vacuous: the same run of planar_2link with a 0.1 % error in the
    // Coriolis torques (tau = 1e-3 C(q, qd) qd, power 1e-3 qd^T C qd =
    // 5e-4 qd^T Ddot qd, not zero) must break both criteria: a drift above
    // 1e-5, which does not fall when the step is halved.
    let k = all().into_iter().find(|k| k.module == "planar_2link").unwrap();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let (q0, qd0) = initial_state(&k, &mut rng);
    let cv = k.coriolis_vector;
    // the torque law sees only qd; carry q along in a cell updated by the rhs
    let q_now = std::cell::RefCell::new(q0.clone());
    let n = k.n;
    let f = {
        let q_now = &q_now;
        let inner = rhs(
            &k,
            move |qd: &DVector<f64>| cv(q_now.borrow().as_slice(), qd.as_slice()) * 1e-3,
            (DVector::zeros(n), DVector::zeros(n)),
        );
        move |x: &DVector<f64>| {
            q_now.borrow_mut().copy_from(&x.rows(0, n));
            inner(x)
        }
    };
    let drift = drift_of(&run(&k, &f, &q0, &qd0));
    let coarse = drift_of(&run_at(&k, &f, &q0, &qd0, 2.0 * DT));
    eprintln!("planar_2link with 0.1 % Coriolis error: drift {drift:.3e}, at 2 DT {coarse:.3e}");
    assert!(drift > 1e-5, "a 0.1 % Coriolis error drifts only {drift:.3e}");
    // and the drift is not the integrator's: it does not fall with the step
    assert!(
        coarse < 8.0 * drift,
        "a 0.1 % Coriolis error drifts {drift:.3e}, and {coarse:.3e} at 2 DT"
    );
}
