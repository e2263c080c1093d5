//! Pulls a PDDL definition out of an LLM's chat answer (to be written).
