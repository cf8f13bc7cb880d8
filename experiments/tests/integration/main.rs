//! The integration tests of the `experiments` crate (one test binary per crate): the job
//! list and its shards, the benchmark folder, and a `regression` module with one test per
//! fixed bug.

mod benchmark;
mod jobs;
mod regression;
