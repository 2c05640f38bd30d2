//! The parameter registry (`registry!` in src/model.rs) against everything it must
//! agree with: the CPU kernel's `Point::set` and `P_*` codes, the GPU parameter
//! block (`GpuParams`, its layout and upload), the CLI names, units and labels, and
//! the WGSL shader, parsed with naga: its `Params` struct (names, offsets, sizes),
//! its `P_*` constants, the `set_param` switch, its `Point` struct and the size of
//! one output element.

use huntmap::cpu::stability::{self, Point, Setup, OUT_WIDTH};
use huntmap::gpu::{
    params64_bytes, params_bytes, stability_shader, PARAMS64_LAYOUT, PARAMS64_SIZE, PARAMS_LAYOUT,
    PARAMS_SIZE,
};
use huntmap::grid::{Quantity, QUANTITIES, QUANTITY_NAMES};
use huntmap::model::{codes, Param, Params, Rule, Units, PARAMS};
use naga::{AddressSpace, Expression, Literal, Module, Statement, SwitchValue, TypeInner};
use std::collections::HashSet;

const SHADER: &str = include_str!("../shaders/stability.wgsl");

/// `src` parsed and validated with naga's `capabilities`.
fn parse_with(src: &str, name: &str, capabilities: naga::valid::Capabilities) -> Module {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name} does not validate: {e:?}"));
    module
}

fn parse(src: &str, name: &str) -> Module {
    parse_with(src, name, naga::valid::Capabilities::default())
}

/// The shader's `const NAME: u32` values.
fn u32_constants(m: &Module) -> Vec<(String, u32)> {
    m.constants
        .iter()
        .filter_map(|(_, c)| match m.global_expressions[c.init] {
            Expression::Literal(Literal::U32(v)) => Some((c.name.clone()?, v)),
            _ => None,
        })
        .collect()
}

/// The shader's type of that name.
fn named_type<'a>(m: &'a Module, name: &str) -> &'a naga::Type {
    m.types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("the shader has no type {name}"))
        .1
}

/// The shader's global variable of that name.
fn global<'a>(m: &'a Module, name: &str) -> &'a naga::GlobalVariable {
    m.global_variables
        .iter()
        .find(|(_, g)| g.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("the shader has no global `{name}`"))
        .1
}

/// (name, offset, size) of each member of the named struct.
fn struct_layout(m: &Module, name: &str) -> Vec<(String, usize, usize)> {
    let ty = named_type(m, name);
    let TypeInner::Struct { members, .. } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    members
        .iter()
        .map(|mb| {
            (
                mb.name.clone().unwrap(),
                mb.offset as usize,
                m.types[mb.ty].inner.size(m.to_ctx()) as usize,
            )
        })
        .collect()
}

fn struct_size(m: &Module, name: &str) -> usize {
    named_type(m, name).inner.size(m.to_ctx()) as usize
}

/// A host layout table (`PARAMS_LAYOUT`, `PARAMS64_LAYOUT`) as [`struct_layout`]
/// gives the shader's, leaving out the entries named in `skip`.
fn host_layout(layout: &[(&str, usize, usize)], skip: &[&str]) -> Vec<(String, usize, usize)> {
    layout
        .iter()
        .filter(|l| !skip.contains(&l.0))
        .map(|&(n, o, s)| (n.to_string(), o, s))
        .collect()
}

/// Field names of a struct in declaration order, from its `Debug` output
/// (`Point { alpha: 1.0, rho_b: 2.0, ... }`).
fn debug_fields(debug: &str) -> Vec<String> {
    let inner = &debug[debug.find('{').unwrap() + 1..debug.rfind('}').unwrap()];
    inner
        .split(',')
        .map(|kv| kv.split(':').next().unwrap().trim().to_string())
        .filter(|k| !k.is_empty())
        .collect()
}

/// A `$ty` (`Params` or the kernel's `Point`) whose fields all differ: field k
/// holds 1 + k.
macro_rules! distinct {
    ($ty:ident) => {
        $ty {
            alpha: 1.0,
            rho_b: 2.0,
            j: 3.0,
            mu: 4.0,
            mu_lat: 5.0,
            eps2: 6.0,
            eps2g: 7.0,
            g: 8.0,
            kappa: 9.0,
            eta: 10.0,
            v: 11.0,
        }
    };
}

