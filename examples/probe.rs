use huntmap::model::Group;
use huntmap::roots::{roots_aberth, roots_schur};
fn main() {
    let v = huntmap::vehicle::builtin();
    let mut shown = 0;
    for kappa in [0.0, 1.0, 0.01, 10.0] { for g in [0.0, 0.5, 2.0] {
    let mut fails = 0;
    for i in 0..200 { for k in 0..100 {
        let ft = 0.5 * 1.05f64.powi(i);
        let mut p = v.params(Group::Lateral, v.v_from_ft_s(ft));
        p.kappa = kappa; p.g = g; p.eps2 = 1e-3 * 10f64.powf(k as f64 / 20.0);
        if let Err(e) = roots_aberth(&p.char_poly()) { fails += 1; if shown < 5 { shown += 1;
          let s = roots_schur(&p.char_poly());
          println!("kappa {kappa} g {g} ft {ft} eps2 {} : {e} ; schur {:?}", p.eps2, s.map(|r| r.max_residual)); } }
    }}
    println!("kappa {kappa} g {g}: fails {fails}");
    }}
}
