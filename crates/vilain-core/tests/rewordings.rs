//! The grammar on rewordings of ProDG's tasks, worded the way people write them (issue 20,
//! item 5): `tests/rewordings/dev.tsv`, the sentences the grammar was developed on;
//! `tests/rewordings/test.tsv`, written after the grammar was frozen, whose wrong goals were
//! then fixed (so it is seen data now), and `tests/rewordings/fresh.tsv`, written blind after
//! that fix (the writer never saw the grammar, its lexicons or the other sets) and measured once.
//!
//! Each line is `domain, problem, instruction, goal`: the scene is the problem's, and the goal
//! (written by hand) is its ground truth, which the test checks against the problem file. A goal
//! read is right when it is that goal; on ProDG blocksworld 3 it may also leave out the `clear`
//! atoms of its towers' tops, which that ground truth adds and no instruction of that task says
//! (6, 8 and 10, the same task told alike, leave them out). Anything else read is wrong, the serious failure; a refusal is a named, located error. The
//! development set and the first test set are never wrong.
//!
//! `cargo test -p vilain-core --test rewordings -- --nocapture` prints the table
//! (`bench/grammar_rewordings.sh` records it).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use vilain_core::estimate::objects;
use vilain_core::estimate::pattern_goal::{self, GoalErrorKind};
use vilain_core::estimate::vocabulary;
use vilain_core::{Knowledge, Scene};

const DOMAINS: [&str; 3] = ["cooking", "blocksworld", "hanoi"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Line {
    at: usize,
    domain: String,
    problem: usize,
    text: String,
    goal: BTreeSet<String>,
}

/// `(on a b) (on b c)` → its atoms, spaces normalised.
fn atoms_of(s: &str) -> BTreeSet<String> {
    s.split_inclusive(')')
        .map(|a| a.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase())
        .map(|a| a.replace("( ", "(").replace(" )", ")"))
        .filter(|a| !a.is_empty())
        .collect()
}

fn lines(file: &str) -> Vec<Line> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/rewordings").join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        if l.trim().is_empty() || l.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = l.split('\t').collect();
        assert_eq!(f.len(), 4, "{file}:{}: want 4 tab-separated fields", i + 1);
        out.push(Line {
            at: i + 1,
            domain: f[0].to_string(),
            problem: f[1].parse().unwrap(),
            text: f[2].to_string(),
            goal: atoms_of(f[3]),
        });
    }
    out
}

