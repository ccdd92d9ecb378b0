//! Block models of nonlinear and sampled-data systems, and their simulation: sources,
//! continuous LTI blocks, the DC motor from its physical parameters with friction that sticks
//! and slips, static nonlinearities (saturation, dead zone, quantiser, PWM), the firmware's
//! discrete PID and sampled noisy sensors held between samples, and equations written by hand.
//! The format is documented in `docs/models.md`.
//!
//! The simulation integrates all continuous states together with [`crate::ode::Dopri5`] (or
//! fixed-step RK4), lands exactly on every output time and every sample instant of a discrete
//! block, where the held outputs change, and stops at the events of the nonlinear blocks: a
//! motor that stops or breaks loose switches its friction mode there, and a saturation or a
//! dead zone that switches is located instead of stepped over.

mod spec;

pub use spec::{Block, FrictionSpec, ModelSpec, Num, Settings};

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector, RowDVector};

use crate::control::{Pid, PidConfig};
use crate::error::{Result, SimError};
use crate::expr::{Env, Program, eval, eval_program, parse};
use crate::noise::Noise;
use crate::nonlinear::{Friction, Motion};
use crate::ode::{Crossing, Dopri5, Dopri5Options, Events, Integrator, Reached, Rk4};

/// What a simulation returns: the output times and every named signal at them.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Output times, s.
    pub t: Vec<f64>,
    /// Each signal by name, one value per output time.
    pub signals: BTreeMap<String, Vec<f64>>,
}

fn err(m: String) -> SimError {
    SimError::InvalidArgument(m)
}

/// A time function of a source block.
#[derive(Debug, Clone)]
enum Source {
    Step { initial: f64, final_value: f64, at: f64 },
    Sine { amplitude: f64, omega: f64, offset: f64, phase: f64 },
    Constant(f64),
    Ramp { slope: f64, start: f64, at: f64 },
    Square { amplitude: f64, period: f64, width: f64, delay: f64, low: f64 },
}

impl Source {
    fn at(&self, t: f64) -> f64 {
        match *self {
            Source::Step { initial, final_value, at } => {
                if t < at {
                    initial
                } else {
                    final_value
                }
            }
            Source::Sine { amplitude, omega, offset, phase } => {
                offset + amplitude * (omega * t + phase).sin()
            }
            Source::Constant(v) => v,
            Source::Ramp { slope, start, at } => start + slope * (t - at).max(0.0),
            Source::Square { amplitude, period, width, delay, low } => {
                if t < delay {
                    low
                } else {
                    let phase = (t - delay).rem_euclid(period);
                    if phase < width { low + amplitude } else { low }
                }
            }
        }
    }

    /// The jumps of a discontinuous source up to `t_end`, where the integration should land.
    fn jumps(&self, t_end: f64) -> Vec<f64> {
        match *self {
            Source::Step { at, .. } => vec![at],
            Source::Square { period, width, delay, .. } => {
                let mut out = Vec::new();
                let mut k = 0u64;
                while out.len() < 2_000_000 {
                    let start = delay + k as f64 * period;
                    if start > t_end {
                        break;
                    }
                    out.push(start);
                    out.push(start + width);
                    k += 1;
                }
                out
            }
            Source::Ramp { at, .. } => vec![at],
            _ => Vec::new(),
        }
    }
}

#[derive(Debug, Clone)]
struct MotorBlock {
    input: usize,
    /// The first of its three states: i, ω, θ.
    state: usize,
    r: f64,
    l: f64,
    ke: f64,
    kt: f64,
    j: f64,
    b: f64,
    friction: Option<Friction>,
    /// Index into the motion modes.
    mode: usize,
}

#[derive(Debug, Clone)]
enum Node {
    Source(Source),
    Sum(Vec<(usize, f64)>),
    Gain(usize, f64),
    Tf {
        input: usize,
        state: usize,
        a: DMatrix<f64>,
        b: DVector<f64>,
        c: RowDVector<f64>,
        d: f64,
    },
    Saturation {
        input: usize,
        min: f64,
        max: f64,
    },
    DeadZone {
        input: usize,
        lower: f64,
        upper: f64,
    },
    Quantizer {
        input: usize,
        step: f64,
    },
    Pwm {
        input: usize,
        step: f64,
        supply: f64,
    },
    Pid {
        input: usize,
        hold: usize,
        dt: f64,
    },
    Sensor {
        input: usize,
        hold: usize,
        dt: f64,
        sd: f64,
    },
    Motor(MotorBlock),
    Ode {
        inputs: Vec<(String, usize)>,
        state: usize,
        names: Vec<String>,
        programs: Vec<Program>,
        /// The variables the derivatives read (the parameters, `t`, the states, the inputs),
        /// built once and updated in place at each evaluation: the right-hand side runs some
        /// ten times per step, and a map built afresh each time would allocate every name.
        env: std::cell::RefCell<Env>,
        /// The derivatives compiled to slots (`NumericProgram`), when every one is a real
        /// expression of the variables; the slots are the parameters in `env`'s order, `t`,
        /// the states and the inputs.
        fast: Option<(Vec<crate::expr::NumericProgram>, std::cell::RefCell<Vec<f64>>)>,
    },
}

