//! Tests of the expression language. Reference coefficients come from python-control 0.10.2
//! (each test names the call); the python values are printed with 17 digits and compared to
//! 1e-12 relative, since both sides do the same few floating-point operations.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic, clippy::float_cmp)]

use proptest::prelude::*;

use super::*;
use crate::lti::Domain;

fn sys(src: &str) -> crate::TransferFunction {
    match eval(src, &Env::new()) {
        Ok(Value::System(g)) => g,
        other => panic!("{src}: expected a system, got {other:?}"),
    }
}

fn num(src: &str) -> f64 {
    num_env(src, &Env::new())
}

fn num_env(src: &str, env: &Env) -> f64 {
    match eval(src, env) {
        Ok(Value::Number(v)) => v,
        other => panic!("{src}: expected a number, got {other:?}"),
    }
}

fn err(src: &str) -> ExprError {
    match eval(src, &Env::new()) {
        Err(SimError::Expr(e)) => e,
        other => panic!("{src}: expected an expression error, got {other:?}"),
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300) || (a - b).abs() <= 1e-300
}

#[track_caller]
fn assert_coeffs(actual: &[f64], expected: &[f64]) {
    assert_eq!(actual.len(), expected.len(), "{actual:?} vs {expected:?}");
    for (a, e) in actual.iter().zip(expected) {
        assert!(close(*a, *e, 1e-12) || (a - e).abs() < 1e-12, "{actual:?} vs {expected:?}");
    }
}

#[track_caller]
fn assert_tf(src: &str, n: &[f64], d: &[f64]) {
    let g = sys(src);
    assert_coeffs(g.num(), n);
    assert_coeffs(g.den(), d);
}

#[test]
fn the_issue_example_matches_python_control() {
    // python-control 0.10.2: ct.feedback(ct.tf(2.5,[0.1,1]), ct.tf(1,[0.05,1]))
    //   -> num [25, 500], den [1, 30, 700] (monic).
    assert_tf(
        "G = 2.5/(0.1*s+1); feedback(G, 1/(0.05*s+1))",
        &[24.999999999999996, 499.9999999999999],
        &[1.0, 30.0, 699.9999999999999],
    );
}

#[test]
fn tf_lists_and_motor_loop() {
    // python-control 0.10.2: ct.feedback(10*ct.tf(2.42,[0.0705,1]),1)
    assert_tf(
        "feedback(10*tf([2.42], [0.0705 1]), 1)",
        &[343.26241134751774],
        &[1.0, 357.44680851063833],
    );
    assert_tf(
        "feedback(10*tf(2.42, [0.0705, 1]))",
        &[343.26241134751774],
        &[1.0, 357.44680851063833],
    );
    // Space- and comma-separated lists are the same; leading zeros are dropped.
    assert_eq!(sys("tf([1 2], [1 3 2])"), sys("tf([1, 2], [0, 1, 3, 2])"));
    // MATLAB's list rule: [1 -2] has two entries, [1 - 2] one.
    assert_tf("tf([1 -2], [1])", &[1.0, -2.0], &[1.0]);
    assert_tf("tf([1 - 2], [1])", &[-1.0], &[1.0]);
    // Entries are expressions over parameters.
    let mut env = Env::new();
    env.insert("K".into(), 2.0);
    env.insert("wn".into(), 3.0);
    env.insert("zeta".into(), 0.5);
    let v = eval("tf([K*wn^2], [1 2*zeta*wn wn^2])", &env).unwrap();
    let Value::System(g) = v else { panic!() };
    assert_coeffs(g.num(), &[18.0]);
    assert_coeffs(g.den(), &[1.0, 3.0, 9.0]);
}