fn truth_goal(name: &str, n: usize) -> BTreeSet<String> {
    let path = root().join(format!("data/prodg/{name}/problems/problem{n}.pddl"));
    let src = pddl::SourceFile::new(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let p = pddl::parse_problem(&src).value.unwrap();
    let mut out = BTreeSet::new();
    let mut stack = vec![p.goal.unwrap()];
    while let Some(c) = stack.pop() {
        match c {
            pddl::ast::Condition::And(v, _) => stack.extend(v),
            pddl::ast::Condition::Atom(a) => {
                out.insert(pddl::print::atom_to_string(&a).to_ascii_lowercase());
            }
            other => panic!("unexpected goal part {other:?}"),
        }
    }
    out
}

/// `(clear x)` for each x that a goal atom `(on x y)` puts on something and none puts anything on:
/// the tops of the towers a goal describes.
fn clear_tops(goal: &BTreeSet<String>) -> BTreeSet<String> {
    let pairs: Vec<(String, String)> = goal
        .iter()
        .filter_map(|a| {
            let w: Vec<&str> = a.trim_matches(|c| c == '(' || c == ')').split_whitespace().collect();
            (w.len() == 3 && w[0] == "on").then(|| (w[1].to_string(), w[2].to_string()))
        })
        .collect();
    pairs.iter().filter(|(x, _)| !pairs.iter().any(|(_, y)| y == x)).map(|(x, _)| format!("(clear {x})")).collect()
}

#[derive(Debug, PartialEq)]
enum Outcome {
    Right,
    Wrong(Vec<String>),
    Refused(String),
}

#[derive(Default)]
struct Tally {
    right: usize,
    wrong: usize,
    refused: usize,
}

struct Scored {
    per_domain: Vec<(&'static str, Tally)>,
    wrong: Vec<String>,
    refused: Vec<String>,
}

impl Scored {
    fn total(&self) -> Tally {
        let mut t = Tally::default();
        for (_, d) in &self.per_domain {
            t.right += d.right;
            t.wrong += d.wrong;
            t.refused += d.refused;
        }
        t
    }

    fn table(&self, set: &str) -> String {
        let mut s = format!("{set}: domain | n | right | wrong | refused\n");
        let row = |name: &str, t: &Tally| {
            let n = t.right + t.wrong + t.refused;
            format!("{set}: {name} | {n} | {} | {} | {}\n", t.right, t.wrong, t.refused)
        };
        for (name, t) in &self.per_domain {
            s.push_str(&row(name, t));
        }
        s.push_str(&row("all", &self.total()));
        s
    }
}

fn score(file: &str) -> Scored {
    let all = lines(file);
    let mut out = Scored { per_domain: Vec::new(), wrong: Vec::new(), refused: Vec::new() };
    for name in DOMAINS {
        let knowledge = Knowledge::load(&root().join(format!("knowledge/{name}.toml"))).unwrap();
        let dir = root().join("data/prodg").join(name);
        let src = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(dir.join("domain.pddl")).unwrap());
        let domain = pddl::parse_domain(&src).value.unwrap();
        let mut tally = Tally::default();
        for l in all.iter().filter(|l| l.domain == name) {
            assert_eq!(l.goal, truth_goal(name, l.problem), "{file}:{}: the goal is not problem {}'s", l.at, l.problem);
            let scene = Scene::load(&dir.join(format!("annotated_bboxes/problem{}.json", l.problem))).unwrap();
            let things = vocabulary::things(&objects::estimate(&scene, &knowledge), &scene, &knowledge, Some(&domain));
            let outcome = match pattern_goal::estimate(knowledge.goal.as_ref(), &things, &l.text) {
                Ok(g) => {
                    let got: BTreeSet<String> = g.atoms.iter().cloned().collect();
                    let with_tops: BTreeSet<String> = got.union(&clear_tops(&got)).cloned().collect();
                    let tops_said_by_truth = (name, l.problem) == ("blocksworld", 3);
                    if got == l.goal || (tops_said_by_truth && with_tops == l.goal) {
                        Outcome::Right
                    } else {
                        Outcome::Wrong(g.atoms)
                    }
                }
                Err(e) => {
                    // A word the grammar does not know is always named and located.
                    if e.kind == GoalErrorKind::UnknownWord {
                        assert!(e.at.is_some() && e.symbol.is_some(), "{file}:{}: {e}", l.at);
                    }
                    Outcome::Refused(format!("[{}] {:?} {}", e.kind.code(), e.symbol, e.message))
                }
            };
            let at = format!("{file}:{} {name} {} `{}`", l.at, l.problem, l.text);
            match outcome {
                Outcome::Right => tally.right += 1,
                Outcome::Wrong(got) => {
                    tally.wrong += 1;
                    out.wrong.push(format!("{at}: got {got:?}"));
                }
                Outcome::Refused(why) => {
                    tally.refused += 1;
                    out.refused.push(format!("{at}: {why}"));
                }
            }
        }
        out.per_domain.push((name, tally));
    }
    out
}

fn report(set: &str, s: &Scored) {
    println!("{}", s.table(set));
    for w in &s.wrong {
        println!("{set} WRONG {w}");
    }
    for r in &s.refused {
        println!("{set} refused {r}");
    }
}

#[test]
fn the_development_set_reads_at_least_nine_in_ten_and_never_wrong() {
    let s = score("dev.tsv");
    report("dev", &s);
    let t = s.total();
    let n = t.right + t.wrong + t.refused;
    assert!(n >= 60, "the development set has {n} lines");
    assert_eq!(t.wrong, 0, "wrong goals:\n{}", s.wrong.join("\n"));
    assert!(t.right * 10 >= n * 9, "{} of {n} right; refused:\n{}", t.right, s.refused.join("\n"));
}

/// Right on the first test set: a regression pin. First measured at ff7746c (77 right, 5 wrong,
/// the grammar frozen at 0dfd03a); its five wrong goals were then fixed to be read right or
/// refused (goal_patterns.rs tests each structure in sentences of its own), which gave 81 right,
/// 0 wrong. That fix looked at this set's wrong lines, so it is seen data now: `fresh.tsv` is the
/// held-out set. The grammar grown after the fresh set's measurement (gapping, relatives, pick-up
/// verbs, purpose clauses, "on it" in a tower, counts, towers after labels; its refusals were
/// read) gives 101; the grammar grown after that on seen data (size rules after "or", at
/// 02d399b) gives 102: a regression pin after growth on seen data.
const TEST_RIGHT_PIN: usize = 102;

#[test]
fn the_first_test_set_reads_no_fewer_than_measured_and_never_wrong() {
    held_out("test.tsv", TEST_RIGHT_PIN, &[]);
}

/// The fresh set, written blind after the grammar was frozen at 7d35e23 and scored once there (52
/// right, 2 wrong, 66 refused). The grammar grown after it (from dev sentences, never from this
/// set's lines, which were not read) gives 69 right, 0 wrong: the regression pin. Its pass or fail
/// was watched while growing the grammar, and one change (a heading's objects as antecedents)
/// was taken out when it failed, so it is no longer blind: the next blind set is. Its refusals
/// were then read (seen data); the grammar grown after that ("everything", a place after the
/// objects that says where they are now, at ab62ab8; size rules in other words, at 02d399b; a
/// quantifier after a list, "each cut", "all sliced", at 63d04b1; "looks the same as it does
/// now", "is the base", "for its part", at 0532119; a place said first, at 283e03d) gives 99: a
/// regression pin after growth on seen data; hanoi's "beneath" ("the larger orange disk beneath
/// the green disk") gives 100; "the peg" for the peg named last ("Rebuild the tower on the third
/// peg: orange on the peg, ...") gives 101; a place said first with a verb of going after it
/// ("Into the bowl go the cucumber and the tomato") gives 102; "finish by" before the last step
/// ("and then finish by setting the red block on the blue one") gives 103; "as it is" after a
/// verb of keeping ("leaving purple on red as it is") and a swap with its purpose ("Swap the red
/// and purple blocks so that red is on top of purple"), measured at b960672, give 105.
/// The grammar grown after that on blind6's and blind7's refusals (seen data; relative clauses that
/// tell the scene ("the tomato that's already been cut on the board")), measured at 4e33b5d (raw
/// `bench/results/grammar_rewordings_4e33b5d.txt`), gives 107: a regression pin after growth on
/// seen data.
/// The grammar grown after that on blind8's refusals (gram10; seen data: a
/// topic said first, "both vegetables on the counter, A and B, ...", a tower told link by link,
/// "so it reads, top to bottom: ...", "goes down first", a bare two-disk chain to a peg, ...),
/// measured at 4af5bd0 (raw `bench/results/grammar_rewordings_4af5bd0.txt`), gives 108: a
/// regression pin after growth on seen data.
const FRESH_RIGHT_PIN: usize = 108;

/// Its wrong goals, each a grammar bug left for a later change (a fix must take its line out of
/// this list; any other wrong goal fails). The two of that measurement are fixed as structures
/// (goal_patterns.rs: a count without a noun names the objects just named; a place after an
/// action that moves nothing is where they are), tested in sentences of their own.
const FRESH_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_fresh_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("fresh.tsv", FRESH_RIGHT_PIN, FRESH_KNOWN_WRONG);
}