#[derive(Debug, Clone, Copy)]
enum EventRef {
    /// A motor's friction mode.
    Motor(usize),
    /// A kink of a static nonlinearity: the input of the node minus a level.
    Kink { input: usize, level: f64 },
}

/// The state of a discrete block, by its hold.
#[derive(Debug, Clone)]
enum Discrete {
    Pid(Pid),
    Noise(Noise),
}

/// The signals a node's output depends on at the same instant (direct feedthrough).
fn feedthrough(n: &Node) -> Vec<usize> {
    match n {
        Node::Sum(t) => t.iter().map(|(s, _)| *s).collect(),
        Node::Gain(i, _)
        | Node::Saturation { input: i, .. }
        | Node::DeadZone { input: i, .. }
        | Node::Quantizer { input: i, .. }
        | Node::Pwm { input: i, .. } => vec![*i],
        Node::Tf { input, d, .. } if *d != 0.0 => vec![*input],
        _ => Vec::new(),
    }
}

/// A model compiled for simulation.
#[derive(Debug, Clone)]
struct Compiled {
    /// The discrete blocks' states, by hold.
    discrete: Vec<Discrete>,
    /// Each node's output signal(s): (node, first signal).
    nodes: Vec<(Node, usize)>,
    /// The order in which outputs are computed.
    order: Vec<usize>,
    signal_names: Vec<String>,
    x0: Vec<f64>,
    holds: usize,
    motors: usize,
    events: Vec<EventRef>,
}

fn num(params: &Env, v: &Num, what: &str) -> Result<f64> {
    let x = match v {
        Num::Value(x) => *x,
        Num::Expr(src) => eval(src, params)
            .map_err(|e| err(format!("{what}: {e}")))?
            .as_number()
            .ok_or_else(|| err(format!("{what} must be a number, not a system")))?,
    };
    if x.is_finite() { Ok(x) } else { Err(err(format!("{what} is not a finite number ({x})"))) }
}

fn opt(params: &Env, v: &Option<Num>, what: &str, default: f64) -> Result<f64> {
    v.as_ref().map_or(Ok(default), |n| num(params, n, what))
}

fn positive(x: f64, what: &str) -> Result<f64> {
    if x > 0.0 {
        Ok(x)
    } else {
        Err(err(format!("{what} must be positive, not {}", crate::fmt::num(x))))
    }
}

