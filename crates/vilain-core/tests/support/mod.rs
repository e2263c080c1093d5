//! Test helpers shared by the integration tests (`mod support;` from a test file).
#![allow(dead_code)]

pub mod atoms;
pub mod mock_llm;
pub mod prompts;
