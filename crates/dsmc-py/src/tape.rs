//! What every run of a sweep evaluates at the same instants in the same order, computed by its
//! first run and replayed by the others: the reference at each sample, and the disturbance's
//! cos(time_freq t) and sin(input_freq t) at each instant RK4 takes. A value is replayed only where
//! the run asks for it at the instant, to the bit, that comes next on the tape; at any other
//! instant, or past the tape's end, it is computed in place. A replayed value is therefore the
//! value the run would have computed itself, whatever the runs do.

use std::cell::{Cell, RefCell};

/// The most memory one tape takes: 2 MiB (a 10 s run at 1 kHz needs under 0.8 MiB for its time
/// terms, 0.4 MiB for its reference). Instants past it are computed by every run.
const MAX_BYTES: usize = 2 << 20;

/// Values of a function of t, each with the bits of its instant, in the order a run asked for them.
pub struct Tape<V> {
    entries: Vec<(u64, V)>,
}

impl<V: Copy> Tape<V> {
    /// An empty tape with room for `expected` values (at most [`MAX_BYTES`]' worth).
    pub fn new(expected: usize) -> Self {
        Self { entries: Vec::with_capacity(expected.min(Self::capacity())) }
    }

    /// The most entries a tape holds.
    fn capacity() -> usize {
        MAX_BYTES / std::mem::size_of::<(u64, V)>()
    }
}

/// One run's access to a tape: the first run records it, the others replay it.
pub enum Cursor<'a, V> {
    /// Computes each value and appends it (until the tape is full).
    Record(RefCell<&'a mut Tape<V>>),
    /// Hands out the tape's values in order while the instants are the recorded ones.
    Replay { entries: &'a [(u64, V)], next: Cell<usize> },
}

impl<'a, V: Copy> Cursor<'a, V> {
    /// A cursor replaying `tape` from its start.
    pub fn replay(tape: &'a Tape<V>) -> Self {
        Self::Replay { entries: &tape.entries, next: Cell::new(0) }
    }

    /// The value at `t`: the tape's next one if it was recorded at these bits of t (the cursor
    /// moves on), else `compute()` (recorded when recording). Cost: a comparison and a copy when
    /// replayed; `compute` otherwise.
    #[inline(always)]
    pub fn get(&self, t: f64, compute: impl FnOnce() -> V) -> V {
        match self {
            Self::Replay { entries, next } => {
                let k = next.get();
                match entries.get(k) {
                    Some(&(bits, value)) if bits == t.to_bits() => {
                        next.set(k + 1);
                        value
                    }
                    _ => compute(),
                }
            }
            Self::Record(tape) => {
                let value = compute();
                let mut tape = tape.borrow_mut();
                if tape.entries.len() < Tape::<V>::capacity() {
                    tape.entries.push((t.to_bits(), value));
                }
                value
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Cursor, Tape};
    use std::cell::RefCell;

    fn square(t: f64) -> f64 {
        t * t
    }

    /// A replay gives the recorded values at the recorded instants, computes at any other (one
    /// missing, one added, one a bit off) and past the end, and stays in step afterwards.
    #[test]
    fn a_replay_computes_wherever_the_instant_is_not_the_next_recorded_one() {
        let mut tape = Tape::new(4);
        let recorder = Cursor::Record(RefCell::new(&mut tape));
        for t in [1.0, 2.0, 3.0] {
            assert_eq!(recorder.get(t, || square(t)), square(t));
        }
        // Recorded values stand out from computed ones: a replay returns whatever was recorded.
        tape.entries.iter_mut().for_each(|(_, v)| *v = -*v);
        let replay = Cursor::replay(&tape);
        let next_up = f64::from_bits(2.0f64.to_bits() + 1);
        let got: Vec<f64> =
            [1.0, 1.5, next_up, 2.0, 3.0, 4.0].iter().map(|&t| replay.get(t, || square(t))).collect();
        assert_eq!(got, [-1.0, 2.25, square(next_up), -4.0, -9.0, 16.0]);
    }

    /// A full tape records no more; its runs compute the rest.
    #[test]
    fn a_tape_stops_recording_at_its_capacity() {
        let mut tape = Tape::new(usize::MAX);
        let n = Tape::<f64>::capacity();
        let recorder = Cursor::Record(RefCell::new(&mut tape));
        for k in 0..n + 10 {
            recorder.get(k as f64, || 0.0);
        }
        assert_eq!(tape.entries.len(), n);
        assert!(tape.entries.capacity() * std::mem::size_of::<(u64, f64)>() <= 2 << 20);
    }
}
