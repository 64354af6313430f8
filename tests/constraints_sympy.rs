//! The four-bar's constrained accelerations and Lagrange multipliers against an independent
//! derivation: sympy.physics.mechanics' `LagrangesMethod` with `hol_coneqs`, the bars as rigid
//! bodies in rotating frames (`tests/support/sympy_four_bar.py`, whose output
//! `tests/support/four_bar_sympy.txt` is committed), at 200 random consistent states.

#[path = "support/loops.rs"]
mod loops;

use lagrangian::constraints::accelerations;
use loops::FourBar;
use nalgebra::vector;

const DATA: &str = include_str!("support/four_bar_sympy.txt");

#[test]
fn four_bar_matches_sympy_lagranges_method_at_200_states() {
    let fb = FourBar::grashof();
    let mut rows = 0;
    let (mut worst_qdd, mut worst_lambda): (f64, f64) = (0.0, 0.0);
    for line in DATA
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().expect("a number"))
            .collect();
        assert_eq!(v.len(), 11, "{line}");
        let q = vector![v[0], v[1], v[2]];
        let qd = vector![v[3], v[4], v[5]];
        let a = accelerations(&fb, 0.0, &q, &qd).unwrap();
        let qdd = vector![v[6], v[7], v[8]];
        let lambda = vector![v[9], v[10]];
        worst_qdd = worst_qdd.max((a.qdd - qdd).amax() / qdd.amax().max(1.0));
        worst_lambda = worst_lambda.max((a.lambda - lambda).amax() / lambda.amax().max(1.0));
        rows += 1;
    }
    eprintln!("four-bar vs SymPy at {rows} states: q̈ {worst_qdd:e}, λ {worst_lambda:e} (relative)");
    assert_eq!(rows, 200);
    assert!(
        worst_qdd < 1e-11 && worst_lambda < 1e-11,
        "{worst_qdd:e} {worst_lambda:e}"
    );
}