impl Compiled {
    fn new(spec: &ModelSpec) -> Result<Compiled> {
        let params: Env = spec.params.clone();
        // Signal names first: each block's outputs.
        let mut signal_names: Vec<String> = Vec::new();
        let mut first_signal = Vec::new();
        for b in &spec.blocks {
            let name = b.name();
            if name.is_empty() || name.contains(char::is_whitespace) || name.starts_with('-') {
                return Err(err(format!(
                    "a block needs a name without spaces that does not start with `-`, not `{name}`"
                )));
            }
            first_signal.push(signal_names.len());
            signal_names.push(name.to_string());
            match b {
                Block::DcMotor { .. } => {
                    signal_names.push(format!("{name}.theta"));
                    signal_names.push(format!("{name}.i"));
                }
                Block::Ode { states, .. } => {
                    signal_names.extend(states.iter().map(|s| format!("{name}.{s}")))
                }
                _ => {}
            }
        }
        let mut seen = std::collections::BTreeSet::new();
        for n in &signal_names {
            if !seen.insert(n.as_str()) {
                return Err(err(format!(
                    "two blocks give the signal `{n}`: every name must be unique"
                )));
            }
        }
        let find = |block: &str, input: &str| -> Result<usize> {
            signal_names.iter().position(|s| s == input).ok_or_else(|| {
                err(format!("block `{block}` reads `{input}`, but no block gives that signal"))
            })
        };
        let mut nodes = Vec::new();
        let mut n_states = 0usize;
        let mut x0 = Vec::new();
        let mut holds = 0usize;
        let mut discrete = Vec::new();
        let mut motors = 0usize;
        let mut events = Vec::new();
        for (b, &sig) in spec.blocks.iter().zip(&first_signal) {
            let name = b.name();
            let w = |field: &str| format!("block `{name}`: `{field}`");
            let node = match b {
                Block::Step { initial, final_value, at, .. } => Node::Source(Source::Step {
                    initial: opt(&params, initial, &w("initial"), 0.0)?,
                    final_value: num(&params, final_value, &w("final"))?,
                    at: opt(&params, at, &w("at"), 0.0)?,
                }),
                Block::Sine { amplitude, omega, offset, phase, .. } => Node::Source(Source::Sine {
                    amplitude: num(&params, amplitude, &w("amplitude"))?,
                    omega: num(&params, omega, &w("omega"))?,
                    offset: opt(&params, offset, &w("offset"), 0.0)?,
                    phase: opt(&params, phase, &w("phase"), 0.0)?,
                }),
                Block::Constant { value, .. } => {
                    Node::Source(Source::Constant(num(&params, value, &w("value"))?))
                }
                Block::Ramp { slope, start, at, .. } => Node::Source(Source::Ramp {
                    slope: num(&params, slope, &w("slope"))?,
                    start: opt(&params, start, &w("start"), 0.0)?,
                    at: opt(&params, at, &w("at"), 0.0)?,
                }),
                Block::Square { amplitude, period, width, delay, low, .. } => {
                    let period = positive(num(&params, period, &w("period"))?, &w("period"))?;
                    let width = num(&params, width, &w("width"))?;
                    if !(0.0..=period).contains(&width) {
                        return Err(err(format!(
                            "{} must lie between 0 and the period",
                            w("width")
                        )));
                    }
                    Node::Source(Source::Square {
                        amplitude: num(&params, amplitude, &w("amplitude"))?,
                        period,
                        width,
                        delay: opt(&params, delay, &w("delay"), 0.0)?,
                        low: opt(&params, low, &w("low"), 0.0)?,
                    })
                }
                Block::Sum { inputs, .. } => {
                    if inputs.is_empty() {
                        return Err(err(format!("block `{name}`: a sum needs `inputs`")));
                    }
                    let mut terms = Vec::new();
                    for i in inputs {
                        let (sign, n) = match i.strip_prefix('-') {
                            Some(rest) => (-1.0, rest),
                            None => (1.0, i.strip_prefix('+').unwrap_or(i)),
                        };
                        terms.push((find(name, n.trim())?, sign));
                    }
                    Node::Sum(terms)
                }
                Block::Gain { input, k, .. } => {
                    Node::Gain(find(name, input)?, num(&params, k, &w("k"))?)
                }
                Block::Tf { input, expr, .. } => {
                    let g = eval(expr, &params)
                        .map_err(|e| err(format!("{}: {e}", w("expr"))))?
                        .to_system()?;
                    if g.domain() != crate::lti::Domain::Continuous {
                        return Err(err(format!(
                            "block `{name}`: a `tf` block takes a continuous transfer function; sample it with a `pid` or `sensor` block instead"
                        )));
                    }
                    let ss = g.to_ss().map_err(|e| err(format!("block `{name}`: {e}")))?;
                    let n = ss.a.nrows();
                    let node = Node::Tf {
                        input: find(name, input)?,
                        state: n_states,
                        a: ss.a,
                        b: ss.b,
                        c: ss.c,
                        d: ss.d,
                    };
                    n_states += n;
                    x0.extend(std::iter::repeat_n(0.0, n));
                    node
                }
                Block::Saturation { input, min, max, .. } => {
                    let (min, max) = (num(&params, min, &w("min"))?, num(&params, max, &w("max"))?);
                    if min >= max {
                        return Err(err(format!("block `{name}`: `min` must be below `max`")));
                    }
                    let input = find(name, input)?;
                    events.push(EventRef::Kink { input, level: min });
                    events.push(EventRef::Kink { input, level: max });
                    Node::Saturation { input, min, max }
                }
                Block::DeadZone { input, lower, upper, .. } => {
                    let (lower, upper) =
                        (num(&params, lower, &w("lower"))?, num(&params, upper, &w("upper"))?);
                    if lower > upper {
                        return Err(err(format!(
                            "block `{name}`: `lower` must not be above `upper`"
                        )));
                    }
                    let input = find(name, input)?;
                    events.push(EventRef::Kink { input, level: lower });
                    events.push(EventRef::Kink { input, level: upper });
                    Node::DeadZone { input, lower, upper }
                }
                Block::Quantizer { input, step, .. } => Node::Quantizer {
                    input: find(name, input)?,
                    step: positive(num(&params, step, &w("step"))?, &w("step"))?,
                },
                Block::Pwm { input, bits, supply, .. } => {
                    if !(1..=24).contains(bits) {
                        return Err(err(format!(
                            "block `{name}`: `bits` must be 1 to 24, not {bits}"
                        )));
                    }
                    let supply = positive(num(&params, supply, &w("supply"))?, &w("supply"))?;
                    let levels = f64::from((1u32 << bits) - 1);
                    Node::Pwm { input: find(name, input)?, step: supply / levels, supply }
                }
                Block::Pid { input, kp, ki, kd, tf, dt, u_min, u_max, .. } => {
                    let dt = positive(num(&params, dt, &w("dt"))?, &w("dt"))?;
                    let cfg = PidConfig {
                        kp: num(&params, kp, &w("kp"))?,
                        ki: opt(&params, ki, &w("ki"), 0.0)?,
                        kd: opt(&params, kd, &w("kd"), 0.0)?,
                        tf: opt(&params, tf, &w("tf"), 0.0)?,
                        ts: dt,
                        u_min: u_min
                            .as_ref()
                            .map_or(Ok(f64::NEG_INFINITY), |n| num(&params, n, &w("u_min")))?,
                        u_max: u_max
                            .as_ref()
                            .map_or(Ok(f64::INFINITY), |n| num(&params, n, &w("u_max")))?,
                    };
                    let pid = Pid::new(cfg).map_err(|e| err(format!("block `{name}`: {e}")))?;
                    holds += 1;
                    discrete.push(Discrete::Pid(pid));
                    Node::Pid { input: find(name, input)?, hold: holds - 1, dt }
                }
                Block::Sensor { input, dt, sd, seed, .. } => {
                    let dt = positive(num(&params, dt, &w("dt"))?, &w("dt"))?;
                    let sd = opt(&params, sd, &w("sd"), 0.0)?;
                    if sd < 0.0 {
                        return Err(err(format!("{} cannot be negative", w("sd"))));
                    }
                    holds += 1;
                    discrete.push(Discrete::Noise(Noise::new(seed.unwrap_or(0))));
                    Node::Sensor { input: find(name, input)?, hold: holds - 1, dt, sd }
                }
                Block::DcMotor { input, r, l, ke, kt, j, b, friction, .. } => {
                    let ke_v = positive(num(&params, ke, &w("ke"))?, &w("ke"))?;
                    let m = MotorBlock {
                        input: find(name, input)?,
                        state: n_states,
                        r: positive(num(&params, r, &w("r"))?, &w("r"))?,
                        l: positive(num(&params, l, &w("l"))?, &w("l"))?,
                        ke: ke_v,
                        kt: positive(opt(&params, kt, &w("kt"), ke_v)?, &w("kt"))?,
                        j: positive(num(&params, j, &w("j"))?, &w("j"))?,
                        b: opt(&params, b, &w("b"), 0.0)?,
                        friction: match friction {
                            None => None,
                            Some(f) => {
                                let coulomb =
                                    opt(&params, &f.coulomb, &w("friction.coulomb"), 0.0)?;
                                let stiction =
                                    opt(&params, &f.stiction, &w("friction.stiction"), coulomb)?;
                                let stribeck_speed = match &f.stribeck_speed {
                                    None => None,
                                    Some(v) => Some(positive(
                                        num(&params, v, &w("friction.stribeck_speed"))?,
                                        &w("friction.stribeck_speed"),
                                    )?),
                                };
                                if coulomb < 0.0 || stiction < coulomb {
                                    return Err(err(format!(
                                        "block `{name}`: the friction needs 0 ≤ coulomb ≤ stiction"
                                    )));
                                }
                                (stiction > 0.0).then_some(Friction {
                                    coulomb,
                                    stiction,
                                    viscous: 0.0,
                                    stribeck_speed,
                                })
                            }
                        },
                        mode: motors,
                    };
                    if m.b < 0.0 {
                        return Err(err(format!("{} cannot be negative", w("b"))));
                    }
                    if m.friction.is_some() {
                        events.push(EventRef::Motor(nodes.len()));
                    }
                    motors += 1;
                    n_states += 3;
                    x0.extend([0.0, 0.0, 0.0]);
                    Node::Motor(m)
                }
                Block::Ode { states, initial, derivatives, inputs, .. } => {
                    if states.is_empty()
                        || states.len() != initial.len()
                        || states.len() != derivatives.len()
                    {
                        return Err(err(format!(
                            "block `{name}`: `states`, `initial` and `derivatives` need one entry per state"
                        )));
                    }
                    for s in states {
                        if crate::expr::reserved(s).is_some() || s == "t" || params.contains_key(s)
                        {
                            return Err(err(format!(
                                "block `{name}`: the state name `{s}` is taken (a built-in, `t` or a parameter)"
                            )));
                        }
                    }
                    let mut programs = Vec::new();
                    for (k, d) in derivatives.iter().enumerate() {
                        programs.push(parse(d).map_err(|e| {
                            err(format!("block `{name}`, derivative {}: {}", k + 1, e.render(d)))
                        })?);
                    }
                    for v in initial {
                        x0.push(num(&params, v, &w("initial"))?);
                    }
                    let ins = inputs
                        .iter()
                        .map(|i| Ok((i.clone(), find(name, i)?)))
                        .collect::<Result<Vec<_>>>()?;
                    let mut env = params.clone();
                    env.insert("t".into(), 0.0);
                    for n in states.iter().chain(inputs.iter()) {
                        env.insert(n.clone(), 0.0);
                    }
                    let mut slot_names: Vec<&str> = params.keys().map(String::as_str).collect();
                    slot_names.push("t");
                    slot_names.extend(states.iter().map(String::as_str));
                    slot_names.extend(inputs.iter().map(String::as_str));
                    let compiled: Option<Vec<crate::expr::NumericProgram>> = programs
                        .iter()
                        .map(|p| crate::expr::NumericProgram::compile(p, &slot_names))
                        .collect();
                    let mut slots: Vec<f64> = params.values().copied().collect();
                    slots.resize(slot_names.len(), 0.0);
                    let fast = compiled.map(|c| (c, std::cell::RefCell::new(slots)));
                    let node = Node::Ode {
                        inputs: ins,
                        state: n_states,
                        names: states.clone(),
                        programs,
                        env: std::cell::RefCell::new(env),
                        fast,
                    };
                    n_states += states.len();
                    node
                }
            };
            nodes.push((node, sig));
        }
        let order = Self::order(&nodes, &signal_names)?;
        Ok(Compiled { discrete, nodes, order, signal_names, x0, holds, motors, events })
    }

