//! Plausibility warnings of vehicle files of members and elements: none for the
//! built-in vehicles, one line naming the field for each unit slip (tonnes for kg,
//! mm for m, MN/m for N/m, a percentage for a loss factor), the same vehicle in
//! imperial units as quiet as in SI, and the command line's warning on stderr with
//! the run going on. Expected frequencies are worked out here from the file's
//! numbers.

mod common;

use huntmap::general::file::{parse, plausibility};
use huntmap::general::BUILTINS;

/// The built-in restrained wheelset (vehicles/restrained-wheelset.toml).
fn restrained() -> &'static str {
    BUILTINS
        .iter()
        .find(|(n, _)| *n == "restrained-wheelset")
        .expect("built in")
        .1
}

/// The warnings of `text` (a valid file), as the fields they name.
fn fields(text: &str) -> Vec<String> {
    let v = parse(text, "f.toml").expect("valid file");
    plausibility(&v, "f.toml")
        .iter()
        .map(|w| {
            assert!(w.starts_with("f.toml: field `"), "{w}");
            w.split('`').nth(1).expect("a field").to_string()
        })
        .collect()
}

/// `text` with `from` (found exactly once) replaced by `to`.
fn with(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "{from}");
    text.replace(from, to)
}

#[test]
fn no_built_in_vehicle_or_shipped_file_of_members_warns() {
    for (name, text) in BUILTINS {
        let v = parse(text, name).unwrap();
        assert_eq!(plausibility(&v, name), Vec::<String>::new(), "{name}");
    }
    let mut files = 0;
    for entry in std::fs::read_dir("vehicles").unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        if huntmap::general::is_general(&text) {
            let v = parse(&text, "file").unwrap();
            assert!(plausibility(&v, "file").is_empty(), "{}", path.display());
            files += 1;
        }
    }
    assert!(files >= 7, "{files} files of members in vehicles/");
}

#[test]
fn each_unit_slip_is_warned_naming_its_field() {
    let t = restrained();
    // the wheelset in tonnes: its mass, and both creep coefficients against the
    // weight the masses give (10e6 N / (1.25 kg x 9.81 m/s^2) = 8e5, above 5000);
    // its yaw inertia's radius of gyration sqrt(700/1.25) = 23.7 m is within
    // 0.2-30 m, and the lateral springs give sqrt(5e6/1.25)/(2 pi) = 318 Hz
    assert_eq!(
        fields(&with(t, "mass = 1250.0", "mass = 1.25")),
        [
            "wheelset.wheelset.mass",
            "wheelset.wheelset.f11",
            "wheelset.wheelset.f22"
        ]
    );
    assert_eq!(
        fields(&with(t, "half_gauge = 0.75", "half_gauge = 750")),
        ["wheelset.wheelset.half_gauge"]
    );
    assert_eq!(
        fields(&with(t, "rolling_radius = 0.45", "rolling_radius = 450")),
        ["wheelset.wheelset.rolling_radius"]
    );
    assert_eq!(
        fields(&with(t, "x = 0.0", "x = 1250.0")),
        ["wheelset.wheelset.x"]
    );
    assert_eq!(
        fields(&with(t, "conicity = 0.15", "conicity = 15")),
        ["wheelset.wheelset.conicity"]
    );
    // a negative conicity is outside the 0-1 the warning names (it tested
    // |conicity| > 1 and said nothing)
    assert_eq!(
        fields(&with(t, "conicity = 0.15", "conicity = -0.2")),
        ["wheelset.wheelset.conicity"]
    );
    // a third spring table with a loss factor given as a percentage
    let g = format!(
        "{t}\n[[spring]]\nname = \"extra\"\nbetween = [\"wheelset\", \"track\"]\ndirection = \"yaw\"\nstiffness = 1e6\nloss_factor = 30\n"
    );
    assert_eq!(fields(&g), ["spring.extra.loss_factor"]);
    // the longitudinal axleboxes at y = 1000 (mm): the attachment point, and the
    // pair's yaw stiffness 2 x 5e6 x 1000^2 N m/rad on 700 kg m^2, which gives
    // sqrt(1e13/700)/(2 pi) = 19 000 Hz, above 500
    let at = with(
        t,
        "at = [0.0, 1.0]             #",
        "at = [0.0, 1000.0]             #",
    );
    assert_eq!(
        fields(&at),
        ["spring.longitudinal.at", "spring.longitudinal.stiffness"]
    );
    // on the centre line a longitudinal element acts on nothing (-y psi = 0)
    let at = with(
        t,
        "at = [0.0, 1.0]             #",
        "at = [0.0, 0.0]             #",
    );
    assert_eq!(fields(&at), ["spring.longitudinal.at"]);
}