/// A held-out set: at least 100 lines, at least `right_pin` right, and wrong exactly on the
/// lines that `known_wrong` names (by a part of their text).
fn held_out(file: &str, right_pin: usize, known_wrong: &[&str]) {
    let s = score(file);
    report(file.trim_end_matches(".tsv"), &s);
    let t = s.total();
    let n = t.right + t.wrong + t.refused;
    assert!(n >= 100, "{file} has {n} lines");
    let unknown: Vec<&String> = s.wrong.iter().filter(|w| !known_wrong.iter().any(|l| w.contains(l))).collect();
    assert!(unknown.is_empty(), "new wrong goals:\n{unknown:#?}");
    assert_eq!(t.wrong, known_wrong.len(), "a known wrong goal went away: update its list\n{:#?}", s.wrong);
    assert!(t.right >= right_pin, "{} of {n} right, pinned at {right_pin}", t.right);
}

/// The third set, written blind (the writer saw only ProDG's files) while the grammar was grown
/// on dev sentences, committed before it ran (8035c3b), and scored once against the grammar
/// frozen at 2ff6a4d: 67 right, 2 wrong, 51 refused (cooking 27/1/12, blocksworld 21/1/18,
/// hanoi 19/0/21). The grammar grown after it, on sets seen since, gives 106 (pegs counted from
/// where the disks stand, "two pegs to the right", at ab62ab8): a regression pin after growth on
/// seen data; a stack reversed, at 578fd02, gives 107; a stack moved whole, at f3f6e66, gives 108;
/// "the empty peg on the right" (its side says which) gives 109; what stays in a tower ("Leave
/// the purple block on the red one, ..."), measured at b960672, gives 110.
const BLIND_RIGHT_PIN: usize = 110;

