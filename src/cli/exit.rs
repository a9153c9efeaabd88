//! Exit codes (docs/reference/cli.md): 0 success, 1 the run failed, 2 bad usage or bad input;
//! a run stopped by SIGINT or SIGTERM exits 130 after committing its finished jobs.

/// Success.
pub const SUCCESS: i32 = 0;
/// The run failed (I/O, every job failed, internal error).
pub const FAILURE: i32 = 1;
/// Bad usage, bad spec, bad gearbox or an infeasible design where one was required.
pub const USAGE: i32 = 2;
