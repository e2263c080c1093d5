//! The original evaluation script's extraction (ViLaIn's `scripts/utils.py`, class `PDDL`),
//! reproduced quirk for quirk so that `--compat paper` gives the published numbers.
//!
//! The script works on strings, not on parsed PDDL. Its quirks, each kept on purpose:
//! 1. The file is flattened: newlines become spaces, then every run of whitespace (Python's
//!    `\s`, which is Unicode whitespace plus U+001C..U+001F) becomes one space.
//! 2. Objects are the text from the first `(:objects` to the *last* `(:init` (a greedy `.*`);
//!    every `(:init`, `(:objects` and `)` in it is deleted, but `(` is kept, so a `(` glued to a
//!    name becomes part of it. Tokens come from splitting on single spaces, so a deleted `)`
//!    between two spaces leaves an empty token, which counts as an object named "".
//! 3. `a b - t` gives `a - t` and `b - t`; the token after `-` is always taken as the type, even
//!    another `-`; untyped names stay bare.
//! 4. The initial state is the text from the first `(:init` to the *last* `(:goal`; the goal is
//!    everything from the first `(:goal` to the end of the file, with the first occurrence of
//!    the substring `(and` deleted (also when it starts a longer word such as `(android`).
//! 5. Atoms are read by counting parentheses: every `)` closes the words collected since the last
//!    emitted atom, so `(not (p a))` becomes `(not p a)` and `(= (f) 3)` becomes `(= f)` and
//!    `(3)`; reading stops when the count drops below zero.
//! 6. Comparison is exact string equality: case, and the order of arguments, matter.
//! 7. A section that is missing gives no parts (the script's `except` branch).

use super::Parts;

/// Parts of a problem text by the paper's rules.
pub fn parts(text: &str) -> Parts {
    let flat = flatten(text);
    Parts { objects: objects(&flat), init: init(&flat), goal: goal(&flat) }
}

/// Python's `str.isspace`: Unicode whitespace plus the four information separators.
fn py_space(c: char) -> bool {
    c.is_whitespace() || ('\u{1c}'..='\u{1f}').contains(&c)
}

/// `re.sub(r"\s+", " ", text)`.
fn collapse(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_space = false;
    for c in text.chars() {
        if py_space(c) {
            if !in_space {
                out.push(' ');
            }
            in_space = true;
        } else {
            out.push(c);
            in_space = false;
        }
    }
    out
}

fn flatten(text: &str) -> String {
    collapse(&text.replace('\n', " "))
}

/// `re.findall(r"START.*END", flat)[0]`: from the first START to the last END after it.
fn greedy_between<'a>(flat: &'a str, start: &str, end: &str) -> Option<&'a str> {
    let s = flat.find(start)?;
    let e = flat.rfind(end).filter(|&e| e >= s + start.len())?;
    Some(&flat[s..e + end.len()])
}

/// Python's `str.strip()`.
fn py_strip(s: &str) -> &str {
    s.trim_matches(py_space)
}

fn objects(flat: &str) -> Vec<String> {
    let Some(text) = greedy_between(flat, "(:objects", "(:init") else {
        return Vec::new();
    };
    let text = text.replace("(:init", "").replace("(:objects", "").replace(')', "");
    let mut objects = Vec::new();
    let mut buff: Vec<&str> = Vec::new();
    let mut type_flag = false;
    for x in py_strip(&text).split(' ') {
        if type_flag {
            objects.extend(buff.drain(..).map(|b| format!("{b} - {x}")));
            type_flag = false;
        } else if x == "-" {
            type_flag = true;
        } else {
            buff.push(x);
        }
    }
    objects.extend(buff.into_iter().map(str::to_string));
    objects
}

fn init(flat: &str) -> Vec<String> {
    let Some(text) = greedy_between(flat, "(:init", "(:goal") else {
        return Vec::new();
    };
    atoms(&text.replace("(:goal", "").replace("(:init", ""))
}

fn goal(flat: &str) -> Vec<String> {
    let Some(s) = flat.find("(:goal") else {
        return Vec::new();
    };
    atoms(&flat[s..].replace("(:goal", "").replacen("(and", "", 1))
}

/// The script's parenthesis counter (quirk 5).
fn atoms(text: &str) -> Vec<String> {
    let spaced = collapse(&text.replace('(', " ( ").replace(')', " ) "));
    let mut conditions = Vec::new();
    let mut buff: Vec<&str> = Vec::new();
    let mut count: i64 = 0;
    for x in py_strip(&spaced).split(' ') {
        match x {
            "(" => count += 1,
            ")" => {
                if !buff.is_empty() {
                    conditions.push(format!("({})", buff.join(" ")));
                    buff.clear();
                }
                count -= 1;
            }
            _ => buff.push(x),
        }
        if count < 0 {
            break;
        }
    }
    conditions
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_objects_and_atoms() {
        let p = parts(
            "(define (problem p) (:domain d)\n (:objects a b - block\n  c - peg)\n (:init (on a b)\n (not (clear c)))\n (:goal (and (on b a) (clear   a))))",
        );
        assert_eq!(p.objects, ["a - block", "b - block", "c - peg"]);
        assert_eq!(p.init, ["(on a b)", "(not clear c)"]);
        assert_eq!(p.goal, ["(on b a)", "(clear a)"]);
    }

    #[test]
    fn quirks_are_kept() {
        // An empty token from a deleted `)` counts as an object; a `(` glued to a name stays.
        let p = parts("(:objects a ) b (c - t (:init (p a) (:goal (p a)))");
        assert_eq!(p.objects, ["a - t", " - t", "b - t", "(c - t"]);
        assert_eq!(parts("(:objects a - - b (:init").objects, ["a - -", "b"]);
        // The last (:goal bounds the init (so the first goal's atom is read as init), and the
        // count stops it at the first unmatched `)`; the first (:goal starts the goal.
        let p = parts("(:objects x (:init (p x) (:goal (q x)) (r x) (:goal (s x))");
        assert_eq!(p.init, ["(p x)", "(q x)"]);
        assert_eq!(p.goal, ["(q x)"]);
        // `(and` is removed once, as a substring.
        assert_eq!(parts("(:goal (android a))").goal, ["(roid a)"]);
        assert_eq!(parts("(:objects a (:init (= (f a) 3) (:goal (p a))").init, ["(= f a)", "(3)"]);
    }

    #[test]
    fn missing_sections_give_nothing() {
        assert_eq!(parts("(define (problem p))"), Parts::default());
        // Objects need an (:init after them.
        assert!(parts("(:init (p a)) (:objects a)").objects.is_empty());
    }
}
