//! Criterion benches (seeded), the fast solver, the paper's method and the damped-least-squares
//! baseline on the same grasps: one iteration, one solve of a random grasp, one warm-started
//! path step; the reach bounds' check; the UR5 + Allegro imported from URDF; and collisions (one
//! distance evaluation, collision-aware solves of box grasps on a table, warm path steps in a
//! scene).
//!
//! `cargo bench -p graspik-benches`. The solves are timed over a fixed batch of seeded grasps (one
//! criterion iteration solves the whole batch; time per solve = reported time / batch).

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use graspik::experiment;
use graspik::kinematics::ReachBounds;
use graspik::solver::{DlsParams, DlsSolver, FastParams, FastSolver};
use graspik::{rx90_mai, Grasp, IkSolver, Method, PaperSolver, Params, Start};

const SEED: u64 = 1;
/// Grasps per solve sample.
const BATCH: usize = 10;

fn iteration(c: &mut Criterion) {
    let model = rx90_mai();
    let (_, grasp) = experiment::random_grasps(&model, SEED, 1).remove(0);
    let mut g = c.benchmark_group("iteration");
    // A solver some way into its first trial, cloned for every iteration timed.
    let mut paper = PaperSolver::new(&model, &grasp, Params::default(), Start::Sequence).unwrap();
    for _ in 0..5 {
        paper.step();
    }
    g.bench_function("paper", |b| {
        b.iter_batched_ref(
            || paper.clone(),
            |s| {
                s.step();
            },
            BatchSize::SmallInput,
        );
    });
    let mut dls = DlsSolver::new(&model, &grasp, DlsParams::default(), Start::Sequence).unwrap();
    for _ in 0..5 {
        dls.step();
    }
    g.bench_function("dls", |b| {
        b.iter_batched_ref(
            || dls.clone(),
            |s| {
                s.step();
            },
            BatchSize::SmallInput,
        );
    });
    let mut fast = FastSolver::new(&model, &grasp, FastParams::default(), Start::Sequence).unwrap();
    for _ in 0..5 {
        fast.step();
    }
    g.bench_function("fast", |b| {
        b.iter_batched_ref(
            || fast.clone(),
            |s| {
                s.step();
            },
            BatchSize::SmallInput,
        );
    });
    g.finish();
}

fn bounds(c: &mut Criterion) {
    // The reach bounds of the model, then the check of a grasp against them: the whole cost
    // of answering a grasp beyond them (the fast solver does both before any iteration).
    let model = rx90_mai();
    let (_, grasp) = experiment::random_grasps(&model, SEED, 1).remove(0);
    let mut g = c.benchmark_group("bounds");
    g.bench_function("of_model_and_check", |b| {
        b.iter(|| {
            let bounds = ReachBounds::of(std::hint::black_box(&model));
            std::hint::black_box(bounds.check(grasp.targets(), 0.0))
        });
    });
    let far = experiment::unreachable_grasps(&model, SEED, 1).remove(1).1;
    g.bench_function("fast_solve_beyond_the_bounds", |b| {
        b.iter(|| {
            let s = Method::Fast
                .default_config()
                .solve(&model, std::hint::black_box(&far), Start::Sequence)
                .unwrap();
            std::hint::black_box(s.found)
        });
    });
    g.finish();
}

fn solve(c: &mut Criterion) {
    let model = rx90_mai();
    let cases: Vec<Grasp> = experiment::random_grasps(&model, SEED, BATCH)
        .into_iter()
        .map(|(_, g)| g)
        .collect();
    let mut g = c.benchmark_group("solve");
    g.sample_size(10);
    g.throughput(Throughput::Elements(BATCH as u64));
    solve_each_method(&mut g, "", &model, &cases);
    g.finish();
}

/// One bench per method: solving every grasp of `cases` from the default start.
fn solve_each_method(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    label: &str,
    model: &graspik::HandArm,
    cases: &[Grasp],
) {
    for method in Method::ALL {
        g.bench_with_input(
            BenchmarkId::new(format!("{label}{}", method.name()), cases.len()),
            cases,
            |b, cases| {
                b.iter(|| {
                    for grasp in cases {
                        let s = method
                            .default_config()
                            .solve(model, grasp, Start::Sequence)
                            .unwrap();
                        std::hint::black_box(s.found);
                    }
                });
            },
        );
    }
}

fn path_step(c: &mut Criterion) {
    let model = rx90_mai();
    // One smooth path (30° span, 100 steps); for each method, the answers along it, then time
    // solving BATCH consecutive steps each warm-started from the previous step's answer.
    let path = experiment::smooth_paths(&model, SEED, 1, 100, 30f32.to_radians()).remove(0);
    let grasps: Vec<Grasp> = path
        .iter()
        .map(|q| Grasp::from_configuration(&model, q))
        .collect();
    let mut g = c.benchmark_group("path_step");
    g.throughput(Throughput::Elements(BATCH as u64));
    for method in Method::ALL {
        let config = method.default_config();
        let solve = |grasp: &Grasp, start: Start| config.solve(&model, grasp, start).unwrap();
        let mut answers = Vec::with_capacity(grasps.len());
        let mut start = Start::Sequence;
        for grasp in &grasps {
            let s = solve(grasp, start);
            start = Start::From(s.joints.clone());
            answers.push(s.joints);
        }
        let from = 40;
        g.bench_function(BenchmarkId::new(method.name(), BATCH), |b| {
            b.iter(|| {
                for i in from..from + BATCH {
                    let s = solve(&grasps[i + 1], Start::From(answers[i].clone()));
                    std::hint::black_box(s.iterations);
                }
            });
        });
    }
    g.finish();
}

