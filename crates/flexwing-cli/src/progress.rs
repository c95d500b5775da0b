//! Progress of a long run of many units (sweep points, flutter conditions) on stderr.
//!
//! Long work shows progress and what it will cost: on a terminal a bar with an eta; in any case,
//! once the first units are timed, one line `LABEL: about T for N NOUNS` when the estimate is
//! long, and without a terminal (a batch job's log) a line every [`LOG_EVERY_S`] seconds, since
//! the bar is not drawn there. `--quiet` silences all of it. Ctrl-C stops the run (the signal
//! thread of `main`), so the estimate says so.

use std::sync::Mutex;
use std::time::Instant;

use crate::common::Options;

/// The units are timed for at least this long before the estimate (the first units include
/// the threads' start and are slower).
const ESTIMATE_AFTER_S: f64 = 1.0;
/// An estimate above this is printed: shorter runs need no warning.
const ESTIMATE_MIN_S: f64 = 10.0;
/// Without a terminal, a progress line this often.
const LOG_EVERY_S: f64 = 10.0;

pub struct Progress {
    bar: indicatif::ProgressBar,
    label: String,
    noun: String,
    total: u64,
    start: Instant,
    /// Lines are printed (not --quiet); `log`: also the periodic ones (no terminal).
    print: bool,
    log: bool,
    state: Mutex<State>,
}

struct State {
    done: u64,
    estimated: bool,
    last_log_s: f64,
}

impl Progress {
    /// `total` units named `noun` (plural: "conditions") of the run `label` ("flutter
    /// boundary").
    pub fn new(opts: &Options, total: u64, label: &str, noun: &str) -> Progress {
        use std::io::IsTerminal;
        let terminal = std::io::stderr().is_terminal();
        Progress {
            bar: crate::common::progress_bar(opts, total, noun),
            label: label.to_string(),
            noun: noun.to_string(),
            total,
            start: Instant::now(),
            print: !opts.quiet,
            log: !opts.quiet && !terminal,
            state: Mutex::new(State {
                done: 0,
                estimated: false,
                last_log_s: 0.0,
            }),
        }
    }

    /// One unit done (from any thread).
    pub fn inc(&self) {
        self.bar.inc(1);
        if !self.print {
            return;
        }
        let elapsed = self.start.elapsed().as_secs_f64();
        let Ok(mut s) = self.state.lock() else {
            return;
        };
        s.done += 1;
        let left = |done: u64| elapsed * (self.total - done) as f64 / done as f64;
        if !s.estimated && elapsed >= ESTIMATE_AFTER_S {
            s.estimated = true;
            let estimate = elapsed * self.total as f64 / s.done as f64;
            if estimate > ESTIMATE_MIN_S && s.done < self.total {
                self.line(&format!(
                    "{}: about {} for {} {} ({} timed in {elapsed:.1} s; Ctrl-C stops it)",
                    self.label,
                    human_seconds(estimate),
                    self.total,
                    self.noun,
                    s.done
                ));
            }
        }
        if self.log && elapsed - s.last_log_s >= LOG_EVERY_S && s.done < self.total {
            s.last_log_s = elapsed;
            self.line(&format!(
                "{}: {}/{} {}, {elapsed:.0} s, about {} left",
                self.label,
                s.done,
                self.total,
                self.noun,
                human_seconds(left(s.done))
            ));
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }

    fn line(&self, text: &str) {
        if self.bar.is_hidden() {
            eprintln!("{text}");
        } else {
            self.bar.println(text);
        }
    }
}

/// `42 s`, `12 min`, `3.4 h`, `2.1 days`.
fn human_seconds(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 2.0 * 3600.0 {
        format!("{:.0} min", s / 60.0)
    } else if s < 2.0 * 86400.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} days", s / 86400.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_in_their_unit() {
        assert_eq!(human_seconds(42.4), "42 s");
        assert_eq!(human_seconds(720.0), "12 min");
        assert_eq!(human_seconds(3.4 * 3600.0), "3.4 h");
        assert_eq!(human_seconds(3.0 * 86400.0), "3.0 days");
    }
}
