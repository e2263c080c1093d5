//! Canonical PDDL from the AST (to be written).
