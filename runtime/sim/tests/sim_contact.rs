//! Simulator validation with contact: a dropped box comes to rest, a box on a slope sticks or
//! slides with the analytic acceleration, a push accelerates a box against friction, and dry
//! joint friction holds or releases a pendulum.

use crate::sim_support;

use nalgebra::{DVector, UnitQuaternion, Vector3, Vector6};
use sim_support::test_model;
use sot_backend::FaultKind;
use sot_model::model::BaseKind;
use sot_sim::solver::{solve, Block, SolverSettings};
use sot_sim::{Ground, JointProperties, Push, SimOptions, Simulator};

const G: f64 = 9.81;
const MASS: f64 = 1.0;
const HALF: f64 = 0.1;

fn box_sim(options: SimOptions) -> Simulator {
    Simulator::new(test_model("box", BaseKind::FreeFlyer), options).unwrap()
}

/// The lowest signed distance of the box's corners to the ground (m).
fn lowest_corner(sim: &Simulator) -> f64 {
    let ground = sim.options().ground.unwrap();
    let q = sim.q();
    let rotation =
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
    let centre = Vector3::new(q[0], q[1], q[2]);
    let mut lowest = f64::INFINITY;
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let p = centre + rotation * Vector3::new(sx * HALF, sy * HALF, sz * HALF);
                lowest = lowest.min(ground.normal.dot(&p) - ground.offset);
            }
        }
    }
    lowest
}

#[test]
fn dropped_box_comes_to_rest_without_sinking() {
    const MAX_SINK: f64 = 1e-3;
    const REST_SPEED: f64 = 1e-6;
    let mut sim = box_sim(SimOptions::default());
    let mut q = sim.q().clone();
    q[2] = 0.6;
    // Tilted so that it lands on a corner and tumbles.
    let tilt = UnitQuaternion::from_euler_angles(0.3, 0.2, 0.0);
    q.fixed_rows_mut::<4>(3)
        .copy_from(&tilt.quaternion().coords);
    sim.set_state(&q, &DVector::zeros(6)).unwrap();
    let mut deepest: f64 = 0.0;
    let mut last_bounce = 0.0;
    for _ in 0..3000 {
        sim.step();
        deepest = deepest.min(lowest_corner(&sim));
        if sim.v()[2].abs() > 1e-3 {
            last_bounce = sim.time();
        }
    }
    println!("deepest penetration {deepest:e} m, last vertical motion at {last_bounce} s");
    assert!(deepest > -MAX_SINK, "sank {deepest} m");
    assert!(sim.v().amax() < REST_SPEED, "still moving: {:?}", sim.v());
    assert!(last_bounce < 1.5, "still bouncing at {last_bounce} s");
    // At rest on a face: the centre is one half side above the ground, the contacts carry m g.
    assert!(
        (sim.q()[2] - HALF).abs() < MAX_SINK,
        "centre at {}",
        sim.q()[2]
    );
    let total: Vector3<f64> = sim.contact_forces().iter().sum();
    assert!(
        (total.z - MASS * G).abs() < 1e-6 && total.xy().norm() < 1e-6,
        "{total:?}"
    );
    // Projected Gauss–Seidel may stop at its cap on the step where an edge lands while sliding
    // (a few thousand sweeps would be needed); the impulse stays feasible. Nothing else may fail.
    const SOLVER_CAP_HITS_ALLOWED: u64 = 2;
    let faults = sim.fault_counts();
    assert!(faults.get(FaultKind::ContactSolver) <= SOLVER_CAP_HITS_ALLOWED);
    assert_eq!(
        faults.total(),
        faults.get(FaultKind::ContactSolver),
        "{faults:?}"
    );
}

