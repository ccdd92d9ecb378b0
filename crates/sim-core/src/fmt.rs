//! Numbers in messages written for students: as typed where that is short (`0.005`, `2.42`),
//! otherwise at most six significant digits, and in exponent form outside 10⁻⁴ … 10⁶, so that
//! `1e308` never prints as 309 digits.

/// A number for a message.
///
/// ```
/// use sim_core::fmt::num;
/// assert_eq!(num(0.005), "0.005");
/// assert_eq!(num(1e308), "1e308");
/// assert_eq!(num(-2.5e-9), "-2.5e-9");
/// assert_eq!(num(1.0 / 3.0), "0.333333");
/// assert_eq!(num(123456789.0), "1.23457e8");
/// assert_eq!(num(f64::INFINITY), "inf");
/// assert_eq!(num(5e-324), "4.94066e-324");
/// assert_eq!(num(-1.7976931348623157e308), "-1.79769e308");
/// assert_eq!(num(9.9999996e9), "1e10");
/// ```
pub fn num(x: impl std::borrow::Borrow<f64>) -> String {
    let x = *x.borrow();
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-4..1e6).contains(&a) {
        let short = format!("{x}");
        if significant_digits(&short) <= 6 {
            return short;
        }
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        trim_fraction(&format!("{x:.decimals$}"))
    } else {
        // Exponent form, written out here: `{:e}` would link a second float formatter into the
        // page's module for this one use.
        let mut e = a.log10().floor() as i32;
        // In two factors, so that neither over- nor underflows (5e-324 needs 10^-324).
        let mut m = x / 10f64.powi(e / 2) / 10f64.powi(e - e / 2);
        if m.abs() >= 10.0 {
            m /= 10.0;
            e += 1;
        } else if m.abs() < 1.0 {
            m *= 10.0;
            e -= 1;
        }
        let mut digits = trim_fraction(&format!("{m:.5}"));
        if digits.trim_start_matches('-').starts_with("10") {
            // 9.999996 rounds up to 10.00000.
            digits = if m < 0.0 { "-1".into() } else { "1".into() };
            e += 1;
        }
        format!("{digits}e{e}")
    }
}

fn significant_digits(s: &str) -> usize {
    let digits: String = s.chars().filter(char::is_ascii_digit).collect();
    digits.trim_start_matches('0').len()
}

fn trim_fraction(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s.to_owned()
    }
}

/// A complex number for a message, as the expression language writes it: `-1+2i`, `3-0.5i`.
pub fn complex(z: num_complex::Complex64) -> String {
    if z.im >= 0.0 {
        format!("{}+{}i", num(z.re), num(z.im))
    } else {
        format!("{}-{}i", num(z.re), num(-z.im))
    }
}
