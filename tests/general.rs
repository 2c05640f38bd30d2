//! The general assembler (issue #13) against independent computations: the 3 x 3
//! model's exact critical speeds for the paper's vehicle, closed forms derived here
//! from first principles, and a second assembly path from the element energies.

mod common;
use common::{huntmap, rel, stderr, stdout};

use huntmap::general::analysis::{critical_speeds, spectrum, Analysis};
use huntmap::general::assemble::{
    complex_state_matrix, element_vectors, matrices, real_state_matrix,
};
use huntmap::general::file::{
    parse, Contact, Direction, Element, ElementKind, GeneralVehicle, Member,
};
use huntmap::general::{builtin, C64};
use huntmap::model::FT;
use nalgebra::{DMatrix, DVector};

fn vehicle(name: &str) -> GeneralVehicle {
    builtin(name).expect("built-in").expect("valid")
}

/// The 3 x 3 report's search range, 1-1000 ft/s, in m/s.
const REPORT_RANGE_M_S: (f64, f64) = (1.0 * FT, 1000.0 * FT);

/// (speed ft/s, frequency Hz, onset) of every exact critical speed the 3 x 3 report
/// gives for both groups at one kappa, sorted by speed.
fn report_speeds(kappa_index: usize) -> Vec<(f64, f64, bool)> {
    let v = huntmap::vehicle::load("vehicles/wickens1965-imperial.toml").unwrap();
    let r = huntmap::report::report(&v).unwrap();
    let mut out = Vec::new();
    for g in &r.groups {
        let e = &g.exact[kappa_index];
        for c in e.body.iter().chain(&e.wheelset) {
            out.push((c.speed_ft_s, c.frequency_hz, c.onset));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

fn general_speeds(a: &Analysis) -> Vec<(f64, f64, bool)> {
    a.critical
        .iter()
        .map(|c| (c.speed_ft_s, c.frequency_hz, c.onset))
        .collect()
}

fn assert_same(general: &[(f64, f64, bool)], three: &[(f64, f64, bool)], what: &str) {
    assert_eq!(
        general.len(),
        three.len(),
        "{what}: general {general:?} against 3x3 {three:?}"
    );
    for (g, t) in general.iter().zip(three) {
        assert!(
            rel(g.0, t.0) < 1e-9,
            "{what}: speed {} against {} ft/s ({:.1e})",
            g.0,
            t.0,
            rel(g.0, t.0)
        );
        assert!(
            rel(g.1, t.1) < 1e-9,
            "{what}: frequency {} against {} Hz ({:.1e})",
            g.1,
            t.1,
            rel(g.1, t.1)
        );
        assert_eq!(g.2, t.2, "{what}: onset at {} ft/s", g.0);
    }
}

#[test]
fn wickens1965_general_reproduces_the_3x3_report_kappa_1_both_groups() {
    let v = vehicle("wickens1965-general");
    let a = critical_speeds(&v, REPORT_RANGE_M_S, 2000).unwrap();
    let three = report_speeds(0);
    // both groups: two body and two wheelset instabilities
    assert_eq!(three.len(), 4);
    assert_same(&general_speeds(&a), &three, "kappa = 1");
}

#[test]
fn wickens1965_general_reproduces_the_3x3_report_kappa_0_both_groups() {
    // the paper's zero wheelset inertia: mass and yaw inertia 0, first-order coordinates
    let mut v = vehicle("wickens1965-general");
    for m in v.members.iter_mut().filter(|m| m.contact.is_some()) {
        m.mass = 0.0;
        m.yaw_inertia = 0.0;
    }
    let sm = real_state_matrix(&v, 30.0).unwrap();
    // body y and psi second order, four wheelset coordinates first order (degree 4 per group)
    assert_eq!(sm.states(), 8);
    let a = critical_speeds(&v, REPORT_RANGE_M_S, 2000).unwrap();
    let three = report_speeds(1);
    assert_eq!(three.len(), 2);
    assert_same(&general_speeds(&a), &three, "kappa = 0");
}

#[test]
fn the_general_file_is_the_imperial_file_s_vehicle() {
    let v = vehicle("wickens1965-general");
    let d = huntmap::vehicle::load("vehicles/wickens1965-imperial.toml")
        .unwrap()
        .dimensional
        .unwrap();
    let w = v.members[0].contact.as_ref().unwrap();
    assert!(rel(w.conicity, d.lambda()) < 1e-15);
    // W eps / l with eps = l/(R - R'), eq. 3
    assert!(rel(w.gravitational_stiffness, d.w * d.epsilon() / d.l) < 1e-14);
    assert_eq!(v.members[0].x - v.members[1].x, 2.0 * d.h * d.l);
}

/// Parameters of a wheelset restrained to the track: (m, I, ky, kpsi, f11, f22, l0, lambda, r0).
fn restrained() -> (GeneralVehicle, [f64; 9]) {
    let v = vehicle("restrained-wheelset");
    let w = &v.members[0];
    let c = w.contact.as_ref().unwrap();
    let mut ky = 0.0;
    let mut kpsi = 0.0;
    for e in &v.elements {
        let n = if e.mirrored { 2.0 } else { 1.0 };
        match e.direction {
            Direction::Lateral => ky += n * e.value,
            Direction::Longitudinal => kpsi += n * e.value * e.at.1 * e.at.1,
            Direction::Yaw => kpsi += n * e.value,
        }
    }
    let p = [
        w.mass,
        w.yaw_inertia,
        ky,
        kpsi,
        c.f11,
        c.f22,
        c.half_gauge,
        c.conicity,
        c.rolling_radius,
    ];
    (v, p)
}

#[test]
fn restrained_wheelset_critical_speed_in_closed_form_routh_hurwitz() {
    // m y'' + (2 f22/V) y' + ky y - 2 f22 psi = 0
    // I psi'' + (2 f11 l0^2/V) psi' + kpsi psi + (2 f11 l0 lambda/r0) y = 0
    // quartic a4 s^4 + ... + a0 with u = 1/V, c1 = C1 u, c2 = C2 u:
    // a4 = m I, a3 = u Q, a2 = m kpsi + I ky + u^2 C1 C2, a1 = u P,
    // a0 = ky kpsi + 4 f11 f22 l0 lambda / r0, Q = m C2 + I C1, P = C1 kpsi + C2 ky.
    // Routh-Hurwitz: a3 a2 a1 - a4 a1^2 - a3^2 a0 = u^2 [Q P (a2) - m I P^2 - Q^2 a0] = 0
    // is linear in u^2; the crossing root is s = i w with w^2 = a1/a3 = P/Q.
    let (v, [m, i, ky, kpsi, f11, f22, l0, lambda, r0]) = restrained();
    let (c1, c2) = (2.0 * f22, 2.0 * f11 * l0 * l0);
    let q = m * c2 + i * c1;
    let p = c1 * kpsi + c2 * ky;
    let a0 = ky * kpsi + 4.0 * f11 * f22 * l0 * lambda / r0;
    let u2 = (m * i * p * p + q * q * a0 - q * p * (m * kpsi + i * ky)) / (q * p * c1 * c2);
    assert!(u2 > 0.0);
    let vc = 1.0 / u2.sqrt();
    let fc = (p / q).sqrt() / (2.0 * std::f64::consts::PI);
    let a = critical_speeds(&v, (0.1, 500.0), 2000).unwrap();
    assert_eq!(a.critical.len(), 1, "{:?}", general_speeds(&a));
    let c = &a.critical[0];
    assert!(c.onset && a.unstable_at_start == 0 && a.unstable_at_end == 1);
    assert!(
        rel(c.speed_m_s, vc) < 1e-9,
        "{} against {vc} m/s",
        c.speed_m_s
    );
    assert!(
        rel(c.frequency_hz, fc) < 1e-9,
        "{} against {fc} Hz",
        c.frequency_hz
    );
    // mode shape: at s = i w, the yaw row gives psi/y = -(2 f11 l0 lambda/r0)/(-I w^2 + i w c2/V + kpsi)
    let w = (p / q).sqrt();
    let den = C64::new(kpsi - i * w * w, w * c2 / vc);
    let ratio = C64::new(-2.0 * f11 * l0 * lambda / r0, 0.0) / den;
    let yaw = &c.mode_shape[1];
    assert!(
        rel(yaw.amplitude, ratio.norm()) < 1e-7,
        "{} against {}",
        yaw.amplitude,
        ratio.norm()
    );
    assert!((yaw.phase_deg - ratio.arg().to_degrees()).abs() < 1e-5);
}

#[test]
fn an_undamped_oscillator_neither_hides_nor_takes_the_place_of_the_crossing_mode() {
    // the restrained wheelset beside an absorber on a spring to the track: a
    // mode on the imaginary axis (no damping reaches it) whose growth rate is
    // rounding. report named it as the crossing mode (3.18 Hz, the absorber's
    // shape) and map took its +4e-15 as the sign: two crossings at 120 m/s in
    // the boundary file, the real one at the wheelset's closed form missing
    let (_, [_, _, ky, ..]) = restrained();
    let (vc, fc) = restrained_closed_form(ky);
    let d = common::tmpdir("undamped");
    let f = d.join("osc.toml");
    let text = vehicle_text("restrained-wheelset");
    // the absorber: 500 kg on 2e5 N/m, sqrt(400)/(2 pi) = 3.183 Hz
    std::fs::write(
        &f,
        format!(
            "{text}\n[[body]]\nname = \"absorber\"\nx = 0.0\nmass = 500.0\nyaw_inertia = 100.0\n\n[[spring]]\nname = \"absorber-spring\"\nbetween = [\"absorber\", \"track\"]\ndirection = \"lateral\"\nat = [0.0, 0.0]\nstiffness = 2.0e5\n"
        ),
    )
    .unwrap();
    let v = huntmap::general::load(f.to_str().unwrap())
        .unwrap()
        .unwrap();
    let a = critical_speeds(&v, (0.1, 500.0), 2000).unwrap();
    assert_eq!(a.critical.len(), 1, "{:?}", general_speeds(&a));
    let c = &a.critical[0];
    assert!(rel(c.speed_m_s, vc) < 1e-9, "{} against {vc}", c.speed_m_s);
    assert!(
        rel(c.frequency_hz, fc) < 1e-9,
        "{} against {fc} Hz",
        c.frequency_hz
    );
    let w = c
        .mode_shape
        .iter()
        .find(|e| e.member == "wheelset")
        .unwrap();
    let b = c
        .mode_shape
        .iter()
        .find(|e| e.member == "absorber")
        .unwrap();
    assert!(
        w.amplitude == 1.0 && b.amplitude == 0.0,
        "{:?}",
        c.mode_shape
    );
    // the map: the field's sign is the count's, one critical value at vc
    let field = d.join("osc.npy");
    let bnd = d.join("osc.csv");
    let o = huntmap(&[
        "map",
        "--vehicle",
        f.to_str().unwrap(),
        "--x",
        "speed:100:200:11",
        "--backend",
        "cpu",
        "--field",
        field.to_str().unwrap(),
        "--boundary",
        bnd.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(&bnd).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 1, "{csv}");
    let cols: Vec<f64> = rows[0]
        .split(',')
        .take(2)
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(rel(cols[0], vc) < 1e-9 && rel(cols[1], fc) < 1e-9, "{csv}");
    let npy = std::fs::read(&field).unwrap();
    let values: Vec<f32> = npy[npy.len() - 44..]
        .chunks(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect();
    // 100..160 m/s stable (below vc = 163.5), 170..200 unstable
    for (k, g) in values.iter().enumerate() {
        let speed = 100.0 + 10.0 * k as f64;
        assert_eq!(*g > 0.0, speed > vc, "{speed} m/s: {g}");
        assert!(g.abs() > 1e-3, "{speed} m/s: {g}");
    }
    // the locus summary: below vc every damped oscillation decays, and the
    // least stable is the wheelset's (it named the absorber, growth 0.0000,
    // damping ratio -0.000 %, the rounding's sign)
    let csv = d.join("locus.csv");
    let o = huntmap(&[
        "locus",
        "--vehicle",
        f.to_str().unwrap(),
        "--speed",
        "100:150:11",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = String::from_utf8_lossy(&o.stdout).to_string() + &stderr(&o);
    let worst = summary
        .split("least stable oscillation (largest growth rate): ")
        .nth(1)
        .unwrap_or_else(|| panic!("{summary}"));
    assert!(
        worst.starts_with("wheelset wheelset") && worst.contains("at 150.0000 m/s"),
        "{summary}"
    );
    // the absorber is tied to the track alone: the wheelset's modes are those
    // of the restrained wheelset without it, whose least damped oscillation
    // at 150 m/s sets the growth printed
    let (alone, _) = restrained();
    let growth = spectrum(&alone, 150.0)
        .unwrap()
        .into_iter()
        .filter(|m| m.s.im > 0.0)
        .map(|m| m.s.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let shown = number_after(worst, "growth ");
    assert!((shown - growth).abs() < 6e-5, "{shown} against {growth}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn restrained_wheelset_tends_to_klingel_s_kinematic_wavelength_at_large_creep() {
    // with creep forces dominant, y' = V psi and psi' = -lambda V y/(r0 l0):
    // wavelength 2 pi sqrt(r0 l0 / lambda) (Klingel 1883)
    let (v, [.., l0, lambda, r0]) = restrained();
    let speed = 30.0;
    let klingel = 2.0 * std::f64::consts::PI * (r0 * l0 / lambda).sqrt();
    let mut last = f64::INFINITY;
    for factor in [1e2, 1e4, 1e6] {
        let mut w = v.clone();
        let c = w.members[0].contact.as_mut().unwrap();
        c.f11 *= factor;
        c.f22 *= factor;
        let osc: Vec<C64> = spectrum(&w, speed)
            .unwrap()
            .into_iter()
            .map(|m| m.s)
            .filter(|s| s.im > 0.0)
            .collect();
        assert_eq!(osc.len(), 1, "{osc:?}");
        let wavelength = speed * 2.0 * std::f64::consts::PI / osc[0].im;
        let err = rel(wavelength, klingel);
        assert!(
            err < last / 10.0 || err < 1e-8,
            "factor {factor}: {err} after {last}"
        );
        assert!(osc[0].re.abs() < 1e-2 * osc[0].im * (1e2 / factor).sqrt());
        last = err;
    }
    assert!(last < 1e-5, "{last}");
}

/// Two wheelsets without inertia at x = +-a, coupled by a shear spring (lateral,
/// at the midpoint) and a bending spring (yaw), no frame, no gravitational stiffness.
fn pair(ks: f64, kb: f64) -> GeneralVehicle {
    let contact = Contact {
        rolling_radius: 0.45,
        half_gauge: 0.75,
        conicity: 0.2,
        f11: 8e6,
        f22: 6e6,
        gravitational_stiffness: 0.0,
    };
    let ws = |name: &str, x: f64| Member {
        name: name.into(),
        x,
        mass: 0.0,
        yaw_inertia: 0.0,
        contact: Some(contact.clone()),
    };
    let el = |name: &str, direction, value| Element {
        name: name.into(),
        kind: ElementKind::Spring,
        a: 0,
        b: Some(1),
        direction,
        at: (0.0, 0.0),
        mirrored: false,
        value,
        loss_factor: 0.0,
    };
    GeneralVehicle {
        name: "pair".into(),
        description: String::new(),
        units: huntmap::model::Units::Si,
        members: vec![ws("front", 1.25), ws("rear", -1.25)],
        elements: vec![
            el("shear", Direction::Lateral, ks),
            el("bending", Direction::Yaw, kb),
        ],
    }
}

#[test]
fn wheelset_pair_with_shear_and_bending_stiffness_stable_at_all_speeds_iff_both_positive() {
    // Without inertia, (C0/V) q' + K q = 0 gives s = V sigma with sigma the roots of
    // det(sigma C0 + K), a quartic whose coefficients do not depend on V. With
    // C0 = diag(2 f22, 2 f11 l0^2, ...) and the shear spring at the midpoint
    // (delta = y1 - a psi1 - y2 - a psi2) it is (derived by hand and checked with a
    // computer-algebra expansion):
    //   a4 = 16 f11^2 f22^2 l0^4,  a3 = 16 f11 f22 l0^2 B,  B = ks (a^2 f22 + f11 l0^2) + f22 kb,
    //   a2 = 16 f22 (ks kb (a^2 f22 + f11 l0^2) r0 + 2 f11^2 f22 l0^3 lambda)/r0,
    //   a1 = 16 f11 f22 l0 lambda B / r0,  a0 = 16 f11 f22 l0 lambda (f11 f22 l0 lambda + ks kb r0)/r0^2,
    // and the Hurwitz determinant a3 a2 a1 - a4 a1^2 - a3^2 a0 =
    //   4096 a^2 f11^2 f22^4 l0^3 lambda ks kb B^2 / r0.
    // So for lambda > 0: stable at every speed iff ks > 0 and kb > 0 (then all a_i > 0);
    // kb = 0 or ks = 0 leaves a root pair on the imaginary axis at every speed, with
    // w^2 = V^2 a1/a3 = V^2 lambda/(r0 l0): Klingel's kinematic frequency.
    for &(ks, kb) in &[
        (1e6, 1e6),
        (5e7, 2e5),
        (1e4, 1e8),
        (-1e6, 1e6),
        (1e6, -1e6),
        (-1e6, -1e6),
        (3e6, -1e3),
    ] {
        let v = pair(ks, kb);
        let predicted = ks > 0.0 && kb > 0.0;
        let a = critical_speeds(&v, (0.5, 300.0), 200).unwrap();
        let stable_everywhere = a.critical.is_empty() && a.unstable_at_start == 0;
        assert_eq!(
            stable_everywhere,
            predicted,
            "ks {ks}, kb {kb}: {:?}",
            general_speeds(&a)
        );
        if !predicted {
            assert!(
                a.critical.is_empty() && a.unstable_at_start > 0,
                "unstable at every speed"
            );
        }
    }
    // the marginal case: kb = 0
    let v = pair(1e6, 0.0);
    let (l0, lambda, r0): (f64, f64, f64) = (0.75, 0.2, 0.45);
    for speed in [1.0, 40.0, 250.0] {
        let kin = speed * (lambda / (r0 * l0)).sqrt();
        let s = spectrum(&v, speed)
            .unwrap()
            .into_iter()
            .map(|m| m.s)
            .min_by(|x, y| x.re.abs().total_cmp(&y.re.abs()))
            .unwrap();
        assert!(s.re.abs() < 1e-9 * s.norm(), "{s}");
        assert!(rel(s.im, kin) < 1e-9, "{} against {kin}", s.im);
    }
}

/// M, C(V), K(V) from Lagrange's equations, built here without the library's
/// element vectors: the element energies from the displacements of the attachment
/// points (a point (x, y) of a member at x_m moves by (-y psi, y_m + (x - x_m) psi)),
/// the Rayleigh function of the dampers, and the virtual work of the creep forces.
fn lagrange(
    v: &GeneralVehicle,
    speed: f64,
) -> (DVector<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = 2 * v.members.len();
    let point = |q: &DVector<f64>, member: Option<usize>, x: f64, y: f64| -> (f64, f64, f64) {
        match member {
            None => (0.0, 0.0, 0.0),
            Some(i) => {
                let (ym, psi) = (q[2 * i], q[2 * i + 1]);
                (-y * psi, ym + (x - v.members[i].x) * psi, psi)
            }
        }
    };
    // the quadratic form 1/2 q^T A q of the elements of one kind (spring or damper)
    let energy = |q: &DVector<f64>, kind: ElementKind, weight: &dyn Fn(&Element) -> f64| -> f64 {
        let mut e = 0.0;
        for el in v.elements.iter().filter(|el| el.kind == kind) {
            let ys: Vec<f64> = if el.mirrored {
                vec![el.at.1, -el.at.1]
            } else {
                vec![el.at.1]
            };
            for y in ys {
                let pa = point(q, Some(el.a), el.at.0, y);
                let pb = point(q, el.b, el.at.0, y);
                let d = match el.direction {
                    Direction::Lateral => pa.1 - pb.1,
                    Direction::Longitudinal => pa.0 - pb.0,
                    Direction::Yaw => pa.2 - pb.2,
                };
                e += 0.5 * weight(el) * d * d;
            }
        }
        e
    };
    let hessian = |f: &dyn Fn(&DVector<f64>) -> f64| -> DMatrix<f64> {
        // exact for a quadratic form: A_ij = f(e_i + e_j) - f(e_i) - f(e_j), A_ii = 2 f(e_i)
        let unit = |i: usize| DVector::from_fn(n, |k, _| if k == i { 1.0 } else { 0.0 });
        DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                2.0 * f(&unit(i))
            } else {
                f(&(unit(i) + unit(j))) - f(&unit(i)) - f(&unit(j))
            }
        })
    };
    let value = |el: &Element| el.value;
    let mut k = hessian(&|q| energy(q, ElementKind::Spring, &value));
    let mut c = hessian(&|q| energy(q, ElementKind::Damper, &value));
    let mass = DVector::from_fn(n, |i, _| {
        let m = &v.members[i / 2];
        if i % 2 == 0 {
            m.mass
        } else {
            m.yaw_inertia
        }
    });
    // creep forces: generalised forces Q_y = F_y, Q_psi = M_z = -C q' - K q
    for (i, m) in v.members.iter().enumerate() {
        if let Some(w) = &m.contact {
            let (y, p) = (2 * i, 2 * i + 1);
            // F_y = -2 f22 (y'/V - psi) - k_g y
            c[(y, y)] += 2.0 * w.f22 / speed;
            k[(y, p)] -= 2.0 * w.f22;
            k[(y, y)] += w.gravitational_stiffness;
            // M_z = -2 f11 l0 (l0 psi'/V + lambda y / r0)
            c[(p, p)] += 2.0 * w.f11 * w.half_gauge * w.half_gauge / speed;
            k[(p, y)] += 2.0 * w.f11 * w.half_gauge * w.conicity / w.rolling_radius;
        }
    }
    let loss = |el: &Element| el.value * el.loss_factor;
    let kh = hessian(&|q| energy(q, ElementKind::Spring, &loss));
    (mass, c, k, kh)
}

fn max_rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1e-300)
}

#[test]
fn assembly_matches_lagrange_s_equations_from_the_element_energies() {
    for name in [
        "bogie-vehicle",
        "two-axle-wagon",
        "bogie",
        "wickens1965-general",
        "restrained-wheelset",
    ] {
        let mut v = vehicle(name);
        // a loss factor on every other spring, to check the hysteretic part too
        for (i, e) in v.elements.iter_mut().enumerate() {
            if e.kind == ElementKind::Spring && i % 2 == 0 {
                e.loss_factor = 0.1 + 0.01 * i as f64;
            }
        }
        for speed in [3.0, 47.0] {
            let (m, c, k, kh) = lagrange(&v, speed);
            let lib = matrices(&v, speed);
            assert_eq!(lib.mass, m, "{name}");
            assert!(max_rel(&lib.damping, &c) < 1e-12, "{name}: C");
            assert!(max_rel(&lib.stiffness, &k) < 1e-12, "{name}: K");
            assert!(max_rel(&lib.loss, &kh) < 1e-12, "{name}: K loss");
            // the state matrix [0 I; -M^-1 K, -M^-1 C] (every mass positive here)
            let n = m.len();
            let minv = DMatrix::from_diagonal(&m.map(|x| 1.0 / x));
            let mut a = DMatrix::zeros(2 * n, 2 * n);
            a.view_mut((0, n), (n, n))
                .copy_from(&DMatrix::identity(n, n));
            a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * &k));
            a.view_mut((n, n), (n, n)).copy_from(&(-&minv * &c));
            let lib_a = real_state_matrix(&v, speed).unwrap().a;
            assert!(max_rel(&lib_a, &a) < 1e-12, "{name}: state matrix");
            let ac = complex_state_matrix(&v, speed).unwrap().a;
            let kc = DMatrix::from_fn(n, n, |i, j| C64::new(k[(i, j)], kh[(i, j)]));
            let lower = -minv.map(|x| C64::new(x, 0.0)) * kc;
            let d = (ac.view((n, 0), (n, n)) - &lower).map(|z| z.norm()).max();
            assert!(
                d <= 1e-12 * lower.map(|z| z.norm()).max(),
                "{name}: complex state matrix"
            );
        }
        // every element appears in the vectors (mirrored ones twice)
        let count: usize = v
            .elements
            .iter()
            .map(|e| if e.mirrored { 2 } else { 1 })
            .sum();
        assert_eq!(element_vectors(&v).len(), count);
    }
}

/// Least singular value of s^2 M + s C + K relative to the size of its terms: the
/// eigenvalues of the state matrix solve the second-order problem.
fn quadratic_residual(m: &DVector<f64>, c: &DMatrix<f64>, k: &DMatrix<C64>, s: C64) -> f64 {
    let n = m.len();
    let mm = DMatrix::from_diagonal(&m.map(|x| C64::new(x, 0.0)));
    let cc = c.map(|x| C64::new(x, 0.0));
    let p = &mm * (s * s) + &cc * s + k;
    let scale = mm.norm() * s.norm_sqr() + cc.norm() * s.norm() + k.norm();
    let sv = p.svd(false, false).singular_values;
    debug_assert_eq!(sv.len(), n);
    sv.min() / scale
}

#[test]
fn eigenvalues_solve_the_second_order_problem_with_zero_inertias_and_loss_factors() {
    let mut v = vehicle("wickens1965-general");
    for mb in v.members.iter_mut().filter(|mb| mb.contact.is_some()) {
        mb.mass = 0.0;
        mb.yaw_inertia = 0.0;
    }
    let mut h = vehicle("bogie-vehicle");
    for e in h
        .elements
        .iter_mut()
        .filter(|e| e.kind == ElementKind::Spring)
    {
        e.loss_factor = 0.2;
    }
    for (veh, speed) in [(&v, 10.0), (&v, 150.0), (&h, 20.0), (&h, 90.0)] {
        let lib = matrices(veh, speed);
        let k = DMatrix::from_fn(lib.stiffness.nrows(), lib.stiffness.ncols(), |i, j| {
            C64::new(lib.stiffness[(i, j)], lib.loss[(i, j)])
        });
        let kr = lib.stiffness.map(|x| C64::new(x, 0.0));
        let modes = spectrum(veh, speed).unwrap();
        assert!(!modes.is_empty());
        for mode in modes {
            let kk = match mode.source {
                huntmap::general::analysis::Source::Hysteretic => &k,
                _ => &kr,
            };
            let r = quadratic_residual(&lib.mass, &lib.damping, kk, mode.s);
            assert!(
                r < 1e-10,
                "{} at {speed}: s = {} residual {r:.1e}",
                veh.name,
                mode.s
            );
            if mode.source == huntmap::general::analysis::Source::Hysteretic {
                assert!(mode.s.im > 0.0, "positive-frequency rule");
            }
        }
    }
}

#[test]
fn the_bogie_vehicle_has_14_degrees_of_freedom() {
    let v = vehicle("bogie-vehicle");
    assert_eq!(v.dof(), 14);
    assert_eq!(real_state_matrix(&v, 50.0).unwrap().states(), 28);
    assert_eq!(v.members.iter().filter(|m| m.contact.is_some()).count(), 4);
}

const MINIMAL: &str = r#"
name = "t"
units = "si"
[[wheelset]]
name = "w"
x = 0.0
mass = 1000.0
yaw_inertia = 500.0
rolling_radius = 0.45
half_gauge = 0.75
conicity = 0.2
f11 = 1e7
f22 = 1e7
gravitational_stiffness = 0.0
[[spring]]
name = "s"
between = ["w", "track"]
direction = "lateral"
at = [0.0, 1.0]
stiffness = 1e6
"#;

fn err(text: &str) -> String {
    parse(text, "vehicle file t.toml").unwrap_err().to_string()
}

#[test]
fn file_errors_name_the_file_the_field_the_rule_and_the_value() {
    assert!(parse(MINIMAL, "t").is_ok());
    assert!(huntmap::general::is_general(MINIMAL));
    assert!(!huntmap::general::is_general(
        huntmap::vehicle::BUILTIN_TOML
    ));
    // unknown key with did-you-mean
    let e = err(&MINIMAL.replace("conicity = 0.2", "conicty = 0.2"));
    assert!(
        e.contains("t.toml")
            && e.contains("`wheelset.w.conicty`")
            && e.contains("did you mean `wheelset.w.conicity`"),
        "{e}"
    );
    // every missing field at once
    let e = err(&MINIMAL
        .replace("mass = 1000.0\n", "")
        .replace("f22 = 1e7\n", "")
        .replace("rolling_radius = 0.45\n", ""));
    for f in [
        "wheelset.w.mass",
        "wheelset.w.f22",
        "wheelset.w.rolling_radius",
    ] {
        assert!(e.contains(f), "{e}");
    }
    assert_eq!(e.lines().count(), 1);
    // a field two rules need (R_rail: the conicity from delta0, the
    // gravitational stiffness from the axle load) is listed once
    let general = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/wickens1965-general.toml"
    ))
    .unwrap();
    let cut = general.replacen("R_rail = 0.69\n", "", 2);
    let cut = cut.replacen(
        "R_rail = 0.69               # rail head radius R' [ft]\n",
        "",
        1,
    );
    assert!(!cut.contains("R_rail"));
    let e = parse(&cut, "g.toml").unwrap_err().to_string();
    assert_eq!(e.matches("`wheelset.front.R_rail`").count(), 1, "{e}");
    // members named in between must exist
    let e = err(&MINIMAL.replace("[\"w\", \"track\"]", "[\"wheel\", \"track\"]"));
    assert!(
        e.ends_with("field `spring.s.between`: \"wheel\" names no member (members: w, track); did you mean \"w\"?"),
        "{e}"
    );
    // rules with values
    let e = err(&MINIMAL.replace("mass = 1000.0", "mass = -1.0"));
    assert!(
        e.contains("`wheelset.w.mass`") && e.contains("must be >= 0") && e.contains("-1"),
        "{e}"
    );
    let e = err(&MINIMAL.replace("stiffness = 1e6", "stiffness = 1e6\nloss_factor = -0.1"));
    assert!(
        e.contains("spring.s.loss_factor") && e.contains("-0.1"),
        "{e}"
    );
    let e = err(&MINIMAL.replace("direction = \"lateral\"", "direction = \"vertical\""));
    assert!(
        e.contains("spring.s.direction") && e.contains("vertical"),
        "{e}"
    );
    let e = err(&MINIMAL.replace("conicity = 0.2", "conicity = 0.2\ndelta0 = 0.05"));
    assert!(e.contains("not both"), "{e}");
    let e = err(&MINIMAL.replace("conicity = 0.2", "R = 0.3\nR_rail = 0.4\ndelta0 = 0.05"));
    assert!(
        e.contains("wheelset.w.R") && e.contains("greater than R_rail"),
        "{e}"
    );
    let e = err(&MINIMAL.replace("[\"w\", \"track\"]", "[\"w\", \"w\"]"));
    assert!(e.contains("two different members"), "{e}");
    let e = err(&MINIMAL.replace("at = [0.0, 1.0]\n", ""));
    assert!(e.contains("spring.s.at"), "{e}");
    let e = err(&MINIMAL.replace("f11 = 1e7", "f11 = nan"));
    assert!(e.contains("wheelset.w.f11") && e.contains("finite"), "{e}");
    let e = err(&MINIMAL.replace("units = \"si\"", "units = \"metric\""));
    assert!(e.contains("units") && e.contains("metric"), "{e}");
    let e = err(&format!(
        "{MINIMAL}\n[[body]]\nname = \"b\"\nx = 0\nmass = 1\nyaw_inertia = 1\n"
    ));
    assert!(
        e.contains("body.b") && e.contains("at least one spring or damper"),
        "{e}"
    );
    // the profile gives conicity and gravitational stiffness
    let v = parse(
        &MINIMAL
            .replace("conicity = 0.2", "R = 0.5\nR_rail = 0.3\ndelta0 = 0.05")
            .replace("gravitational_stiffness = 0.0", "axle_load = 1e5"),
        "t",
    )
    .unwrap();
    let c = v.members[0].contact.as_ref().unwrap();
    assert!(rel(c.conicity, 0.5 * 0.05 / 0.2) < 1e-15);
    assert!(rel(c.gravitational_stiffness, 1e5 / 0.2) < 1e-15);
}

