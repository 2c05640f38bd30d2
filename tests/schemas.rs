//! The serde schemas of `huntmap report --json` and the sidecar axes, and the typed
//! error variants: the same bytes and texts as the hand-written JSON and the bare
//! `Request` errors they replaced, with the new structure a caller can act on.

use huntmap::grid::{parse_fixed, Axis, Grid, Quantity};
use huntmap::model::{Param, Units};
use huntmap::report::{report, report_in, DampingJson};
use huntmap::vehicle::load as builtin;
use huntmap::Error;

fn negative_cone() -> huntmap::model::Vehicle {
    let mut v = builtin("wickens1965").unwrap();
    v.nd.alpha = -0.2;
    v
}

/// Keys of every object in document order, recursively.
fn keys_in_order(v: &serde_json::Value, out: &mut Vec<Vec<String>>) {
    match v {
        serde_json::Value::Object(m) => {
            out.push(m.keys().cloned().collect());
            m.values().for_each(|x| keys_in_order(x, out));
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| keys_in_order(x, out)),
        _ => {}
    }
}

#[test]
fn report_schema_serialised_directly_is_the_json_value_byte_for_byte() {
    // the README's key order is the sorted order serde_json's Value writes; the
    // schema structs declare their fields in it, so both paths give the same bytes
    for (vehicle, units) in [
        (builtin("wickens1965").unwrap(), Units::Imperial),
        (builtin("wickens1965-si").unwrap(), Units::Si),
        (negative_cone(), Units::Imperial),
    ] {
        let r = report_in(&vehicle, units).unwrap();
        let direct = serde_json::to_string_pretty(&r.schema()).unwrap();
        let value = serde_json::to_string_pretty(&r.to_json()).unwrap();
        assert_eq!(direct, value, "{}", vehicle.name);
        let mut keys = Vec::new();
        keys_in_order(&serde_json::from_str(&direct).unwrap(), &mut keys);
        for k in keys {
            let mut sorted = k.clone();
            sorted.sort();
            assert_eq!(k, sorted);
        }
    }
}

#[test]
fn report_schema_values() {
    let r = report(&builtin("wickens1965").unwrap()).unwrap();
    let s = r.schema();
    assert_eq!(s.vehicle, "wickens1965");
    assert_eq!(s.units, "imperial");
    assert_eq!(
        s.damping,
        DampingJson::Undamped {
            g: 0.0,
            law: "none"
        }
    );
    assert_eq!(
        s.groups.keys().copied().collect::<Vec<_>>(),
        ["lateral", "yaw"]
    );
    let lat = &s.groups["lateral"];
    let c = &r.groups[0].closed;
    // every finite closed-form speed has its m/s twin, 0.3048 m per ft
    assert_eq!(lat.closed_form.eq31_speed_ft_s, c.eq31_speed_ft_s);
    assert_eq!(
        lat.closed_form.eq31_speed_m_s,
        Some(c.eq31_speed_ft_s * 0.3048)
    );
    assert_eq!(lat.divergence, None);
    let j = r.to_json();
    assert!(j["groups"]["lateral"].get("divergence").is_none());
    assert_eq!(
        j["groups"]["yaw"]["exact"]["kappa1"]["body"][0]["onset"],
        serde_json::json!(s.groups["yaw"].exact.kappa1.body[0].onset)
    );

    // alpha < 0: the closed forms are not defined (null, the m/s twin too: the
    // key was left out), nor eq. 10's frequency and eq. 21's least damping
    // (they were numbers while the text said "not defined"), a divergence
    let r = report(&negative_cone()).unwrap();
    let j = r.to_json();
    let cf = &j["groups"]["lateral"]["closed_form"];
    for key in [
        "eq10_speed_ft_s",
        "eq10_speed_m_s",
        "eq12_limit_stiff_gravity_m_s",
        "eq31_speed_m_s",
        "eq33_speed_m_s",
        "eq10_frequency_hz",
        "eq21_min_damping_g",
    ] {
        assert!(cf.get(key).is_some_and(|v| v.is_null()), "{key}: {cf}");
    }
    let d = &j["groups"]["lateral"]["divergence"];
    assert_eq!(d["onset_speed_ft_s"], serde_json::json!(0.0));
    assert!(d["growth_rate_at_lowest_speed"].as_f64().unwrap() > 0.0);
}