/// A box resting on a 20° slope, its bottom face on the plane.
fn box_on_slope(mu: f64) -> Simulator {
    let angle = 20f64.to_radians();
    let mut sim = box_sim(SimOptions {
        ground: Some(Ground::slope(angle, mu)),
        ..SimOptions::default()
    });
    let mut q = sim.q().clone();
    let rotation = UnitQuaternion::from_euler_angles(0.0, angle, 0.0);
    q.fixed_rows_mut::<4>(3)
        .copy_from(&rotation.quaternion().coords);
    sim.set_state(&q, &DVector::zeros(6)).unwrap();
    sim.place_on_ground();
    sim
}

#[test]
fn box_on_a_twenty_degree_slope_sticks_with_enough_friction() {
    // tan 20° = 0.364 < μ = 0.5.
    const MAX_CREEP: f64 = 1e-6;
    let mut sim = box_on_slope(0.5);
    let start = sim.q().fixed_rows::<3>(0).into_owned();
    for _ in 0..2000 {
        sim.step();
    }
    let moved = (sim.q().fixed_rows::<3>(0) - start).norm();
    println!("moved {moved:e} m in 2 s");
    assert!(moved < MAX_CREEP, "crept {moved} m");
    assert!(sim.v().amax() < 1e-6);
    assert_eq!(sim.fault_counts().total(), 0);
}

/// A box standing on flat ground, moved along it by `set_state` while in contact, stays where it
/// is put: the contacts' friction anchors (`docs/simulator.md`, "Contact") are dropped with the
/// old placement instead of pulling the box back to it.
#[test]
fn a_state_set_from_outside_forgets_where_the_contacts_stuck() {
    const SHIFT: f64 = 0.01;
    const HELD: f64 = 1e-6;
    let mut sim = box_sim(SimOptions::default());
    sim.place_on_ground();
    for _ in 0..200 {
        sim.step();
    }
    let mut q = sim.q().clone();
    q[0] += SHIFT;
    let put = q[0];
    sim.set_state(&q, &DVector::zeros(6)).unwrap();
    for _ in 0..500 {
        sim.step();
    }
    let moved = (sim.q()[0] - put).abs();
    println!("moved {moved:e} m after being put {SHIFT} m along");
    assert!(moved < HELD, "pulled back by {moved} m");
}

#[test]
fn box_on_a_twenty_degree_slope_slides_with_the_analytic_acceleration() {
    const RELATIVE: f64 = 1e-3;
    let (angle, mu) = (20f64.to_radians(), 0.2);
    let expected = G * (angle.sin() - mu * angle.cos());
    let mut sim = box_on_slope(mu);
    let down = Vector3::new(angle.cos(), 0.0, -angle.sin());
    let world_velocity = |sim: &Simulator| {
        let q = sim.q();
        let rotation =
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
        rotation * Vector3::new(sim.v()[0], sim.v()[1], sim.v()[2])
    };
    for _ in 0..500 {
        sim.step();
    }
    let (t0, v0) = (sim.time(), world_velocity(&sim).dot(&down));
    for _ in 0..500 {
        sim.step();
    }
    let (t1, v1) = (sim.time(), world_velocity(&sim).dot(&down));
    let acceleration = (v1 - v0) / (t1 - t0);
    println!("acceleration {acceleration} m/s², analytic {expected} m/s²");
    assert!((acceleration - expected).abs() < RELATIVE * expected);
    assert!(
        (v1 - expected * t1).abs() < 0.01 * expected * t1,
        "from rest: {v1}"
    );
    assert!(lowest_corner(&sim) > -1e-3, "stays on the slope surface");
    assert!(lowest_corner(&sim) < 1e-3, "does not jump off the slope");
}

