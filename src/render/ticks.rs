//! Axis ticks and their labels (decades on log axes), and the clipping of
//! polylines to the axis ranges.

use super::figure::AxisSpec;
use plotters::prelude::*;

/// Superscript digits and minus sign (DejaVu Sans has them all).
fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// A tick label without trailing zeros: 0.01, 0.5, 10, 250; 2×10⁵ for large or
/// small magnitudes; 10ᵏ for the decades of a log axis.
pub fn tick_label(v: f64, decades: bool) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let e = a.log10().floor() as i32;
    let m = v / 10f64.powi(e);
    if decades && (m.abs() - 1.0).abs() < 1e-9 {
        return format!("{}10{}", if v < 0.0 { "−" } else { "" }, superscript(e));
    }
    if !(1e-3..1e5).contains(&a) {
        let ms = format!("{m:.2}");
        let ms = ms.trim_end_matches('0').trim_end_matches('.');
        return if ms == "1" {
            format!("10{}", superscript(e))
        } else {
            format!("{ms}×10{}", superscript(e))
        };
    }
    let s = format!("{v:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A colour bar's value: signed, three significant digits, in fixed notation
/// from 0.0001 to 99 999 (+0.432, -0.000975, +17.3) and in e-notation beyond
/// (+4.32e-5); 0 as 0. It reads back as a number (`str::parse::<f64>`).
pub fn signed_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let sign = if v < 0.0 { "-" } else { "+" };
    // the exponent of the value rounded to three significant digits (9.996 is 10.0)
    let e0 = a.log10().floor() as i32;
    let step = 10f64.powi(e0 - 2);
    let a = (a / step).round() * step;
    if (1e-4..1e5).contains(&a) {
        let e = a.log10().floor() as i32;
        let decimals = (2 - e).max(0) as usize;
        format!("{sign}{a:.decimals$}")
    } else {
        format!("{sign}{a:.2e}")
    }
}

/// A linear tick a rounding error away from zero is zero.
pub(super) fn snap(v: f64, a: &AxisSpec) -> f64 {
    if !a.log && v.abs() < 1e-9 * (a.hi - a.lo).abs() {
        0.0
    } else {
        v
    }
}

/// Tick positions of an axis: labelled major ticks, unlabelled minor ticks, and
/// whether the labels are decades (10ᵏ).
pub fn ticks(a: &AxisSpec) -> (Vec<f64>, Vec<f64>, bool) {
    let inside = |v: f64| v >= a.lo.min(a.hi) * (1.0 - 1e-9) && v <= a.hi.max(a.lo) * (1.0 + 1e-9);
    if a.log && a.lo > 0.0 {
        let (k0, k1) = (a.lo.log10().floor() as i32, a.hi.log10().ceil() as i32);
        let multiples = |ms: &[f64]| -> Vec<f64> {
            (k0..=k1)
                .flat_map(|k| ms.iter().map(move |m| m * 10f64.powi(k)))
                .filter(|&v| inside(v))
                .collect()
        };
        let all = multiples(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        if a.hi / a.lo >= 999.0 {
            let major = multiples(&[1.0]);
            let minor = all.into_iter().filter(|v| !major.contains(v)).collect();
            return (major, minor, true);
        }
        let major = multiples(&[1.0, 2.0, 5.0]);
        if major.len() >= 3 {
            let minor = all.into_iter().filter(|v| !major.contains(v)).collect();
            return (major, minor, false);
        }
    }
    // linear: plotters' own 1-2-5 choice (what the chart labels), minor ticks
    // subdividing its step
    let r: plotters::coord::types::RangedCoordf64 = (a.lo..a.hi).into();
    let major: Vec<f64> = r.key_points(LINEAR_LABELS);
    if major.len() < 2 {
        return (major, Vec::new(), false);
    }
    let step = major[1] - major[0];
    let m = step / 10f64.powf(step.log10().floor());
    let sub = if (m - 2.0).abs() < 0.1 { 4.0 } else { 5.0 };
    let ms = step / sub;
    let lo = a.lo.min(a.hi);
    let mfirst = (lo / ms).ceil() as i64;
    let mlast = (a.hi.max(a.lo) / ms).floor() as i64;
    let minor = (mfirst..=mlast)
        .map(|i| i as f64 * ms)
        .filter(|v| major.iter().all(|mj| (mj - v).abs() > 1e-6 * ms))
        .collect();
    (major, minor, false)
}

/// Most labels plotters puts on a linear axis.
pub(super) const LINEAR_LABELS: usize = 9;

/// Splits a polyline where it leaves the axis ranges (plotters would draw outside).
pub(super) fn clip(points: &[(f64, f64)], x: &AxisSpec, y: &AxisSpec) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: &(f64, f64)| {
        let (fx, fy) = (x.fraction(p.0), y.fraction(p.1));
        (-1e-9..=1.0 + 1e-9).contains(&fx) && (-1e-9..=1.0 + 1e-9).contains(&fy)
    };
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for p in points {
        if inside(p) {
            cur.push(*p);
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out.retain(|l| l.len() > 1);
    out
}

#[cfg(test)]
mod tests {
    use super::signed_label;

    #[test]
    fn colour_bar_values_have_three_significant_digits_and_read_back() {
        for (v, want) in [
            (0.0, "0"),
            (0.43215, "+0.432"),
            (-0.0039012, "-0.00390"),
            (-9.7512e-4, "-0.000975"),
            (17.286, "+17.3"),
            (-432.4, "-432"),
            (12345.6, "+12300"),
            (4.3215e-5, "+4.32e-5"),
            (-2.5e7, "-2.50e7"),
            (9.996, "+10.0"),
            (0.099951, "+0.100"),
        ] {
            let s = signed_label(v);
            assert_eq!(s, want, "{v}");
            let back: f64 = s.parse().unwrap();
            assert!((back - v).abs() <= 5e-3 * v.abs(), "{v}: {s}");
        }
    }
}