/// Its wrong goals: none now. The two of that measurement are fixed as structures: "in it" after a
/// place named first says that place again ("the bowl should end up with A and B in it", "a bowl
/// with A in it"), and a pronoun or a verb ends a noun phrase ("they go red, blue, ..." names red).
const BLIND_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind.tsv", BLIND_RIGHT_PIN, BLIND_KNOWN_WRONG);
}

/// The fourth set, written blind (the writer saw only ProDG's files: never the grammar, its
/// lexicons or the earlier sets) and committed (4255b93) before it ran; scored once against the
/// grammar frozen at e763aae (run at dd29dd0, raw `bench/results/grammar_rewordings_dd29dd0.txt`):
/// 86 right, 1 wrong, 33 refused (cooking 34/1/5, blocksworld 30/0/10, hanoi 22/0/18). Its
/// refusals were read after it, so it is no longer blind. The grammar grown after it ("the slices
/// of each" at 9a13e0a, a colour named again in a hanoi tower told apart by the size rule at
/// c300a50; pegs counted from the right or from here, "off", "everything", a place that says
/// where the objects are now, at ab62ab8; size rules in other words, at 02d399b; "every slice",
/// "would you mind", at 63d04b1; a stack reversed, at 578fd02; the tops of the stacks, at
/// 6133fc3; "looks the same as it does now", at 0532119; parentheses, at bc61eed; "remember:"
/// before a rule, at 6dedadd) gives 109: a regression pin after growth on seen data; a
/// predicate said of the whole list that a verb of wanting takes ("I need A and B sliced") gives
/// 111.
const BLIND2_RIGHT_PIN: usize = 111;

/// Its wrong goals: none now. The one of that measurement ("the slices of each" put only the
/// last vegetable named in the bowl) is fixed as a structure: "of each", "of both", "of them",
/// "of all three" after what an action made is every object the action was just asked of, and
/// "the slices" alone after objects cut one clause each is refused (goal_patterns.rs and dev
/// sentences of their own).
const BLIND2_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_second_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind2.tsv", BLIND2_RIGHT_PIN, BLIND2_KNOWN_WRONG);
}

/// The fifth set, written blind (the writer saw only ProDG's files: never the grammar, its
/// lexicons or the earlier sets) and committed (8b5f28e) before it ran, while the grammar was
/// grown on dev and on the seen sets by a developer who never read it; scored once against the
/// grammar frozen at 4a067ca (run at bb0a106, raw `bench/results/grammar_rewordings_bb0a106.txt`):
/// 89 right, 0 wrong, 31 refused (cooking 35/0/5, blocksworld 29/0/11, hanoi 25/0/15). The pins
/// hold that measurement; its refusals were read after it, so it is no longer blind. The grammar
/// grown after it on seen data (a heading that is only a place and an order, "Right peg, bottom
/// up: ...") gives 93: a regression pin after growth on seen data; a count of a stack's objects
/// before it ("a five-block stack") gives 95; an order kept in other words ("without changing the
/// order of the disks", "in the same order they're in now") gives 97; a pronoun's "'s" read as
/// "is" ("once it's sliced") gives 98; a greeting and its addressee ("Hey robot, ...") gives 99;
/// "the full stack" read as "the stack" gives 100; an order kept said between commas inside its
/// clause ("Move the tower, keeping its order, onto ...") gives 101; a tower's ends beside links
/// to the member named just before ("pink at the bottom, purple on pink, ...") gives 102; hanoi's
/// "below" ("the bigger orange one below the green one") gives 103; measured at b960672, after
/// a stack named by its blocks reversed with "it" as its new top ("Turn the pink-purple-blue
/// stack upside down and then put the red block on top of it"), a tower by its ends after a place
/// heading ("Stack on the right peg, starting from the bottom: ..."), and what stays in a tower
/// ("Leave purple on red, then ..."), 106.
/// The grammar grown after that on blind6's and blind7's refusals (seen data; relative clauses that
/// tell the scene), measured at 4e33b5d (raw `bench/results/grammar_rewordings_4e33b5d.txt`), gives
/// 107: a regression pin after growth on seen data.
/// The grammar grown after that on blind8's refusals (gram10; seen data: a
/// topic said first, "both vegetables on the counter, A and B, ...", a tower told link by link,
/// "so it reads, top to bottom: ...", "goes down first", a bare two-disk chain to a peg, ...),
/// measured at 4af5bd0 (raw `bench/results/grammar_rewordings_4af5bd0.txt`), gives 111: a
/// regression pin after growth on seen data.
const BLIND3_RIGHT_PIN: usize = 111;

