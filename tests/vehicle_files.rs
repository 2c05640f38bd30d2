//! Vehicle files: units, derived groups, and every validation rule's message.

mod common;
use common::rel;
use huntmap::report::report;
use huntmap::vehicle::{builtin, load, parse};

const IMPERIAL: &str = include_str!("../vehicles/wickens1965-imperial.toml");

/// Rounds to 4 significant figures.
fn sig4(x: f64) -> f64 {
    let e = x.abs().log10().floor() as i32 - 3;
    (x / 10f64.powi(e)).round() * 10f64.powi(e)
}

#[test]
fn imperial_file_derives_the_model_md_groups_to_4_figures() {
    let v = load("vehicles/wickens1965-imperial.toml").unwrap();
    let nd = v.nd;
    // MODEL.md §5 table, as printed
    for (name, got, printed) in [
        ("alpha", nd.alpha, 4.0 / 7.0),
        ("rho", nd.rho, 4.4),
        ("sigma", nd.sigma, 68.82),
        ("h", nd.h, 3.6),
        ("j", nd.j, 0.628),
        ("mu", nd.mu, 16.64),
        ("mu_lat", nd.mu_lat, 16.64),
        ("eps2", nd.eps2, 0.06912),
        ("eps2g", nd.eps2g, 0.6539),
    ] {
        assert_eq!(sig4(got), sig4(printed), "{name}: {got} vs {printed}");
    }
    let d = v.dimensional.unwrap();
    assert_eq!(sig4(d.lambda()), 0.4);
    assert_eq!(sig4(d.epsilon()), 25.36);
}

#[test]
fn si_and_imperial_files_give_the_same_report() {
    let imp = report(&load("vehicles/wickens1965-imperial.toml").unwrap()).unwrap();
    let si = report(&load("vehicles/wickens1965-si.toml").unwrap()).unwrap();
    assert!(rel(imp.stiffness_ratio, si.stiffness_ratio) < 1e-12);
    let mut compared = 0;
    for (a, b) in imp.groups.iter().zip(&si.groups) {
        for (ea, eb) in a.exact.iter().zip(&b.exact) {
            for (la, lb) in [(&ea.body, &eb.body), (&ea.wheelset, &eb.wheelset)] {
                assert_eq!(la.len(), lb.len());
                for (x, y) in la.iter().zip(lb) {
                    assert!(rel(x.speed_ft_s, y.speed_ft_s) < 1e-12, "{x:?} {y:?}");
                    assert!(rel(x.speed_m_s, y.speed_m_s) < 1e-12);
                    assert!(rel(x.frequency_hz, y.frequency_hz) < 1e-12);
                    compared += 1;
                }
            }
        }
        let (ca, cb) = (a.closed, b.closed);
        for (x, y) in [
            (ca.eq10_speed_ft_s, cb.eq10_speed_ft_s),
            (ca.eq10_frequency_hz, cb.eq10_frequency_hz),
            (ca.eq31_speed_ft_s, cb.eq31_speed_ft_s),
            (ca.eq32_speed_ft_s, cb.eq32_speed_ft_s),
            (ca.eq33_speed_ft_s, cb.eq33_speed_ft_s),
        ] {
            assert!(rel(x, y) < 1e-12);
        }
    }
    assert!(compared >= 4);
}

#[test]
fn builtin_is_the_canonical_nondimensional_set() {
    let v = builtin();
    assert_eq!(v.name, "wickens1965");
    assert_eq!(v.nd.alpha, 4.0 / 7.0);
    assert_eq!(
        (v.nd.rho, v.nd.sigma, v.nd.h, v.nd.j),
        (4.4, 68.82, 3.6, 0.628)
    );
    assert_eq!((v.nd.mu, v.nd.mu_lat), (16.64, 16.64));
    assert_eq!((v.nd.eps2, v.nd.eps2g), (0.06912, 0.6539));
    assert!(rel(v.v0_ft_s(), 100.0) < 1e-15);
    assert_eq!((v.g, v.kappa), (0.0, 1.0));
    assert_eq!(load("wickens1965").unwrap(), v);
}

/// The imperial file with one line replaced.
fn with_line(key: &str, line: &str) -> String {
    let mut out = String::new();
    let mut replaced = false;
    for l in IMPERIAL.lines() {
        let t = l.trim_start();
        if !replaced && t.starts_with(key) && t[key.len()..].trim_start().starts_with('=') {
            out.push_str(line);
            replaced = true;
        } else {
            out.push_str(l);
        }
        out.push('\n');
    }
    assert!(replaced, "no line for {key}");
    out
}

