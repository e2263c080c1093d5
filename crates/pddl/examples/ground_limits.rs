//! Grounds an n-block blocksworld under a memory limit and prints where it stopped.
use pddl::limits::Limits;
use std::time::Instant;
fn main() {
    let n: usize = std::env::args().nth(1).map_or(3000, |s| s.parse().unwrap());
    let mb: usize = std::env::args().nth(2).map_or(50, |s| s.parse().unwrap());
    let dom = std::fs::read_to_string("data/prodg/blocksworld/domain.pddl").unwrap();
    let mut s = String::from("(define (problem big) (:domain blocksworld) (:objects robot - robot");
    for i in 0..n {
        s.push_str(&format!(" b{i}"));
    }
    s.push_str(" - block) (:init (handempty robot)");
    for i in 0..n {
        s.push_str(&format!(" (ontable b{i}) (clear b{i})"));
    }
    s.push_str(") (:goal (and (on b0 b1) (on b1 b2))))");
    let t = Instant::now();
    let d = pddl::parse_domain(&pddl::SourceFile::new("d", dom)).value.unwrap();
    let p = pddl::parse_problem(&pddl::SourceFile::new("p", s)).value.unwrap();
    eprintln!("parse {:?}", t.elapsed());
    let t0 = Instant::now();
    let norm = pddl::normalize::normalize(&d, &p).unwrap();
    eprintln!("normalize {:?}", t0.elapsed());
    let l = Limits {
        max_bytes: Some(mb << 20),
        deadline: Some(Instant::now() + std::time::Duration::from_millis(500)),
        ..Limits::default()
    };
    let r = pddl::ground::ground_with(&norm, &l);
    eprintln!("ground {:?} {:?}", t0.elapsed(), r.as_ref().err());
}