/// Its wrong goals at that measurement: none.
const BLIND3_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_third_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind3.tsv", BLIND3_RIGHT_PIN, BLIND3_KNOWN_WRONG);
}

/// The sixth set, written blind by a helper that read only ProDG's files (never the grammar, its
/// lexicons or the earlier sets), its goals copied by a script from each problem's `:goal`, and
/// committed (8355809) before it ran; scored once against the grammar frozen at 98d4e2f (raw
/// `bench/results/grammar_rewordings_blind4_98d4e2f.txt`): 73 right, 0 wrong, 47 refused
/// (cooking 22/0/18, blocksworld 24/0/16, hanoi 27/0/13). The pins held that measurement; the
/// knowledge's words for how objects look ("the red tomato", "the wooden board") give 75: a
/// regression pin after growth on seen data; the contractions "you've", "I'm", "you'll" spelled
/// out give 76; numbered steps ("1. ... 2. ...", "1) ... 2) ...") read as sentences give 78; an
/// action's instrument ("slice it with the knife") dropped gives 79; "take the stack apart and
/// rebuild it as two towers" before the towers' lists gives 80; a stack's size after it ("two
/// towers of three") gives 81; the closing remarks "that's all" and "instead" give 83; "things"
/// for all the objects ("rearrange things so ...") gives 84; a tower's ends beside links to the
/// member named just before ("green at the bottom with orange on it, blue on the orange") gives
/// 86; "the peg" for the peg named last ("Move the tower to peg 3: orange on the peg, ...") gives
/// 87; "the empty peg on the right" (its side says which) gives 88; a place used as a verb
/// ("then bowl them", `[goal.place_verbs]`) gives 90; a heading that names objects after a
/// step word ("First the cucumber: slice it ...") gives 91; "done" for the state already made
/// ("tomato's done", a noun's "'s" before a state read as "is") gives 92; measured at b960672,
/// after what stays in a tower ("... and purple stays on red"), "where it is" after a verb of
/// keeping, a swap with its purpose, and a sentence that only frees something ("The red block
/// doesn't matter."), 96.
/// The grammar grown after that on blind6's and blind7's refusals (seen data; relative clauses that
/// tell the scene, a place heading named by "peg3", a negation that begins a size rule ("Don't ever
/// put ..."), a dish named first ("I'm making a salad - ...")), measured at 4e33b5d (raw
/// `bench/results/grammar_rewordings_4e33b5d.txt`), gives 101: a regression pin after growth on
/// seen data.
/// The grammar grown after that on blind8's refusals (gram10; seen data: a
/// topic said first, "both vegetables on the counter, A and B, ...", a tower told link by link,
/// "so it reads, top to bottom: ...", "goes down first", a bare two-disk chain to a peg, ...),
/// measured at 4af5bd0 (raw `bench/results/grammar_rewordings_4af5bd0.txt`), gives 103: a
/// regression pin after growth on seen data.
const BLIND4_RIGHT_PIN: usize = 103;

/// Its wrong goals at that measurement: none.
const BLIND4_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_fourth_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind4.tsv", BLIND4_RIGHT_PIN, BLIND4_KNOWN_WRONG);
}