    /// The order of the nodes' outputs: a node whose output depends on an input at the same
    /// instant (direct feedthrough) comes after the node of that input.
    fn order(nodes: &[(Node, usize)], names: &[String]) -> Result<Vec<usize>> {
        let producer = |signal: usize| nodes.iter().rposition(|(_, s)| *s <= signal);
        let deps = feedthrough;
        let mut state = vec![0u8; nodes.len()]; // 0 new, 1 visiting, 2 done
        let mut order = Vec::with_capacity(nodes.len());
        fn visit(
            k: usize,
            nodes: &[(Node, usize)],
            names: &[String],
            state: &mut [u8],
            order: &mut Vec<usize>,
            deps: &dyn Fn(&Node) -> Vec<usize>,
            producer: &dyn Fn(usize) -> Option<usize>,
        ) -> Result<()> {
            match state.get(k) {
                Some(2) => return Ok(()),
                Some(1) => {
                    let name =
                        nodes.get(k).and_then(|(_, s)| names.get(*s)).cloned().unwrap_or_default();
                    return Err(err(format!(
                        "the signal `{name}` depends on itself at the same instant (an algebraic loop): put a dynamic block (a strictly proper `tf`, a motor, a `pid` or a `sensor`) in the loop"
                    )));
                }
                _ => {}
            }
            if let Some(s) = state.get_mut(k) {
                *s = 1;
            }
            if let Some((n, _)) = nodes.get(k) {
                for sig in deps(n) {
                    if let Some(p) = producer(sig) {
                        visit(p, nodes, names, state, order, deps, producer)?;
                    }
                }
            }
            if let Some(s) = state.get_mut(k) {
                *s = 2;
            }
            order.push(k);
            Ok(())
        }
        for k in 0..nodes.len() {
            visit(k, nodes, names, &mut state, &mut order, &deps, &producer)?;
        }
        Ok(order)
    }

