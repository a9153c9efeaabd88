//! Finished units to the writer in order, by whichever worker finds it free
//! ([`Commits::offer`]), and the queue and permits the workers share
//! ([`crate::sweep::executor`]).

use super::progress::Progress;
use crate::store::writer::{Chunk, EncodedChunk, Writer};
use crate::store::StoreError;
use std::collections::BTreeMap;

/// The shared queue of pending jobs.
pub(super) struct Work<'a> {
    pub(super) pending: Box<dyn Iterator<Item = u64> + Send + 'a>,
    pub(super) next_seq: u64,
    pub(super) stop: bool,
}

/// A counting semaphore whose waiters sleep.
pub(super) struct Semaphore {
    count: std::sync::Mutex<usize>,
    cv: std::sync::Condvar,
}

impl Semaphore {
    pub(super) fn new(n: usize) -> Self {
        Semaphore {
            count: std::sync::Mutex::new(n),
            cv: std::sync::Condvar::new(),
        }
    }

    pub(super) fn acquire(&self) {
        let mut c = self.count.lock().unwrap_or_else(|e| e.into_inner());
        while *c == 0 {
            c = self.cv.wait(c).unwrap_or_else(|e| e.into_inner());
        }
        *c -= 1;
    }

    pub(super) fn release(&self) {
        *self.count.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        self.cv.notify_one();
    }
}

/// What goes to the writer: batches to encode there, or row groups encoded by a worker.
pub(super) enum Piece {
    Raw(Chunk),
    Encoded(EncodedChunk),
}

/// A finished unit waiting for its turn: its job count and its rows (or why it failed).
pub(super) type Ready = (usize, Result<Piece, StoreError>);

/// Finished units and the writer, shared by the workers.
pub(super) struct Commits {
    /// Units finished out of order, by sequence number (held briefly).
    pub(super) ready: std::sync::Mutex<BTreeMap<u64, Ready>>,
    /// The writer and what goes with it (held while writing).
    pub(super) writing: std::sync::Mutex<Committer>,
}

/// The writer's side of a run.
pub(super) struct Committer {
    pub(super) writer: Writer,
    pub(super) progress: Progress,
    /// The next unit to write.
    pub(super) next: u64,
    /// The first failure: nothing more is written, no more units are started.
    pub(super) failure: Option<StoreError>,
}

impl Commits {
    /// Offers finished unit `seq`; writes it, and every unit after it that is ready, if the
    /// writer is free (and leaves them to the worker writing otherwise). Every unit offered
    /// is written (or passed over after a failure) and its permit released: a worker that
    /// leaves its unit to the writing worker has put it in `ready` before trying the writer,
    /// and the writing worker looks at `ready` again after letting the writer go.
    pub(super) fn offer(
        &self,
        seq: u64,
        jobs: usize,
        r: Result<Piece, StoreError>,
        work: &std::sync::Mutex<Work<'_>>,
        permits: &Semaphore,
    ) {
        self.ready
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(seq, (jobs, r));
        loop {
            let mut c = match self.writing.try_lock() {
                Ok(c) => c,
                Err(std::sync::TryLockError::WouldBlock) => return,
                Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner(),
            };
            loop {
                let next = c.next;
                let Some((n, r)) = self
                    .ready
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .remove(&next)
                else {
                    break;
                };
                c.next += 1;
                c.write(n, r);
                if c.failure.is_some() {
                    work.lock().unwrap_or_else(|e| e.into_inner()).stop = true;
                }
                permits.release();
            }
            let next = c.next;
            drop(c);
            let more = self
                .ready
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .contains_key(&next);
            if !more {
                return;
            }
        }
    }
}

impl Committer {
    /// Writes one unit in order (nothing after a failure).
    fn write(&mut self, jobs: usize, r: Result<Piece, StoreError>) {
        if self.failure.is_some() {
            return;
        }
        let written = r.and_then(|piece| match piece {
            Piece::Raw(chunk) => self.writer.write(&chunk),
            Piece::Encoded(chunk) => self.writer.write_encoded(chunk),
        });
        match written {
            Ok(()) => self.progress.inc(jobs as u64),
            Err(e) => self.failure = Some(e),
        }
    }
}
