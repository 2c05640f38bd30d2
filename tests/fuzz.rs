//! The bounded fuzzing budget CI runs on every submission (a few seconds); a long
//! campaign is `cargo run --release -- fuzz --cases 250000` (README).

use huntmap::fuzz::{campaign, Target};

fn run(target: Target, cases: u64) {
    match campaign(target, cases, 20261213) {
        Ok(s) => {
            assert_eq!(s.cases, cases);
            // both kinds of input occur: the generator is not trivially one-sided
            assert!(
                s.accepted > 0 && (s.refused > 0 || target == Target::Map),
                "{target:?}: {s:?}"
            );
            assert!(s.slowest < 5.0, "{target:?}: slowest case {} s", s.slowest);
        }
        Err(f) => panic!(
            "{}: case {}: {}\ninput: {}",
            f.target.name(),
            f.case,
            f.what,
            f.input
        ),
    }
}

#[test]
fn fuzz_vehicle_files() {
    run(Target::VehicleFile, 20_000);
}

#[test]
fn fuzz_axes() {
    run(Target::Axis, 50_000);
}

#[test]
fn fuzz_fixed_values() {
    run(Target::Fixed, 50_000);
}

#[test]
fn fuzz_maps() {
    run(Target::Map, 1_500);
}

#[test]
fn fuzz_part_files() {
    // mutated part headers and data through `merge`
    run(Target::Part, 400);
}