    /// The order of the discrete updates at one instant: a block whose input depends (through
    /// blocks with direct feedthrough) on another discrete block's output updates after it (a
    /// sensor before the controller that reads it). A cycle keeps the blocks' order.
    fn discrete_order(&self) -> Vec<usize> {
        let producer = |signal: usize| self.nodes.iter().rposition(|(_, s)| *s <= signal);
        let feeds = feedthrough;
        let disc: Vec<usize> = (0..self.nodes.len())
            .filter(|&k| {
                matches!(self.nodes.get(k), Some((Node::Pid { .. } | Node::Sensor { .. }, _)))
            })
            .collect();
        // For each discrete block, the discrete blocks upstream of its input.
        let upstream = |k: usize| -> Vec<usize> {
            let input = match self.nodes.get(k) {
                Some((Node::Pid { input, .. } | Node::Sensor { input, .. }, _)) => *input,
                _ => return Vec::new(),
            };
            let mut out = Vec::new();
            let mut stack = vec![input];
            let mut seen = std::collections::BTreeSet::new();
            while let Some(sig) = stack.pop() {
                let Some(p) = producer(sig) else { continue };
                if !seen.insert(p) {
                    continue;
                }
                match self.nodes.get(p) {
                    Some((Node::Pid { .. } | Node::Sensor { .. }, _)) => out.push(p),
                    Some((n, _)) => stack.extend(feeds(n)),
                    None => {}
                }
            }
            out
        };
        let mut done: Vec<usize> = Vec::new();
        let mut left = disc.clone();
        while !left.is_empty() {
            let ready = left.iter().position(|&k| {
                upstream(k).iter().all(|u| *u == k || done.contains(u) || !left.contains(u))
            });
            let pick = ready.unwrap_or(0);
            if pick < left.len() {
                done.push(left.remove(pick));
            }
        }
        done
    }