#[test]
fn polynomials_in_s_match_python_control() {
    // python-control 0.10.2: s = ct.tf('s'); (s+1)**2/(s**3+2*s**2+3*s+4)
    assert_tf("(s+1)^2/(s^3+2*s^2+3*s+4)", &[1.0, 2.0, 1.0], &[1.0, 2.0, 3.0, 4.0]);
    // -s**2/(s+1)**-1 -> -(s^3 + s^2)
    assert_tf("-s^2/(s+1)^-1", &[-1.0, -1.0, 0.0, 0.0], &[1.0]);
    // 1e-3 notation, unary minus binds looser than ^.
    assert_tf("1e-3*s + 1", &[1e-3, 1.0], &[1.0]);
    assert_tf("-s^2", &[-1.0, 0.0, 0.0], &[1.0]);
    // Numbers mix with systems.
    assert_tf("2*(1/(s+1)) + 1", &[1.0, 3.0], &[1.0, 1.0]);
    assert_tf("1/(s+1) - 1", &[-1.0, 0.0], &[1.0, 1.0]);
    assert_tf("2/(s+1)/2", &[1.0], &[1.0, 1.0]);
}

#[test]
fn zpk_with_complex_literals() {
    // python-control 0.10.2: ct.zpk([], [-2+4j,-2-4j], 20) -> 20/(s^2+4s+20)
    assert_tf("zpk([], [-2+4i -2-4i], 20)", &[20.0], &[1.0, 4.0, 20.0]);
    assert_tf("zpk([], [-2+4j, -2-4j], 20)", &[20.0], &[1.0, 4.0, 20.0]);
    // ct.zpk([-1], [-2,-3+1j,-3-1j], 5) -> (5s+5)/(s^3+8s^2+22s+20)
    assert_tf("zpk([-1], [-2 -3+1i -3-1i], 5)", &[5.0, 5.0], &[1.0, 8.0, 22.0, 20.0]);
    // A list may be named first.
    assert_tf("p = [-2+4i -2-4i]; zpk([], p, 20)", &[20.0], &[1.0, 4.0, 20.0]);
    let e = err("zpk([], [-2+4i], 20)");
    assert!(e.message.contains("no conjugate partner"), "{}", e.message);
    assert_eq!(e.column, Some(0));
}

#[test]
fn connections_match_python_control() {
    // ct.series(ct.tf(1,[1,1]), ct.tf(2,[1,3])) -> 2/(s^2+4s+3)
    assert_tf("series(1/(s+1), 2/(s+3))", &[2.0], &[1.0, 4.0, 3.0]);
    // ct.parallel(...) -> (3s+5)/(s^2+4s+3)
    assert_tf("parallel(1/(s+1), 2/(s+3))", &[3.0, 5.0], &[1.0, 4.0, 3.0]);
    // ct.feedback(ct.tf(1,[1,2]), 1, sign=1) -> 1/(s+1)
    assert_tf("feedback(1/(s+2), 1, +1)", &[1.0], &[1.0, 1.0]);
    // Ball and beam, b = 7 (≈ 5g/7), PD with Kp = 1.96/7·7... as python-control:
    // ct.feedback(ct.tf([1.4, 1.96],[1]) * ct.tf(7,[1,0,0]), 1)
    assert_tf(
        "feedback(tf([1.4 1.96], 1) * 7/s^2, 1)",
        &[9.799999999999999, 13.719999999999999],
        &[1.0, 9.799999999999999, 13.719999999999999],
    );
}

#[test]
fn pid_matches_python_control() {
    // s = ct.tf('s'); 10 + 5/s + 0.1*s/(0.01*s+1) -> (20s^2+1005s+500)/(s^2+100s)
    assert_tf("pid(10, 5, 0.1, 0.01)", &[20.0, 1005.0, 500.0], &[1.0, 100.0, 0.0]);
    // 2 + 3/s
    assert_tf("pid(2, 3)", &[2.0, 3.0], &[1.0, 0.0]);
}