#[test]
fn a_push_accelerates_the_box_against_friction() {
    const FORCE: f64 = 50.0;
    const DURATION: f64 = 0.1;
    let mu = 0.5;
    let mut wrench = Vector6::zeros();
    wrench[0] = FORCE;
    let mut sim = box_sim(SimOptions {
        ground: Some(Ground {
            mu,
            ..Ground::default()
        }),
        pushes: vec![Push {
            body: "box".into(),
            start: 0.05,
            duration: DURATION,
            wrench,
        }],
        ..SimOptions::default()
    });
    for _ in 0..50 {
        sim.step();
    }
    assert!(sim.v().amax() < 1e-9, "at rest before the push");
    for _ in 0..100 {
        sim.step();
    }
    let expected = (FORCE / MASS - mu * G) * DURATION;
    println!(
        "speed after the push {} m/s, expected {expected}",
        sim.v()[0]
    );
    assert!((sim.v()[0] - expected).abs() < 1e-3 * expected);
    // Then friction stops it.
    for _ in 0..2000 {
        sim.step();
    }
    assert!(sim.v().amax() < 1e-6);
}

#[test]
fn dry_joint_friction_holds_or_releases_a_pendulum() {
    // Gravity torque at the shoulder at q = (0.3, 0): (m lc + m l + m lc) g sin 0.3 = 5.80 N·m.
    let run = |coulomb: f64| {
        let mut sim = Simulator::new(
            test_model("double_pendulum", BaseKind::Fixed),
            SimOptions {
                ground: None,
                joints: JointProperties {
                    coulomb,
                    ..JointProperties::default()
                },
                ..SimOptions::default()
            },
        )
        .unwrap();
        sim.set_state(&DVector::from_column_slice(&[0.3, 0.0]), &DVector::zeros(2))
            .unwrap();
        for _ in 0..500 {
            sim.step();
        }
        sim.q()[0]
    };
    // The solver stops when velocities change by less than 1e-7 rad/s per sweep.
    const HELD: f64 = 1e-6;
    assert!((run(10.0) - 0.3).abs() < HELD, "held by friction");
    assert!(run(2.0) < 0.2, "friction too weak to hold it");
    assert!(run(0.0) < run(2.0), "friction slows the fall");
}

#[test]
fn armature_adds_to_the_inertia_of_its_joint() {
    // From rest at q = (0.3, 0), one step gives v = h (M + A)⁻¹ (−g(q)).
    const ARMATURE: f64 = 2.0;
    let mut sim = Simulator::new(
        test_model("double_pendulum", BaseKind::Fixed),
        SimOptions {
            ground: None,
            joints: JointProperties {
                armature: ARMATURE,
                ..JointProperties::default()
            },
            ..SimOptions::default()
        },
    )
    .unwrap();
    sim.set_state(&DVector::from_column_slice(&[0.3, 0.0]), &DVector::zeros(2))
        .unwrap();
    sim.step();
    let s1 = 0.3f64.sin();
    let gravity = nalgebra::Vector2::new(2.0 * G * s1, 0.5 * G * s1);
    let c2 = 1.0;
    let i = 1.0 / 12.0;
    let m11 = 2.0 * i + 0.25 + 1.0 + 0.25 + c2 + ARMATURE;
    let m12 = i + 0.25 + 0.5 * c2;
    let m22 = i + 0.25 + ARMATURE;
    let m = nalgebra::Matrix2::new(m11, m12, m12, m22);
    let expected = m.try_inverse().unwrap() * -gravity * 1e-3;
    assert!((sim.v()[0] - expected[0]).abs() < 1e-12 && (sim.v()[1] - expected[1]).abs() < 1e-12);
}

