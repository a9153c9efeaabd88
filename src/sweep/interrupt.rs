//! SIGINT and SIGTERM during a run: the first stops the scheduling of new units, the units
//! being computed finish and are written, and the open part pair is committed (the run then
//! reports [`crate::sweep::Summary::interrupted`]); a second one ends the process at once
//! (exit 130 for either). Nothing committed is damaged either way: parts
//! are written as `.tmp` files and renamed into place once whole, and the next run of the
//! shard removes the `.tmp` files an immediate exit leaves.
//!
//! The handlers only set atomic flags ([`signal_hook::flag`]), which the executor polls
//! between units; nothing else runs in the signal handler.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// Exit code after SIGINT (128 + 2), as shells report it.
pub const SIGINT_EXIT: i32 = 130;

/// Exit code after SIGTERM: 130 as for SIGINT (not the shell's 143), so that one code means
/// "stopped by a signal, finished jobs kept, resumable" whichever signal a user, a service
/// manager or Slurm sent.
pub const SIGTERM_EXIT: i32 = 130;

/// The flags: either signal came (the executor stops), SIGINT came, SIGTERM came.
struct Flags {
    stop: Arc<AtomicBool>,
    int: Arc<AtomicBool>,
    term: Arc<AtomicBool>,
}

fn flags() -> &'static Flags {
    static FLAGS: OnceLock<Flags> = OnceLock::new();
    FLAGS.get_or_init(|| Flags {
        stop: Arc::new(AtomicBool::new(false)),
        int: Arc::new(AtomicBool::new(false)),
        term: Arc::new(AtomicBool::new(false)),
    })
}

/// Installs the handlers of SIGINT and SIGTERM (once; later calls do nothing). Without it
/// (library use) [`requested`] stays false.
pub fn install() -> std::io::Result<()> {
    static DONE: OnceLock<std::io::Result<()>> = OnceLock::new();
    let r = DONE.get_or_init(|| {
        let f = flags();
        for (sig, code, which) in [
            (SIGINT, SIGINT_EXIT, &f.int),
            (SIGTERM, SIGTERM_EXIT, &f.term),
        ] {
            // Registered first, so it sees the flag as the previous signal left it: the
            // second signal exits at once, the first only sets the flags.
            signal_hook::flag::register_conditional_shutdown(sig, code, f.stop.clone())?;
            signal_hook::flag::register(sig, f.stop.clone())?;
            signal_hook::flag::register(sig, which.clone())?;
        }
        Ok(())
    });
    match r {
        Ok(()) => Ok(()),
        Err(e) => Err(std::io::Error::new(e.kind(), e.to_string())),
    }
}

/// Whether SIGINT or SIGTERM asked the run to stop.
pub fn requested() -> bool {
    flags().stop.load(Ordering::Relaxed)
}

/// The exit code of an interrupted run: [`SIGTERM_EXIT`] if only SIGTERM came, else
/// [`SIGINT_EXIT`].
pub fn exit_code() -> i32 {
    let f = flags();
    if f.term.load(Ordering::Relaxed) && !f.int.load(Ordering::Relaxed) {
        SIGTERM_EXIT
    } else {
        SIGINT_EXIT
    }
}