#[test]
fn discrete_models() {
    // ct.c2d(ct.tf(1,[1,1]), 0.1, 'zoh') -> 0.09516258196404048/(z - 0.9048374180359595)
    let g = sys("c2d(1/(s+1), 0.1)");
    assert_eq!(g.domain(), Domain::Discrete { ts: 0.1 });
    assert_coeffs(g.num(), &[0.09516258196404048]);
    assert_coeffs(g.den(), &[1.0, -0.9048374180359595]);
    assert_eq!(sys("c2d(1/(s+1), 0.1, 'zoh')"), g);
    assert_eq!(sys("c2d(1/(s+1), 0.1, \"ZOH\")"), g);
    // ct.c2d(ct.tf(2.42,[0.0705,1]), 0.005, 'tustin')
    let g = sys("c2d(2.42/(0.0705*s+1), 0.005, 'tustin')");
    assert_coeffs(g.num(), &[0.08287671232876714, 0.08287671232876714]);
    assert_coeffs(g.den(), &[1.0, -0.9315068493150686]);
    // tf with a sample time, and z = tf('z', Ts).
    let g = sys("tf([1 2], [1 3 2], 0.1)");
    assert_eq!(g.domain(), Domain::Discrete { ts: 0.1 });
    let h = sys("z = tf('z', 0.1); (z+2)/(z^2+3*z+2)");
    assert_eq!(g, h);
    // Numbers take the domain of the discrete system they meet.
    let cl = sys("feedback(c2d(1/(s+1), 0.1), 1)");
    assert_eq!(cl.domain(), Domain::Discrete { ts: 0.1 });
    // Mixing domains is an error that names the fix, pointing at the operator.
    let e = err("c2d(1/(s+1), 0.1) + 1/(s+2)");
    assert_eq!(e.column, Some(18));
    assert!(e.message.contains("discretise the continuous one first"), "{}", e.message);
    assert!(matches!(e.cause.as_deref(), Some(SimError::DomainMismatch { .. })));
    let e = err("c2d(1/(s+1), 0.1, 'foh')");
    assert!(e.message.contains("'zoh' or 'tustin'"));
    assert_eq!(e.column, Some(18));
    let e = err("c2d(1/(s+1), 0.1, zoh)");
    assert!(e.message.contains("put the c2d method in quotes"), "{}", e.message);
}

#[test]
fn assignments_shadow_parameters() {
    let mut env = Env::new();
    env.insert("K".into(), 2.0);
    assert_eq!(num_env("K", &env), 2.0);
    assert_eq!(num_env("K = 3; K", &env), 3.0);
    assert_eq!(num_env("K = 3", &env), 3.0);
    assert_eq!(num_env("a = 2; b = a^2; a + b;", &env), 6.0);
    // MATLAB's s = tf('s') is accepted; other values of s are not.
    assert_eq!(sys("s = tf('s'); 1/(s+1)"), sys("1/(s+1)"));
    assert!(err("s = 2; s").message.contains("Laplace variable"));
    assert!(err("pi = 3").message.contains("constant"));
    assert!(err("tf = 3").message.contains("name of a function"));
    let mut env = Env::new();
    env.insert("s".into(), 5.0);
    env.insert("bad".into(), f64::NAN);
    assert_eq!(eval("s", &env).unwrap(), Value::System(crate::TransferFunction::s()));
    assert!(
        matches!(eval("bad + 1", &env), Err(SimError::Expr(e)) if e.message.contains("not a finite number"))
    );
}