/// The UR5 + Allegro from their URDF files: the import (parse, tree, model), and one solve of a
/// random grasp by each method.
fn urdf(c: &mut Criterion) {
    use graspik::kinematics::urdf::{from_urdf_mounted, Mount, UrdfOptions};
    let arm = include_str!("../robots/ur5/ur5.urdf");
    let hand = include_str!("../robots/allegro_hand_right/allegro_hand_description_right.urdf");
    let mount = Mount {
        link: "ee_link".into(),
        xyz_mm: [0.0, 0.0, 95.0],
        rpy_deg: [0.0, 0.0, 0.0],
    };
    let options = UrdfOptions {
        continuous_range_deg: 360.0,
        ..UrdfOptions::default()
    };
    let import = || {
        from_urdf_mounted(arm, hand, &mount, &options)
            .and_then(|s| s.build())
            .unwrap()
    };
    let mut g = c.benchmark_group("urdf");
    g.bench_function("import UR5 + Allegro", |b| {
        b.iter(|| std::hint::black_box(import().dof()))
    });
    let model = import();
    let cases: Vec<Grasp> = experiment::random_grasps(&model, SEED, BATCH)
        .into_iter()
        .map(|(_, g)| g)
        .collect();
    g.sample_size(10);
    g.throughput(Throughput::Elements(BATCH as u64));
    solve_each_method(&mut g, "solve UR5 + Allegro ", &model, &cases);
    g.finish();
}

criterion_group!(benches, iteration, solve, path_step, bounds, urdf, collisions);
criterion_main!(benches);

fn collisions(c: &mut Criterion) {
    use graspik::collision::{Collider, CollisionTolerances, Environment};
    use std::sync::Arc;
    let model = rx90_mai();
    let table_z = -graspik::kinematics::RX90_SHOULDER_HEIGHT_MM as f32;
    let scene = experiment::table_scene(&model, table_z);
    let collider = Arc::new(Collider::new(&model, scene, CollisionTolerances::default()).unwrap());
    let boxes: Vec<Grasp> = experiment::box_grasps(&model, &collider, table_z, SEED, BATCH)
        .into_iter()
        .map(|b| b.grasp)
        .collect();
    let mut g = c.benchmark_group("collisions");
    // One evaluation of every checked pair within the margin (table, box, self) at the
    // configuration a box grasp was made around.
    let env = Environment::new(collider.clone(), boxes[0].object().cloned());
    let frames = model.forward(&model.mid_configuration());
    let mut prox = Vec::new();
    g.bench_function("proximities", |b| {
        b.iter(|| {
            env.proximities(&frames, 2.0, &mut prox);
            std::hint::black_box(prox.len());
        });
    });
    let fast = Method::Fast.default_config();
    g.throughput(Throughput::Elements(BATCH as u64));
    g.bench_function(BenchmarkId::new("fast_box_grasps", BATCH), |b| {
        b.iter(|| {
            for grasp in &boxes {
                let s = fast
                    .solve_in(&model, grasp, Start::Sequence, Some(&collider), None)
                    .unwrap();
                std::hint::black_box(s.found);
            }
        });
    });
    // Warm path steps in the table scene: the first seeded path whose every configuration is
    // itself clear of the scene by 5 mm (a path through the table has no collision-free
    // answers to step along).
    let clear = Environment::new(collider.clone(), None);
    let path = experiment::smooth_paths(&model, SEED, 200, 100, 30f32.to_radians())
        .into_iter()
        .find(|p| {
            p.iter()
                .all(|q| clear.clearance(&model.forward(q)).min_mm > 5.0)
        })
        .expect("a clear path among 200");
    let grasps: Vec<Grasp> = path
        .iter()
        .map(|q| Grasp::from_configuration(&model, q))
        .collect();
    let mut answers = Vec::with_capacity(grasps.len());
    let mut start = Start::Sequence;
    for grasp in &grasps {
        let s = fast
            .solve_in(&model, grasp, start, Some(&collider), None)
            .unwrap();
        start = Start::From(s.joints.clone());
        answers.push(s.joints);
    }
    g.bench_function(BenchmarkId::new("fast_path_step_in_scene", BATCH), |b| {
        b.iter(|| {
            for i in 40..40 + BATCH {
                let s = fast
                    .solve_in(
                        &model,
                        &grasps[i + 1],
                        Start::From(answers[i].clone()),
                        Some(&collider),
                        None,
                    )
                    .unwrap();
                std::hint::black_box(s.iterations);
            }
        });
    });
    g.finish();
}
