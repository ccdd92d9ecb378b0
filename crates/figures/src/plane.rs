//! The s-plane: pole–zero maps and root loci.

use sim_core::analysis::{damp, poles, zeros};
use sim_core::control::{rlocus, rlocus_between};
use sim_core::expr::Env;
use sim_core::{Complex64, TransferFunction};

use super::{Model, Opts, Output, sim};
use crate::chart::{Annotation, Axis, Chart, Series, Shape};
use crate::format::num;
use crate::palette::Colour;

fn axes(title: &str) -> Chart {
    let mut c = Chart::new(
        title,
        Axis::linear("real part σ", "1/s"),
        Axis::linear("imaginary part jω", "1/s"),
    );
    c.x.include_zero = true;
    c.y.include_zero = true;
    c
}

fn complex(c: &Complex64) -> String {
    if c.im.abs() < 1e-9 * c.norm().max(1.0) {
        num(c.re, 4)
    } else {
        format!("{} {} {}j", num(c.re, 4), if c.im < 0.0 { "−" } else { "+" }, num(c.im.abs(), 4))
    }
}

/// Symmetric imaginary range with a margin, so conjugate pairs sit evenly.
fn square_up(c: &mut Chart, pts: &[Complex64]) {
    let im = pts.iter().map(|p| p.im.abs()).fold(0.0, f64::max);
    let re_lo = pts.iter().map(|p| p.re).fold(0.0, f64::min);
    let re_hi = pts.iter().map(|p| p.re).fold(0.0, f64::max);
    let span = (re_hi - re_lo).max(im * 2.0).max(1e-3);
    let y = (im.max(span * 0.25)) * 1.25;
    c.y.range = Some((-y, y));
    c.x.range = Some((re_lo - 0.15 * span, re_hi + 0.15 * span));
}

fn axis_lines(c: &mut Chart) {
    c.annotations.push(Annotation::VLine { x: 0.0, colour: Colour::Grey, label: String::new() });
    c.annotations.push(Annotation::HLine { y: 0.0, colour: Colour::Grey, label: String::new() });
}

/// The `pzmap` figure.
pub fn pzmap_figure(m: &Model, env: &Env, opts: &Opts) -> Result<Output, String> {
    let g = m.plant(env, opts)?;
    let p = sim(poles(&g))?;
    let z = sim(zeros(&g))?;
    let mut c = axes(&m.spec.title);
    c.series.push(Series::points(
        "poles ×",
        Colour::Blue,
        Shape::Cross,
        p.iter().map(|c| (c.re, c.im)).collect(),
    ));
    c.series.push(Series::points(
        "zeros ○",
        Colour::Vermillion,
        Shape::Circle,
        z.iter().map(|c| (c.re, c.im)).collect(),
    ));
    let all: Vec<Complex64> = p.iter().chain(z.iter()).copied().collect();
    square_up(&mut c, &all);
    axis_lines(&mut c);
    let mut out = Output::default();
    if g.domain().is_continuous() {
        for d in sim(damp(&g))? {
            out.notes.push(format!(
                "pole {}: ζ = {}, ωn = {} rad/s",
                complex(&d.pole),
                num(d.zeta, 3),
                num(d.wn, 4)
            ));
        }
    } else {
        out.notes.extend(
            p.iter().map(|c| format!("pole z = {} (|z| = {})", complex(c), num(c.norm(), 4))),
        );
    }
    if z.is_empty() {
        out.notes.push("no finite zeros".into());
    } else {
        out.notes.push(format!("zeros: {}", z.iter().map(complex).collect::<Vec<_>>().join(", ")));
    }
    out.charts.push(c);
    Ok(out)
}