/// A point whose fields all differ: field k holds 1 + k.
fn distinct_point() -> Point<f32> {
    distinct!(Point)
}

/// The setup both upload tests write: two groups with rho_b 20 and 21, eps2 on a
/// 300-point x axis, no y parameter, ny 7.
fn upload_setup<T>(base: Point<T>, rho_b: [T; 2]) -> Setup<T> {
    Setup {
        base,
        rho_b,
        n_groups: 2,
        x_param: stability::P_EPS2,
        y_param: stability::P_NONE,
        nx: 300,
        ny: 7,
    }
}

/// The words of [`upload_setup`] other than its point, read back from an upload by
/// field name: `float_at` in the block's precision, `u32_at` for the counts.
fn assert_setup_words<T: PartialEq + std::fmt::Debug + From<f32>>(
    float_at: impl Fn(&str) -> T,
    u32_at: impl Fn(&str) -> u32,
) {
    assert_eq!(float_at("rho_b0"), T::from(20.0));
    assert_eq!(float_at("rho_b1"), T::from(21.0));
    assert_eq!(u32_at("n_groups"), 2);
    assert_eq!(u32_at("x_param"), 1);
    assert_eq!(u32_at("y_param"), 255);
    assert_eq!(u32_at("nx"), 300);
    assert_eq!(u32_at("ny"), 7);
}

/// Value of a named field in a `Debug` print.
fn debug_value(debug: &str, field: &str) -> String {
    let inner = &debug[debug.find('{').unwrap() + 1..debug.rfind('}').unwrap()];
    inner
        .split(',')
        .find_map(|kv| {
            let (k, v) = kv.split_once(':')?;
            (k.trim() == field).then(|| v.trim().to_string())
        })
        .unwrap_or_else(|| panic!("no field {field} in {debug}"))
}

#[test]
fn registry_codes_are_the_enum_discriminants_and_the_kernel_constants() {
    // the kernel's codes as the shader and the part files have always used them
    let expected = [
        (Param::Speed, "speed", "v", "P_SPEED", 0),
        (Param::Eps2, "eps2", "eps2", "P_EPS2", 1),
        (Param::G, "g", "g", "P_G", 2),
        (Param::Kappa, "kappa", "kappa", "P_KAPPA", 3),
        (Param::Eps2g, "epsg", "eps2g", "P_EPS2G", 4),
        (Param::Alpha, "alpha", "alpha", "P_ALPHA", 5),
        (Param::Eta, "eta", "eta", "P_ETA", 6),
    ];
    assert_eq!(PARAMS.len(), expected.len());
    for (spec, (p, name, field, constant, code)) in PARAMS.iter().zip(expected) {
        assert_eq!(spec.param, p);
        assert_eq!(
            (spec.name, spec.field, spec.constant, spec.code),
            (name, field, constant, code)
        );
        assert_eq!(p as u32, code);
        assert_eq!(p.code(), code);
        assert_eq!(p.spec(), spec);
    }
    assert_eq!(
        [
            stability::P_SPEED,
            stability::P_EPS2,
            stability::P_G,
            stability::P_KAPPA,
            stability::P_EPS2G,
            stability::P_ALPHA,
            stability::P_ETA,
        ],
        [0, 1, 2, 3, 4, 5, 6]
    );
    assert_eq!(stability::P_NONE, 255);
    assert_eq!(codes::P_NONE, 255);
    assert!(PARAMS.iter().all(|s| s.code != codes::P_NONE));
}

#[test]
fn params_get_with_and_point_set_touch_the_registry_field() {
    let base = distinct!(Params);
    // Params and the kernel's Point have the same fields in the same order
    assert_eq!(
        debug_fields(&format!("{base:?}")),
        debug_fields(&format!("{:?}", distinct_point()))
    );
    for spec in PARAMS {
        let before = format!("{base:?}");
        assert_eq!(
            debug_value(&before, spec.field),
            format!("{:?}", base.get(spec.param))
        );
        let after = format!("{:?}", base.with(spec.param, -42.5));
        assert_eq!(debug_value(&after, spec.field), "-42.5", "{}", spec.name);
        // nothing else changed
        for f in debug_fields(&before) {
            if f != spec.field {
                assert_eq!(debug_value(&after, &f), debug_value(&before, &f));
            }
        }

        let mut p = distinct_point();
        let before = format!("{p:?}");
        p.set(spec.code, -42.5);
        let after = format!("{p:?}");
        assert_eq!(
            debug_value(&after, spec.field),
            "-42.5",
            "{}",
            spec.constant
        );
        for f in debug_fields(&before) {
            if f != spec.field {
                assert_eq!(debug_value(&after, &f), debug_value(&before, &f));
            }
        }
    }
    // P_NONE sets nothing
    let mut p = distinct_point();
    p.set(codes::P_NONE, -1.0);
    assert_eq!(p, distinct_point());
}