/// The seventh set, written blind by a helper that read only ProDG's files (never the grammar,
/// its lexicons or the earlier sets), its goals copied by a script from each problem's `:goal`,
/// and committed (9507f51) before it ran, while the grammar grew on blind4's refusals by a
/// developer who never read it; scored once against the grammar frozen at bc746d5 (raw
/// `bench/results/grammar_rewordings_blind5_bc746d5.txt`): 89 right, 0 wrong, 31 refused
/// (cooking 29/0/11, blocksworld 29/0/11, hanoi 31/0/9). The pins held that measurement; its
/// refusals were read after it, so it is no longer blind. "over" as a particle before where
/// from or to ("move the slices over to the bowl") and the closing "that's it" give 92: a
/// regression pin after growth on seen data; a rule whose verb follows a negation ("and don't
/// ever put a wide disk on a narrow one") and "anything" in a rule give 94; a tower's ends beside
/// links to the member named just before ("orange at the bottom, pink on it, blue on pink") and
/// hanoi's "above" give 96; the member a heading's order starts from begins the list ("a tower
/// going up from red: purple, blue, ...") gives 98; an order kept said as "exactly as it is on
/// peg one" gives 99; a place used as a verb ("then bowl it together with ...") gives 100; a place
/// said first with a verb of going after it ("into the bowl they go") gives 101; a heading's
/// count of a kind that is all of that kind here ("Tower of Hanoi with ten disks: finish with all
/// of them on ...") gives 102; a pronoun right before a chain is the chain ("so it goes yellow on
/// red, red on blue, ...") gives 103; "keep" with named objects and a tower's relation
/// ("keeping purple on blue, blue on green, ..."), measured at b960672, gives 104.
/// The grammar grown after that on blind6's and blind7's refusals (seen data; relative clauses that
/// tell the scene), measured at 4e33b5d (raw `bench/results/grammar_rewordings_4e33b5d.txt`), gives
/// 105: a regression pin after growth on seen data.
/// The grammar grown after that on blind8's refusals (gram10; seen data: a
/// topic said first, "both vegetables on the counter, A and B, ...", a tower told link by link,
/// "so it reads, top to bottom: ...", "goes down first", a bare two-disk chain to a peg, ...),
/// measured at 4af5bd0 (raw `bench/results/grammar_rewordings_4af5bd0.txt`), gives 106: a
/// regression pin after growth on seen data. The grammar grown after that on blind9's refusals
/// (gram11; seen data: "leave them in the bowl" after what was just cut, ...), measured at
/// 6ca0047, gives 107: a regression pin after growth on seen data.
const BLIND5_RIGHT_PIN: usize = 107;

/// Its wrong goals at that measurement: none.
const BLIND5_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_fifth_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind5.tsv", BLIND5_RIGHT_PIN, BLIND5_KNOWN_WRONG);
}

/// The eighth set, written blind by a helper that read only ProDG's files (never the grammar, its
/// lexicons or the earlier sets), its goals copied by a script from each problem's `:goal`, and
/// committed (db03611) before it ran, while the grammar grew on blind5's refusals by a developer
/// who never read it; scored once against the grammar frozen at 361c6b3 (raw
/// `bench/results/grammar_rewordings_blind6_361c6b3.txt`): 65 right, 0 wrong, 55 refused
/// (cooking 28/0/12, blocksworld 17/0/23, hanoi 20/0/20). The pins held that measurement; its
/// refusals were read after it, so it is no longer blind. The grammar grown on them, measured at
/// b960672 (notation signs "/", "|", "=", "->"; an order or an end in parentheses; a peg alone
/// as a heading; "there should be"; "out of" after a stack; a tower by its ends after a place
/// heading; "X first, ..., Y last"; a position said again in parentheses; "where it is" after a
/// verb of keeping; "in between"; "is lowest" and a purpose that names an end; "the same as now";
/// a state before a picked noun; a sentence that only frees something), gives 83: a regression
/// pin after growth on seen data.
/// The grammar grown after that on blind6's and blind7's refusals (seen data; relative clauses that
/// tell the scene, "isn't yet", orders from the base, a place heading before a chain ending "on the
/// peg", "has" in a goal, "have nothing on them", a superlative before a name, a bare name and
/// links to "it" after a place heading, a dish named first), measured at 4e33b5d (raw
/// `bench/results/grammar_rewordings_4e33b5d.txt`), gives 94: a regression pin after growth on seen
/// data.
/// The grammar grown after that on blind8's refusals (gram10; seen data: a
/// topic said first, "both vegetables on the counter, A and B, ...", a tower told link by link,
/// "so it reads, top to bottom: ...", "goes down first", a bare two-disk chain to a peg, ...),
/// measured at 4af5bd0 (raw `bench/results/grammar_rewordings_4af5bd0.txt`), gives 96: a
/// regression pin after growth on seen data.
const BLIND6_RIGHT_PIN: usize = 96;

/// Its wrong goals at that measurement: none.
const BLIND6_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_sixth_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind6.tsv", BLIND6_RIGHT_PIN, BLIND6_KNOWN_WRONG);
}

