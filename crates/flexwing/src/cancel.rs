//! Cooperative cancellation: a long analysis stops at its next checkpoint when asked to.
//!
//! A [`Cancel`] token is a shared flag. Whoever runs an analysis on behalf of a user (the
//! Python package, on Ctrl-C) makes it current for that work with [`Cancel::scope`] and sets it
//! from another thread with [`Cancel::cancel`]; the long loops of the library call
//! [`checkpoint`] between their units of work (sweep points, flutter conditions, blocks of time
//! steps), which returns [`Error::Interrupted`] once the current token is set. An interrupted
//! analysis returns that error and no result, so a half-computed answer never looks like a
//! whole one; the sweep engine ([`crate::sweep::run_points`]) instead returns the points it
//! finished, each of them whole.
//!
//! The token is current per thread: parallel loops capture it with [`current`] and check it
//! (or install it with [`Cancel::scope`]) on their worker threads. Code that never installs a
//! token is never interrupted, and a checkpoint then costs one thread-local read.

use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::Error;

/// A stop request shared between the thread that asks and the threads that work.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A token not (yet) cancelled.
    pub fn new() -> Cancel {
        Cancel::default()
    }

    /// Asks every analysis under this token to stop at its next checkpoint.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// [`Error::Interrupted`] once cancelled.
    pub fn check(&self) -> Result<(), Error> {
        if self.is_cancelled() {
            Err(Error::Interrupted)
        } else {
            Ok(())
        }
    }

    /// Runs `f` with this token current on this thread (the one [`checkpoint`] checks), the
    /// previous one restored afterwards, also when `f` panics.
    pub fn scope<T>(&self, f: impl FnOnce() -> T) -> T {
        struct Restore(Option<Cancel>);
        impl Drop for Restore {
            fn drop(&mut self) {
                CURRENT.with(|c| *c.borrow_mut() = self.0.take());
            }
        }
        let _restore = Restore(CURRENT.with(|c| c.borrow_mut().replace(self.clone())));
        f()
    }
}

thread_local! {
    static CURRENT: RefCell<Option<Cancel>> = const { RefCell::new(None) };
}

/// The token current on this thread, if any (to hand to worker threads).
pub fn current() -> Option<Cancel> {
    CURRENT.with(|c| c.borrow().clone())
}

/// [`Error::Interrupted`] when this thread's current token is cancelled; a checkpoint between
/// units of work of a long loop.
pub fn checkpoint() -> Result<(), Error> {
    CURRENT.with(|c| c.borrow().as_ref().map_or(Ok(()), Cancel::check))
}

/// Time steps between two checkpoints of a time simulation with cheap steps (modal or small
/// state spaces: well under a millisecond for the block, and a check costs a thread-local
/// read, a negligible share of the block).
pub const STEPS_PER_CHECK: usize = 256;

#[cfg(test)]
mod tests {
    use super::*;

    /// A checkpoint sees the token of its scope only, and the previous one comes back after.
    #[test]
    fn checkpoints_see_the_scope_token() {
        assert!(checkpoint().is_ok());
        let outer = Cancel::new();
        let inner = Cancel::new();
        inner.cancel();
        outer.scope(|| {
            assert!(checkpoint().is_ok());
            inner.scope(|| assert!(matches!(checkpoint(), Err(Error::Interrupted))));
            assert!(checkpoint().is_ok());
            outer.cancel();
            assert!(matches!(checkpoint(), Err(Error::Interrupted)));
        });
        assert!(checkpoint().is_ok());
        assert!(current().is_none());
    }

    /// A token set from another thread stops the work of the thread that has it current.
    #[test]
    fn another_thread_cancels() {
        let token = Cancel::new();
        let remote = token.clone();
        let stopper = std::thread::spawn(move || remote.cancel());
        stopper.join().unwrap();
        assert!(token.scope(checkpoint).is_err());
    }
}
