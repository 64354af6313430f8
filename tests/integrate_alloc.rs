//! No heap allocation per step: a counting global allocator shows that the number of
//! allocations of a run grows only with the logarithm of its length (the output vectors
//! doubling their capacity), not with the number of steps.
//!
//! This test binary has a `#[global_allocator]` of its own; only allocations made on the
//! thread that is measuring are counted, so the test harness does not disturb the counts.

use lagrangian::integrate::{
    Dopri5, Event, LagrangianEvent, LagrangianProblem, OdeJacobian, OdeSystem, Options, Problem,
    Rk4, Rodas4, SecondOrder, Solver,
};
use lagrangian::nalgebra::{matrix, vector, SMatrix, SVector};
use lagrangian::{DualScalar, Error, Lagrangian};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static MEASURING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if MEASURING.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting has no effect on
// the memory handed out.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` and returns its result and the number of allocations it made on this thread.
fn allocations<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    MEASURING.with(|m| m.set(true));
    let out = f();
    MEASURING.with(|m| m.set(false));
    (out, ALLOCATIONS.load(Ordering::Relaxed) - before)
}

struct Oscillator;
impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![x[1], -x[0]])
    }
}

impl OdeJacobian<2> for Oscillator {
    fn jacobian(&self, _t: f64, _x: &SVector<f64, 2>) -> Result<SMatrix<f64, 2, 2>, Error> {
        Ok(matrix![0.0, 1.0; -1.0, 0.0])
    }
}

/// A spherical pendulum (2 DOF, configuration-dependent mass matrix), through the AD path.
struct Spherical;
impl Lagrangian<2> for Spherical {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let s = q[0].sin();
        (qd[0] * qd[0] + s * s * qd[1] * qd[1]) * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        -q[0].cos() * 9.81
    }
}

/// Allocations of the same run at two lengths, 10× apart in steps. Each growing vector of the
/// output (times, states, interpolants, events) reallocates ~log2(10) ≈ 3.3 times more for the
/// longer run; anything per step would add thousands.
fn check<S: Solver, const R: usize, const C: usize>(
    label: &str,
    solver: &S,
    system: &impl OdeSystem<R, C>,
    x0: SMatrix<f64, R, C>,
    events: bool,
) -> Result<(), Error> {
    let mut counts = vec![];
    for t_end in [10.0, 100.0] {
        let mut problem = Problem::new(0.0, x0, t_end)?.with_stop_times(&[t_end / 3.0])?;
        if events {
            problem = problem
                .with_event(Event::new(|_t, x: &SMatrix<f64, R, C>| x[0]))
                .with_event(Event::new(|_t, x: &SMatrix<f64, R, C>| x[0] - 0.05).terminal(false));
        }
        let (sol, n) = allocations(|| solver.solve(system, &problem).map_err(Error::from));
        let sol = sol?;
        println!(
            "{label}, t_end = {t_end}: {} steps, {} events, {n} allocations",
            sol.stats.accepted,
            sol.events.len()
        );
        counts.push((sol.stats.accepted, n));
    }
    let ((s1, n1), (s2, n2)) = (counts[0], counts[1]);
    assert!(s2 >= 9 * s1 && s1 >= 500, "{label}: steps {s1}, {s2}");
    assert!(
        n2 <= n1 + 30,
        "{label}: {n1} → {n2} allocations for {s1} → {s2} steps"
    );
    assert!(n2 < 120, "{label}: {n2} allocations");
    Ok(())
}

