//! Throughput of the front end, bytes in to verdict out: `source_from_bytes` (UTF-8 check, line
//! index) then `parse` alone, or then `check_sources` (parse both files and check).
//!
//! Two inputs: the benchmark corpus (`../shared/benchmarks`, 310 instances; ProDG's 30 when the
//! shared data is absent), which is what the planner reads, and one ~10 MB generated problem,
//! which shows how the front end scales. Results and the command line are in BENCHMARKS.md.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

#[path = "../tests/common/mod.rs"]
mod common;

fn read(name: &str, bytes: &[u8]) -> pddl::SourceFile {
    pddl::source_from_bytes(name, bytes).expect("UTF-8 input")
}

fn corpus(c: &mut Criterion) {
    let (label, pairs) = match common::shared("benchmarks") {
        Some(root) => ("benchmarks", common::benchmark_pairs(&root)),
        None => ("prodg", common::prodg_pairs(&common::prodg())),
    };
    let pairs: Vec<(Vec<u8>, Vec<u8>)> =
        pairs.iter().map(|(d, p)| (std::fs::read(d).unwrap(), std::fs::read(p).unwrap())).collect();
    // Each domain once for `parse`; `check_sources` re-reads a domain with each of its problems,
    // as the planner does, so its byte count includes the domain every time.
    let mut files: Vec<&[u8]> = pairs.iter().flat_map(|(d, p)| [d.as_slice(), p.as_slice()]).collect();
    files.sort();
    files.dedup();
    let file_bytes: usize = files.iter().map(|f| f.len()).sum();
    let pair_bytes: usize = pairs.iter().map(|(d, p)| d.len() + p.len()).sum();
    let rejected = pairs
        .iter()
        .filter(|(d, p)| !pddl::check_sources(&read("d", d), Some(&read("p", p)), pddl::Mode::Strict).ok())
        .count();
    eprintln!(
        "corpus {label}: {} instances, {} distinct files ({file_bytes} bytes), {pair_bytes} bytes with domains repeated; \
         {rejected} instances rejected in strict mode",
        pairs.len(),
        files.len()
    );

    let mut g = c.benchmark_group(format!("corpus-{label}"));
    g.throughput(Throughput::Bytes(file_bytes as u64));
    g.bench_function("parse", |b| {
        b.iter(|| {
            for f in &files {
                black_box(pddl::parse(&read("f", f)));
            }
        })
    });
    g.throughput(Throughput::Bytes(pair_bytes as u64));
    g.bench_function("check_sources", |b| {
        b.iter(|| {
            for (d, p) in &pairs {
                black_box(pddl::check_sources(&read("d", d), Some(&read("p", p)), pddl::Mode::Strict));
            }
        })
    });
    g.finish();
}

fn large(c: &mut Criterion) {
    let domain = std::fs::read(common::prodg().join("blocksworld/domain.pddl")).unwrap();
    let problem = common::large_problem(50_000).into_bytes();
    let r = pddl::check_sources(&read("d", &domain), Some(&read("p", &problem)), pddl::Mode::Strict);
    let atoms = r.problem.as_ref().map_or(0, |p| p.init.len());
    eprintln!("large problem: {} bytes, {atoms} init atoms, ok = {}", problem.len(), r.ok());

    let mut g = c.benchmark_group("large-10MB");
    // One iteration takes a large fraction of a second: the fewest samples criterion allows.
    g.sample_size(10);
    g.throughput(Throughput::Bytes(problem.len() as u64));
    g.bench_function("parse", |b| b.iter(|| black_box(pddl::parse(&read("p", &problem)))));
    g.throughput(Throughput::Bytes((domain.len() + problem.len()) as u64));
    g.bench_function("check_sources", |b| {
        b.iter(|| black_box(pddl::check_sources(&read("d", &domain), Some(&read("p", &problem)), pddl::Mode::Strict)))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // Short runs: these numbers track regressions, they are not a paper's table.
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = corpus, large
}
criterion_main!(benches);