#[test]
fn names_aliases_units_and_labels_come_from_the_registry() {
    assert_eq!(
        QUANTITY_NAMES,
        ["speed", "eps2", "k2", "g", "kappa", "epsg", "alpha", "eta", "c2"]
    );
    let mut seen = HashSet::new();
    for q in QUANTITIES {
        for n in std::iter::once(&q.name).chain(q.aliases) {
            assert!(seen.insert(*n), "name {n} twice");
            assert_eq!(Quantity::parse(n).unwrap(), q.quantity);
        }
        assert_eq!(q.quantity.name(), q.name);
        assert_eq!(q.quantity.param(), q.param);
    }
    assert_eq!(Quantity::parse("eps2g").unwrap(), Quantity::Epsg);
    assert_eq!(Quantity::K2.param(), Param::Eps2);
    assert_eq!(Quantity::C2.param(), Param::Eta);
    // every parameter is reachable from the CLI
    for spec in PARAMS {
        assert!(
            QUANTITIES.iter().any(|q| q.param == spec.param),
            "{}",
            spec.name
        );
        assert_eq!(Param::parse(spec.name).unwrap(), spec.param);
        for a in spec.aliases {
            assert_eq!(Param::parse(a).unwrap(), spec.param);
        }
    }
    assert_eq!(Param::parse("v").unwrap(), Param::Speed);
    assert_eq!(
        Param::parse("mass").unwrap_err().to_string(),
        "unknown parameter `mass`: expected one of speed, eps2, g, kappa, epsg, alpha, eta"
    );
    assert_eq!(Quantity::Speed.unit(Units::Imperial), "ft/s");
    assert_eq!(Quantity::Speed.unit(Units::Si), "m/s");
    assert_eq!(Quantity::K2.unit(Units::Imperial), "lbf/ft");
    assert_eq!(Quantity::C2.unit(Units::Si), "N s/m");
    assert_eq!(Quantity::Alpha.unit(Units::Si), "-");
    assert_eq!(Quantity::Alpha.spec().rule, Rule::Any);
    assert_eq!(
        huntmap::figures::axis_title(Quantity::K2, Units::Si, true),
        "lateral stiffness per side k₂ [N/m], log scale"
    );
    assert_eq!(
        huntmap::figures::axis_title(Quantity::Epsg, Units::Imperial, false),
        "gravitational stiffness ε₂~ [-]"
    );
}

#[test]
fn quantity_rules_give_the_same_messages() {
    let e = huntmap::grid::parse_fixed("speed=0")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "--fixed speed: speed must be > 0 (the creep terms mu/v are singular at zero speed), got 0"
    );
    let e = huntmap::grid::parse_fixed("c2=-1").unwrap_err().to_string();
    assert_eq!(e, "--fixed c2: must be >= 0, got -1");
    assert!(huntmap::grid::parse_fixed("alpha=-1").is_ok());
}