#[test]
fn numbers_and_functions() {
    assert_eq!(num("1 + 2*3 - 4/8"), 6.5);
    assert_eq!(num("2^3^2"), 64.0); // left to right, as in MATLAB
    assert_eq!(num("-2^2"), -4.0);
    assert_eq!(num("2^-1"), 0.5);
    assert_eq!(num("10^(-20/20)"), 0.1);
    assert_eq!(num("sqrt(16) + abs(-1) + ln(exp(2)) + log(1) + log10(1000)"), 10.0);
    assert!(close(num("sin(pi/6) + cos(pi/3) + tan(pi/4)"), 2.0, 1e-15));
    assert!(close(num("asin(1) + acos(1) + atan(1)*4"), 1.5 * std::f64::consts::PI, 1e-15));
    assert!(close(num("atan2(1, -1)"), 0.75 * std::f64::consts::PI, 1e-15));
    assert_eq!(num("min(3, 1, 2) + max(3, 1, 2)"), 4.0);
    assert_eq!(num("abs(3+4i)"), 5.0);
    assert_eq!(num("(2i)^2"), -4.0);
    assert_eq!(num(".5 + 5."), 5.5);
    let e = err("sqrt(-1)");
    assert!(e.message.contains("sqrt(-1) is not defined"), "{}", e.message);
    assert_eq!(e.column, Some(5));
    assert!(err("ln(0)").message.contains("a number > 0"));
    assert!(err("asin(2)").message.contains("between -1 and 1"));
    assert!(err("exp(1000)").message.contains("not a finite number"));
    assert!(err("1/0").message.contains("division by zero"));
    assert!(err("(-8)^(1/3)").message.contains("fractional power"));
    assert!(err("0^-1").message.contains("infinite"));
    assert!(err("2i").message.contains("complex number"));
}