#[test]
fn a_stiffness_in_mn_per_m_is_warned_with_the_frequency_it_gives() {
    // the lateral pair at 2.5 (MN/m meant): 2 x 2.5 N/m on 1250 kg
    let t = with(restrained(), "stiffness = 2.5e6", "stiffness = 2.5");
    let v = parse(&t, "f.toml").unwrap();
    let w = plausibility(&v, "f.toml");
    assert_eq!(w.len(), 1, "{w:?}");
    let hz = (2.0 * 2.5 / 1250.0f64).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((hz - 0.0100658).abs() < 1e-7, "{hz}");
    assert!(
        w[0].starts_with("f.toml: field `spring.lateral.stiffness`: 2.5 N/m alone would make its members oscillate at 0.010066 Hz"),
        "{}",
        w[0]
    );
}

/// The restrained wheelset in imperial units (ft, lbf, slug), converted here with
/// the international foot and pound.
fn restrained_imperial(lateral_stiffness_n_per_m: f64) -> String {
    let ft = 0.3048;
    let lbf = 0.453_592_37 * 9.806_65;
    let slug = lbf / ft; // lbf s^2 / ft
    format!(
        "name = \"r\"\nunits = \"imperial\"\n\
         [[wheelset]]\nname = \"w\"\nx = 0.0\nmass = {}\nyaw_inertia = {}\n\
         rolling_radius = {}\nhalf_gauge = {}\nconicity = 0.15\nf11 = {}\nf22 = {}\n\
         gravitational_stiffness = 0.0\n\
         [[spring]]\nname = \"lat\"\nbetween = [\"w\", \"track\"]\ndirection = \"lateral\"\n\
         at = [0.0, {}]\nmirrored = true\nstiffness = {}\n\
         [[spring]]\nname = \"lon\"\nbetween = [\"w\", \"track\"]\ndirection = \"longitudinal\"\n\
         at = [0.0, {}]\nmirrored = true\nstiffness = {}\n",
        1250.0 / slug,
        700.0 / (slug * ft * ft),
        0.45 / ft,
        0.75 / ft,
        10e6 / lbf,
        10e6 / lbf,
        1.0 / ft,
        lateral_stiffness_n_per_m * ft / lbf,
        1.0 / ft,
        5e6 * ft / lbf,
    )
}

#[test]
fn the_vehicle_in_imperial_units_warns_as_in_si() {
    assert_eq!(fields(&restrained_imperial(2.5e6)), Vec::<String>::new());
    // 2.5 N/m, given in lbf/ft: the same 0.010066 Hz as the SI file's slip
    let t = restrained_imperial(2.5);
    let v = parse(&t, "f.toml").unwrap();
    let w = plausibility(&v, "f.toml");
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("lbf/ft (2.5 N/m)"), "{}", w[0]);
    assert!(w[0].contains("at 0.010066 Hz"), "{}", w[0]);
}

#[test]
fn the_command_line_warns_on_stderr_and_goes_on() {
    let d = common::tmpdir("slip");
    let f = d.join("tonnes.toml");
    std::fs::write(
        &f,
        // 7.5 m, not 750 (mm): a half gauge of 750 m puts the yaw creep
        // damping 2 f11 l0^2/(I V) at 1.6e11 1/s at 0.1 m/s, refused
        // (file::check_rates)
        with(restrained(), "half_gauge = 0.75", "half_gauge = 7.5"),
    )
    .unwrap();
    let o = common::huntmap(&["report", "--vehicle", f.to_str().unwrap()]);
    let err = common::stderr(&o);
    assert!(o.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0].starts_with(&format!(
            "huntmap: warning: vehicle file {}: field `wheelset.wheelset.half_gauge`: 7.5 m is outside",
            f.display()
        )),
        "{err}"
    );
    assert!(common::stdout(&o).contains("critical speeds"));
    // a built-in vehicle: no warning
    let o = common::huntmap(&["report", "--vehicle", "bogie-vehicle"]);
    assert!(o.status.success());
    assert_eq!(common::stderr(&o), "");
    std::fs::remove_dir_all(&d).ok();
}
