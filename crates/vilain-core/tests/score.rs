//! `vilain score`'s metrics: ground truth against itself, hand-perturbed copies with exact
//! expected fractions, and the paper's reference scores for GPT-4's plain-step outputs.

use std::path::{Path, PathBuf};
use std::time::Duration;
use vilain_core::eval::score::PlanVerdict;
use vilain_core::eval::{score_dir, Compat, Parts, ScoreOptions, ScoreReport};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn prodg() -> PathBuf {
    root().join("data/prodg")
}

/// `../shared/<name>`: a skip with a message outside CI, a failure in CI (which has it).
fn shared(name: &str) -> Option<PathBuf> {
    let p = root().join("../shared").join(name);
    if p.is_dir() {
        return Some(p);
    }
    assert!(std::env::var_os("CI").is_none(), "{} is missing, and CI must have it", p.display());
    eprintln!("skipping: {} not found (the shared data sits beside the checkout)", p.display());
    None
}

fn options(compat: Compat, repeat: usize) -> ScoreOptions {
    ScoreOptions { repeat, compat, time_limit: Duration::from_secs(60) }
}

fn score(domain: &str, generated: &Path, compat: Compat, repeat: usize) -> ScoreReport {
    score_dir(&prodg(), domain, generated, &options(compat, repeat)).unwrap()
}

#[test]
fn ground_truth_scores_one_everywhere_in_both_modes() {
    for domain in ["cooking", "blocksworld", "hanoi"] {
        for compat in [Compat::Default, Compat::Paper] {
            let r = score(domain, &prodg().join(domain).join("problems"), compat, 1);
            let m = &r.metrics;
            assert_eq!(m.counts.problems, 10, "{domain} {compat:?}");
            for (name, v) in [
                ("r_syntax", m.r_syntax),
                ("r_plan", m.r_plan),
                ("r_part_objects", m.r_part_objects),
                ("r_part_init", m.r_part_init),
                ("r_part_goal", m.r_part_goal),
                ("r_all", m.r_all),
            ] {
                assert_eq!(
                    v,
                    1.0,
                    "{domain} {compat:?} {name}: {:#?}",
                    r.rows.iter().find(|r| !r.complete || !r.syntax_ok)
                );
            }
        }
    }
}

#[test]
fn paper_mode_reproduces_the_reference_scores_of_the_plain_step() {
    let Some(gpt4) = shared("prodg-gpt4-plain") else { return };
    // The README of ../shared/prodg-gpt4-plain: R_syntax, R_plan, R_part O, I, G, R_all.
    let reference = [
        ("cooking", [0.60, 0.18, 1.0000, 0.6000, 0.8222, 0.09]),
        ("blocksworld", [0.72, 0.47, 0.9677, 0.7615, 0.9154, 0.34]),
        ("hanoi", [1.00, 0.06, 0.8953, 0.3800, 0.0179, 0.00]),
    ];
    for (domain, want) in reference {
        let r = score(domain, &gpt4.join(domain).join("problems"), Compat::Paper, 10);
        let m = &r.metrics;
        let got = [m.r_syntax, m.r_plan, m.r_part_objects, m.r_part_init, m.r_part_goal, m.r_all];
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            let digits = if (2..5).contains(&i) { 1e4 } else { 1e2 };
            assert_eq!((g * digits).round() / digits, w, "{domain} metric {i}: {got:?} vs {want:?}; {:?}", m.counts);
        }
    }
}

#[test]
fn paper_mode_matches_vals_verdict_on_every_plain_step_problem() {
    let Some(gpt4) = shared("prodg-gpt4-plain") else { return };
    let tsv = std::fs::read_to_string(gpt4.join("val_verdicts.tsv")).unwrap();
    let mut checked = 0;
    for domain in ["cooking", "blocksworld", "hanoi"] {
        let r = score(domain, &gpt4.join(domain).join("problems"), Compat::Paper, 10);
        for line in tsv.lines().skip(1).filter(|l| l.starts_with(&format!("{domain}\t"))) {
            let f: Vec<&str> = line.split('\t').collect();
            let k: usize = f[1].parse().unwrap();
            let row = &r.rows[k - 1];
            assert_eq!(row.k, k);
            assert_eq!(row.syntax_ok, f[2] == "1", "{domain} problem{k}: R_syntax verdict, codes {:?}", row.codes);
            let plan_ok = matches!(row.plan, PlanVerdict::Valid { .. });
            assert_eq!(plan_ok, f[3] == "1", "{domain} problem{k}: R_plan verdict {:?}", row.plan);
            checked += 1;
        }
    }
    assert_eq!(checked, 300);
}