    /// Every signal at `(t, x)` with the held outputs `holds`.
    fn signals(&self, t: f64, x: &[f64], holds: &[f64], modes: &[Motion], sig: &mut [f64]) {
        let g = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
        for &k in &self.order {
            let Some((node, out)) = self.nodes.get(k) else { continue };
            let value = match node {
                Node::Source(s) => s.at(t),
                Node::Sum(terms) => terms.iter().map(|(i, sign)| sign * g(sig, *i)).sum(),
                Node::Gain(i, k) => k * g(sig, *i),
                Node::Tf { input, state, c, d, .. } => {
                    let n = c.len();
                    let y: f64 =
                        (0..n).map(|j| c.get(j).copied().unwrap_or(0.0) * g(x, state + j)).sum();
                    y + d * g(sig, *input)
                }
                Node::Saturation { input, min, max } => g(sig, *input).clamp(*min, *max),
                Node::DeadZone { input, lower, upper } => {
                    let u = g(sig, *input);
                    if u > *upper {
                        u - upper
                    } else if u < *lower {
                        u - lower
                    } else {
                        0.0
                    }
                }
                Node::Quantizer { input, step } => (g(sig, *input) / step).round() * step,
                Node::Pwm { input, step, supply } => {
                    ((g(sig, *input) / step).round() * step).clamp(-supply, *supply)
                }
                Node::Pid { hold, .. } | Node::Sensor { hold, .. } => g(holds, *hold),
                Node::Motor(m) => {
                    if let Some(s) = sig.get_mut(out + 1) {
                        *s = g(x, m.state + 2);
                    }
                    if let Some(s) = sig.get_mut(out + 2) {
                        *s = g(x, m.state);
                    }
                    let _ = modes;
                    g(x, m.state + 1)
                }
                Node::Ode { state, names, .. } => {
                    for j in 0..names.len() {
                        if let Some(s) = sig.get_mut(out + 1 + j) {
                            *s = g(x, state + j);
                        }
                    }
                    g(x, *state)
                }
            };
            if let Some(s) = sig.get_mut(*out) {
                *s = value;
            }
        }
    }

    /// The derivatives of every continuous state, with the signals already computed.
    fn derivatives(&self, t: f64, x: &[f64], sig: &[f64], modes: &[Motion], dx: &mut [f64]) {
        let g = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
        let mut set = |i: usize, v: f64| {
            if let Some(d) = dx.get_mut(i) {
                *d = v;
            }
        };
        for (node, _) in &self.nodes {
            match node {
                Node::Tf { input, state, a, b, .. } => {
                    let n = a.nrows();
                    let u = g(sig, *input);
                    for r in 0..n {
                        let mut acc = b.get(r).copied().unwrap_or(0.0) * u;
                        for c in 0..n {
                            acc += a.get((r, c)).copied().unwrap_or(0.0) * g(x, state + c);
                        }
                        set(state + r, acc);
                    }
                }
                Node::Motor(m) => {
                    let (i, w) = (g(x, m.state), g(x, m.state + 1));
                    let v = g(sig, m.input);
                    set(m.state, (v - m.r * i - m.ke * w) / m.l);
                    let torque = m.kt * i - m.b * w;
                    let dw = match (m.friction, modes.get(m.mode)) {
                        (None, _) => torque / m.j,
                        (Some(_), Some(Motion::Stuck)) => 0.0,
                        (Some(f), Some(Motion::Forwards)) => (torque - f.sliding_force(w)) / m.j,
                        (Some(f), _) => (torque + f.sliding_force(w)) / m.j,
                    };
                    set(m.state + 1, dw);
                    set(m.state + 2, w);
                }
                Node::Ode { inputs, state, names, fast: Some((fast, slots)), .. } => {
                    let mut slots = slots.borrow_mut();
                    // After the parameters: t, the states, the inputs.
                    let first = slots.len().saturating_sub(1 + names.len() + inputs.len());
                    let values = std::iter::once(t)
                        .chain((0..names.len()).map(|j| g(x, state + j)))
                        .chain(inputs.iter().map(|(_, s)| g(sig, *s)));
                    for (slot, v) in slots.iter_mut().skip(first).zip(values) {
                        *slot = v;
                    }
                    for (j, p) in fast.iter().enumerate() {
                        set(state + j, p.eval(&slots));
                    }
                }
                Node::Ode { inputs, state, names, programs, env, fast: None } => {
                    let mut env = env.borrow_mut();
                    let mut put = |name: &str, v: f64| {
                        if let Some(slot) = env.get_mut(name) {
                            *slot = v;
                        }
                    };
                    put("t", t);
                    for (j, n) in names.iter().enumerate() {
                        put(n, g(x, state + j));
                    }
                    for (n, s) in inputs {
                        put(n, g(sig, *s));
                    }
                    for (j, p) in programs.iter().enumerate() {
                        let v = eval_program(p, &env)
                            .ok()
                            .and_then(|v| v.as_number())
                            .unwrap_or(f64::NAN);
                        set(state + j, v);
                    }
                }
                _ => {}
            }
        }
    }