/// The `rlocus` figure: the closed-loop poles of 1 + k·L as k sweeps its range, the open-loop
/// poles and zeros, and the poles at the slider's gain.
pub fn rlocus_figure(m: &Model, env: &Env, opts: &Opts) -> Result<Output, String> {
    let l: TransferFunction = m.plant(env, opts)?;
    let name = m.spec.gain.clone().unwrap_or_else(|| "k".into());
    let [lo, hi] = m.spec.gain_range.ok_or("this figure needs `gain_range`")?;
    let locus = sim(rlocus_between(&l, lo, hi))?;
    let branches: Vec<Vec<(f64, f64)>> = (0..locus.branches())
        .map(|j| locus.branch(j).iter().map(|p| (p.re, p.im)).collect())
        .collect();
    let stable_ks: Vec<f64> =
        locus.k.iter().zip(&locus.stable).filter(|(_, s)| **s).map(|(k, _)| *k).collect();
    let mut c = axes(&m.spec.title);
    let mut all: Vec<Complex64> = Vec::new();
    for (i, b) in branches.into_iter().enumerate() {
        all.extend(b.iter().map(|&(re, im)| Complex64::new(re, im)));
        let mut s = Series::line(&format!("branch {}", i + 1), Colour::SkyBlue, b);
        s.legend = i == 0;
        if i == 0 {
            s.name = format!("closed-loop poles, {name} from {} to {}", num(lo, 3), num(hi, 3));
        }
        c.series.push(s);
    }
    let p = sim(poles(&l))?;
    let z = sim(zeros(&l))?;
    c.series.push(Series::points(
        "open-loop poles ×",
        Colour::Blue,
        Shape::Cross,
        p.iter().map(|c| (c.re, c.im)).collect(),
    ));
    c.series.push(Series::points(
        "open-loop zeros ○",
        Colour::Vermillion,
        Shape::Circle,
        z.iter().map(|c| (c.re, c.im)).collect(),
    ));
    let mut out = Output::default();
    if let Some(&k) = env.get(&name) {
        let at = sim(rlocus(&l, Some(&[k])))?;
        let poles_at = at.poles.first().cloned().unwrap_or_default();
        for r in &poles_at {
            c.annotations.push(Annotation::Point {
                x: r.re,
                y: r.im,
                colour: Colour::Black,
                label: String::new(),
            });
        }
        let stable = at.stable.first().copied().unwrap_or(false);
        out.notes.push(format!(
            "at {name} = {}: closed-loop poles {} ({})",
            num(k, 4),
            poles_at.iter().map(complex).collect::<Vec<_>>().join(", "),
            if stable { "stable" } else { "not asymptotically stable" }
        ));
        all.extend(poles_at);
    }
    match (stable_ks.first(), stable_ks.last()) {
        (Some(a), Some(b)) => out.notes.push(format!(
            "in this sweep the loop is stable for {name} from about {} to {}",
            num(*a, 3),
            num(*b, 3)
        )),
        _ => out
            .notes
            .push(format!("the loop is not asymptotically stable for any {name} in this sweep")),
    }
    all.extend(p.iter().chain(z.iter()).copied());
    square_up(&mut c, &all);
    axis_lines(&mut c);
    out.charts.push(c);
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::testutil::{env, model};

    #[test]
    fn pzmap_lists_poles_with_damping() {
        // s² + 2s + 4: poles −1 ± 1.732j, ωn = 2, ζ = 0.5 (analytic).
        let m = model(r#"{"id":"z","kind":"pzmap","title":"PZ","plant":"(s+3)/(s^2+2*s+4)"}"#);
        let out = m.compute(&Env::new(), &Opts::default()).unwrap();
        assert!(out.notes.iter().any(|n| n.contains("ζ = 0.5, ωn = 2 rad/s")), "{:?}", out.notes);
        assert!(out.notes.iter().any(|n| n == "zeros: -3"), "{:?}", out.notes);
        assert_eq!(out.charts[0].series[0].points.len(), 2);
    }

    #[test]
    fn a_double_integrator_under_p_control_oscillates_for_every_gain() {
        // Ball and beam, 1 + k·b/s² = 0: poles ±j·sqrt(k·b), on the imaginary axis for every k.
        let m = model(
            r#"{"id":"r","kind":"rlocus","title":"RL","plant":"7/s^2","gain":"Kp","gain_range":[0,5]}"#,
        );
        let out = m.compute(&env(&[("Kp", 1.0)]), &Opts::default()).unwrap();
        assert!(out.notes[0].contains("±") || out.notes[0].contains("2.646j"), "{:?}", out.notes);
        assert!(out.notes[0].contains("not asymptotically stable"));
        assert!(out.notes[1].contains("not asymptotically stable for any Kp"));
        for s in &out.charts[0].series[..2] {
            assert!(s.points.iter().all(|p| p.0.abs() < 1e-6), "{:?}", &s.points[..3]);
        }
    }

    #[test]
    fn branches_are_continuous() {
        let m = model(
            r#"{"id":"r","kind":"rlocus","title":"RL","plant":"1/(s*(s+2)*(s+4))","gain":"k","gain_range":[0,100]}"#,
        );
        let out = m.compute(&Env::new(), &Opts::default()).unwrap();
        for s in out.charts[0].series.iter().take(3) {
            for w in s.points.windows(2) {
                let d = ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt();
                assert!(d < 1.0, "jump of {d}");
            }
        }
        // Routh: 1 + k/(s(s+2)(s+4)) is stable for 0 < k < 48 (analytic).
        let note = &out.notes[0];
        assert!(note.contains("to 47.") || note.contains("to 48"), "{note}");
    }
}