#[test]
fn a_zero_mass_body_without_damping_is_refused_not_a_panic() {
    let text = format!(
        "{MINIMAL}\n[[body]]\nname = \"b\"\nx = 0\nmass = 0\nyaw_inertia = 10\n[[spring]]\nname = \"s2\"\nbetween = [\"w\", \"b\"]\ndirection = \"lateral\"\nat = [0, 1]\nstiffness = 1e5\n"
    );
    let v = parse(&text, "t").unwrap();
    let e = real_state_matrix(&v, 10.0).unwrap_err().to_string();
    assert!(e.contains("b lateral") && e.contains("no damping"), "{e}");
}

#[test]
fn control_characters_in_names_are_refused_as_in_3x3_files() {
    // TOML basic strings spell the control characters as escapes: ESC, newline, tab
    for bad in ["\\u001b[2J\\u001b[31mt", "two\\nlines", "tab\\there"] {
        for (old, new, field) in [
            ("name = \"t\"", format!("name = \"{bad}\""), "`name`"),
            (
                "name = \"w\"",
                format!("name = \"{bad}\""),
                "`wheelset[1].name`",
            ),
            (
                "name = \"s\"",
                format!("name = \"{bad}\""),
                "`spring[1].name`",
            ),
            (
                "units = \"si\"",
                format!("units = \"si\"\ndescription = \"{bad}\""),
                "`description`",
            ),
        ] {
            let e = err(&MINIMAL.replacen(old, &new, 1));
            assert!(
                e.contains("t.toml")
                    && e.contains(&format!(
                        "field {field}: must not contain control characters"
                    )),
                "{field}: {e}"
            );
            assert!(
                !e.chars().any(char::is_control),
                "raw control character in {e:?}"
            );
        }
    }
    // printable names, quotes and non-ASCII included, are kept as written
    let v = parse(
        &MINIMAL.replacen("name = \"t\"", "name = \"Wagen \\\"Ü\\\" 1\"", 1),
        "t",
    )
    .unwrap();
    assert_eq!(v.name, "Wagen \"Ü\" 1");
}