#[test]
fn system_queries() {
    // 2.42/(0.0705 s + 1): DC gain 2.42; bandwidth 1/τ (-3 dB exactly at the pole);
    // python-control 0.10.2: ct.bandwidth(ct.tf(2.42,[0.0705,1])) = 14.150756668241131.
    assert!(close(num("dcgain(2.42/(0.0705*s+1))"), 2.42, 1e-14));
    assert!(close(num("bandwidth(2.42/(0.0705*s+1))"), 14.150756668241131, 1e-9));
    // ct.bandwidth(ct.feedback(10*ct.tf(2.42,[0.0705,1]),1)) = 356.5990680396699
    assert!(close(num("bandwidth(feedback(10*2.42/(0.0705*s+1), 1))"), 356.5990680396699, 1e-9));
    // 16/(s^2+2s+16): ζ = 0.25, ωn = 4. Analytic: %OS = 100·exp(-πζ/√(1-ζ²)) = 44.4344 %,
    // Tp = π/(ωn√(1-ζ²)) = 0.81116 s, peak = 1.444344. python-control 0.10.2
    // ct.step_info(g, T=np.linspace(0,20,200001)): RiseTime 0.3149, SettlingTime 3.5293.
    let g = "16/(s^2+2*s+16)";
    let z: f64 = 0.25;
    let os = 100.0 * (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
    assert!(close(num(&format!("overshoot({g})")), os, 1e-4));
    assert!(close(num(&format!("peak({g})")), 1.0 + os / 100.0, 1e-5));
    let tp = std::f64::consts::PI / (4.0 * (1.0 - z * z).sqrt());
    assert!(close(num(&format!("peak_time({g})")), tp, 1e-3));
    assert!(close(num(&format!("rise_time({g})")), 0.3149, 1e-3));
    assert!(close(num(&format!("settling_time({g})")), 3.5293, 1e-3));
    // First-order lag: rise time τ·ln 9 (analytic).
    assert!(close(num("rise_time(1/(0.5*s+1))"), 0.5 * 9f64.ln(), 1e-3));
    // Margins: python-control 0.10.2 ct.margin(ct.tf(10,[1,6,5,0])):
    // gm = 3 (9.54242509439325 dB) at 2.23606797749979 rad/s, pm = 25.389823263353776° at
    // 1.2270638838477825 rad/s.
    let l = "10/(s*(s+1)*(s+5))";
    assert!(close(num(&format!("gain_margin_db({l})")), 9.54242509439325, 1e-9));
    assert!(close(num(&format!("phase_margin_deg({l})")), 25.389823263353776, 1e-9));
    assert!(close(num(&format!("wpc({l})")), 2.23606797749979, 1e-9));
    assert!(close(num(&format!("wgc({l})")), 1.2270638838477825, 1e-9));
    // ct.margin(ct.tf(10,[1,1,0])): gm = inf, pm = 17.964235916371365 at 3.0842328377167627.
    assert!(close(num("phase_margin_deg(10/(s*(s+1)))"), 17.964235916371365, 1e-9));
    assert!(close(num("wgc(10/(s*(s+1)))"), 3.0842328377167627, 1e-9));
    let e = err("gain_margin_db(10/(s*(s+1)))");
    assert!(e.message.contains("gain margin is infinite"), "{}", e.message);
    assert!(err("wpc(10/(s*(s+1)))").message.contains("never crosses -180°"));
    assert!(err("phase_margin_deg(0.5/(s+1))").message.contains("never crosses 1 (0 dB)"));
    // Point evaluations: G(j10) for 2.42/(0.0705 s+1), numpy: |G| = 1.9778841010726418,
    // 5.924016789315116 dB, -35.18383662124626°.
    assert!(close(num("mag_at(2.42/(0.0705*s+1), 10)"), 1.9778841010726418, 1e-12));
    assert!(close(num("mag_db_at(2.42/(0.0705*s+1), 10)"), 5.924016789315116, 1e-12));
    assert!(close(num("phase_at(2.42/(0.0705*s+1), 10)"), -35.18383662124626, 1e-10));
    // The phase is continuous from low frequency, as on a Bode plot: 1/(s+1)^4 at 10 rad/s is
    // -4·atan(10) = -337.1576°, not the principal value +22.84°.
    assert!(close(num("phase_at(1/(s+1)^4, 10)"), -4.0 * 10f64.atan().to_degrees(), 1e-10));
    assert!(close(num("phase_at(1/s^3, 1)"), -270.0, 1e-12));
    assert_eq!(num("pole_real_max(1/((s+1)*(s+3)))"), -1.0);
    assert!(err("pole_real_max(5)").message.contains("no poles"));
}

#[test]
fn queries_that_do_not_exist_say_why() {
    let e = err("settling_time(1/(s-1))");
    assert!(e.message.contains("unstable"), "{}", e.message);
    assert_eq!(e.column, Some(0));
    assert!(err("overshoot(1/s)").message.contains("marginally stable"));
    assert!(err("overshoot(1/((s^2+4)*(s+2)))").message.contains("marginally stable"));
    assert!(err("overshoot(1/s^2)").message.contains("unstable"));
    let e = err("dcgain(1/s)");
    assert!(
        e.message.contains("DC gain is infinite") && e.message.contains("s = 0"),
        "{}",
        e.message
    );
    assert!(err("dcgain(tf(1, [1 -1], 0.1))").message.contains("z = 1"));
    assert!(err("bandwidth(1/s)").message.contains("DC gain is infinite"));
    assert!(err("bandwidth(s/(s+1))").message.contains("DC gain is 0"));
    assert!(err("mag_at(1/s, 0)").message.contains("infinite"));
    assert!(err("mag_db_at(s/(s+1), 0)").message.contains("minus infinity"));
    // An improper model: the step response cannot be computed, and the error says so.
    let e = err("rise_time(s^2/(s+1))");
    assert!(e.message.contains("improper"), "{}", e.message);
    assert!(matches!(e.cause.as_deref(), Some(SimError::Improper { .. })));
    // dcgain of a pole-zero cancellation at the origin is the limit (python-control #640).
    assert_eq!(num("dcgain(s/(s*(s+1)))"), 1.0);
}

#[test]
fn design_helpers() {
    // Analytic: ζ = -ln(0.1)/√(π² + ln²(0.1)) = 0.5911550337988976.
    let l = 0.1f64.ln();
    let zeta = -l / (std::f64::consts::PI.powi(2) + l * l).sqrt();
    assert!(close(num("zeta_from_os(10)"), zeta, 1e-14));
    assert!(close(num("wn_from_tp(0.1, 0.6)"), std::f64::consts::PI / (0.1 * 0.8), 1e-14));
    assert!(close(num("wn_from_ts(0.5, 0.8)"), 10.0, 1e-14));
    // PI for K/(τs+1): kp = (2ζωnτ − 1)/K, ki = ωn²τ/K.
    assert!(close(num("pi_kp(2, 0.5, 0.7, 10)"), (2.0 * 0.7 * 10.0 * 0.5 - 1.0) / 2.0, 1e-14));
    assert!(close(num("pi_ki(2, 0.5, 0.7, 10)"), 100.0 * 0.5 / 2.0, 1e-14));
    // PD for b/s²: kp = ωn²/b, kd = 2ζωn/b; the ball and beam with b = 7, ζ = 0.7, ωn = 2.
    assert!(close(num("pd_kp(7, 0.7, 2)"), 4.0 / 7.0, 1e-14));
    assert!(close(num("pd_kd(7, 0.7, 2)"), 2.8 / 7.0, 1e-14));
    // The designed loop has the requested poles.
    let g = sys(
        "b = 7; zeta = 0.7; wn = 2; feedback((pd_kp(b, zeta, wn) + pd_kd(b, zeta, wn)*s)*b/s^2, 1)",
    );
    assert_coeffs(g.den(), &[1.0, 2.8, 4.0]);
    assert!(err("zeta_from_os(150)").message.contains("between 0 and 100"));
}

#[test]
fn arity_and_type_errors_name_the_function_and_show_an_example() {
    let e = err("feedback(1, 2, 3, 4)");
    assert_eq!(
        e.message,
        "feedback takes 1 to 3 arguments, feedback(G[, H[, sign]]), but was given 4; e.g. feedback(G, 1/(0.05*s+1))"
    );
    assert_eq!(e.column, Some(0));
    let e = err("sqrt()");
    assert!(e.message.starts_with("sqrt takes 1 argument, sqrt(x), but was given 0"));
    let e = err("mag_at(1/(s+1), 1/(s+2))");
    assert_eq!(e.column, Some(16));
    assert!(
        e.message.starts_with("`w` (argument 2 of mag_at) must be a number, but it is a system"),
        "{}",
        e.message
    );
    assert!(e.message.contains("e.g. mag_at(G, 10)"));
    let e = err("tf([1 s], [1 1])");
    assert!(e.message.contains("entries of a list must be numbers"));
    assert_eq!(e.column, Some(6));
    let e = err("tf([1 2i], [1 1])");
    assert!(e.message.contains("coefficients must be real"));
    let e = err("[1 2] + 1");
    assert!(e.message.contains("only an argument of tf or zpk"));
    assert!(err("s^0.5").message.contains("whole number"));
    assert!(err("2^s").message.contains("exponent must be a number"));
    assert!(err("s^100").message.contains("too large"));
    assert!(err("((s+1)^60)^2").message.contains("the limit is 100"));
    assert!(err("'zoh' + 1").message.contains("text in quotes"));
    assert!(err("tf('q')").message.contains("tf('q') is not defined"));
    assert!(err("tf('z')").message.contains("needs a sample time"));
    assert!(err("G = 1/(s+1); G(2)").message.contains("not a function"));
    assert!(err("feedback").message.contains("is a function"));
    assert!(err("s(1)").message.contains("Laplace variable"));
}

#[test]
fn unknown_names_suggest_the_closest() {
    let e = err("feedbak(1/(s+1))");
    assert_eq!(e.message, "unknown function `feedbak`; did you mean `feedback`?");
    let mut env = Env::new();
    env.insert("Kp".into(), 1.0);
    let Err(SimError::Expr(e)) = eval("Kpp/(s+1)", &env) else { panic!() };
    assert_eq!(e.message, "unknown name `Kpp`; did you mean `Kp`?");
    assert_eq!(e.column, Some(0));
    let e = err("G = 1/(s+1); feedback(GG, 1)");
    assert!(e.message.contains("did you mean `G`?"), "{}", e.message);
    assert_eq!(e.column, Some(22));
    assert!(err("2*j").message.contains("2j"));
    assert!(err("e^2").message.contains("exp(1)"));
    assert!(err("step(1/(s+1))").message.contains("type the system itself"));
    assert!(err("qqqqqq").message.contains("define it first"));
}

#[test]
fn display_and_caret_rendering() {
    let src = "G = (s+1";
    let e = err(src);
    assert_eq!(
        e.to_string(),
        "at column 9: expected `)` to close the `(` at column 5, found the end of the input"
    );
    assert_eq!(
        e.render(src),
        "G = (s+1\n        ^ expected `)` to close the `(` at column 5, found the end of the input"
    );
    let src = "1 + * 2";
    assert_eq!(
        err(src).render(src),
        "1 + * 2\n    ^ expected a number, a name, `(` or `[`, found `*` (an operator needs a value on each side)"
    );
    // SimError's Display is the same one line.
    let Err(e) = eval("feedbak(1)", &Env::new()) else { panic!() };
    assert_eq!(e.to_string(), "at column 1: unknown function `feedbak`; did you mean `feedback`?");
    // Multi-line input shows the offending line.
    let src = "G = 1/(s+1);\nH = 2*GG";
    assert_eq!(
        err(src).render(src),
        "line 2: H = 2*GG\n              ^ unknown name `GG`; did you mean `G`?"
    );
    // Non-ASCII characters count as one column each.
    let src = "2·s";
    assert_eq!(
        err(src).render(src),
        "2·s\n ^ unexpected character `·` (use * to multiply, e.g. 2*s)"
    );
    let none = ExprError { message: "m".into(), column: None, cause: None };
    assert_eq!(none.render("x"), "m");
    assert_eq!(none.to_string(), "m");
}

#[test]
fn functions_table_is_complete() {
    // Every listed function is implemented: calling it with its example gives a value or an
    // evaluation error other than "not implemented".
    let mut env = Env::new();
    env.insert("G".into(), 1.0);
    env.insert("C".into(), 1.0);
    env.insert("H".into(), 1.0);
    for f in FUNCTIONS {
        let src = format!("G = 2.42/(0.0705*s+1); C = 1; H = 1/(s+2); {}", f.example);
        match eval(&src, &env) {
            Ok(_) => {}
            Err(e) => assert!(!e.to_string().contains("not implemented"), "{}: {e}", f.name),
        }
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let deep = format!("{}s{}", "(".repeat(10_000), ")".repeat(10_000));
    assert!(err(&deep).message.contains("too long") || err(&deep).message.contains("too deeply"));
    let ok = format!("{}s{}", "(".repeat(MAX_DEPTH - 2), ")".repeat(MAX_DEPTH - 2));
    assert_eq!(sys(&ok), crate::TransferFunction::s());
    let calls = format!("{}1{}", "abs(".repeat(MAX_DEPTH - 2), ")".repeat(MAX_DEPTH - 2));
    assert_eq!(num(&calls), 1.0);
    let lists = format!("{}1{}", "[".repeat(300), "]".repeat(300));
    assert!(err(&lists).message.contains("too deeply"));
}

/// Well-formed expressions built from the grammar.
fn arb_expr() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        (0.0f64..100.0).prop_map(|v| format!("{v}")),
        Just("s".to_owned()),
        Just("pi".to_owned()),
        Just("K".to_owned()),
        Just("tf([1 2], [1 3 2])".to_owned()),
        Just("zpk([], [-1+2i -1-2i], 5)".to_owned()),
        Just("c2d(1/(s+1), 0.1)".to_owned()),
        (1i32..5).prop_map(|n| format!("{n}j")),
    ];
    leaf.prop_recursive(6, 48, 3, |inner| {
        prop_oneof![
            (inner.clone(), prop_oneof![Just("+"), Just("-"), Just("*"), Just("/")], inner.clone())
                .prop_map(|(a, op, b)| format!("({a}) {op} ({b})")),
            (inner.clone(), -3i32..4).prop_map(|(a, n)| format!("({a})^{n}")),
            inner.clone().prop_map(|a| format!("-({a})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("feedback({a}, {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("series({a}, {b})")),
            inner.clone().prop_map(|a| format!("dcgain({a})")),
            inner.clone().prop_map(|a| format!("overshoot({a})")),
            inner.clone().prop_map(|a| format!("phase_margin_deg({a})")),
            inner.clone().prop_map(|a| format!("bandwidth({a})")),
            (inner.clone(), 0.0f64..10.0).prop_map(|(a, w)| format!("phase_at({a}, {w})")),
            inner.clone().prop_map(|a| format!("c2d({a}, 0.05, 'tustin')")),
            inner.clone().prop_map(|a| format!("sqrt({a})")),
            (inner.clone(), inner).prop_map(|(a, b)| format!("tf([{a} 1], [1 {b}])")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(7), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(src in any::<String>()) {
        let _ = eval(&src, &Env::new());
    }

    #[test]
    fn token_soup_never_panics(src in "[-+*/^()\\[\\],; 0-9.eijsKz'=a-f_]{0,80}") {
        let env: Env = [("K".to_owned(), 2.0)].into_iter().collect();
        if let Err(SimError::Expr(e)) = eval(&src, &env) {
            // Every error points inside (or just past) the input, and renders.
            prop_assert!(e.column.is_none_or(|c| c <= src.chars().count()));
            let _ = e.render(&src);
        }
    }

    #[test]
    fn generated_expressions_evaluate_or_fail_cleanly(src in arb_expr()) {
        let env: Env = [("K".to_owned(), 2.0)].into_iter().collect();
        match eval(&src, &env) {
            Ok(Value::Number(v)) => prop_assert!(v.is_finite()),
            Ok(Value::System(g)) => prop_assert!(g.num().iter().chain(g.den()).all(|c| c.is_finite())),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn print_then_parse_round_trips(src in arb_expr()) {
        let p = parse(&src).unwrap();
        let printed = p.to_string();
        let again = parse(&printed).unwrap();
        prop_assert_eq!(again.to_string(), printed);
        // And the printed form means the same thing.
        let env: Env = [("K".to_owned(), 2.0)].into_iter().collect();
        let a = eval(&src, &env).ok();
        let b = eval_program(&again, &env).ok();
        prop_assert_eq!(a, b);
    }
}

/// The student reference documents every function and its examples all evaluate.
#[test]
fn reference_document_is_in_step_with_the_language() {
    let doc = include_str!("../../../../docs/expression-language.md");
    for f in FUNCTIONS {
        assert!(
            doc.contains(&format!("`{}(", f.name)),
            "docs/expression-language.md misses {}",
            f.name
        );
    }
    let block = doc.split("```loopbook").nth(1).and_then(|b| b.split("```").next()).unwrap();
    let mut n = 0;
    for line in block.lines().map(str::trim).filter(|l| !l.is_empty()) {
        assert!(eval(line, &Env::new()).is_ok(), "{line}: {:?}", eval(line, &Env::new()));
        n += 1;
    }
    assert!(n >= 10);
    // The messages quoted in the table are the real ones.
    for (src, msg) in [
        (
            "2s+1",
            "expected an operator before the name `s`: write `*` for a product, e.g. 2*s or (s+1)*(s+2)",
        ),
        (
            "G = 1/(s+1); c2d(G, 0.1, zoh)",
            "unknown name `zoh`: put the c2d method in quotes, e.g. c2d(G, 0.01, 'tustin')",
        ),
        (
            "zpk([], [-2+4i], 20)",
            "the complex pole -2+4i has no conjugate partner: add -2-4i too so the model has real coefficients",
        ),
        (
            "G = 1/(s+1); mag_at(G, 1/(s+2))",
            "`w` (argument 2 of mag_at) must be a number, but it is a system; mag_at takes mag_at(G, w), e.g. mag_at(G, 10)",
        ),
    ] {
        assert_eq!(err(src).message, msg);
        assert!(doc.contains(msg), "the doc quotes: {msg}");
    }
}