/// The default mode's numbers beside the paper's, and every difference accounted for: parts
/// differ only on the two files that do not parse (blocksworld 36 has a refusal in the middle,
/// hanoi 35 a stray `<|endofchunk|>`), which score no parts; R_syntax differs only where VAL
/// checks nothing (hanoi has no `(:types ...)`, so VAL accepts undeclared objects, which the
/// strict checker rejects) or where VAL's own leniencies apply.
#[test]
fn default_mode_differs_from_the_paper_only_where_explained() {
    let Some(gpt4) = shared("prodg-gpt4-plain") else { return };
    // Measured by this test (R_syntax, R_plan, R_part O, I, G, R_all).
    let want = [
        ("cooking", [0.60, 0.18, 1.0000, 0.6000, 0.8222, 0.09]),
        ("blocksworld", [0.72, 0.47, 0.9581, 0.7615, 0.9154, 0.34]),
        ("hanoi", [0.20, 0.06, 0.8895, 0.3781, 0.0179, 0.00]),
    ];
    let mut part_differences = Vec::new();
    for (domain, want) in want {
        let generated = gpt4.join(domain).join("problems");
        let d = score(domain, &generated, Compat::Default, 10);
        let p = score(domain, &generated, Compat::Paper, 10);
        let m = &d.metrics;
        let got = [m.r_syntax, m.r_plan, m.r_part_objects, m.r_part_init, m.r_part_goal, m.r_all];
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            let digits = if (2..5).contains(&i) { 1e4 } else { 1e2 };
            assert_eq!((g * digits).round() / digits, w, "{domain} metric {i}: {got:?}");
        }
        for (dr, pr) in d.rows.iter().zip(&p.rows) {
            if dr.missing != pr.missing {
                let text = std::fs::read_to_string(generated.join(format!("problem{}.pddl", dr.k))).unwrap();
                assert!(
                    Parts::parsed(&pddl::SourceFile::new("problem.pddl", text)).is_none(),
                    "{domain} problem{}: parts differ although it parses: {:?}",
                    dr.k,
                    dr.codes
                );
                part_differences.push(format!("{domain}/problem{}", dr.k));
            }
            if dr.syntax_ok != pr.syntax_ok {
                assert!(
                    pr.syntax_ok && !dr.syntax_ok,
                    "{domain} problem{}: VAL rejects what the strict checker accepts: {:?}",
                    dr.k,
                    pr.codes
                );
                assert_eq!(domain, "hanoi", "problem{}: {:?}", dr.k, dr.codes);
            }
        }
    }
    assert_eq!(part_differences, ["blocksworld/problem36", "hanoi/problem35"]);
}

/// Lines of a ground-truth file, edited by hand-written rules (one perturbation each).
fn gt(n: usize) -> String {
    std::fs::read_to_string(prodg().join(format!("blocksworld/problems/problem{n}.pddl"))).unwrap()
}

/// (objects, init facts, goal conjuncts) of a ground-truth problem, counted on the syntax tree.
fn sizes(text: &str) -> (usize, usize, usize) {
    let p = pddl::parse_problem(&pddl::SourceFile::new("p.pddl", text.to_string())).value.unwrap();
    let goals = match p.goal {
        Some(pddl::ast::Condition::And(cs, _)) => cs.len(),
        Some(_) => 1,
        None => 0,
    };
    (p.objects.len(), p.init.len(), goals)
}