fn err(text: &str) -> String {
    parse(text, "vehicle file test.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn every_positive_field_rejects_zero_and_negative_values() {
    for key in [
        "m", "m_body", "C", "C_body", "h", "l", "r0", "f", "f_lat", "W", "R_rail", "V0",
    ] {
        for bad in ["0", "-3"] {
            let e = err(&with_line(key, &format!("{key} = {bad}")));
            assert!(
                e.contains(&format!("field `dimensional.{key}`")) && e.contains("must be > 0"),
                "{key} = {bad}: {e}"
            );
            assert!(e.starts_with("vehicle file test.toml:"), "{e}");
            assert!(e.contains(&format!("got {bad}")), "{e}");
        }
    }
}

#[test]
fn stiffness_may_be_zero_but_not_negative() {
    assert!(parse(&with_line("k2", "k2 = 0"), "t").is_ok());
    let e = err(&with_line("k2", "k2 = -4811"));
    assert!(
        e.contains("`dimensional.k2`") && e.contains("must be >= 0") && e.contains("-4811"),
        "{e}"
    );
}

#[test]
fn wheel_radius_must_exceed_rail_radius() {
    let e = err(&with_line("R", "R = 0.5"));
    assert!(
        e.contains("`dimensional.R`") && e.contains("greater than R_rail") && e.contains("got 0.5"),
        "{e}"
    );
    let e = err(&with_line("R", "R = 0.69"));
    assert!(e.contains("R - R' > 0"), "{e}");
}

#[test]
fn non_finite_numbers_are_rejected() {
    for bad in ["nan", "inf", "-inf"] {
        let e = err(&with_line("m", &format!("m = {bad}")));
        assert!(
            e.contains("`dimensional.m`") && e.contains("finite"),
            "{bad}: {e}"
        );
    }
}

#[test]
fn g_and_kappa_must_be_non_negative() {
    let e = err(&with_line("g", "g = -0.1"));
    assert!(
        e.contains("field `g`") && e.contains(">= 0") && e.contains("-0.1"),
        "{e}"
    );
    let e = err(&with_line("kappa", "kappa = -1"));
    assert!(e.contains("field `kappa`") && e.contains(">= 0"), "{e}");
}

#[test]
fn unknown_fields_get_the_nearest_valid_name() {
    let e = err(&with_line("k2", "k22 = 4811"));
    assert!(
        e.contains("unknown field `dimensional.k22`")
            && e.contains("did you mean `dimensional.k2`"),
        "{e}"
    );
    let e = err(&IMPERIAL.replace("kappa = 1.0", "kapa = 1.0"));
    assert!(
        e.contains("unknown field `kapa`")
            && e.contains("did you mean `kappa`")
            && e.contains("line"),
        "{e}"
    );
}

#[test]
fn malformed_toml_reports_line_and_column() {
    let text = IMPERIAL.replace("m = 87.0", "m = = 87.0");
    let e = err(&text);
    let line = IMPERIAL
        .lines()
        .position(|l| l.starts_with("m = 87.0"))
        .unwrap()
        + 1;
    assert!(
        e.contains("not valid TOML") && e.contains(&format!("line {line}")) && e.contains("column"),
        "{e}"
    );
}

#[test]
fn wrong_types_missing_fields_and_units() {
    let e = err(&with_line("m", "m = \"heavy\""));
    assert!(
        e.contains("`dimensional.m`") && e.contains("must be a number"),
        "{e}"
    );
    let e = err(&with_line("W", "# no axle load"));
    assert!(
        e.contains("missing field `dimensional.W`") && e.contains("lbf"),
        "{e}"
    );
    let e = err(&with_line("units", "units = \"furlongs\""));
    assert!(e.contains("field `units`") && e.contains("imperial"), "{e}");
    let e = err(&with_line("units", ""));
    assert!(e.contains("missing field `units`"), "{e}");
    let e = err("units = \"si\"\n");
    assert!(e.contains("[dimensional] or [nondimensional]"), "{e}");
}

#[test]
fn nondimensional_rules() {
    let text = huntmap::vehicle::BUILTIN_TOML;
    for key in ["rho", "sigma", "h", "j", "mu", "mu_lat", "V0", "l"] {
        let bad = text
            .lines()
            .map(|l| {
                if l.starts_with(&format!("{key} ")) {
                    format!("{key} = -1")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let e = err(&bad);
        assert!(
            e.contains(&format!("`nondimensional.{key}`")) && e.contains("must be > 0"),
            "{key}: {e}"
        );
    }
    let bad = text.replace("eps2 = 0.06912", "eps2 = -0.06912");
    let e = err(&bad);
    assert!(
        e.contains("`nondimensional.eps2`") && e.contains(">= 0"),
        "{e}"
    );
    // negative conicity is allowed (divergence is physics, not bad input)
    assert!(parse(
        &text.replace("alpha = 0.5714285714285714", "alpha = -0.5"),
        "t"
    )
    .is_ok());
}

#[test]
fn a_missing_file_names_its_path() {
    let e = load("no/such/wagon.toml").unwrap_err().to_string();
    assert!(e.contains("no/such/wagon.toml"), "{e}");
}

#[test]
fn groups_outside_the_computable_range_are_refused() {
    // f in lbf given as if in N x 1e14: mu = 2 f l/(m V0^2) far too large
    let e = err(&with_line("f", "f = 2.895e20"));
    assert!(
        e.contains("non-dimensional group mu")
            && e.contains("1e-9..1e9")
            && e.contains("check the units"),
        "{e}"
    );
    let e = err(&with_line("g", "g = 1e308"));
    assert!(e.contains("`g`") || e.contains("group g"), "{e}");
}