#[test]
fn no_allocation_per_step() -> Result<(), Error> {
    let max_step = &Dopri5::new(Options::default().rtol(1e-8).atol(1e-8).max_step(0.01))?;
    let fixed = &Rk4::new(0.01)?;
    check(
        "dopri5, first-order",
        max_step,
        &Oscillator,
        vector![1.0, 0.0],
        true,
    )?;
    check(
        "rk4, first-order",
        fixed,
        &Oscillator,
        vector![1.0, 0.0],
        true,
    )?;
    let x0 = SecondOrder::<Spherical, 2>::state(&vector![1.0, 0.0], &vector![0.0, 1.5]);
    let pendulum = SecondOrder::new(&Spherical);
    check("dopri5, Lagrangian", max_step, &pendulum, x0, true)?;
    check("rk4, Lagrangian", fixed, &pendulum, x0, false)?;

    // Output times only (steps not kept): same bound.
    let grid: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.1).collect();
    let problem = Problem::new(0.0, vector![1.0, 0.0], 100.0)?.with_output_times(&grid)?;
    let solver = Dopri5::new(Options::default().max_step(0.01))?;
    let (sol, n) = allocations(|| solver.solve(&Oscillator, &problem).map_err(Error::from));
    let sol = sol?;
    println!(
        "dopri5 with 1001 output times: {} steps, {n} allocations",
        sol.stats.accepted
    );
    assert!(sol.stats.accepted >= 10_000 && n < 60, "{n}");

    // A backward run (integrated in s = −t) through the Lagrangian route, with an event, a
    // stop time, dense output and an integral along the run: the same bound.
    let mut counts = vec![];
    for t_end in [10.0, 100.0] {
        let problem = LagrangianProblem::new(0.0, vector![1.0, 0.0], vector![0.0, 1.5], -t_end)?
            .with_stop_times(&[-t_end / 3.0])?
            .with_event(LagrangianEvent::new(|_t, q, _qd| q[0] - 1.0))
            .with_integrals(|_t, _q, qd| vector![qd.norm_squared()]);
        let (sol, n) = allocations(|| max_step.simulate(&Spherical, &problem).map_err(Error::from));
        let sol = sol?;
        println!(
            "dopri5, Lagrangian route backward, t_end = {}: {} steps, {} events, {n} allocations",
            -t_end,
            sol.stats.accepted,
            sol.events.len()
        );
        counts.push((sol.stats.accepted, n));
    }
    let ((s1, n1), (s2, n2)) = (counts[0], counts[1]);
    assert!(s2 >= 9 * s1 && s1 >= 500, "steps {s1}, {s2}");
    assert!(n2 <= n1 + 30 && n2 < 120, "{n1} → {n2} allocations");
    rodas4_allocations()
}

/// Called from `no_allocation_per_step`: the counter is global, so measurements must not run
/// on two test threads at once.
fn rodas4_allocations() -> Result<(), Error> {
    // The Solver path (finite-difference Jacobian) through the shared check.
    let rodas = &Rodas4::new(
        Rodas4::default_options()
            .rtol(1e-8)
            .atol(1e-8)
            .max_step(0.01),
    )?;
    check(
        "rodas4, differences",
        rodas,
        &Oscillator,
        vector![1.0, 0.0],
        true,
    )?;
    // The exact-Jacobian path, same bounds.
    let mut counts = vec![];
    for t_end in [10.0, 100.0] {
        let problem = Problem::new(0.0, vector![1.0, 0.0], t_end)?
            .with_stop_times(&[t_end / 3.0])?
            .with_event(Event::new(|_t, x: &SVector<f64, 2>| x[0]));
        let (sol, n) = allocations(|| {
            rodas
                .solve_with_jacobian(&Oscillator, &problem)
                .map_err(Error::from)
        });
        let sol = sol?;
        println!(
            "rodas4, exact Jacobian, t_end = {t_end}: {} steps, {} LU, {n} allocations",
            sol.stats.accepted, sol.stats.factorizations
        );
        counts.push((sol.stats.accepted, n));
    }
    let ((s1, n1), (s2, n2)) = (counts[0], counts[1]);
    assert!(s2 >= 9 * s1 && s1 >= 500, "steps {s1}, {s2}");
    assert!(n2 <= n1 + 30 && n2 < 120, "{n1} → {n2} allocations");
    Ok(())
}