#[test]
fn gpu_parameter_block_layout_and_upload() {
    // independent expectation: 20 four-byte words, eta in word 16 (it came after
    // ny), the block padded to a multiple of 16 bytes for the uniform
    assert_eq!(PARAMS_SIZE, 80);
    assert_eq!(PARAMS_LAYOUT.len(), 20);
    let mut end = 0;
    for &(name, offset, size) in PARAMS_LAYOUT {
        assert_eq!(offset, end, "{name}: gap before it");
        assert_eq!(size, 4, "{name}");
        end = offset + size;
    }
    assert_eq!(end, PARAMS_SIZE);
    let offset_of = |f: &str| {
        PARAMS_LAYOUT
            .iter()
            .find(|l| l.0 == f)
            .unwrap_or_else(|| panic!("GpuParams has no field {f}"))
            .1
    };
    assert_eq!(offset_of("eta"), 64);
    assert_eq!(offset_of("v"), 32);

    let setup = upload_setup(distinct_point(), [20.0, 21.0]);
    let bytes = params_bytes(&setup);
    assert_eq!(bytes.len(), PARAMS_SIZE);
    let word = |f: &str| {
        let o = offset_of(f);
        [bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]
    };
    let f32_at = |f: &str| f32::from_le_bytes(word(f));
    let u32_at = |f: &str| u32::from_le_bytes(word(f));
    // every swept parameter lands in its registry field
    for spec in PARAMS {
        let mut p = setup.base;
        p.set(spec.code, 0.0);
        // the value set before is the distinct one of the field the code names
        let expected: f32 = debug_value(&format!("{:?}", setup.base), spec.field)
            .parse()
            .unwrap();
        assert_ne!(p, setup.base, "{}", spec.name);
        assert_eq!(f32_at(spec.field), expected, "{}", spec.field);
    }
    assert_eq!(f32_at("j"), 3.0);
    assert_eq!(f32_at("mu"), 4.0);
    assert_eq!(f32_at("mu_lat"), 5.0);
    assert_setup_words(f32_at, u32_at);
    for pad in ["pad0", "pad1", "pad2"] {
        assert_eq!(u32_at(pad), 0);
    }
}

#[test]
fn every_shader_parses_and_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "wgsl") {
            let src = std::fs::read_to_string(&path).unwrap();
            parse(&src, &path.display().to_string());
            n += 1;
        }
    }
    assert!(n >= 1, "no shader in {}", dir.display());
}

#[test]
fn shader_params_struct_matches_gpu_params() {
    let m = parse(SHADER, "stability.wgsl");
    let wgsl = struct_layout(&m, "Params");
    let rust = host_layout(PARAMS_LAYOUT, &[]);
    assert_eq!(wgsl, rust, "WGSL Params vs GpuParams (name, offset, size)");
    assert_eq!(struct_size(&m, "Params"), PARAMS_SIZE);
    // the uniform the kernel reads is that struct
    let params = global(&m, "params");
    assert_eq!(params.space, AddressSpace::Uniform);
    assert_eq!(m.types[params.ty].name.as_deref(), Some("Params"));
    // every swept parameter has a f32 field there
    for spec in PARAMS {
        assert!(
            wgsl.iter().any(|(n, _, s)| n == spec.field && *s == 4),
            "{}",
            spec.field
        );
    }
}

#[test]
fn shader_constants_match_the_registry() {
    let m = parse(SHADER, "stability.wgsl");
    let consts = u32_constants(&m);
    let get = |name: &str| {
        consts
            .iter()
            .find(|c| c.0 == name)
            .unwrap_or_else(|| panic!("the shader has no constant {name}"))
            .1
    };
    for spec in PARAMS {
        assert_eq!(get(spec.constant), spec.code, "{}", spec.constant);
    }
    assert_eq!(get("P_NONE"), stability::P_NONE);
    assert_eq!(get("RUN") as usize, stability::RUN);
    // no parameter code in the shader that the registry does not know
    for (name, v) in &consts {
        if name.starts_with("P_") && name != "P_NONE" {
            assert!(
                PARAMS.iter().any(|s| s.constant == name && s.code == *v),
                "shader constant {name} = {v} is not in the registry"
            );
        }
    }
}

