//! SIGINT and SIGTERM during a run: the first stops the scheduling of new units, the units
//! being computed finish and are written, and the open part pair is committed (the run then
//! reports [`crate::sweep::Summary::interrupted`]); a second one ends the process at once
//! (exit 130 for either). Nothing committed is damaged either way: parts
//! are written as `.tmp` files and renamed into place once whole, and the next run of the
//! shard removes the `.tmp` files an immediate exit leaves.
//!
//! The handlers only set an atomic flag ([`signal_hook::flag`]), which the executor polls
//! between units; nothing else runs in the signal handler.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// Exit code of a run stopped by SIGINT or SIGTERM (128 + 2, as shells report SIGINT): one
/// code, not the shell's 143 for SIGTERM, so that 130 means "stopped by a signal, finished
/// jobs kept, resumable" whichever signal a user, a service manager or Slurm sent.
pub const EXIT: i32 = 130;

/// Set by either signal: the executor stops; a second signal exits at once.
fn flag() -> &'static Arc<AtomicBool> {
    static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    STOP.get_or_init(|| Arc::new(AtomicBool::new(false)))
}

/// Installs the handlers of SIGINT and SIGTERM (once; later calls do nothing). Without it
/// (library use) [`requested`] stays false.
pub fn install() -> std::io::Result<()> {
    static DONE: OnceLock<std::io::Result<()>> = OnceLock::new();
    let r = DONE.get_or_init(|| {
        let stop = flag();
        for sig in [SIGINT, SIGTERM] {
            // Registered first, so it sees the flag as the previous signal left it: the
            // second signal exits at once, the first only sets the flag.
            signal_hook::flag::register_conditional_shutdown(sig, EXIT, stop.clone())?;
            signal_hook::flag::register(sig, stop.clone())?;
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
    flag().load(Ordering::Relaxed)
}
