//! The init atoms of a problem, lowercase, as a set: what the geometry tests compare.

use std::collections::BTreeSet;

/// The atoms of `text`'s `(:init ...)` (numeric parts left out), lowercase. Panics if the text
/// does not parse: the tests give it problems they wrote or the dataset's.
pub fn init_atoms(text: &str) -> BTreeSet<String> {
    let p = pddl::parse_problem(&pddl::SourceFile::new("problem.pddl", text.to_string())).value.unwrap();
    p.init
        .iter()
        .filter_map(|e| match e {
            pddl::ast::InitElement::Atom(a) => Some(pddl::print::atom_to_string(a).to_ascii_lowercase()),
            _ => None,
        })
        .collect()
}