#[test]
fn viscous_damping_schema() {
    let v = huntmap::vehicle::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/wagon-visc.toml"
    ))
    .unwrap();
    let r = report_in(&v, Units::Si).unwrap();
    let DampingJson::Viscous {
        c2,
        c2_unit,
        eta,
        law,
    } = r.schema().damping
    else {
        panic!("a viscous damper: {:?}", r.schema().damping);
    };
    assert_eq!((c2_unit, law), ("N s/m", "viscous"));
    assert_eq!(eta, v.nd.eta);
    assert_eq!(c2, v.dimensional.as_ref().map(|d| d.c2));
    let text = serde_json::to_string(&r.to_json()["damping"]).unwrap();
    assert!(text.starts_with("{\"c2\":"), "{text}");
    assert!(text.contains("\"c2_unit\":\"N s/m\",\"eta\":"), "{text}");
}

#[test]
fn sidecar_axes_schema() {
    let grid = Grid::new(
        vec![
            Axis::parse("speed:10:250:5", "--x").unwrap(),
            Axis::parse("k2:1e4:1e6:3:log", "--y").unwrap(),
        ],
        vec![parse_fixed("g=0.25").unwrap()],
        Units::Si,
    )
    .unwrap();
    let text = serde_json::to_string(&grid.axes_json()).unwrap();
    assert_eq!(
        text,
        "[{\"count\":5,\"end\":250.0,\"name\":\"speed\",\"numpy_axis\":1,\"role\":\"x\",\"spacing\":\"linear\",\"start\":10.0,\"unit\":\"m/s\"},\
         {\"count\":3,\"end\":1000000.0,\"name\":\"k2\",\"numpy_axis\":0,\"role\":\"y\",\"spacing\":\"log\",\"start\":10000.0,\"unit\":\"N/m\"}]"
    );
    assert_eq!(
        serde_json::to_string(&grid.fixed_json()).unwrap(),
        "{\"g\":{\"unit\":\"-\",\"value\":0.25}}"
    );
    // the schema serialised directly: the same bytes
    assert_eq!(serde_json::to_string(&grid.axes_schema()).unwrap(), text);
}

#[test]
fn flag_errors_name_their_flag_with_the_same_text() {
    let e = Axis::parse("speed:10:5:8", "--y").unwrap_err();
    assert_eq!(e.flag(), Some("--y"));
    assert_eq!(
        e.to_string(),
        "--y speed:10:5:8: START 10 must be below END 5 (expected NAME:START:END:COUNT[:log], e.g. speed:10:250:512)"
    );
    let e = parse_fixed("g=-1").unwrap_err();
    assert_eq!(e.flag(), Some("--fixed"));
    assert_eq!(e.to_string(), "--fixed g: must be >= 0, got -1");
    let e = parse_fixed("g").unwrap_err();
    assert!(matches!(&e, Error::Flag { flag, .. } if flag == "--fixed"));
    assert_eq!(e.to_string(), "--fixed g: expected NAME=VALUE, e.g. g=0.5");
    let e = Grid::new(
        vec![Axis::parse("speed:10:250:5", "--x").unwrap()],
        vec![parse_fixed("speed=3").unwrap()],
        Units::Imperial,
    )
    .unwrap_err();
    assert_eq!(e.flag(), Some("--fixed"));
    assert_eq!(
        e.to_string(),
        "--fixed speed: that parameter is already an axis (or fixed twice)"
    );
}

#[test]
fn fixed_values_out_of_range_name_the_flag() {
    let grid = Grid::new(
        vec![Axis::parse("speed:10:250:5", "--x").unwrap()],
        vec![parse_fixed("kappa=1e-12").unwrap()],
        Units::Imperial,
    )
    .unwrap();
    let v = builtin("wickens1965").unwrap();
    let e = grid
        .base_params(&v, huntmap::model::Group::Lateral)
        .unwrap_err();
    assert_eq!(e.flag(), Some("--fixed"));
    assert_eq!(
        e.to_string(),
        "--fixed kappa=1e-12: kappa = 1e-12 must be 0 or lie within 1e-9..1e9 in magnitude \
         (the range the characteristic polynomial is computed in; check the units)"
    );
}