/// A probe for development, never run by default: `REWORD_PROBE=FILE cargo test -p vilain-core
/// --test rewordings probe -- --ignored --nocapture` reads FILE's lines `domain<TAB>problem<TAB>
/// instruction` and prints each reading (its atoms and constructions) or its refusal.
#[test]
#[ignore]
fn probe() {
    let Ok(file) = std::env::var("REWORD_PROBE") else { return };
    for l in std::fs::read_to_string(file).unwrap().lines().filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = l.split('\t').collect();
        let (name, n, text) = (f[0], f[1], f[2]);
        let knowledge = Knowledge::load(&root().join(format!("knowledge/{name}.toml"))).unwrap();
        let dir = root().join("data/prodg").join(name);
        let src = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(dir.join("domain.pddl")).unwrap());
        let domain = pddl::parse_domain(&src).value.unwrap();
        let scene = Scene::load(&dir.join(format!("annotated_bboxes/problem{n}.json"))).unwrap();
        let things = vocabulary::things(&objects::estimate(&scene, &knowledge), &scene, &knowledge, Some(&domain));
        println!("## {name} {n} `{text}`");
        match pattern_goal::estimate(knowledge.goal.as_ref(), &things, text) {
            Ok(g) => {
                let truth = truth_goal(name, n.parse().unwrap());
                let got: BTreeSet<String> = g.atoms.iter().cloned().collect();
                println!("   {} {:?}", if got == truth { "RIGHT" } else { "differs" }, g.atoms);
                for p in &g.patterns {
                    println!("   - {p}");
                }
            }
            Err(e) => println!("   refused [{}] {:?} {}", e.kind.code(), e.symbol, e.message),
        }
    }
}

/// The ninth set, written blind by a helper that read only ProDG's files (never the grammar, its
/// lexicons or the earlier sets' sentences), its goals copied by a script from each problem's
/// `:goal`, and committed (dc01801) before it ran, while the grammar grew on blind6's refusals by
/// a developer who never read it; scored once against the grammar frozen at adab08d (17:53 UTC,
/// raw `bench/results/grammar_rewordings_blind7_adab08d.txt`): 77 right, 0 wrong, 43 refused
/// (cooking 32/0/8, blocksworld 25/0/15, hanoi 20/0/20). The pin is that measurement.
/// The grammar grown after that on blind6's and blind7's refusals (seen data; arrow pipelines,
/// numbered steps and "(1) ... (2)", "unstack", "listed", "That's the tomato, ...", a floated
/// "all", "do the tomato", place headings ("Target on peg 3", "peg3 ="), a size rule in
/// parentheses, an order in parentheses, "top->bottom", "rebuilt", a heading's ends before its
/// list, "from top", a negated rule, a superlative before a name, "..., small orange on it"),
/// measured at 4e33b5d (raw `bench/results/grammar_rewordings_4e33b5d.txt`), gives 98: a regression
/// pin after growth on seen data.
/// The grammar grown after that on blind8's refusals (gram10; seen data: a
/// topic said first, "both vegetables on the counter, A and B, ...", a tower told link by link,
/// "so it reads, top to bottom: ...", "goes down first", a bare two-disk chain to a peg, ...),
/// measured at 4af5bd0 (raw `bench/results/grammar_rewordings_4af5bd0.txt`), gives 100: a
/// regression pin after growth on seen data.
const BLIND7_RIGHT_PIN: usize = 100;

/// Its wrong goals at that measurement: none.
const BLIND7_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_seventh_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind7.tsv", BLIND7_RIGHT_PIN, BLIND7_KNOWN_WRONG);
}

/// The tenth set, written blind by a helper that read only ProDG's files (never the grammar, its
/// lexicons or the earlier sets' sentences), its goals copied by a script from each problem's
/// `:goal` (sha256 c1b78a57… at 20:30:01 UTC), and committed (47a7911) before it ran, while the
/// grammar grew on blind7's and blind6's refusals by developers who never read it; scored once
/// against the grammar frozen at e3d490a (21:43 UTC, raw
/// `bench/results/grammar_rewordings_blind8_e3d490a.txt`): 85 right, 1 wrong, 34 refused (cooking
/// 32/1/7, blocksworld 27/0/13, hanoi 26/0/14). Its refusals and its wrong goal were read after
/// it, so it is no longer blind; the wrong goal's fix (below) gives 86: a regression pin after
/// growth on seen data.
/// The grammar grown after that on blind8's refusals (gram10; seen data: a
/// topic said first, "both vegetables on the counter, A and B, ...", a tower told link by link,
/// "so it reads, top to bottom: ...", "goes down first", a bare two-disk chain to a peg, ...),
/// measured at 4af5bd0 (raw `bench/results/grammar_rewordings_4af5bd0.txt`), gives 100: a
/// regression pin after growth on seen data.
const BLIND8_RIGHT_PIN: usize = 100;