#[test]
fn shader_set_param_sets_the_registry_field() {
    let m = parse(SHADER, "stability.wgsl");
    let point = struct_layout(&m, "Point");
    // the shader's Point has the CPU twin's fields, in order
    let names: Vec<String> = point.iter().map(|p| p.0.clone()).collect();
    assert_eq!(names, debug_fields(&format!("{:?}", distinct_point())));

    let (_, f) = m
        .functions
        .iter()
        .find(|(_, f)| f.name.as_deref() == Some("set_param"))
        .expect("fn set_param");
    let cases = f
        .body
        .iter()
        .find_map(|s| match s {
            Statement::Switch { cases, .. } => Some(cases),
            _ => None,
        })
        .expect("set_param switches on the code");
    let mut found = Vec::new();
    for case in cases {
        let code = match case.value {
            SwitchValue::U32(v) => v,
            SwitchValue::Default => {
                assert!(
                    !case
                        .body
                        .iter()
                        .any(|s| matches!(s, Statement::Store { .. })),
                    "the default case sets nothing"
                );
                continue;
            }
            SwitchValue::I32(v) => panic!("i32 case {v}"),
        };
        assert!(!case.fall_through);
        let stores: Vec<_> = case
            .body
            .iter()
            .filter_map(|s| match s {
                Statement::Store { pointer, .. } => Some(*pointer),
                _ => None,
            })
            .collect();
        assert_eq!(stores.len(), 1, "case {code}: one store");
        let Expression::AccessIndex { base, index } = f.expressions[stores[0]] else {
            panic!("case {code}: the store is not to a field");
        };
        // into the pointer argument, through a field of Point
        assert!(
            matches!(f.expressions[base], Expression::FunctionArgument(0)),
            "case {code}: store into the argument p"
        );
        found.push((code, names[index as usize].clone()));
    }
    let expected: Vec<(u32, String)> = PARAMS
        .iter()
        .map(|s| (s.code, s.field.to_string()))
        .collect();
    assert_eq!(found, expected, "set_param cases (code, Point field)");
}

#[test]
fn shader_output_element_matches_the_rust_width() {
    let m = parse(SHADER, "stability.wgsl");
    let out = global(&m, "out");
    assert!(matches!(out.space, AddressSpace::Storage { .. }));
    let TypeInner::Array { base, stride, .. } = m.types[out.ty].inner else {
        panic!("out is not an array");
    };
    // one point's values: OUT_WIDTH f32 (16 bytes today)
    let element = m.types[base].inner.size(m.to_ctx()) as usize;
    assert_eq!(element, OUT_WIDTH * std::mem::size_of::<f32>());
    assert_eq!(stride as usize, OUT_WIDTH * std::mem::size_of::<f32>());
    assert_eq!(element, 16);
}

/// The shader's f64 build (`huntmap::gpu::stability_shader(true)`), parsed and
/// validated with naga's f64 capability (the device requires SHADER_F64).
fn parse_f64_build() -> Module {
    parse_with(
        &stability_shader(true),
        "the f64 build",
        naga::valid::Capabilities::FLOAT64,
    )
}

/// The shader's `const NAME` float values (f32 or f64), as f64.
fn float_constant(m: &Module, name: &str) -> f64 {
    let c = m
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no const {name}"))
        .1;
    match m.global_expressions[c.init] {
        Expression::Literal(Literal::F32(v)) => v as f64,
        Expression::Literal(Literal::F64(v)) => v,
        ref e => panic!("{name} = {e:?}"),
    }
}

#[test]
fn the_f64_build_differs_only_in_its_precision_block() {
    let f64_src = stability_shader(true);
    assert_eq!(stability_shader(false), SHADER);
    let begin = SHADER.find("// PRECISION BEGIN").unwrap();
    let end = SHADER.find("// PRECISION END").unwrap() + "// PRECISION END".len();
    assert!(f64_src.starts_with(&SHADER[..begin]));
    assert!(f64_src.ends_with(&SHADER[end..]));
    assert!(f64_src.contains("alias R = f64;"));
    assert!(SHADER[begin..end].contains("alias R = f32;"));
    // the tolerances are the CPU twin's in each precision (T::EPSILON, its square
    // root, real_tol 1e-4 in f32 and 1e-9 in f64: src/cpu/stability.rs)
    let m32 = parse(SHADER, "stability.wgsl");
    assert_eq!(float_constant(&m32, "EPS"), f32::EPSILON as f64);
    assert_eq!(float_constant(&m32, "SQRT_EPS"), f32::EPSILON.sqrt() as f64);
    assert_eq!(float_constant(&m32, "REAL_TOL"), 1e-4f32 as f64);
    assert_eq!(float_constant(&m32, "R_MAX"), f32::MAX as f64);
    let m64 = parse_f64_build();
    assert_eq!(float_constant(&m64, "EPS"), f64::EPSILON);
    assert_eq!(float_constant(&m64, "SQRT_EPS"), f64::EPSILON.sqrt());
    assert_eq!(float_constant(&m64, "REAL_TOL"), 1e-9);
    assert_eq!(float_constant(&m64, "R_MAX"), f64::MAX);
}