#[test]
fn unknown_names_carry_the_suggestion() {
    let axes = "speed, eps2, k2, g, kappa, epsg, alpha, eta, c2";
    match Quantity::parse("sped").unwrap_err() {
        Error::UnknownName {
            kind,
            name,
            suggestion,
            message,
        } => {
            assert_eq!((kind, name.as_str()), ("axis", "sped"));
            assert_eq!(suggestion.as_deref(), Some("speed"));
            assert_eq!(
                message,
                format!("unknown axis `sped`; did you mean `speed`? (axes: {axes})")
            );
        }
        e => panic!("{e:?}"),
    }
    match Quantity::parse("zzzzzz").unwrap_err() {
        Error::UnknownName {
            suggestion,
            message,
            ..
        } => {
            assert_eq!(suggestion, None);
            assert_eq!(message, format!("unknown axis `zzzzzz` (axes: {axes})"));
        }
        e => panic!("{e:?}"),
    }
    let e = Quantity::parse("conicity").unwrap_err();
    assert!(matches!(
        &e,
        Error::UnknownName {
            suggestion: None,
            ..
        }
    ));
    assert!(e
        .to_string()
        .starts_with("`conicity` is not an axis: the conicity lambda"));
    let e = Param::parse("zeta").unwrap_err();
    assert!(matches!(
        &e,
        Error::UnknownName {
            kind: "parameter",
            ..
        }
    ));
    // inside an axis spec: the flag's error, the name's message within it
    let e = Axis::parse("sped:1:2:3", "--x").unwrap_err();
    assert_eq!(e.flag(), Some("--x"));
    assert!(e.to_string().contains("did you mean `speed`?"));
}

#[test]
fn render_and_output_errors_keep_their_text() {
    assert_eq!(
        Error::render("drawing failed: x").to_string(),
        "numerical failure: drawing failed: x"
    );
    assert_eq!(
        Error::Output("field has 3 values, expected 4".into()).to_string(),
        "numerical failure: field has 3 values, expected 4"
    );
}

#[test]
fn the_nondimensional_groups_of_a_part_and_a_sidecar_are_one_struct_with_the_old_bytes() {
    // a part lists `eta`, a field's sidecar does not: one struct, the key
    // skipped where absent, both the bytes of the two structs it replaced
    use huntmap::run::sidecar::NonDimJson;
    let mut v = builtin("wickens1965").unwrap();
    v.nd.eta = 0.25;
    let n = &v.nd;
    let old_sidecar = serde_json::json!({
        "alpha": n.alpha, "rho": n.rho, "sigma": n.sigma, "h": n.h, "j": n.j,
        "mu": n.mu, "mu_lat": n.mu_lat, "eps2": n.eps2, "eps2g": n.eps2g,
    });
    let mut old_part = old_sidecar.clone();
    old_part["eta"] = 0.25.into();
    let sidecar = serde_json::to_value(NonDimJson::new(n, false)).unwrap();
    let part = serde_json::to_value(NonDimJson::new(n, true)).unwrap();
    assert_eq!(sidecar.to_string(), old_sidecar.to_string());
    assert_eq!(part.to_string(), old_part.to_string());
    assert!(sidecar.get("eta").is_none());
    assert_eq!(part["eta"], 0.25);
    // as the formats carry them: a part's vehicle, a field's sidecar
    let grid = Grid::new(
        vec![Axis::parse("speed:5:250:4", "--x").unwrap()],
        Vec::new(),
        Units::Imperial,
    )
    .unwrap();
    let req = huntmap::map::MapRequest {
        vehicle: v.clone(),
        vehicle_source: "wickens1965".into(),
        grid,
        groups: vec![huntmap::model::Group::Lateral],
        options: Default::default(),
        field: None,
        png: None,
        color: huntmap::figures::ColorMode::Regions,
        boundary: Vec::new(),
        slab: None,
        layers: Vec::new(),
        svg: None,
        speed_unit: Default::default(),
    };
    let part = serde_json::to_value(huntmap::slab::PartRequest::new(&req)).unwrap();
    assert_eq!(part["vehicle"]["nd"].to_string(), old_part.to_string());
    let side = huntmap::run::sidecar(&req, &Default::default());
    assert_eq!(
        side["vehicle"]["nondimensional"].to_string(),
        old_sidecar.to_string()
    );
}