    fn motor(&self, node: usize) -> Option<&MotorBlock> {
        match self.nodes.get(node) {
            Some((Node::Motor(m), _)) => Some(m),
            _ => None,
        }
    }
}

/// The model's right-hand side and events for the integrator, with the held outputs and the
/// motors' modes of the current segment.
struct Segment<'a> {
    model: &'a Compiled,
    holds: &'a [f64],
    modes: &'a [Motion],
    sig: Vec<f64>,
}

impl crate::ode::Rhs for Segment<'_> {
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.model.signals(t, x, self.holds, self.modes, &mut self.sig);
        self.model.derivatives(t, x, &self.sig, self.modes, dx);
    }
}

struct SegmentEvents<'a> {
    model: &'a Compiled,
    holds: &'a [f64],
    modes: &'a [Motion],
    sig: Vec<f64>,
}

impl Events for SegmentEvents<'_> {
    fn count(&self) -> usize {
        self.model.events.len()
    }
    fn eval(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        self.model.signals(t, x, self.holds, self.modes, &mut self.sig);
        for (e, out) in self.model.events.iter().zip(g.iter_mut()) {
            *out = match *e {
                EventRef::Kink { input, level } => {
                    self.sig.get(input).copied().unwrap_or(0.0) - level
                }
                EventRef::Motor(node) => match self.model.motor(node) {
                    Some(m) => match (self.modes.get(m.mode), m.friction) {
                        (Some(Motion::Stuck), Some(f)) => {
                            (m.kt * x.get(m.state).copied().unwrap_or(0.0)).abs() - f.stiction
                        }
                        _ => x.get(m.state + 1).copied().unwrap_or(0.0),
                    },
                    None => 0.0,
                },
            };
        }
    }
    fn crossing(&self, i: usize) -> Crossing {
        match self.model.events.get(i) {
            Some(EventRef::Motor(node)) => {
                match self.model.motor(*node).and_then(|m| self.modes.get(m.mode)) {
                    Some(Motion::Forwards) => Crossing::Falling,
                    Some(Motion::Backwards) | Some(Motion::Stuck) => Crossing::Rising,
                    None => Crossing::Either,
                }
            }
            _ => Crossing::Either,
        }
    }
}