#[test]
fn the_f64_build_params_match_gpu_params64_and_its_output_stays_f32() {
    let m = parse_f64_build();
    let wgsl = struct_layout(&m, "Params");
    // the host's `hole` is the 4 bytes WGSL leaves before eta (8-byte aligned)
    let rust = host_layout(PARAMS64_LAYOUT, &["hole"]);
    assert_eq!(wgsl, rust, "f64 WGSL Params vs GpuParams64");
    // independent expectation: 11 f64 (88 bytes), 5 u32 (20), 4 bytes of
    // alignment, eta and 3 pads in f64: 144 bytes
    assert_eq!(PARAMS64_SIZE, 144);
    assert_eq!(struct_size(&m, "Params"), PARAMS64_SIZE);
    let names32: Vec<&str> = PARAMS_LAYOUT.iter().map(|l| l.0).collect();
    let names64: Vec<&str> = rust.iter().map(|l| l.0.as_str()).collect();
    assert_eq!(names32, names64, "the same fields in the same order");
    for (name, offset, size) in &rust {
        let u = ["n_groups", "x_param", "y_param", "nx", "ny"].contains(&name.as_str());
        assert_eq!(*size, if u { 4 } else { 8 }, "{name}");
        assert_eq!(offset % size, 0, "{name} aligned");
    }
    assert_eq!(rust.iter().find(|l| l.0 == "eta").unwrap().1, 112);
    // axis values in f64, the output vec4<f32> as in the f32 shader
    for (name, stride) in [("xs", 8), ("ys", 8), ("out", 16)] {
        let TypeInner::Array { stride: s, .. } = m.types[global(&m, name).ty].inner else {
            panic!("{name} is not an array");
        };
        assert_eq!(s, stride, "{name}");
    }

    // the upload: f64 values at the f64 offsets
    // the distinct point in f64, alpha, j and eta 0.1 off it (no f32 holds those)
    let mut base: Point<f64> = distinct!(Point);
    base.alpha += 0.1;
    base.j += 0.1;
    base.eta += 0.1;
    let setup = upload_setup(base, [20.0, 21.0]);
    let bytes = params64_bytes(&setup);
    assert_eq!(bytes.len(), PARAMS64_SIZE);
    let at = |f: &str| PARAMS64_LAYOUT.iter().find(|l| l.0 == f).unwrap().1;
    let f64_at = |f: &str| f64::from_le_bytes(bytes[at(f)..at(f) + 8].try_into().unwrap());
    let u32_at = |f: &str| u32::from_le_bytes(bytes[at(f)..at(f) + 4].try_into().unwrap());
    assert_eq!(f64_at("alpha"), base.alpha);
    assert_eq!(f64_at("j"), base.j);
    assert_eq!(f64_at("eta"), base.eta);
    assert_eq!(f64_at("v"), base.v);
    assert_setup_words(f64_at, u32_at);
}

/// The shader's one pipeline-overridable constant, `ILP` (the warm Newton of
/// degrees 6 and 4 with the roots' Horner chains interleaved), a bool true by
/// default in both builds; src/gpu.rs sets it by that name.
#[test]
fn the_shader_overrides_are_ilp_alone_true_by_default() {
    for (m, build) in [
        (parse(SHADER, "stability.wgsl"), "f32"),
        (parse_f64_build(), "f64"),
    ] {
        let overrides: Vec<_> = m.overrides.iter().map(|(_, o)| o).collect();
        assert_eq!(overrides.len(), 1, "{build}: {overrides:?}");
        let o = overrides[0];
        assert_eq!(o.name.as_deref(), Some("ILP"), "{build}");
        assert!(o.id.is_none(), "{build}: set by name");
        assert!(
            matches!(
                m.types[o.ty].inner,
                TypeInner::Scalar(naga::Scalar {
                    kind: naga::ScalarKind::Bool,
                    ..
                })
            ),
            "{build}: {:?}",
            m.types[o.ty].inner
        );
        let init = o.init.expect("a default");
        assert!(
            matches!(
                m.global_expressions[init],
                Expression::Literal(Literal::Bool(true))
            ),
            "{build}: default {:?}",
            m.global_expressions[init]
        );
    }
    assert!(include_str!("../src/gpu.rs").contains("(\"ILP\", ilp)"));
}