#[test]
fn report_json_lists_critical_speeds_with_mode_shapes() {
    let out = huntmap(&[
        "report",
        "--vehicle",
        "vehicles/restrained-wheelset.toml",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let list = j["critical_speeds"].as_array().unwrap();
    assert_eq!(list.len(), 1);
    let c = &list[0];
    let (ms, fts) = (
        c["speed_m_s"].as_f64().unwrap(),
        c["speed_ft_s"].as_f64().unwrap(),
    );
    assert!(rel(ms / FT, fts) < 1e-14);
    assert_eq!(c["onset"], "unstable above");
    assert!(c["frequency_hz"].as_f64().unwrap() > 0.0);
    let shape = c["mode_shape"].as_array().unwrap();
    assert_eq!(shape.len(), 2);
    assert_eq!(shape[0]["coordinate"], "lateral");
    assert_eq!(shape[0]["amplitude"], 1.0);
    assert_eq!(j["speed_range_m_s"][1], 500.0);
    // the speed flag
    let out = huntmap(&[
        "report",
        "--vehicle",
        "restrained-wheelset",
        "--json",
        "--speed",
        "1:100",
    ]);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["critical_speeds"].as_array().unwrap().len(), 0);
    for (bad, says) in [
        ("0:100", "START must be > 0"),
        ("5:1", "END must be greater"),
        ("1", "START:END"),
        ("1:2:1", "SAMPLES"),
    ] {
        let out = huntmap(&["report", "--vehicle", "restrained-wheelset", "--speed", bad]);
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && e.contains(says) && e.lines().count() == 1,
            "{bad}: {e}"
        );
    }
    let out = huntmap(&["report", "--speed", "1:100"]);
    assert!(
        !out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--speed applies")
    );
}

