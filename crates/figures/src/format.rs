//! Numbers as a student reads them on an axis, in a data tip or in a CSV file.

/// `x` with `sig` significant digits, without trailing zeros; scientific notation when the
/// magnitude is below 1e-3 or at least 1e5. Non-finite values are written out in words.
pub fn num(x: f64, sig: usize) -> String {
    if x.is_nan() {
        return "undefined".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "∞".into() } else { "−∞".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let sig = sig.clamp(1, 15);
    let mag = x.abs();
    if !(1e-3..1e5).contains(&mag) {
        // The mantissa and exponent by hand: `{:.*e}` would link the exponent-form float
        // formatter into the module for this one use.
        let mut e = mag.log10().floor() as i32;
        // In two factors, so that neither over- nor underflows (5e-324 needs 10^-324).
        let mut m = x / 10f64.powi(e / 2) / 10f64.powi(e - e / 2);
        if m.abs() >= 10.0 {
            m /= 10.0;
            e += 1;
        } else if m.abs() < 1.0 {
            m *= 10.0;
            e -= 1;
        }
        let mut digits = trim_zeros(&format!("{:.*}", sig - 1, m));
        if digits.trim_start_matches('-').starts_with("10") {
            // 9.996 rounds up to 10.0.
            digits = if m < 0.0 { "-1".into() } else { "1".into() };
            e += 1;
        }
        return format!("{digits}e{e}");
    }
    let exponent = mag.log10().floor() as i64;
    let decimals = (sig as i64 - 1 - exponent).max(0) as usize;
    let s = format!("{:.*}", decimals, x);
    let s = trim_zeros(&s);
    if s == "-0" { "0".into() } else { s }
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// A tick label: enough digits to tell neighbouring ticks `step` apart.
pub fn tick(x: f64, step: f64) -> String {
    if !(step.is_finite() && step > 0.0) || x == 0.0 {
        return num(x, 4);
    }
    if x.abs() < step * 1e-6 {
        return "0".into();
    }
    let digits = (x.abs().log10().floor() - step.log10().floor()) as i64 + 2;
    num(x, digits.clamp(1, 8) as usize)
}

/// A number for a CSV cell: full precision, `.` decimal separator, empty for NaN.
pub fn csv(x: f64) -> String {
    if x.is_finite() { format!("{x}") } else { String::new() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(num(0.070_512, 3), "0.0705");
        assert_eq!(num(2.42, 3), "2.42");
        assert_eq!(num(1234.6, 3), "1235");
        assert_eq!(num(-3.0, 3), "-3");
        assert_eq!(num(0.0, 3), "0");
        assert_eq!(num(1.5e-5, 3), "1.5e-5");
        assert_eq!(num(2.0e6, 3), "2e6");
        assert_eq!(num(f64::NAN, 3), "undefined");
        assert_eq!(num(-0.000_1, 2), "-1e-4");
        assert_eq!(num(9.9996e7, 4), "1e8");
        assert_eq!(num(-1.2345e-7, 3), "-1.23e-7");
        assert_eq!(num(5e-324, 3), "4.94e-324");
        assert_eq!(num(1.7976931348623157e308, 4), "1.798e308");
    }

    #[test]
    fn ticks() {
        assert_eq!(tick(0.25, 0.05), "0.25");
        assert_eq!(tick(1.0, 0.2), "1");
        assert_eq!(tick(1e-17, 0.1), "0");
        assert_eq!(tick(100.0, 20.0), "100");
    }

    #[test]
    fn csv_cells() {
        assert_eq!(csv(0.1), "0.1");
        assert_eq!(csv(f64::INFINITY), "");
    }
}
