//! Reading programs back: a strict parser of exactly the subset of RAPID, URScript and YAML that
//! cutsim writes, for the replay that checks them against the plan ([`super::replay`]). Strict,
//! so that a damaged program (a comma deleted, a bracket lost, a word changed) is an error naming
//! its line rather than a different motion. It is not a parser of either language at large.
//! [`tokens`] splits a line into words, numbers and marks; each language's file reads its
//! statements in the order cutsim writes them.

mod rapid;
mod tokens;
mod trajectory;
mod urscript;

pub use rapid::{rapid_pose, read_rapid, RapidMove, RapidProgram};
pub use trajectory::{read_trajectory, Trajectory, TrajectoryPoint};
pub use urscript::{read_urscript, UrMove, UrProgram};

/// What is wrong with a program, and on which line (1-based).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadError {
    /// Line of the program.
    pub line: usize,
    /// What was expected there.
    pub message: String,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ReadError {}
