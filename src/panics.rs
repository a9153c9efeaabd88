//! Panics caught at a boundary: inside a sweep job (where a panic becomes that job's `failed`
//! row and nothing else) and at the top of the command line (one clear line, exit 1).
//!
//! The process-wide panic hook (installed by the CLI) asks [`in_job`] whether the panicking
//! thread is running a job under [`catch_in_job`]; if so it stays silent, since the message
//! is written to the job's row instead of over the progress bar once per job.

use std::any::Any;
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};

thread_local! {
    static IN_JOB: Cell<u32> = const { Cell::new(0) };
}

/// The message a panic was raised with (`panic!("...")` payloads are `&str` or `String`).
pub(crate) fn message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Whether the current thread is inside [`catch_in_job`] (the panic hook stays silent there).
pub(crate) fn in_job() -> bool {
    IN_JOB.with(|c| c.get() > 0)
}

/// Runs `f`, turning a panic into its message. While `f` runs, the panic hook of the CLI
/// prints nothing for this thread: the caller reports the message (as a `failed` row).
pub(crate) fn catch_in_job<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    struct Scope;
    impl Drop for Scope {
        fn drop(&mut self) {
            IN_JOB.with(|c| c.set(c.get() - 1));
        }
    }
    IN_JOB.with(|c| c.set(c.get() + 1));
    let _scope = Scope;
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| message(p.as_ref()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_caught_panic_gives_its_message_and_leaves_the_scope() {
        assert!(!in_job());
        let r: Result<(), String> = catch_in_job(|| {
            assert!(in_job());
            panic!("boom {}", 7)
        });
        assert_eq!(r, Err("boom 7".to_string()));
        assert!(!in_job());
        assert_eq!(catch_in_job(|| 3), Ok(3));
        let p: Box<dyn Any + Send> = Box::new(5u8);
        assert_eq!(message(p.as_ref()), "unknown panic");
    }
}