/// The contact problem of `fixtures/contact/yoga_two_feet.txt`: `W`, `b`, the warm start and
/// the blocks.
fn captured_problem() -> (nalgebra::DMatrix<f64>, Vec<f64>, Vec<f64>, Vec<Block>) {
    let text = include_str!("fixtures/contact/yoga_two_feet.txt");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let numbers = |line: &str| -> Vec<f64> {
        line.split_whitespace()
            .map(|x| x.parse().expect("a number"))
            .collect()
    };
    let m: usize = lines.next().expect("m").trim().parse().expect("m");
    let mut w = nalgebra::DMatrix::zeros(m, m);
    for i in 0..m {
        for (j, x) in numbers(lines.next().expect("a row of W"))
            .into_iter()
            .enumerate()
        {
            w[(i, j)] = x;
        }
    }
    let b = numbers(lines.next().expect("b"));
    let warm = numbers(lines.next().expect("the warm start"));
    let blocks = lines
        .map(|line| {
            let fields: Vec<f64> = line
                .split(|c: char| c == ',' || c == '{' || c == '}' || c.is_whitespace())
                .filter_map(|x| x.parse().ok())
                .collect();
            Block::Contact {
                row: fields[0] as usize,
                mu: fields[1],
                target: fields[2],
            }
        })
        .collect();
    (w, b, warm, blocks)
}

#[test]
fn the_contact_solver_stops_at_its_accuracy_floor_when_redundant_corners_cycle() {
    let (w, b, warm, blocks) = captured_problem();
    let m = b.len();
    let velocity = |lambda: &[f64]| -> Vec<f64> {
        (0..m)
            .map(|i| b[i] + (0..m).map(|j| w[(i, j)] * lambda[j]).sum::<f64>())
            .collect()
    };
    // Sweeps 2000 and 2001 from the warm start: the updates still move their rows by more than
    // the tolerance (|Δλᵢ| Wᵢᵢ), along impulses that move no velocity: the per-row test alone
    // never stops (it failed on this problem at 1000 and at 20 000 sweeps).
    let sweeps = |count: usize| {
        let mut lambda = warm.clone();
        let settings = SolverSettings {
            max_iterations: count,
            tolerance: 0.0,
        };
        solve(
            &w,
            &b,
            &blocks,
            &mut lambda,
            &mut vec![0.0; 2 * m],
            settings,
        );
        lambda
    };
    let (a, c) = (sweeps(2000), sweeps(2001));
    let per_row = (0..m)
        .map(|i| (c[i] - a[i]).abs() * w[(i, i)])
        .fold(0.0, f64::max);
    let moved: Vec<f64> = (0..m).map(|i| c[i] - a[i]).collect();
    let settled = (0..m)
        .map(|i| (0..m).map(|j| w[(i, j)] * moved[j]).sum::<f64>().abs())
        .fold(0.0, f64::max);
    let tolerance = SolverSettings::default().tolerance;
    assert!(
        per_row > tolerance,
        "the corners no longer drift: {per_row:e}"
    );
    assert!(settled < 1e-12, "velocities still move: {settled:e}");
    // The solver stops well before its cap, once the velocities have settled, at a solution of
    // the contact problem.
    let mut lambda = warm.clone();
    let report = solve(
        &w,
        &b,
        &blocks,
        &mut lambda,
        &mut vec![0.0; 2 * m],
        SolverSettings::default(),
    );
    println!("{report:?}");
    assert!(report.converged, "{report:?}");
    assert!(report.iterations < 100, "{report:?}");
    let u = velocity(&lambda);
    for block in &blocks {
        let Block::Contact { row, mu, target } = *block else {
            unreachable!()
        };
        let (ln, lt) = (
            lambda[row],
            (lambda[row + 1].powi(2) + lambda[row + 2].powi(2)).sqrt(),
        );
        let gap = u[row] - target;
        let slip = (u[row + 1].powi(2) + u[row + 2].powi(2)).sqrt();
        assert!(
            ln >= 0.0 && gap > -1e-6,
            "row {row}: λn {ln:e}, un − target {gap:e}"
        );
        assert!(ln * gap.abs() < 1e-7, "row {row}: not complementary");
        assert!(
            lt <= mu * ln * (1.0 + 1e-9) + 1e-12,
            "row {row}: outside the cone"
        );
        if lt < mu * ln * (1.0 - 1e-6) {
            assert!(slip < 1e-6, "row {row}: slips {slip:e} inside the cone");
        }
    }
}