#[test]
fn the_report_speed_range_is_in_the_runs_units_as_the_locus_takes_it() {
    // wickens1965-general is an imperial file: critical speeds 20.2393, 22.2196,
    // 88.4393 and 88.4968 ft/s (6.1689, 6.7725, 26.9563, 26.9738 m/s). Its
    // --speed 10:100 is 10-100 ft/s (all four inside), with --units si 10-100 m/s
    // (the two body speeds below it). It was m/s for every file.
    let run = |extra: &[&str]| {
        let mut a = vec![
            "report",
            "--vehicle",
            "wickens1965-general",
            "--speed",
            "10:100:200",
        ];
        a.extend_from_slice(extra);
        let out = huntmap(&a);
        assert!(out.status.success(), "{}", stderr(&out));
        out
    };
    let j: serde_json::Value = serde_json::from_slice(&run(&["--json"]).stdout).unwrap();
    let crit: Vec<f64> = j["critical_speeds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["speed_ft_s"].as_f64().unwrap())
        .collect();
    assert_eq!(crit.len(), 4, "{crit:?}");
    assert!((crit[0] - 20.2393).abs() < 1e-4, "{crit:?}");
    assert!(rel(j["speed_range_m_s"][0].as_f64().unwrap(), 10.0 * FT) < 1e-15);
    assert!(rel(j["speed_range_ft_s"][1].as_f64().unwrap(), 100.0) < 1e-14);
    let j: serde_json::Value =
        serde_json::from_slice(&run(&["--json", "--units", "si"]).stdout).unwrap();
    assert_eq!(j["critical_speeds"].as_array().unwrap().len(), 2, "{j}");
    assert_eq!(j["unstable_modes_at_start"], 2);
    assert_eq!(j["speed_range_m_s"][1], 100.0);
    // "units" is the run's, as in the 3 x 3 report (it was the file's)
    assert_eq!(
        (&j["units"], &j["file_units"]),
        (&"si".into(), &"imperial".into())
    );
    // the table: the run's units first, the range in them
    let text = stdout(&run(&[]));
    assert!(
        text.contains("searched 10-100 ft/s = 3.048-30.48 m/s ("),
        "{text}"
    );
    assert!(
        text.contains("    speed ft/s    speed m/s   freq Hz"),
        "{text}"
    );
    assert!(
        text.contains("mode shape at critical speed 1 (20.2393 ft/s,"),
        "{text}"
    );
    let text = stdout(&run(&["--units", "si"]));
    assert!(text.contains("searched 10-100 m/s ("), "{text}");
    assert!(
        text.contains("  2 mode(s) already unstable at 10 m/s"),
        "{text}"
    );
    assert!(
        text.contains("     speed m/s   speed ft/s   freq Hz"),
        "{text}"
    );
    // the default range prints in both where the run's units are imperial
    let out = huntmap(&["report", "--vehicle", "wickens1965-general"]);
    assert!(stdout(&out).contains("searched 0.328084-1640.42 ft/s = 0.1-500 m/s ("));
    // errors name the unit of the run
    let out = huntmap(&[
        "report",
        "--vehicle",
        "wickens1965-general",
        "--speed",
        "0:100",
    ]);
    assert!(
        stderr(&out).contains("START must be > 0 ft/s"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn design_without_axes_and_bench_refuse_vehicles_of_members_in_one_line() {
    for args in [
        &["design", "--vehicle", "bogie-vehicle"][..],
        &["bench", "--vehicle", "two-axle-wagon"][..],
    ] {
        let out = huntmap(args);
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success()
                && e.contains("a vehicle of members and elements")
                && e.lines().count() == 1,
            "{args:?}: {e}"
        );
    }
}

/// Every exact critical speed of the 3 x 3 model (both groups, body and wheelset
/// modes) at kappa = 1 and loss factor `g`, of a 3 x 3 vehicle, sorted, ft/s.
fn three_by_three(v: &huntmap::model::Vehicle, g: f64) -> Vec<(f64, f64, bool)> {
    use huntmap::critical::{critical_values, Sweep};
    use huntmap::model::{Group, Param};
    use huntmap::modes::ModeSel;
    let mut out = Vec::new();
    for group in Group::ALL {
        let mut base = v.params(group, 1.0);
        base.g = g;
        base.kappa = 1.0;
        let sweep = Sweep::new(
            Param::Speed,
            v.v_from_ft_s(1.0),
            v.v_from_ft_s(1000.0),
            2000,
            true,
        )
        .unwrap();
        for sel in [ModeSel::Body, ModeSel::Wheelset] {
            for c in critical_values(&base, &sweep, sel).unwrap() {
                out.push((v.speed_ft_s(c.value), v.hz(c.nu), c.onset));
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[test]
fn hysteretic_springs_follow_the_3x3_model_s_positive_frequency_roots() {
    // the loss factor of docs/MODEL.md section 3 on the paper's vehicle: K = k2 (1 + i g)
    let three_v = huntmap::vehicle::load("vehicles/wickens1965-imperial.toml").unwrap();
    for g in [0.03, 0.5] {
        let mut v = vehicle("wickens1965-general");
        for e in v.elements.iter_mut() {
            e.loss_factor = g;
        }
        let a = critical_speeds(&v, REPORT_RANGE_M_S, 2000).unwrap();
        let three = three_by_three(&three_v, g);
        assert!(!three.is_empty());
        assert_same(&general_speeds(&a), &three, &format!("g = {g}"));
    }
}

#[test]
fn viscous_dampers_follow_the_3x3_model_s_viscous_suspension() {
    // c2 per side in parallel with k2 (the 3 x 3 model's damping = "viscous")
    let c2 = 150.0; // lbf s/ft
    let text = std::fs::read_to_string("vehicles/wickens1965-imperial.toml")
        .unwrap()
        .replace("g = 0.0 ", "damping = \"viscous\"\ng = 0.0 ")
        .replace("V0 = 100.0", &format!("V0 = 100.0\nc2 = {c2}"));
    let three_v = huntmap::vehicle::parse(&text, "viscous").unwrap();
    assert!(three_v.nd.eta > 0.0);
    let mut v = vehicle("wickens1965-general");
    let dampers: Vec<Element> = v
        .elements
        .iter()
        .map(|e| Element {
            name: format!("{}-damper", e.name),
            kind: ElementKind::Damper,
            value: c2,
            ..e.clone()
        })
        .collect();
    v.elements.extend(dampers);
    let a = critical_speeds(&v, REPORT_RANGE_M_S, 2000).unwrap();
    let three = three_by_three(&three_v, 0.0);
    assert!(!three.is_empty());
    assert_same(&general_speeds(&a), &three, "viscous");
}

/// The restrained wheelset's critical speed (m/s) in closed form (see above) with
/// lateral restraint `ky`.
fn restrained_critical_speed(ky: f64) -> f64 {
    restrained_closed_form(ky).0
}

/// The restrained wheelset's critical speed (m/s) and crossing frequency (Hz)
/// with lateral stiffness `ky`, by Routh-Hurwitz (see the closed-form test).
fn restrained_closed_form(ky: f64) -> (f64, f64) {
    let (_, [m, i, _, kpsi, f11, f22, l0, lambda, r0]) = restrained();
    let (c1, c2) = (2.0 * f22, 2.0 * f11 * l0 * l0);
    let q = m * c2 + i * c1;
    let p = c1 * kpsi + c2 * ky;
    let a0 = ky * kpsi + 4.0 * f11 * f22 * l0 * lambda / r0;
    let u2 = (m * i * p * p + q * q * a0 - q * p * (m * kpsi + i * ky)) / (q * p * c1 * c2);
    (
        1.0 / u2.sqrt(),
        (p / q).sqrt() / (2.0 * std::f64::consts::PI),
    )
}

#[test]
fn map_over_speed_and_an_element_stiffness_agrees_with_the_closed_form() {
    use huntmap::general::map::GeneralMap;
    let v = vehicle("restrained-wheelset");
    let m = GeneralMap::new(
        v,
        &[
            "speed:50:400:40".into(),
            "lateral.stiffness:2e5:2e7:24:log".into(),
        ],
        &[],
        huntmap::model::Units::Si,
    )
    .unwrap();
    assert_eq!(m.shape(), vec![24, 40]);
    let s = m.run().unwrap();
    let (mut checked, mut unstable) = (0, 0);
    for (k, &g) in s.field.iter().enumerate() {
        let (ix, iy) = (k % 40, k / 40);
        let speed = m.axes[0].value(ix);
        // the file's lateral spring is a mirrored pair: ky = 2 x stiffness
        let vc = restrained_critical_speed(2.0 * m.axes[1].value(iy));
        if (speed - vc).abs() > 0.01 * vc {
            assert_eq!(
                g > 0.0,
                speed > vc,
                "speed {speed}, critical {vc}: growth {g}"
            );
            checked += 1;
            unstable += usize::from(speed > vc);
        }
    }
    assert!(
        checked > 900 && unstable > 100 && unstable < checked - 100,
        "{checked} {unstable}"
    );
    // the field and its sidecar
    let dir = std::env::temp_dir().join(format!("huntmap-general-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("w.npy");
    let out = huntmap(&[
        "map",
        "--vehicle",
        "restrained-wheelset",
        "--units",
        "si",
        "--x",
        "speed:50:400:40",
        "--y",
        "lateral.stiffness:2e5:2e7:24:log",
        "--field",
        f.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&f).unwrap();
    let header = huntmap::output::npy_header(&[24, 40]);
    assert_eq!(&bytes[..header.len()], &header[..]);
    let from_file: Vec<f32> = bytes[header.len()..]
        .chunks(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    assert_eq!(from_file, s.field);
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("w.json")).unwrap()).unwrap();
    assert_eq!(side["axes"][1]["unit"], "N/m (N m/rad for yaw)");
    // the axes in the 3 x 3 model's sidecar schema: the same keys, the field's
    // numpy axes (shape (ny, nx)), the spacing by name
    let f3 = dir.join("w3.npy");
    let out = huntmap(&[
        "map",
        "--x",
        "speed:5:250:8",
        "--y",
        "eps2:0.01:100:6:log",
        "--backend",
        "cpu",
        "--quiet",
        "--field",
        f3.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let side3: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("w3.json")).unwrap()).unwrap();
    let keys = |a: &serde_json::Value| a.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    for k in 0..2 {
        assert_eq!(keys(&side["axes"][k]), keys(&side3["axes"][k]), "axis {k}");
    }
    assert_eq!(
        (
            side["axes"][0]["role"].as_str(),
            side["axes"][0]["numpy_axis"].as_u64()
        ),
        (Some("x"), Some(1))
    );
    assert_eq!(
        (
            side["axes"][1]["role"].as_str(),
            side["axes"][1]["numpy_axis"].as_u64()
        ),
        (Some("y"), Some(0))
    );
    assert_eq!(side["axes"][0]["spacing"], "linear");
    assert_eq!(side["axes"][1]["spacing"], "log");
    assert!(side["fixed"].is_object() && side3["fixed"].is_object());
    std::fs::remove_dir_all(&dir).unwrap();
    // refusals, one line each
    for (args, says) in [
        (
            &["--x", "speed:50:400:8", "--png", "x.png"][..],
            "--png needs a two-axis map",
        ),
        (
            &["--x", "lateral.stifness:1:2:8", "--fixed", "speed=50"][..],
            "did you mean `lateral.stiffness`",
        ),
        (
            &["--x", "wheelset.mass:-1:2:8", "--fixed", "speed=50"][..],
            "must be >= 0",
        ),
        (
            &["--x", "lateral.stiffness:1:2:8"][..],
            "speed is neither an axis nor fixed",
        ),
        // speeds of a mistaken unit or exponent (1e300 m/s mapped without a word before)
        (
            &[
                "--x",
                "speed:1:1e300:8:log",
                "--y",
                "lateral.stiffness:1e5:1e7:8",
            ][..],
            "speed must be at most 10000",
        ),
        (
            &["--x", "lateral.stiffness:1:2:8", "--fixed", "speed=2e4"][..],
            "speed must be at most 10000",
        ),
    ] {
        let mut a = vec!["map", "--vehicle", "restrained-wheelset"];
        a.extend_from_slice(args);
        let out = huntmap(&a);
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && e.contains(says) && e.lines().count() == 1,
            "{args:?}: {e}"
        );
    }
}

#[test]
fn a_pattern_addresses_every_matching_element() {
    use huntmap::general::map::{glob, target, Target};
    assert!(glob(
        "*primary-longitudinal",
        "front-leading-primary-longitudinal"
    ));
    assert!(glob("front-*-lateral", "front-leading-primary-lateral"));
    assert!(!glob("front-*-lateral", "rear-leading-primary-lateral"));
    assert!(!glob("ab*ba", "aba"));
    let v = vehicle("bogie-vehicle");
    match target(&v, "*primary-longitudinal.stiffness", "--y").unwrap() {
        Target::Element(list, "stiffness") => assert_eq!(list.len(), 4),
        t => panic!("{t:?}"),
    }
    // a pattern takes what it matches that has the key: `*-frame*` matches
    // frames and springs, and only springs have a stiffness (it was refused as
    // matching both members and elements), `*` matches bodies and wheelsets,
    // and only wheelsets have a conicity
    let springs: Vec<usize> = (0..v.elements.len())
        .filter(|&i| {
            v.elements[i].name.contains("-frame")
                && v.elements[i].kind == huntmap::general::file::ElementKind::Spring
        })
        .collect();
    assert!(!springs.is_empty());
    assert!(v.members.iter().any(|m| m.name.contains("-frame")));
    match target(&v, "*-frame*.stiffness", "--y").unwrap() {
        Target::Element(list, "stiffness") => assert_eq!(list, springs),
        t => panic!("{t:?}"),
    }
    let wheelsets: Vec<usize> = (0..v.members.len())
        .filter(|&i| v.members[i].contact.is_some())
        .collect();
    assert!(wheelsets.len() < v.members.len());
    match target(&v, "*.conicity", "--y").unwrap() {
        Target::Member(list, "conicity") => assert_eq!(list, wheelsets),
        t => panic!("{t:?}"),
    }
    let e = target(&v, "*-frame*.conicity", "--y")
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown quantity"), "{e}");
    // a fixed value through the pattern equals editing the four elements by hand
    let m = huntmap::general::map::GeneralMap::new(
        v.clone(),
        &["speed:50:60:2".into()],
        &["*primary-longitudinal.stiffness=2e6".into()],
        huntmap::model::Units::Si,
    )
    .unwrap();
    let mut by_hand = v.clone();
    for e in by_hand
        .elements
        .iter_mut()
        .filter(|e| e.name.ends_with("primary-longitudinal"))
    {
        e.value = 2e6;
    }
    let g = huntmap::general::analysis::largest_growth(&spectrum(&by_hand, 50.0).unwrap());
    assert_eq!(m.point(0).unwrap().0, g);
    assert_ne!(m.vehicle, v);
}

#[test]
fn mutated_files_give_a_vehicle_or_a_one_line_error_never_a_panic() {
    // every line of every built-in file removed, or its value replaced by an
    // absurd one; the survivors are analysed on a coarse speed sample
    let absurd = ["-1", "0", "1e300", "1e-300", "\"x\"", "[]", "nan", "true"];
    let mut cases = 0;
    for (name, text) in huntmap::general::BUILTINS {
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            if line.trim().is_empty() || line.trim_start().starts_with('#') {
                continue;
            }
            let mut variants = vec![lines
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")];
            if let Some((key, _)) = line.split_once('=') {
                for a in absurd {
                    let mut l = lines.clone();
                    let new = format!("{key}= {a}");
                    l[i] = &new;
                    variants.push(l.join("\n"));
                }
            }
            for t in variants {
                cases += 1;
                let r = std::panic::catch_unwind(|| match parse(&t, "m.toml") {
                    Ok(v) => critical_speeds(&v, (1.0, 300.0), 6)
                        .map(|_| ())
                        .map_err(|e| e.to_string()),
                    Err(e) => Err(e.to_string()),
                });
                match r {
                    Ok(Ok(())) => {}
                    Ok(Err(e)) => assert_eq!(e.lines().count(), 1, "{name} line {}: {e}", i + 1),
                    Err(_) => panic!("{name}: line {} mutated: panic on\n{t}", i + 1),
                }
            }
        }
    }
    assert!(cases > 1000, "{cases}");
}

#[test]
fn a_vehicle_free_to_move_without_restoring_force_is_flagged() {
    use huntmap::general::report::report;
    // a frame tied to a wheelset by one lateral spring: its yaw about the spring
    // meets no stiffness (K singular), so zero eigenvalues occur at every speed
    let text = format!(
        "{}\n[[body]]\nname = \"frame\"\nx = 0.0\nmass = 2000.0\nyaw_inertia = 1500.0\n",
        MINIMAL.replace("[\"w\", \"track\"]", "[\"w\", \"frame\"]")
    );
    let v = parse(&text, "t").unwrap();
    let r = report(&v, Some(((1.0, 50.0), 50)), v.units).unwrap();
    // the spring is at the frame's centre: its yaw meets no force at all, and its
    // two states are left out exactly; what is left is not singular
    assert_eq!((r.free_states, r.free_motion), (2, false));
    assert!(r
        .to_text()
        .contains("note: 2 of the 8 states meet no force"));
    // two frames tied to each other laterally, one of them to the wheelset by a
    // damper: their common lateral motion meets no stiffness, but no coordinate
    // is free alone, so the stiffness matrix stays singular
    let text = format!(
        r#"{MINIMAL}
[[body]]
name = "f1"
x = 0.0
mass = 2000.0
yaw_inertia = 1500.0
[[body]]
name = "f2"
x = 0.0
mass = 2000.0
yaw_inertia = 1500.0
[[spring]]
name = "f12"
between = ["f1", "f2"]
direction = "lateral"
at = [0.0, 1.0]
stiffness = 1e6
[[damper]]
name = "wf"
between = ["w", "f1"]
direction = "lateral"
at = [0.0, 1.0]
damping = 1e4
"#
    );
    let r = report(
        &parse(&text, "t").unwrap(),
        Some(((1.0, 50.0), 50)),
        huntmap::model::Units::Si,
    )
    .unwrap();
    assert!(r.free_motion);
    assert!(r.to_text().contains("stiffness matrix is singular"));
    assert_eq!(r.to_json()["singular_stiffness"], true);
    let r = report(
        &vehicle("restrained-wheelset"),
        Some(((1.0, 50.0), 50)),
        huntmap::model::Units::Si,
    )
    .unwrap();
    assert!(!r.free_motion && !r.to_text().contains("singular"));
}

/// A design cell of the README's bogie-vehicle chart where nalgebra's Schur
/// iteration stalls (four nearly equal wheelset creep modes near -1373 1/s at
/// 5.42 m/s) and `huntmap design` failed: the spectrum now comes from the Francis
/// QR fallback. Checked here from the definition of an eigenvalue (the least
/// singular value of A - s I, by SVD) and from Newton's identities: the sums of
/// s and s^2 over all eigenvalues equal trace A and trace A^2 (which also checks
/// that each of a cluster's eigenvalues is there once).
#[test]
fn bogie_vehicle_spectrum_where_nalgebra_schur_stalls() {
    use huntmap::general::boundary::vehicle_at;
    use huntmap::general::map::GeneralMap;
    let axes = [
        "*primary-longitudinal.stiffness:1e6:1e8:32:log".to_string(),
        "*primary-lateral.stiffness:1e5:1e8:32:log".to_string(),
    ];
    let m = GeneralMap::new(
        vehicle("bogie-vehicle"),
        &axes,
        &["speed=5.4222222222222225".to_string()],
        huntmap::model::Units::Si,
    )
    .unwrap();
    let (v, speed) = vehicle_at(&m, &[2101748.0113324886, 243835.40982688285]).unwrap();
    let a = real_state_matrix(&v, speed).unwrap().a;
    assert!(
        nalgebra::Schur::try_new(a.clone(), f64::EPSILON, 28 * 1000).is_none(),
        "nalgebra converges here now: pick another case for the fallback"
    );
    let modes = spectrum(&v, speed).unwrap();
    let n = a.nrows();
    // every eigenvalue once: the physical ones (Im >= 0) and the conjugates of the complex ones
    let all: Vec<C64> = modes
        .iter()
        .flat_map(|m| {
            if m.s.im > 0.0 {
                vec![m.s, m.s.conj()]
            } else {
                vec![m.s]
            }
        })
        .collect();
    assert_eq!(all.len(), n);
    let ac = a.map(|x| C64::new(x, 0.0));
    let norm = a.norm();
    for s in &all {
        let least = (&ac - DMatrix::<C64>::identity(n, n) * *s)
            .singular_values()
            .min();
        assert!(least < 1e-11 * norm, "{s}: least singular value {least:e}");
    }
    let sum: C64 = all.iter().sum();
    let sum2: C64 = all.iter().map(|s| s * s).sum();
    let trace2 = (&a * &a).trace();
    assert!(rel(sum.re, a.trace()) < 1e-9 && sum.im.abs() < 1e-9 * norm);
    assert!(rel(sum2.re, trace2) < 1e-9, "{} vs {trace2}", sum2.re);
    // the cluster the Schur iteration stalls on
    let cluster = all.iter().filter(|s| (s.re + 1373.3).abs() < 0.1).count();
    assert_eq!(cluster, 4);
}

#[test]
fn rigid_bogie_tends_to_its_kinematic_wavelength_at_large_creep() {
    // Cooperrider's bogie with its primary springs made rigid: the frame and both
    // wheelsets move as one body (y, psi) with the wheelsets at x = +-b. With creep
    // forces dominant the lateral forces and the yaw moments balance alone:
    //   sum of lateral creepages = 0:  y' = V psi
    //   yaw moment: f11 l0 (2 l0 psi'/V + 2 lambda y/r0) + f22 (2 b^2 psi'/V) = 0
    // so y'' = -V^2 lambda / (r0 l0 (1 + (f22/f11)(b/l0)^2)) y: the rigid bogie's
    // kinematic wavelength 2 pi sqrt(r0 l0 (1 + (f22/f11)(b/l0)^2) / lambda)
    // (Wickens, Fundamentals of Rail Vehicle Dynamics, 2003, ch. 4).
    let v = builtin("cooperrider-bogie").unwrap().unwrap();
    let c = v.members[0].contact.clone().unwrap();
    let b = v.members[0].x;
    assert_eq!(v.members[1].x, -b);
    let (r0, l0, lambda) = (c.rolling_radius, c.half_gauge, c.conicity);
    let expected = 2.0
        * std::f64::consts::PI
        * (r0 * l0 * (1.0 + c.f22 / c.f11 * (b / l0).powi(2)) / lambda).sqrt();
    let speed = 30.0;
    let mut last = f64::INFINITY;
    for factor in [1e1, 1e2, 1e3] {
        let mut w = v.clone();
        for m in w.members.iter_mut() {
            if let Some(c) = m.contact.as_mut() {
                c.f11 *= factor;
                c.f22 *= factor;
            }
        }
        for e in w.elements.iter_mut().filter(|e| e.name.contains("primary")) {
            e.value *= 1e3 * factor;
        }
        // the slowest oscillation is the kinematic one; the rest are the stiff
        // primary modes and creep-damped motions far above it
        let s = spectrum(&w, speed)
            .unwrap()
            .into_iter()
            .map(|m| m.s)
            .filter(|s| s.im > 0.0)
            .min_by(|a, b| a.im.total_cmp(&b.im))
            .unwrap();
        let wavelength = speed * 2.0 * std::f64::consts::PI / s.im;
        let err = rel(wavelength, expected);
        assert!(
            err < last / 5.0 || err < 1e-7,
            "factor {factor}: {wavelength} m against {expected} m ({err} after {last})"
        );
        last = err;
    }
    // the error falls as 1/factor: 2.7e-2, 2.7e-3, 2.6e-4 measured
    assert!(last < 5e-4, "{last}");
}

/// A file of `n` wheelsets, each restrained to the track laterally (the
/// restrained wheelset's members and springs, repeated).
fn wheelsets_file(n: usize) -> String {
    let mut s = String::from("name = \"many\"\nunits = \"si\"\n");
    for i in 0..n {
        s += &format!(
            "[[wheelset]]\nname = \"w{i}\"\nx = {x}\nmass = 1250.0\nyaw_inertia = 700.0\nrolling_radius = 0.45\nhalf_gauge = 0.75\nconicity = 0.15\nf11 = 10e6\nf22 = 10e6\ngravitational_stiffness = 0.0\n\
             [[spring]]\nname = \"s{i}\"\nbetween = [\"w{i}\", \"track\"]\ndirection = \"lateral\"\nat = [{x}, 1.0]\nmirrored = true\nstiffness = 2.5e6\n",
            x = 2.0 * i as f64
        );
    }
    s
}

#[test]
fn a_vehicle_of_more_members_than_assembled_is_refused_before_it_is_read() {
    // 64 members (128 degrees of freedom, 256 states at most) is the limit
    let v = parse(&wheelsets_file(64), "vehicle file many.toml").unwrap();
    assert_eq!(v.dof(), huntmap::general::file::MAX_DOF);
    // one more is refused with the count and the limit; the reviewer's file of
    // 20 000 wheelsets (8.9 MB) had run out of memory (23 GB) at its first point
    let d = common::tmpdir("many-members");
    for n in [65, 1000] {
        let f = d.join(format!("many{n}.toml"));
        std::fs::write(&f, wheelsets_file(n)).unwrap();
        let o = huntmap(&["report", "--vehicle", f.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains(&format!("{n} members"))
                && err.contains(&format!("{} degrees of freedom", 2 * n))
                && err.contains("at most 128"),
            "{err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The free-yaw wagon (tests/data/free-yaw-wagon.toml) with its body's yaw tied
/// to the track by a yaw spring and damper: that yaw mode is then stable and,
/// as nothing else acts on the body's yaw, uncoupled from every other mode.
fn free_yaw_wagon_tied() -> (String, String) {
    let free = std::fs::read_to_string("tests/data/free-yaw-wagon.toml").unwrap();
    let tied = format!(
        "{free}\n[[spring]]\nname = \"body-yaw\"\nbetween = [\"body\", \"track\"]\ndirection = \"yaw\"\nstiffness = 1e6\n\
         [[damper]]\nname = \"body-yaw-damper\"\nbetween = [\"body\", \"track\"]\ndirection = \"yaw\"\ndamping = 1e5\n"
    );
    (free, tied)
}

#[test]
fn free_states_are_left_out_and_the_other_modes_kept_exactly() {
    use huntmap::general::analysis::kept_states;
    use huntmap::general::report::report;
    // the body yaw of the free wagon meets no force: its position and velocity are
    // left out (2 states), and the critical speed is that of the wagon whose body
    // yaw is tied, a mode of the other coordinates (it was reported at 0 Hz with the
    // free yaw as its mode shape, and the map found spurious crossings)
    let (free, tied) = free_yaw_wagon_tied();
    let (vf, vt) = (parse(&free, "free").unwrap(), parse(&tied, "tied").unwrap());
    let range = Some(((0.5, 50.0), 400));
    let (rf, rt) = (
        report(&vf, range, vf.units).unwrap(),
        report(&vt, range, vt.units).unwrap(),
    );
    assert_eq!((rf.free_states, rf.free_motion), (2, false));
    assert_eq!((rt.free_states, rt.free_motion), (0, false));
    assert!(rf
        .to_text()
        .contains("note: 2 of the 12 states meet no force"));
    assert_eq!(rf.to_json()["free_states_left_out"], 2);
    let (cf, ct) = (&rf.analysis.critical, &rt.analysis.critical);
    assert!(!cf.is_empty() && cf.len() == ct.len(), "{cf:?}\n{ct:?}");
    for (a, b) in cf.iter().zip(ct) {
        // the two state matrices round differently
        assert!(rel(a.speed, b.speed) < 1e-9, "{} {}", a.speed, b.speed);
        assert!(rel(a.frequency_hz, b.frequency_hz) < 1e-9);
        assert!(a.frequency_hz > 0.1, "{}", a.frequency_hz);
        assert_eq!(a.onset, b.onset);
        for (x, y) in a.mode_shape.iter().zip(&b.mode_shape) {
            assert_eq!((&x.member, x.coordinate), (&y.member, y.coordinate));
            assert!((x.amplitude - y.amplitude).abs() < 1e-6, "{x:?} {y:?}");
        }
    }
    // which states: x = [q_n; q_n'; q_z] over lateral/yaw of lead, trail, body
    // (all with inertia), so the body yaw is coordinate 5, position state 5 and
    // velocity state 6 + 5 = 11
    let sm = huntmap::general::assemble::real_state_matrix(&vf, 10.0).unwrap();
    let kept = kept_states(&sm.a);
    assert_eq!(
        kept,
        (0..12).filter(|&i| i != 5 && i != 11).collect::<Vec<_>>()
    );
}

#[test]
fn a_member_tied_by_a_damper_only_loses_its_position_states() {
    use huntmap::general::analysis::kept_states;
    // a light body on the restrained wheelset by one lateral damper at its centre:
    // no stiffness acts on its lateral or yaw position (2 states left out), and
    // nothing at all on its yaw velocity (a third); the damped lateral velocity stays
    let text = format!(
        "{}\n[[body]]\nname = \"float\"\nx = 0.0\nmass = 500.0\nyaw_inertia = 100.0\n\
         [[damper]]\nname = \"fd\"\nbetween = [\"float\", \"wheelset\"]\ndirection = \"lateral\"\nat = [0.0, 0.0]\ndamping = 1e3\n",
        std::fs::read_to_string("vehicles/restrained-wheelset.toml").unwrap()
    );
    let v = parse(&text, "t").unwrap();
    let sm = huntmap::general::assemble::real_state_matrix(&v, 30.0).unwrap();
    // x = [y_w, psi_w, y_f, psi_f; their velocities]
    assert_eq!(kept_states(&sm.a), [0, 1, 4, 5, 6]);
    let r = huntmap::general::report::report(&v, Some(((1.0, 300.0), 300)), v.units).unwrap();
    assert_eq!((r.free_states, r.free_motion), (3, false));
    // the old report's crossings of rounding about the zero eigenvalues came with
    // 0 Hz: every critical speed now has a frequency of the wheelset's modes
    assert!(!r.analysis.critical.is_empty());
    for c in &r.analysis.critical {
        assert!(c.frequency_hz > 1.0, "{c:?}");
    }
}

#[test]
fn a_map_of_the_free_yaw_wagon_finds_only_its_real_crossing() {
    // it found three more at 0 Hz (rounding about the free yaw's double zero
    // eigenvalue, read as growth) between 1.5 and 1.8 m/s
    let d = common::tmpdir("free-yaw");
    let b = d.join("b.csv");
    let o = huntmap(&[
        "map",
        "--vehicle",
        "tests/data/free-yaw-wagon.toml",
        "--x",
        "speed:0.5:5:64",
        "--backend",
        "cpu",
        "--boundary",
        b.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(&b).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 1, "{csv}");
    let (free, _) = free_yaw_wagon_tied();
    let r = huntmap::general::report::report(
        &parse(&free, "f").unwrap(),
        Some(((0.5, 5.0), 100)),
        huntmap::model::Units::Si,
    )
    .unwrap();
    let c = &r.analysis.critical[0];
    let cols: Vec<f64> = rows[0]
        .split(',')
        .take(2)
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(rel(cols[0], c.speed_m_s) < 1e-9, "{cols:?} {}", c.speed_m_s);
    assert!(
        rel(cols[1], c.frequency_hz) < 1e-6,
        "{cols:?} {}",
        c.frequency_hz
    );
    std::fs::remove_dir_all(&d).ok();
}

/// The text report's mode shapes: of two equal amplitudes (wheelsets in
/// antiphase) the first in file order is the reference (amplitude 1, phase 0),
/// not whichever rounding made larger; phases print in (-180, 180] after
/// rounding, and never as -0.00.
#[test]
fn mode_shape_reference_and_phases_print_stably() {
    for name in ["wickens1965-general", "two-axle-wagon", "bogie-vehicle"] {
        let out = huntmap(&["report", "--vehicle", name, "--json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let crit = j["critical_speeds"].as_array().unwrap();
        assert!(!crit.is_empty(), "{name}");
        for c in crit {
            let shape = c["mode_shape"].as_array().unwrap();
            let reference = shape
                .iter()
                .find(|e| e["unit"] == "-" && e["amplitude"].as_f64().unwrap() >= 1.0 - 1e-9)
                .unwrap_or_else(|| panic!("{name}: no reference in {c}"));
            assert_eq!(
                reference["amplitude"].as_f64().unwrap(),
                1.0,
                "{name}: {reference}"
            );
            assert_eq!(
                reference["phase_deg"].as_f64().unwrap(),
                0.0,
                "{name}: {reference}"
            );
        }
        let text = huntmap(&["report", "--vehicle", name]);
        let t = String::from_utf8_lossy(&text.stdout);
        assert!(t.contains("phase deg"), "{t}");
        for bad in [" -0.00\n", " -180.00\n"] {
            assert!(!t.contains(bad), "{name}: {bad:?} in\n{t}");
        }
        // an amplitude printed as 0.00000 has no phase (a dash), any other a number
        for line in t
            .lines()
            .filter(|l| l.contains(" lateral ") || l.contains(" yaw "))
        {
            let f: Vec<&str> = line.split_whitespace().collect();
            if f.len() == 5 {
                let phase = f[4];
                if f[2] == "0.00000" {
                    assert_eq!(phase, "-", "{name}: {line}");
                } else {
                    assert!(phase.parse::<f64>().is_ok(), "{name}: {line}");
                }
            }
        }
    }
}

/// A duplicate name is refused naming the table of the entry that repeats it
/// and the table that has it already.
#[test]
fn a_duplicate_name_says_which_tables_hold_it() {
    let text = std::fs::read_to_string("tests/data/free-yaw-wagon.toml").unwrap();
    for (from, to, field, holder) in [
        (
            "name = \"trail\"",
            "name = \"lead\"",
            "wheelset.name",
            "a [[wheelset]] has it already",
        ),
        (
            "name = \"trail-lat\"",
            "name = \"lead-lat\"",
            "spring.name",
            "a [[spring]] has it already",
        ),
        (
            "name = \"trail-lat\"",
            "name = \"body\"",
            "spring.name",
            "a [[body]] has it already",
        ),
        (
            "name = \"trail-lat\"",
            "name = \"track\"",
            "spring.name",
            "is the ground end of an element",
        ),
    ] {
        assert!(text.contains(from));
        let e = parse(&text.replacen(from, to, 1), "vehicle file dup.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("field `{field}`")) && e.contains(holder),
            "{to}: {e}"
        );
    }
}

/// `n` copies of the restrained wheelset, each on its own springs to the track.
fn identical_restrained_wheelsets(n: usize) -> String {
    let one = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/restrained-wheelset.toml"
    ))
    .unwrap();
    let body = &one[one.find("[[wheelset]]").unwrap()..];
    let mut text = String::from("name = \"train\"\nunits = \"si\"\n");
    for i in 0..n {
        let x = -3.0 * i as f64;
        text.push_str(
            &body
                .replace("name = \"wheelset\"", &format!("name = \"w{i}\""))
                .replace("\"wheelset\", \"track\"", &format!("\"w{i}\", \"track\""))
                .replace("name = \"lateral\"", &format!("name = \"lat{i}\""))
                .replace("name = \"longitudinal\"", &format!("name = \"lon{i}\""))
                .replace("x = 0.0", &format!("x = {x:.1}"))
                .replace("at = [0.0, 1.0]", &format!("at = [{x:.1}, 1.0]")),
        );
    }
    text
}

#[test]
fn a_vehicle_larger_than_the_kernel_gets_every_eigenvalue_where_schur_stalls() {
    // eleven restrained wheelsets, their lateral springs 1 % apart, uncoupled:
    // 22 degrees of freedom, 44 states. At 0.4239 m/s nalgebra's Schur stalls
    // on the cluster of creep modes, and the QR fallback took at most the
    // kernel's 40 states: report, locus and map failed ("44 states, more than
    // the 40 it takes"), though files may have 128 degrees of freedom. The
    // spectrum is the union of the eleven wheelsets' own (4 states each)
    let scaled = |text: &str| {
        let mut v = parse(text, "train").unwrap();
        for e in v.elements.iter_mut() {
            if let Some(i) = e.name.strip_prefix("lat") {
                e.value *= 1.0 + 0.01 * i.parse::<f64>().unwrap();
            }
        }
        v
    };
    let text = identical_restrained_wheelsets(11);
    let v = scaled(&text);
    let speed = 0.4239;
    let got = spectrum(&v, speed).unwrap();
    // each copy alone: the header and its [[wheelset]] with its two springs
    let chunks: Vec<&str> = text.split("[[wheelset]]").collect();
    assert_eq!(chunks.len(), 12);
    let mut want = Vec::new();
    for chunk in &chunks[1..] {
        let v1 = scaled(&format!("{}[[wheelset]]{chunk}", chunks[0]));
        assert_eq!((v1.members.len(), v1.elements.len()), (1, 2));
        want.extend(spectrum(&v1, speed).unwrap());
    }
    assert_eq!(got.len(), want.len());
    let top = got.iter().map(|m| m.s.norm()).fold(0.0, f64::max);
    let mut used = vec![false; got.len()];
    for w in &want {
        let (k, d) = got
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, g)| (k, (g.s - w.s).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[k] = true;
        assert!(
            d <= 1e-9 * top,
            "{} against {} (max |s| {top})",
            got[k].s,
            w.s
        );
    }
}

#[test]
fn identical_modes_crossing_together_are_one_critical_speed() {
    // six identical restrained wheelsets lose stability together at the single
    // wheelset's critical speed (closed form); the report listed seven crossings
    // there within a few ulps (0 -> 4, 4 -> 3 "stable above", ..., 5 -> 6)
    let v = parse(&identical_restrained_wheelsets(6), "train").unwrap();
    assert_eq!(v.members.len(), 6);
    let r = huntmap::general::report::report(&v, None, v.units).unwrap();
    let c = &r.analysis.critical;
    assert_eq!(c.len(), 1, "{c:?}");
    assert_eq!((c[0].unstable_below, c[0].unstable_above), (0, 6));
    assert!(c[0].onset);
    let vc = restrained_critical_speed(5e6);
    assert!(rel(c[0].speed_m_s, vc) < 1e-9, "{} vs {vc}", c[0].speed_m_s);
    // the rule itself: a cluster within 1e-9 of its first speed is one crossing
    // from its first count to its last; a net change of 0 is no crossing
    use huntmap::general::analysis::{merge_coincident, Crossing};
    let a = 100.0;
    // each bracket one ulp either side of its speed
    let c = |speed: f64, below, above| Crossing {
        speed,
        below,
        above,
        bracket: (speed * (1.0 - 1e-16), speed * (1.0 + 2e-16)),
    };
    let merged = merge_coincident(vec![
        c(a, 0, 4),
        c(a * (1.0 + 1e-15), 4, 3),
        c(a * (1.0 + 3e-15), 3, 6),
        c(150.0, 6, 5),
        c(150.0, 5, 6),
        c(200.0, 6, 5),
    ]);
    let first = c(a, 0, 6);
    let last = c(a * (1.0 + 3e-15), 3, 6);
    assert_eq!(
        merged,
        [
            Crossing {
                bracket: (first.bracket.0, last.bracket.1),
                ..first
            },
            c(200.0, 6, 5)
        ]
    );
}

#[test]
fn names_that_an_axis_a_fixed_value_or_a_csv_cannot_hold_are_refused_naming_the_field() {
    // `lat,eral` made a design CSV header of 6 fields over rows of 5, and a
    // locus CSV's member column split in two; `lat:eral` or `lat=eral` could be
    // read but never typed in --x or --fixed
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/restrained-wheelset.toml"
    ))
    .unwrap();
    for c in [',', ':', '=', '"', '*'] {
        let quoted = if c == '"' {
            "\\\"".to_string()
        } else {
            c.to_string()
        };
        for (from, to, field) in [
            (
                "name = \"lateral\"".to_string(),
                format!("name = \"lat{quoted}eral\""),
                "spring[1].name",
            ),
            (
                "name = \"wheelset\"".to_string(),
                format!("name = \"wheel{quoted}set\""),
                "wheelset[1].name",
            ),
        ] {
            let mut t = text.replace(&from, &to);
            if field.starts_with("wheelset") {
                t = t.replace(
                    "\"wheelset\", \"track\"",
                    &format!("\"wheel{quoted}set\", \"track\""),
                );
            }
            assert_ne!(t, text);
            let e = parse(&t, "f").unwrap_err().to_string();
            assert!(
                e.contains(&format!("field `{field}`"))
                    && e.contains(&format!("must not contain `{c}`"))
                    && e.lines().count() == 1,
                "{c}: {e}"
            );
        }
    }
    // a table without a name is named by its index (it read `wheelset.[1].mass`)
    let e = parse("name = \"x\"\nunits = \"si\"\n[[wheelset]]\nx = 0.0\n", "f")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`wheelset[1].name`") && e.contains("`wheelset[1].mass`"),
        "{e}"
    );
    // what axes and CSVs can hold stays allowed
    for name in ["lat.eral", "lat eral", "lat-eral_2"] {
        let t = text.replace("name = \"lateral\"", &format!("name = \"{name}\""));
        assert!(parse(&t, "f").is_ok(), "{name}");
    }
}

#[test]
fn a_quantity_given_twice_names_both_flags_and_a_file_without_wheelsets_is_told_so() {
    for (args, says) in [
        (
            &[
                "map",
                "--vehicle",
                "two-axle-wagon",
                "--x",
                "speed:50:100:8",
                "--y",
                "speed:50:100:8",
            ][..],
            "speed is given twice (--x and --y)",
        ),
        (
            &[
                "map",
                "--vehicle",
                "two-axle-wagon",
                "--x",
                "speed:50:100:8",
                "--fixed",
                "speed=60",
            ],
            "speed is given twice (--x and --fixed)",
        ),
        (
            &[
                "design",
                "--vehicle",
                "two-axle-wagon",
                "--x",
                "front-lateral.stiffness:1e6:2e6:3",
                "--y",
                "front-lateral.stiffness:1e6:2e6:3",
                "--speed",
                "10:100:4",
            ],
            "front-lateral.stiffness is given twice (--x and --y)",
        ),
        // a pattern and a name that set one spring: the --fixed value was
        // silently lost (a design cell read 54.003 m/s, the vehicle with the
        // front spring at 5e5 gives 60.197)
        (
            &[
                "design",
                "--vehicle",
                "two-axle-wagon",
                "--x",
                "*-lateral.stiffness:1e5:1e6:3",
                "--y",
                "*-longitudinal.stiffness:1e6:1e7:3",
                "--fixed",
                "front-lateral.stiffness=5e5",
                "--speed",
                "5:150:20",
            ],
            "--x *-lateral.stiffness and --fixed front-lateral.stiffness both set front-lateral.stiffness",
        ),
        (
            &[
                "map",
                "--vehicle",
                "two-axle-wagon",
                "--x",
                "speed:50:100:8",
                "--y",
                "*.stiffness:1e5:2e6:3",
                "--fixed",
                "rear*.stiffness=1e6",
            ],
            "--y *.stiffness and --fixed rear*.stiffness both set rear-lateral.stiffness",
        ),
    ] {
        // it said "(axes and --fixed)" with nothing given to --fixed
        let o = huntmap(args);
        let e = stderr(&o);
        assert!(
            !o.status.success() && e.contains(says) && e.lines().count() == 1,
            "{e}"
        );
    }
    // bodies and springs but no wheelset: read as a 3 x 3 file, it said
    // "unknown field `body`" with the 3 x 3 model's fields
    let d = common::tmpdir("nows");
    let f = d.join("nows.toml");
    std::fs::write(
        &f,
        "name = \"nows\"\nunits = \"si\"\n[[body]]\nname = \"b\"\nx = 0.0\nmass = 1000.0\nyaw_inertia = 1000.0\n",
    )
    .unwrap();
    let o = huntmap(&["report", "--vehicle", f.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("no [[wheelset]]") && !e.contains("unknown field"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_absurd_value_of_the_map_names_its_grid_corner() {
    // creep coefficients of 1e300 give a finite state matrix whose eigenvalues
    // neither Schur nor QR find: the error named the speed in file units only,
    // not the grid point (the other axis's value, the --fixed values); which
    // point failed first depended on the threads. Now the rates' limit
    // (file::numerical_limits) refuses the grid's first corner before any work,
    // naming it with the --fixed values and the field
    let d = common::tmpdir("numfail");
    let field = d.join("f.npy");
    let o = huntmap(&[
        "map",
        "--vehicle",
        "two-axle-wagon",
        "--x",
        "speed:5:100:4",
        "--y",
        "rear.f11:1e299:1e300:2:log",
        "--fixed",
        "front.f11=1e300",
        "--fixed",
        "front.f22=1e300",
        "--fixed",
        "rear.f22=1e300",
        "--backend",
        "cpu",
        "--field",
        field.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(
        !o.status.success()
            && e.contains("at the grid's corner speed = 5, rear.f11 = 1e299 (with --fixed front.f11 = 1e300, --fixed front.f22 = 1e300, --fixed rear.f22 = 1e300): field `wheelset.front.f")
            // f11 or f22 of the front wheelset: both 1e300
            && e.contains(": its creep forces couple lateral and yaw at |s| = ")
            && e.lines().count() == 1,
        "{e}"
    );
    // the front wheelset's (4 f11 f22 lambda l0/(m r0 I))^(1/4), two-axle-wagon.toml
    let w = 1e150 * (4.0 * 0.2 * 0.75 / (1250.0 * 0.46 * 700.0f64)).powf(0.25);
    let shown = number_after(&e, "|s| = ");
    assert!(rel(shown, w) < 1e-3, "{shown} against {w}");
    assert!(std::fs::read_dir(&d).unwrap().next().is_none(), "no output");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_overflowing_axis_is_refused_at_its_corner_and_a_yaw_element_refuses_at() {
    // a stiffness of 1.7e308 on an axis: "check the magnitudes in the vehicle
    // file" at some point, naming neither the axis nor the value
    for args in [
        &[
            "map",
            "--vehicle",
            "restrained-wheelset",
            "--x",
            "speed:100:200:8",
            "--y",
            "lateral.stiffness:1e6:1.7e308:4:log",
        ][..],
        &[
            "design",
            "--vehicle",
            "restrained-wheelset",
            "--x",
            "lateral.stiffness:1e6:1.7e308:4:log",
            "--y",
            "longitudinal.stiffness:1e6:2e6:3",
            "--speed",
            "50:100:4",
        ],
    ] {
        let o = huntmap(args);
        let e = stderr(&o);
        assert!(
            !o.status.success()
                && e.contains("lateral.stiffness = 1.7e308")
                && e.contains("field `spring.lateral.stiffness`: with wheelset (mass 1250) it alone is an oscillation at ")
                && e.lines().count() == 1,
            "{e}"
        );
        // a mirrored pair: sqrt(2 k/m)/(2 pi)
        let hz = 2f64.sqrt() * 1.7e308f64.sqrt() / 1250f64.sqrt() / (2.0 * std::f64::consts::PI);
        let shown = number_after(&e, "oscillation at ");
        assert!(rel(shown, hz) < 1e-3, "{shown} against {hz}");
    }
    // an overflowing --fixed value is named as such
    let o = huntmap(&[
        "map",
        "--vehicle",
        "restrained-wheelset",
        "--x",
        "speed:10:100:5",
        "--fixed",
        "lateral.stiffness=1.7e308",
    ]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("(with --fixed lateral.stiffness = 1.7e308)"),
        "{e}"
    );
    // `at` on a yaw element was read and ignored
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/restrained-wheelset.toml"
    ))
    .unwrap()
    .replace(
        "direction = \"longitudinal\"\nat = [0.0, 1.0]             # axleboxes 1 m either side of the centre line\nmirrored = true             # yaw stiffness 2 x 5 MN/m x (1 m)^2 = 10 MN m/rad\nstiffness = 5e6",
        "direction = \"yaw\"\nat = [0.0, 1.0]\nstiffness = 1e7",
    );
    assert!(text.contains("direction = \"yaw\""));
    let e = parse(&text, "f").unwrap_err().to_string();
    assert!(
        e.contains("field `spring.longitudinal.at`") && e.contains("not used by a yaw element"),
        "{e}"
    );
    assert!(parse(
        &text.replace("at = [0.0, 1.0]\nstiffness = 1e7", "stiffness = 1e7"),
        "f"
    )
    .is_ok());
}

#[test]
fn three_by_three_flags_are_refused_for_a_vehicle_of_members_even_at_their_defaults() {
    // `--group both`, `--kappa 1` and the default stiffness axis were taken
    // silently (equal to the default, they could not be told from absent)
    let design = [
        "design",
        "--vehicle",
        "bogie-vehicle",
        "--x",
        "*primary-longitudinal.stiffness:3e6:3e7:3:log",
        "--y",
        "*primary-lateral.stiffness:3e5:1e7:3:log",
        "--speed",
        "20:200:4",
    ];
    for (extra, flag) in [
        (&["--group", "both"][..], "--group"),
        (&["--kappa", "1"], "--kappa"),
        (&["--stiffness", "eps2:0.01:100:1024:log"], "--stiffness"),
        (&["--damping", "g:0:2:64"], "--damping"),
    ] {
        let o = huntmap(&[&design[..], extra].concat());
        let e = stderr(&o);
        assert!(
            !o.status.success() && e.starts_with(&format!("huntmap: error: {flag}")),
            "{e}"
        );
    }
    let o = huntmap(&[
        "map",
        "--vehicle",
        "bogie-vehicle",
        "--x",
        "speed:20:30:4",
        "--group",
        "both",
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("--group"),
        "{}",
        stderr(&o)
    );
    // and the 3 x 3 model takes them as before
    let o = huntmap(&["map", "--x", "speed:20:30:4", "--group", "both", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The two-axle wagon with its body's mass set to `mass` kg (yaw inertia 0,
/// first-order yaw), as a file's text.
fn wagon_with_body_mass(mass: &str) -> String {
    vehicle_text("two-axle-wagon")
        .replace("mass = 10000.0", &format!("mass = {mass}"))
        .replace("yaw_inertia = 1.71e5", "yaw_inertia = 0.0")
}

/// A body of 1e-12 kg on the wagon's springs and dampers: its rates (2e16 1/s
/// on the dampers) put the hunting modes in the rounding, and `report` read
/// the wagon stable over 1-500 m/s, `map` gave no boundary, while `locus` gave
/// an unstable mode (1e-9 kg moved the massless limit's 65.34 m/s to 65.85).
/// Expected: refused, naming the element and the mass, in every command and
/// for a mass set by an axis; a body of 1e-3 kg (rate 2e7 1/s) accepted, its
/// critical speeds those of the massless limit (mass 0, a first-order
/// coordinate) to 1e-7 relative, the difference the physics allows (m w^2/k
/// is below 5e-6 of the springs' force).
#[test]
fn a_mass_next_to_zero_is_refused_and_a_small_one_gives_the_massless_limit() {
    let d = common::tmpdir("tiny-mass");
    let tiny = d.join("tiny.toml");
    std::fs::write(&tiny, wagon_with_body_mass("1e-12")).unwrap();
    let t = tiny.to_str().unwrap();
    let out = d.join("o.csv");
    let o = out.to_str().unwrap();
    for args in [
        vec!["report", "--vehicle", t, "--speed", "1:500:400"],
        vec!["locus", "--vehicle", t, "--speed", "50:120:8", "--csv", o],
        vec![
            "map",
            "--vehicle",
            t,
            "--x",
            "speed:1:120:12",
            "--boundary",
            o,
        ],
    ] {
        let r = huntmap(&args);
        assert!(!r.status.success(), "{args:?}: {}", stdout(&r));
        let e = stderr(&r);
        assert!(
            e.contains("field `damper.front-lateral-damper.damping`")
                && e.contains("body (mass 1.000e-12)")
                // a mirrored pair of 1e4 N s/m dampers on 1e-12 kg: 2 c/m
                && e.contains("2.000e16 1/s")
                && e.lines().count() == 1,
            "{args:?}: {e}"
        );
        assert!(!out.exists(), "{args:?}");
    }
    // an axis that reaches the tiny mass is refused at its corner
    let wagon = d.join("w.toml");
    std::fs::write(&wagon, wagon_with_body_mass("1.0")).unwrap();
    let r = huntmap(&[
        "map",
        "--vehicle",
        wagon.to_str().unwrap(),
        "--x",
        "speed:1:120:4",
        "--y",
        "body.mass:1e-12:1:4:log",
        "--boundary",
        o,
    ]);
    assert!(!r.status.success());
    let e = stderr(&r);
    assert!(
        e.contains("at the grid's corner") && e.contains("body.mass = 1e-12") && e.contains("1/s"),
        "{e}"
    );
    assert!(!out.exists());
    // the massless limit, and 1e-3 kg beside it
    let speeds = |mass: &str| {
        let f = d.join(format!("m{mass}.toml"));
        std::fs::write(&f, wagon_with_body_mass(mass)).unwrap();
        let r = huntmap(&[
            "report",
            "--vehicle",
            f.to_str().unwrap(),
            "--speed",
            "1:500:400",
            "--json",
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        let j: serde_json::Value = serde_json::from_str(&stdout(&r)).unwrap();
        j["critical_speeds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["speed_m_s"].as_f64().unwrap())
            .collect::<Vec<f64>>()
    };
    let (limit, small) = (speeds("0.0"), speeds("1e-3"));
    assert!(
        limit.len() >= 2 && limit.len() == small.len(),
        "{limit:?} {small:?}"
    );
    for (a, b) in limit.iter().zip(&small) {
        assert!(rel(*a, *b) < 1e-7, "{a} against {b}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The number that follows `key` in `text` (up to a space or comma).
fn number_after(text: &str, key: &str) -> f64 {
    let rest = text
        .split(key)
        .nth(1)
        .unwrap_or_else(|| panic!("{key} in {text}"));
    let n: String = rest
        .chars()
        .take_while(|c| !c.is_whitespace() && *c != ',')
        .collect();
    n.parse()
        .unwrap_or_else(|_| panic!("{n:?} after {key} in {text}"))
}

/// A speed of 1e-300 m/s was computed without a word by `report` and
/// `locus`; 1e-308 failed as a numerical failure printing a 320-digit speed.
/// Expected: below 0.001 (m/s or ft/s) refused in one line naming the flag,
/// in every command; 0.001 itself computed.
#[test]
fn speeds_below_a_thousandth_are_refused_by_every_command() {
    let d = common::tmpdir("lowspeed");
    let csv = d.join("l.csv");
    let c = csv.to_str().unwrap();
    for (args, flag) in [
        (
            vec!["report", "--vehicle", "bogie", "--speed", "1e-308:1"],
            "--speed 1e-308:1: START 1e-308",
        ),
        (
            vec![
                "locus",
                "--vehicle",
                "bogie",
                "--speed",
                "1e-300:1:5",
                "--csv",
                c,
            ],
            "--speed: START 1e-300",
        ),
        (
            vec![
                "map",
                "--vehicle",
                "bogie",
                "--x",
                "speed:1e-4:1:5",
                "--boundary",
                c,
            ],
            "--x speed:1e-4:1:5: START 0.0001",
        ),
        (
            vec![
                "map",
                "--vehicle",
                "bogie",
                "--x",
                "frame.mass:1000:2000:3",
                "--fixed",
                "speed=1e-9",
                "--boundary",
                c,
            ],
            "--fixed speed=1e-9",
        ),
    ] {
        let o = huntmap(&args);
        let e = stderr(&o);
        assert!(
            !o.status.success()
                && e.contains(flag)
                && e.contains("speed must be at least 0.001")
                && e.lines().count() == 1
                && e.len() < 400,
            "{args:?}: {e}"
        );
        assert!(!csv.exists());
    }
    let o = huntmap(&["report", "--vehicle", "bogie", "--speed", "0.001:1:50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

/// Two findings of a fuzz review: a date where a number belongs showed the
/// TOML library's inline table (`datetime { "$__toml_private_datetime" = ...
/// }`), and a 3 x 3 file with a [[wheelset]] said "unknown field `g`; did you
/// mean `name`?". Expected: the date as written; the mixture named as such.
#[test]
fn a_date_reads_as_written_and_a_mixed_file_is_named_as_one() {
    let e = err(&MINIMAL.replace("mass = 1000.0", "mass = 1979-05-27"));
    assert!(
        e.contains("must be a number, got datetime 1979-05-27") && !e.contains("toml_private"),
        "{e}"
    );
    // top-level name and units, a member's name, an element's point
    for (from, to, field) in [
        ("name = \"t\"", "name = 1979-05-27", "field `name`"),
        ("units = \"si\"", "units = 1979-05-27", "field `units`"),
        (
            "name = \"w\"",
            "name = 1979-05-27",
            "field `wheelset[1].name`",
        ),
        (
            "at = [0.0, 1.0]",
            "at = [1979-05-27, 1.0]",
            "field `spring.s.at`",
        ),
    ] {
        assert!(MINIMAL.contains(from), "{from}");
        let e = err(&MINIMAL.replacen(from, to, 1));
        assert!(
            e.contains(field) && e.contains("datetime 1979-05-27") && !e.contains("toml_private"),
            "{e}"
        );
    }
    let three = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/wickens1965.toml"
    ))
    .unwrap();
    let members = &MINIMAL[MINIMAL.find("[[wheelset]]").unwrap()..];
    let e = err(&format!("{three}\n{members}"));
    assert!(
        e.contains("mixes the two kinds of vehicle file: `g` is a field of the 3 x 3 model's file")
            && e.contains("[[wheelset]]")
            && !e.contains("did you mean"),
        "{e}"
    );
}

/// Rates the per-element check does not see one by one, found by a review
/// (each ran with exit 0, the critical speeds off by up to 13 %): a body's
/// yaw inertia next to zero under lateral dampers with a lever arm; a
/// wheelset's mass next to zero under its creep damping 2 f22/(m V); an axis
/// from 0 (a first-order coordinate, bounded) whose next value is next to
/// zero. Expected: refused by the state matrix's largest eigenvalue at the
/// lowest speed, the rate that of the closed form.
#[test]
fn rates_of_lever_arms_creep_damping_and_axes_from_zero_are_refused() {
    let d = common::tmpdir("rates");
    let wagon = vehicle_text("two-axle-wagon");
    let restrained = vehicle_text("restrained-wheelset");
    // the body's yaw: two mirrored pairs of 1e4 N s/m lateral dampers at
    // x = +-4.5 m, 2 x 2 c d^2/I; the wheelset's lateral creep damping at
    // 0.1 m/s (report's lowest speed), 2 f22/(m V) with f22 = 1e7 N
    let cases = [
        (
            wagon.replace("yaw_inertia = 1.71e5", "yaw_inertia = 1e-9"),
            4.0 * 1e4 * 4.5 * 4.5 / 1e-9,
        ),
        (
            restrained.replacen("mass = 1250.0", "mass = 1e-9", 1),
            2.0 * 1e7 / (1e-9 * 0.1),
        ),
    ];
    for (k, (text, rate)) in cases.iter().enumerate() {
        let f = d.join(format!("v{k}.toml"));
        std::fs::write(&f, text).unwrap();
        let o = huntmap(&["report", "--vehicle", f.to_str().unwrap()]);
        let e = stderr(&o);
        assert!(
            !o.status.success()
                && e.contains("at 0.1 m/s the state matrix has an eigenvalue of ")
                && e.lines()
                    .filter(|l| l.starts_with("huntmap: error"))
                    .count()
                    == 1,
            "{e}"
        );
        let shown = number_after(&e, "has an eigenvalue of ");
        assert!(rel(shown, *rate) < 1e-3, "{shown} against {rate}");
    }
    // an axis of the body's mass from 0 in steps of 1e-4 kg: at 1e-4 a
    // mirrored damper pair alone gives 2 c/m = 2e8 1/s; at 0 and at the end,
    // 5 kg, the rates are fine, and the corners alone passed
    let o = huntmap(&[
        "map",
        "--vehicle",
        "two-axle-wagon",
        "--x",
        "body.mass:0:5:50001",
        "--fixed",
        "speed=60",
        "--backend",
        "cpu",
    ]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("at the grid's corner body.mass = 0.0001"),
        "{e}"
    );
    let shown = number_after(&e, "it alone is a decay at ");
    assert!(rel(shown, 2.0 * 1e4 / 1e-4) < 1e-3, "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The text of `vehicles/NAME.toml`.
fn vehicle_text(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("vehicles/{name}.toml")),
    )
    .unwrap()
}
