//! One ray's sample intervals (the rules of [`crate::render`]): a
//! [`Sampler`] cuts a span into the settings' `samples` equal intervals
//! and searches, in order and each once, those that a 16-tree leaf or a
//! screen-space leaf tile chooses ([`Choice`]; the whole span, for plain
//! sampling), by the settings' root rule ([`super::roots`]).
//!
//! In: the span's ends, F along the ray ([`RayField`]), the t-ranges to
//! search and the nearest hit so far. Out: the first root, or (for a
//! caller that refines many rays side by side, [`Sampler::search`]) the
//! first sampled sign change's bracket. What holds:
//! which intervals a t-range chooses depends only on the span and the
//! t-range, so searching extra ones in order never changes which root
//! comes first; F at an interval's start is shared with the interval
//! before when that was evaluated.

use std::ops::{ControlFlow, Range};

use super::prepared::Prepared;
use super::roots::{certified_root, sign_change, RayField, Refinement};
use super::rules::INTERVAL_GUARD;
use crate::ir::Roots;

/// Which sample intervals a t-range [t0, t1] chooses, each widened by
/// [`INTERVAL_GUARD`] of an interval against rounding.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Choice {
    /// Those that overlap it: the rule of the 16-tree's leaves (see
    /// [`crate::render`]) and of plain sampling (the whole span).
    Overlapping,
    /// Those that start in it: the screen-space tiles' rule, whose
    /// t-ranges partition the span, so that each interval belongs to one
    /// leaf (or two, within the guard), and a leaf's box need reach only
    /// one interval past its end ([`super::tiles`]).
    Starting,
}

/// How a search of a leaf's intervals ended ([`Sampler::search`]).
pub enum Found {
    /// The first root before the limit, or `None` once the intervals
    /// reach it.
    Root(Option<f64>),
    /// A sampled sign change: its bracket, to refine.
    Bracket(Refinement),
}

/// The sample intervals of one ray's span (see [`crate::render`]) and how
/// far they have been evaluated.
pub struct Sampler<'a> {
    prepared: &'a Prepared,
    choice: Choice,
    enter: f64,
    step: f64,
    samples: usize,
    /// The first interval not yet evaluated.
    next: usize,
    /// The last sample evaluated, by index, and F there.
    last: Option<(usize, f64)>,
}

impl<'a> Sampler<'a> {
    pub fn new(prepared: &'a Prepared, choice: Choice, enter: f64, exit: f64) -> Sampler<'a> {
        let samples = prepared.settings.samples as usize;
        Sampler {
            prepared,
            choice,
            enter,
            step: (exit - enter) / samples as f64,
            samples,
            next: 0,
            last: None,
        }
    }

    /// The ray parameter of sample k.
    pub fn sample_t(&self, k: usize) -> f64 {
        self.enter + k as f64 * self.step
    }

    /// The length of one sample interval.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The last sample's ray parameter: no evaluation is further along.
    pub fn last_t(&self) -> f64 {
        self.sample_t(self.samples)
    }

    /// The intervals not yet searched that [`Sampler::leaf`] over [t0, t1]
    /// would search, before any limit: those that the [`Choice`] picks
    /// for [t0, t1] widened by [`INTERVAL_GUARD`] (searching extra
    /// intervals in order never changes which root comes first).
    fn intervals(&self, t0: f64, t1: f64) -> Range<usize> {
        let index = |t: f64| (t - self.enter) / self.step;
        let (first, end) = match self.choice {
            // k + 1 > index(t0) and k < index(t1), widened.
            Choice::Overlapping => (
                (index(t0) - INTERVAL_GUARD).floor(),
                (index(t1) + INTERVAL_GUARD).floor() + 1.0,
            ),
            // index(t0) <= k < index(t1), widened.
            Choice::Starting => (
                (index(t0) - INTERVAL_GUARD).ceil(),
                (index(t1) + INTERVAL_GUARD).ceil(),
            ),
        };
        let samples = self.samples as f64;
        (first.clamp(0.0, samples) as usize).max(self.next)..end.clamp(0.0, samples) as usize
    }

    /// The samples whose F a sampled search of [`Sampler::leaf`] over
    /// [t0, t1] reads at its intervals' ends, but the one it already has,
    /// up to the first interval starting at or beyond `limit`.
    pub fn ends_to_read(&self, t0: f64, t1: f64, limit: f64) -> Range<usize> {
        let intervals = self.intervals(t0, t1);
        let end = intervals
            .clone()
            .find(|&k| self.sample_t(k) >= limit)
            .unwrap_or(intervals.end);
        if intervals.start >= end {
            return 0..0;
        }
        let first = match self.last {
            Some((at, _)) if at == intervals.start => at + 1,
            _ => intervals.start,
        };
        first..end + 1
    }

    /// Searches, in order, the intervals not yet searched that overlap a
    /// leaf's t-range [t0, t1], by the settings' root rule. Breaks with the
    /// first root, or with `None` once the intervals reach `limit`.
    pub fn leaf(
        &mut self,
        f: &mut impl RayField,
        t0: f64,
        t1: f64,
        limit: f64,
    ) -> ControlFlow<Option<f64>> {
        let ControlFlow::Break(found) = self.search(f, t0, t1, limit) else {
            return ControlFlow::Continue(());
        };
        ControlFlow::Break(match found {
            Found::Root(root) => root,
            Found::Bracket(bracket) => {
                let root = bracket.run(|t| f.value(t));
                (root < limit).then_some(root)
            }
        })
    }

    /// [`Sampler::leaf`], but a sampled sign change breaks with its
    /// bracket unrefined, so that a caller can refine many rays' brackets
    /// side by side; its root counts where it lies before `limit`.
    pub fn search(
        &mut self,
        f: &mut impl RayField,
        t0: f64,
        t1: f64,
        limit: f64,
    ) -> ControlFlow<Found> {
        let settings = &self.prepared.settings;
        for k in self.intervals(t0, t1) {
            let t_a = self.sample_t(k);
            if t_a >= limit {
                return ControlFlow::Break(Found::Root(None));
            }
            let t_b = self.sample_t(k + 1);
            let tolerance = || self.prepared.view.root_tolerance(t_a);
            match settings.roots {
                Roots::Sampled => {
                    let (a, b) = self.ends(f, k);
                    if sign_change(a.1, b.1) {
                        let bracket = Refinement::new(a, b, settings.bisection, tolerance());
                        return ControlFlow::Break(Found::Bracket(bracket));
                    }
                }
                Roots::Certified if f.may_vanish(t_a, t_b) => {
                    let (a, b) = self.ends(f, k);
                    let root = certified_root(f, a, b, settings.bisection, tolerance(), limit);
                    if let Some(root) = root {
                        return ControlFlow::Break(Found::Root((root < limit).then_some(root)));
                    }
                }
                Roots::Certified => {}
            }
            self.next = k + 1;
        }
        ControlFlow::Continue(())
    }

    /// Interval k's ends and F there, sharing F at its start with the
    /// interval before when that was evaluated.
    fn ends(&mut self, f: &mut impl RayField, k: usize) -> ((f64, f64), (f64, f64)) {
        let (t_a, t_b) = (self.sample_t(k), self.sample_t(k + 1));
        let f_a = match self.last {
            Some((at, value)) if at == k => value,
            _ => f.value(t_a),
        };
        let f_b = f.value(t_b);
        self.last = Some((k + 1, f_b));
        ((t_a, f_a), (t_b, f_b))
    }
}