/// Hand-perturbed copies of blocksworld's ground truth give exactly the fractions each edit
/// should cost, in both modes.
#[test]
fn perturbed_copies_give_the_expected_fractions() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("score-perturbed");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let drop_line = |text: &str, needle: &str| {
        let i = text.find(needle).unwrap();
        let end = text[i..].find('\n').map_or(text.len(), |e| i + e + 1);
        format!("{}{}", &text[..i], &text[end..])
    };
    // 1: (handempty robot) dropped: one init fact missing, and nothing can be picked up.
    let p1 = drop_line(&gt(1), "(handempty robot)");
    // 2: red_block renamed everywhere: one object, and every part that names it, missing.
    let p2 = gt(2).replace("red_block", "crimson_block");
    let red_init = gt(2).split("(:goal").next().unwrap().matches("red_block").count() - 1; // minus the object line
    let red_goal = gt(2).split("(:goal").nth(1).unwrap().matches("red_block").count();
    // 3: an `on` reversed: one init fact missing (and one extra).
    let p3 = gt(3).replace("(on purple_block red_block)", "(on red_block purple_block)");
    // 4: one goal conjunct dropped.
    let p4 = {
        let text = gt(4);
        let start = text.find("(:goal (and ").unwrap() + "(:goal (and ".len();
        let end = start + text[start..].find(')').unwrap() + 1;
        format!("{}{}", &text[..start], &text[end..])
    };
    // 5: does not parse, no section survives.
    let p5 = "(define (problem blocksworld5".to_string();
    // 6: a problem for another domain.
    let p6 = std::fs::read_to_string(prodg().join("hanoi/problems/problem1.pddl")).unwrap();
    let edited = [p1, p2, p3, p4, p5, p6];
    for (i, text) in edited.iter().enumerate() {
        std::fs::write(dir.join(format!("problem{}.pddl", i + 1)), text).unwrap();
    }
    for n in 7..=10 {
        std::fs::write(dir.join(format!("problem{n}.pddl")), gt(n)).unwrap();
    }
    assert_eq!(red_init, 2, "problem2's red_block facts");
    let (mut o, mut i, mut g) = (0, 0, 0);
    for n in 1..=10 {
        let (a, b, c) = sizes(&gt(n));
        o += a;
        i += b;
        g += c;
    }
    let (o5, i5, g5) = sizes(&gt(5));
    let (o6, i6, g6) = sizes(&gt(6));
    for compat in [Compat::Default, Compat::Paper] {
        let r = score("blocksworld", &dir, compat, 1);
        let c = &r.metrics.counts;
        assert_eq!((c.objects_total, c.init_total, c.goal_total), (o, i, g), "{compat:?}");
        assert_eq!(c.objects_matched, o - 1 - o5 - o6, "{compat:?}");
        assert_eq!(c.init_matched, i - 1 - red_init - 1 - i5 - i6, "{compat:?}");
        assert_eq!(c.goal_matched, g - red_goal - 1 - g5 - g6, "{compat:?}");
        assert_eq!(c.all_matched, 4, "{compat:?}");
        assert_eq!(r.rows[2].extra.init, ["(on red_block purple_block)"], "{compat:?}");
        let syntax: Vec<bool> = r.rows.iter().map(|r| r.syntax_ok).collect();
        // 5 does not parse; 6 is hanoi's.
        assert_eq!(syntax, [true, true, true, true, false, false, true, true, true, true], "{compat:?}");
        assert!(matches!(r.rows[0].plan, PlanVerdict::Unsolvable { .. }), "{:?}", r.rows[0].plan);
        assert!(matches!(r.rows[1].plan, PlanVerdict::Valid { .. }), "{:?}", r.rows[1].plan);
        assert!(matches!(r.rows[3].plan, PlanVerdict::Valid { .. }), "{:?}", r.rows[3].plan);
        for k in [5, 6] {
            assert_eq!(r.rows[k - 1].plan, PlanVerdict::Rejected, "{compat:?} problem{k}");
        }
        assert_eq!(r.metrics.counts.syntax_ok, 8);
    }
}
