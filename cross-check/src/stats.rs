//! Counting and the 95% Wilson score interval: moved to [`instances::stats`] so that the
//! experiments share it; re-exported here for the cross-check's callers.

pub use instances::stats::{rate, wilson};