/// Its wrong goals: none now. The one of that measurement ("make sure the tomato gets sliced,
/// and that the tomato and the already sliced carrot both end up in the bowl" left the tomato out
/// of the bowl) is fixed as a structure (4e4d2ed, `subject_start` in
/// pattern_goal/mod.rs): the subject of a verb after a clause that has one begins where "that",
/// a floated "both" after one noun phrase, ", and" or a noun said again shows it does, not at
/// its last "and" (which left its first member the object of the verb before); dev.tsv has
/// sentences of their own for it.
const BLIND8_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_eighth_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind8.tsv", BLIND8_RIGHT_PIN, BLIND8_KNOWN_WRONG);
}

/// The eleventh set, written blind by a helper that read only ProDG's files (never the grammar,
/// its lexicons or the earlier sets' sentences), its goals copied by a script from each problem's
/// `:goal` (sha256 cb9af837… at 00:09:02 UTC), and committed (365b901) before it ran, while the
/// grammar grew on blind8's refusals by a developer who never read it; scored once against the
/// grammar frozen at 866a3a3 (main 0645e1a, 01:09 UTC, raw
/// `bench/results/grammar_rewordings_blind9_0645e1a.txt`): 102 right, 0 wrong, 18 refused (cooking
/// 33/0/7, blocksworld 32/0/8, hanoi 37/0/3). Its refusals were read after it, so it is no
/// longer blind. The grammar grown on those refusals (gram11: a lead that only names the task
/// before "by"/"so", "for a salad", "the tops of yellow and red clear", "both yellow and red",
/// ", both into the bowl", "leave them in the bowl" after cutting, "sliced as well"), measured
/// at 6ca0047, gives 110: a regression pin after growth on seen data.
const BLIND9_RIGHT_PIN: usize = 110;

/// Its wrong goals at that measurement: none.
const BLIND9_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_ninth_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind9.tsv", BLIND9_RIGHT_PIN, BLIND9_KNOWN_WRONG);
}

/// The twelfth set, written blind by a helper that read only ProDG's files (never the grammar,
/// its lexicons or the earlier sets' sentences), its goals copied by a script from each problem's
/// `:goal` (sha256 30047cf4… at 01:12:02 UTC), and committed (796ab86) before it ran, while the
/// grammar grew on blind9's refusals by a developer who never read it; scored once against the
/// grammar frozen at dceb04b (gram11 aa4c416; 01:30 UTC, raw
/// `bench/results/grammar_rewordings_blind10_dceb04b.txt`): 94 right, 2 wrong, 24 refused (cooking
/// 36/2/2, blocksworld 31/0/9, hanoi 27/0/13). Its refusals and wrong goals were read after it, so
/// it is no longer blind. Raised to 96 after its two wrong goals were fixed as structures (gram12):
/// a regression pin on seen data, not a measurement.
const BLIND10_RIGHT_PIN: usize = 96;

/// Its wrong goals at that measurement were grammar bugs, both fixed (gram12), each with dev.tsv
/// sentences of its own: "the two of them" after two objects kept only the last in the bowl (a
/// count before a pronoun now counts the objects it means, as "the two" does, in
/// `Resolver::resolve`, pattern_goal/phrases.rs; "all of them" after one object named last
/// refuses, as "them" does); a fact already true ("the carrot is already sliced on the board")
/// after the goal put the carrot's goal place on the board, against "in the bowl" (a clause with
/// "already" and no verb that acts or places says where a thing is now, and does not replace the
/// place an earlier clause asked for: `said_now`, pattern_goal/reader.rs).
const BLIND10_KNOWN_WRONG: &[&str] = &[];

#[test]
fn the_tenth_blind_set_reads_no_fewer_than_measured_and_no_new_wrong_goal() {
    held_out("blind10.tsv", BLIND10_RIGHT_PIN, BLIND10_KNOWN_WRONG);
}
