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
    // docs/MODEL.md §5 table, as printed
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

/// `text` with its first line setting `key` replaced by `line`.
fn replace_line(text: &str, key: &str, line: &str) -> String {
    let mut out = String::new();
    let mut replaced = false;
    for l in text.lines() {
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

/// The imperial file with one line replaced.
fn with_line(key: &str, line: &str) -> String {
    replace_line(IMPERIAL, key, line)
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
        e.contains("non-dimensional group mu = longitudinal creep group 2 f l/(m V0^2), from [dimensional]")
            && e.contains("1e-9..1e9")
            && e.contains("check the units"),
        "{e}"
    );
    // a mass of 1e-300: the error says what rho is made of (it named the
    // group alone)
    let e = err(&with_line("m", "m = 1e-300"));
    assert!(
        e.contains("non-dimensional group rho = body/wheelset mass ratio m'/m, from [dimensional]"),
        "{e}"
    );
    let e = err(&with_line("g", "g = 1e308"));
    assert!(e.contains("`g`") || e.contains("group g"), "{e}");
}

// ---- the SI two-axle wagon of issue 10 (tests/data/) ----

const WAGON: &str = include_str!("data/wagon.toml");

/// The wagon's file with one line replaced.
fn wagon_with(key: &str, line: &str) -> String {
    replace_line(WAGON, key, line)
}

fn warnings(text: &str) -> Vec<String> {
    huntmap::vehicle::parse_full(text, "vehicle file w.toml")
        .unwrap()
        .warnings
}

#[test]
fn the_wagon_files_load_in_si_without_warnings() {
    for f in [
        "tests/data/wagon.toml",
        "tests/data/wagon-g.toml",
        "tests/data/wagon-visc.toml",
        "tests/data/wagon-engineer.toml",
        "vehicles/wickens1965.toml",
        "vehicles/wickens1965-imperial.toml",
        "vehicles/wickens1965-si.toml",
    ] {
        let l = huntmap::vehicle::load_full(f).unwrap();
        assert!(l.warnings.is_empty(), "{f}: {:?}", l.warnings);
        let want = if f.contains("wagon") || f.ends_with("-si.toml") {
            huntmap::model::Units::Si
        } else {
            huntmap::model::Units::Imperial
        };
        assert_eq!(l.units, want, "{f}");
    }
    // the wagon's groups by hand (docs/MODEL.md §2)
    let v = load("tests/data/wagon.toml").unwrap();
    let mv2 = 1400.0 * 30.0 * 30.0;
    assert!(rel(v.nd.mu, 2.0 * 1e7 * 0.75 / mv2) < 1e-14);
    assert!(rel(v.nd.eps2, 2.0 * 5e5 * 0.75 * 0.75 / mv2) < 1e-14);
    assert!(rel(v.nd.eps2g, 111834.0 * (0.75 / 0.1) * 0.75 / mv2) < 1e-12);
    assert!(rel(v.nd.alpha, 0.2 * 0.75 / 0.46) < 1e-12);
    assert!(rel(v.nd.h, 6.0) < 1e-15);
}

#[test]
fn conicity_and_wheelbase_stand_for_delta0_and_h() {
    let a = load("tests/data/wagon.toml").unwrap();
    let b = load("tests/data/wagon-engineer.toml").unwrap();
    let d = b.dimensional.as_ref().unwrap();
    assert!((d.lambda() - 0.2).abs() < 1e-15, "{}", d.lambda());
    assert!(rel(2.0 * d.h * d.l, 9.0) < 1e-15);
    for (x, y) in [
        (a.nd.alpha, b.nd.alpha),
        (a.nd.h, b.nd.h),
        (a.nd.eps2g, b.nd.eps2g),
        (a.nd.mu, b.nd.mu),
        (a.nd.sigma, b.nd.sigma),
    ] {
        assert!(rel(x, y) < 1e-14, "{x} vs {y}");
    }
    // one of each pair, never both
    let e = err(&wagon_with("delta0", "delta0 = 0.05\nconicity = 0.2"));
    assert!(
        e.contains("give `dimensional.delta0` or `dimensional.conicity`, not both"),
        "{e}"
    );
    let e = err(&wagon_with("h", "h = 6.0\nwheelbase = 9.0"));
    assert!(
        e.contains("`dimensional.h` or `dimensional.wheelbase`, not both"),
        "{e}"
    );
    // the engineer's names for fields are suggested as the fields they mean
    for (typed, meant) in [
        ("lambda", "conicity"),
        ("gauge", "l"),
        ("wheel_radius", "r0"),
        ("axle_load", "W"),
        ("wheelbase_m", "wheelbase"),
    ] {
        let e = err(&wagon_with(
            "delta0",
            &format!("delta0 = 0.05\n{typed} = 1.0"),
        ));
        assert!(
            e.contains(&format!("unknown field `dimensional.{typed}`"))
                && e.contains(&format!("did you mean `dimensional.{meant}`")),
            "{typed}: {e}"
        );
    }
    // nothing near: every field is listed, not a misleading neighbour
    let e = err(&wagon_with("delta0", "delta0 = 0.05\nbogie_pitch = 1.0"));
    assert!(
        e.contains("the fields of [dimensional] are m, m_body") && !e.contains("did you mean"),
        "{e}"
    );
}

#[test]
fn missing_fields_are_reported_all_at_once() {
    let text = wagon_with("W", "")
        .replace("V0 = 30.0", "")
        .replace("delta0 = 0.05", "");
    let e = err(&text);
    assert_eq!(e.lines().count(), 1, "{e}");
    for want in [
        "missing 3 fields",
        "`dimensional.W` (axle load, N)",
        "`dimensional.V0` (reference speed, m/s)",
        "`dimensional.delta0` (contact-plane slope, non-dimensional) or `dimensional.conicity`",
    ] {
        assert!(e.contains(want), "{want}: {e}");
    }
    let nd = huntmap::vehicle::BUILTIN_TOML
        .replace("rho = 4.4", "")
        .replace("mu = 16.64", "");
    let e = err(&nd);
    assert!(
        e.contains("missing 2 fields")
            && e.contains("`nondimensional.rho`")
            && e.contains("`nondimensional.mu`"),
        "{e}"
    );
}

#[test]
fn viscous_damping_needs_a_damper() {
    let e = err(&WAGON.replace("units = \"si\"", "units = \"si\"\ndamping = \"viscous\""));
    assert!(
        e.contains("field `damping`: needs a damper: give `dimensional.c2` (N s/m, > 0)"),
        "{e}"
    );
    let nd = huntmap::vehicle::BUILTIN_TOML.replace("g = 0.0 ", "damping = \"viscous\" ");
    let e = err(&nd);
    assert!(e.contains("give `nondimensional.eta`"), "{e}");
}

#[test]
fn control_characters_in_names_are_refused() {
    for bad in ["\\u001b[2J\\u001b[31mwagon", "two\\nlines", "tab\\there"] {
        let e = err(&WAGON.replace("name = \"two-axle wagon\"", &format!("name = \"{bad}\"")));
        assert!(
            e.contains("field `name`: must not contain control characters"),
            "{e}"
        );
        assert!(
            !e.chars().any(char::is_control),
            "raw control character in {e:?}"
        );
    }
    let e = err(&WAGON.replace(
        "units = \"si\"",
        "units = \"si\"\ndescription = \"a\\u0007b\"",
    ));
    assert!(e.contains("field `description`"), "{e}");
}

#[test]
fn implausible_values_warn_naming_the_field() {
    // masses in tonnes, stiffness in MN/m, creep in MN: every value a unit slip
    let tonnes = WAGON
        .replace("m = 1400.0", "m = 1.4")
        .replace("m_body = 20000.0", "m_body = 20.0")
        .replace("C = 700.0", "C = 0.7")
        .replace("C_body = 340000.0", "C_body = 340.0")
        .replace("k2 = 5.0e5", "k2 = 0.5")
        .replace("f = 1.0e7", "f = 10.0")
        .replace("f_lat = 1.0e7", "f_lat = 10.0");
    let w = warnings(&tonnes);
    for field in ["m", "m_body", "W", "f", "f_lat", "k2"] {
        assert!(
            w.iter().any(|x| x.starts_with(&format!(
                "vehicle file w.toml: field `dimensional.{field}`: "
            ))),
            "{field}: {w:#?}"
        );
    }
    assert!(w.iter().any(|x| x.contains("masses in tonnes?")), "{w:#?}");
    // lengths in mm
    let mm = WAGON
        .replace("l = 0.75", "l = 750.0")
        .replace("r0 = 0.46", "r0 = 460.0")
        .replace("R = 0.4 ", "R = 400.0 ")
        .replace("R_rail = 0.3", "R_rail = 300.0");
    let w = warnings(&mm);
    for field in ["l", "r0", "R_rail", "h"] {
        assert!(
            w.iter()
                .any(|x| x.contains(&format!("field `dimensional.{field}`: "))),
            "{field}: {w:#?}"
        );
    }
    assert!(w.iter().any(|x| x.contains("lengths in mm?")), "{w:#?}");
    // the axle load against the masses: (1400 + 20000/2) x 9.80665 = 111 796 N
    // (the creep coefficients, compared with that load, warn too)
    let w = warnings(&wagon_with("W", "W = 111.834"));
    assert!(
        w[0].contains("field `dimensional.W`") && w[0].contains("111796 N"),
        "{}",
        w[0]
    );
    assert!(
        w[1..]
            .iter()
            .all(|x| x.contains("`dimensional.f") && x.contains("times the axle load")),
        "{w:#?}"
    );
    // a loss factor given as a percentage
    let w = warnings(&WAGON.replace("units = \"si\"", "units = \"si\"\ng = 30"));
    assert_eq!(w.len(), 1, "{w:#?}");
    assert!(
        w[0].contains("field `g`") && w[0].contains("not a percentage"),
        "{}",
        w[0]
    );
    // non-dimensional groups far outside any real vehicle's
    let w = warnings(&huntmap::vehicle::BUILTIN_TOML.replace("rho = 4.4", "rho = 4400.0"));
    assert_eq!(w.len(), 1, "{w:#?}");
    assert!(
        w[0].contains("field `nondimensional.rho`: the body/wheelset mass ratio m'/m = 4400"),
        "{}",
        w[0]
    );
    // every warning is one line
    for x in warnings(&tonnes).iter().chain(&warnings(&mm)) {
        assert!(!x.contains('\n'), "{x}");
    }
}

#[test]
fn built_in_vehicles_by_name_and_near_misses() {
    let si = load("wickens1965-si").unwrap();
    let file = load("vehicles/wickens1965-si.toml").unwrap();
    assert_eq!(si.nd, file.nd);
    let e = load("wickens").unwrap_err().to_string();
    assert!(
        e.contains("did you mean `wickens1965`?")
            && e.contains("wickens1965-imperial, wickens1965-si"),
        "{e}"
    );
    // a path that does not exist stays an I/O error naming it
    let e = load("wagon.toml").unwrap_err().to_string();
    assert!(e.contains("vehicle file wagon.toml: No such file"), "{e}");
}

/// K*(v, nu) of docs/MODEL.md §3, the complex suspension stiffness that puts a root
/// of one group at s = i nu, written out here from the rank-one formula.
fn k_star(
    v: &huntmap::model::Vehicle,
    group: huntmap::model::Group,
    kappa: f64,
    speed: f64,
    nu: f64,
) -> nalgebra::Complex<f64> {
    use nalgebra::Complex;
    let p = v.params(group, speed);
    let s = Complex::new(0.0, nu);
    let a = s * s * kappa + s * (p.mu_lat / speed) + p.eps2g;
    let by = s * s * (kappa * p.j) + s * (p.mu / speed);
    let z = a * by + p.mu * p.mu_lat * p.alpha;
    let body = s * s * (p.rho_b / 2.0);
    -body * z / (body * by + z)
}

/// [`k_star`] at a critical point of the wagon's report, its speed and frequency
/// made non-dimensional with the wagon's V0 = 30 m/s and l = 0.75 m.
fn k_star_at(
    v: &huntmap::model::Vehicle,
    group: huntmap::model::Group,
    kappa: f64,
    c: &huntmap::report::CriticalSpeed,
) -> (nalgebra::Complex<f64>, f64) {
    let speed = c.speed_m_s / 30.0;
    let nu = c.frequency_hz * 2.0 * std::f64::consts::PI * 0.75 / 30.0;
    (k_star(v, group, kappa, speed, nu), nu)
}

#[test]
fn report_uses_the_files_damping() {
    use huntmap::model::Units;
    use huntmap::report::report_in;
    let undamped = report_in(&load("tests/data/wagon.toml").unwrap(), Units::Si).unwrap();
    // hysteretic g = 0.3: at kappa = 0 the exact speeds are those of eqs. 16-18
    // (exact there) with the file's g, and differ from the undamped vehicle's
    let v = load("tests/data/wagon-g.toml").unwrap();
    assert_eq!(v.g, 0.3);
    let r = report_in(&v, Units::Si).unwrap();
    assert_eq!(r.damping, huntmap::report::Damping::Hysteretic { g: 0.3 });
    let mut compared = 0;
    for (gr, gu) in r.groups.iter().zip(&undamped.groups) {
        let mut p = v.params(gr.group, 1.0);
        p.kappa = 0.0;
        let expected = huntmap::closed_form::eq16_18_critical(&p);
        assert_eq!(expected.len(), 2, "{expected:?}");
        let exact = &gr.exact[1].body;
        assert_eq!(exact.len(), 2, "{exact:?}");
        for (e, (speed, nu)) in exact.iter().zip(&expected) {
            assert!(
                rel(e.speed_m_s, speed * 30.0) < 1e-8,
                "{} vs {}",
                e.speed_m_s,
                speed * 30.0
            );
            let hz = nu * 30.0 / (2.0 * std::f64::consts::PI * 0.75);
            assert!(rel(e.frequency_hz, hz) < 1e-8);
            compared += 1;
        }
        assert!(exact[0].onset && !exact[1].onset);
        // the undamped wagon has one kappa = 0 onset, lower
        assert_eq!(gu.exact[1].body.len(), 1);
        assert!(gu.exact[1].body[0].speed_m_s < exact[0].speed_m_s - 0.1);
        // kappa = 1: every critical point has K* = eps2 (1 + i g)
        for c in gr.exact[0].body.iter().chain(&gr.exact[0].wheelset) {
            let (k, _) = k_star_at(&v, gr.group, 1.0, c);
            assert!(
                rel(k.re, v.nd.eps2) < 1e-7 && (k.im / k.re - 0.3).abs() < 1e-7,
                "{k}"
            );
            compared += 1;
        }
    }
    assert!(compared >= 8, "{compared}");
    let text = r.to_text();
    assert!(
        text.contains("suspension damping: hysteretic, loss factor g = 0.3"),
        "{text}"
    );
    assert!(
        text.contains("exact critical speeds, g = 0.3, searched"),
        "{text}"
    );

    // viscous c2 = 20 kN s/m: every critical point has K* = eps2 + i eta nu
    let v = load("tests/data/wagon-visc.toml").unwrap();
    let eta = 2.0 * 2.0e4 * 0.75 / (1400.0 * 30.0);
    assert!(rel(v.nd.eta, eta) < 1e-14);
    let r = report_in(&v, Units::Si).unwrap();
    let mut compared = 0;
    for gr in &r.groups {
        for (e, kappa) in gr.exact.iter().zip([1.0, 0.0]) {
            for c in e.body.iter().chain(&e.wheelset) {
                let (k, nu) = k_star_at(&v, gr.group, kappa, c);
                assert!(rel(k.re, v.nd.eps2) < 1e-7, "{k} vs {}", v.nd.eps2);
                assert!(rel(k.im, eta * nu) < 1e-7, "{k} vs eta nu {}", eta * nu);
                compared += 1;
            }
        }
    }
    assert!(compared >= 6, "{compared}");
    let text = r.to_text();
    assert!(
        text.contains("viscous damper, c2 = 20000 N s/m per side, eta = 2 c2 l/(m V0) = 0.714286"),
        "{text}"
    );
}