/// Simulates a model from rest (every state 0 but the `ode` blocks' initial values).
///
/// ```
/// use sim_core::model::{ModelSpec, simulate};
/// // A first-order lag under a unit step: 1 − e^(−t/τ).
/// let spec: ModelSpec = serde_json::from_str(r#"{
///   "params": {"tau": 0.5},
///   "simulation": {"t_final": 1.0, "dt": 0.5},
///   "block": [
///     {"kind": "step", "name": "u", "final": 1},
///     {"kind": "tf", "name": "y", "input": "u", "expr": "1/(tau*s + 1)"}
///   ]}"#).unwrap();
/// let sim = simulate(&spec).unwrap();
/// assert!((sim.signals["y"][2] - (1.0 - (-2.0f64).exp())).abs() < 1e-6);
/// ```
///
/// # Errors
/// What the blocks refuse (unknown inputs, bad numbers, algebraic loops, discrete transfer
/// functions), bad settings, and what the integrator refuses (a model that blows up).
pub fn simulate(spec: &ModelSpec) -> Result<Simulation> {
    let s = &spec.simulation;
    let t_final = positive(s.t_final, "`t_final`")?;
    let dt = positive(s.dt, "`dt`")?;
    if t_final / dt > 2e6 {
        return Err(err(format!(
            "{} output samples are too many: raise `dt` or shorten `t_final`",
            (t_final / dt).round()
        )));
    }
    let mut model = Compiled::new(spec)?;
    // Every instant the integration lands on: the outputs, the discrete samples, the sources'
    // jumps.
    let n_out = (t_final / dt + 1e-9).floor() as usize;
    let out_times: Vec<f64> = (0..=n_out).map(|k| k as f64 * dt).collect();
    let mut instants: Vec<f64> = out_times.clone();
    for (node, _) in &model.nodes {
        match node {
            Node::Pid { dt: d, .. } | Node::Sensor { dt: d, .. } => {
                let n = (t_final / d + 1e-9).floor() as usize;
                if n > 2_000_000 {
                    return Err(err(
                        "a discrete block samples more than 2 000 000 times: raise its `dt`".into(),
                    ));
                }
                instants.extend((0..=n).map(|k| k as f64 * d));
            }
            Node::Source(src) => {
                instants.extend(src.jumps(t_final).into_iter().filter(|&t| t > 0.0 && t < t_final))
            }
            _ => {}
        }
    }
    instants.sort_by(f64::total_cmp);
    instants.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1.0));
    let mut integrator: Box<dyn Integrator> = match s.method.as_str() {
        "dopri5" => Box::new(
            Dopri5::new(
                0.0,
                &model.x0,
                Dopri5Options {
                    rtol: s.rtol,
                    atol: s.atol,
                    h_max: f64::INFINITY,
                    h_init: None,
                    max_steps: 20_000_000,
                },
            )
            .map_err(|e| err(e.to_string()))?,
        ),
        "rk4" => {
            Box::new(Rk4::new(0.0, &model.x0, s.h.unwrap_or(dt)).map_err(|e| err(e.to_string()))?)
        }
        other => {
            return Err(err(format!("`method` must be \"dopri5\" or \"rk4\", not \"{other}\"")));
        }
    };
    let n_sig = model.signal_names.len();
    let mut holds = vec![0.0; model.holds];
    let mut modes = vec![Motion::Stuck; model.motors];
    let mut signals: Vec<Vec<f64>> = vec![Vec::with_capacity(out_times.len()); n_sig];
    let mut sig = vec![0.0; n_sig];
    let mut t_out = Vec::with_capacity(out_times.len());
    let mut next_out = 0usize;
    // Motors start from rest, stuck (friction free motors ignore their mode).
    let mut x = model.x0.clone();
    let disc_order = model.discrete_order();
    for &tk in &instants {
        // Integrate to tk, switching the motors' modes at their events.
        let mut guard = 0usize;
        while integrator.t() < tk {
            guard += 1;
            if guard > 100_000 {
                return Err(err(format!(
                    "the model switches too often near t = {} s (friction or saturation chattering)",
                    crate::fmt::num(integrator.t())
                )));
            }
            let reached = {
                let mut rhs =
                    Segment { model: &model, holds: &holds, modes: &modes, sig: vec![0.0; n_sig] };
                let mut ev = SegmentEvents {
                    model: &model,
                    holds: &holds,
                    modes: &modes,
                    sig: vec![0.0; n_sig],
                };
                integrator
                    .advance_to(&mut rhs, tk, &mut ev, &[], &mut |_, _| {})
                    .map_err(|e| err(e.to_string()))?
            };
            if let Reached::Event { index, t } = reached {
                x.copy_from_slice(integrator.x());
                if let Some(EventRef::Motor(node)) = model.events.get(index).copied()
                    && let Some(m) = model.motor(node)
                {
                    let torque = m.kt * x.get(m.state).copied().unwrap_or(0.0);
                    let stiction = m.friction.map_or(0.0, |f| f.stiction);
                    let next = match modes.get(m.mode) {
                        Some(Motion::Stuck) => {
                            if torque > 0.0 {
                                Motion::Forwards
                            } else {
                                Motion::Backwards
                            }
                        }
                        _ => {
                            if torque.abs() > stiction {
                                if torque > 0.0 { Motion::Forwards } else { Motion::Backwards }
                            } else {
                                Motion::Stuck
                            }
                        }
                    };
                    if let Some(md) = modes.get_mut(m.mode) {
                        *md = next;
                    }
                    if let Some(w) = x.get_mut(m.state + 1) {
                        *w = 0.0;
                    }
                    let _ = t;
                }
                integrator.restart(&x).map_err(|e| err(e.to_string()))?;
            }
        }
        x.copy_from_slice(integrator.x());
        // The discrete blocks sampled at tk, upstream ones first; each sees the others' new
        // outputs. A new held value changes the right-hand side: the integrator restarts.
        let mut changed = false;
        for &k in &disc_order {
            let (input, hold, dt_b, sd) = match model.nodes.get(k) {
                Some((Node::Pid { input, hold, dt }, _)) => (*input, *hold, *dt, None),
                Some((Node::Sensor { input, hold, dt, sd }, _)) => (*input, *hold, *dt, Some(*sd)),
                _ => continue,
            };
            if ((tk / dt_b).round() * dt_b - tk).abs() > 1e-9 * dt_b {
                continue;
            }
            model.signals(tk, &x, &holds, &modes, &mut sig);
            let v = sig.get(input).copied().unwrap_or(0.0);
            let new = match (model.discrete.get_mut(hold), sd) {
                (Some(Discrete::Pid(pid)), _) => pid.update(v, 0.0),
                (Some(Discrete::Noise(n)), Some(sd)) => v + n.gaussian(sd),
                _ => v,
            };
            if let Some(h) = holds.get_mut(hold) {
                *h = new;
            }
            changed = true;
        }
        if changed {
            integrator.restart(&x).map_err(|e| err(e.to_string()))?;
        }
        if next_out < out_times.len()
            && out_times.get(next_out).is_some_and(|&to| (to - tk).abs() <= 1e-12 * tk.max(1.0))
        {
            model.signals(tk, &x, &holds, &modes, &mut sig);
            for (col, v) in signals.iter_mut().zip(&sig) {
                col.push(*v);
            }
            t_out.push(tk);
            next_out += 1;
        }
    }
    Ok(Simulation { t: t_out, signals: model.signal_names.iter().cloned().zip(signals).collect() })
}

#[cfg(test)]
mod tests;
