//! Evaluations per second on ZDT1 (30 variables, population 100): the bare evaluation of one
//! population (serial and on the rayon pool), and each algorithm's whole loop over 10 generations
//! (1100 evaluations with the initial population), where sorting, crowding and the archive cost
//! far more than ZDT1 itself. On the suspension model the evaluation dominates instead.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rig_optim::problem::evaluate_all;
use rig_optim::{
    ImprovedMopsoSettings, MopsoSettings, Nsga2Settings, SwarmSettings, Zdt, ZdtFunction,
    improved_mopso, keep_going, mopso, nsga2,
};

const POPULATION: usize = 100;
const GENERATIONS: usize = 10;

fn benches(c: &mut Criterion) {
    let problem = Zdt::new(ZdtFunction::Zdt1);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let population: Vec<Vec<f64>> = (0..POPULATION)
        .map(|_| (0..30).map(|_| rng.random::<f64>()).collect())
        .collect();

    let mut group = c.benchmark_group("zdt1 evaluate one population");
    group.throughput(Throughput::Elements(POPULATION as u64));
    group.bench_function("serial", |b| {
        b.iter(|| evaluate_all(&problem, black_box(&population), false))
    });
    group.bench_function("rayon", |b| {
        b.iter(|| evaluate_all(&problem, black_box(&population), true))
    });
    group.finish();

    let mut group = c.benchmark_group("zdt1 10 generations");
    group.throughput(Throughput::Elements(
        (POPULATION * (GENERATIONS + 1)) as u64,
    ));
    group.sample_size(20);
    group.bench_function("improved-mopso", |b| {
        let s = ImprovedMopsoSettings {
            swarm: SwarmSettings {
                population: POPULATION,
                iterations: GENERATIONS,
                ..SwarmSettings::default()
            },
            ..Default::default()
        };
        b.iter(|| improved_mopso::run(&problem, &s, 1, keep_going))
    });
    group.bench_function("mopso", |b| {
        let s = MopsoSettings {
            swarm: SwarmSettings {
                population: POPULATION,
                iterations: GENERATIONS,
                ..SwarmSettings::default()
            },
            ..Default::default()
        };
        b.iter(|| mopso::run(&problem, &s, 1, keep_going))
    });
    group.bench_function("nsga2", |b| {
        let s = Nsga2Settings {
            population: POPULATION,
            iterations: GENERATIONS,
            ..Default::default()
        };
        b.iter(|| nsga2::run(&problem, &s, 1, keep_going))
    });
    group.finish();
}

criterion_group!(zdt, benches);
criterion_main!(zdt);
