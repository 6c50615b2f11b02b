//! Roots along a ray: refining a bracketed sign change (false position
//! with the Anderson-Björck rule, guarded by halvings) and the certified search of one sample
//! interval (interval arithmetic, halving what it cannot decide). The rules
//! are those of [`crate::render`]; raycast.wgsl follows them in f32.
//!
//! In: F along the ray as a [`RayField`] (values at ray parameters, and
//! "may F vanish between these two?"), a bracket or an interval, and the
//! settings' step cap and tolerance. Out: a ray parameter. A
//! [`Refinement`] takes [`refine`]'s steps one probe at a time, so that a
//! caller can refine many rays' brackets side by side.
//!
//! What holds: every answer reads only its bracket or interval, the cap
//! and the tolerance, never the tree, so every tree depth finds the same
//! root; a certified search discards a part of the ray only where F's
//! enclosure excludes 0, so it never misses a root.

/// F along one ray, in the surface's coordinates.
pub trait RayField {
    /// F at the ray parameter `t`.
    fn value(&mut self, t: f64) -> f64;
    /// Whether F's interval enclosure over the ray's points from `t0` to
    /// `t1` may contain 0 (a NaN enclosure may; an empty one, F undefined
    /// on all of them, may not).
    fn may_vanish(&mut self, t0: f64, t1: f64) -> bool;
}

/// Whether F changes sign between two samples; NaN never does.
pub fn sign_change(a: f64, b: f64) -> bool {
    (a <= 0.0 && b > 0.0) || (a > 0.0 && b <= 0.0)
}

/// Which end of a bracket the last chord step moved.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Moved {
    Neither,
    Lo,
    Hi,
}

/// Refines a bracket `[lo, hi]` of a sign change, with F(lo) = `f_lo` and
/// F(hi) = `f_hi`, by at most `steps` evaluations of F, stopping once
/// `hi - lo <= tolerance` (checked before each step). Returns the final
/// bracket's midpoint, or a point where F is exactly 0.
///
/// Each step evaluates F at the false-position point (where the chord
/// between the ends crosses 0), kept at least `tolerance / 2` inside the
/// bracket so that a converged estimate also closes the bracket, and
/// keeps the part whose ends differ in sign, as halving did. Two rules
/// make it fast on every bracket: when the same end moves twice in a row,
/// the other end's F value is scaled down for the next chord (the
/// Anderson-Björck rule, by `1 - F(new) / F(old)`, or by 1/2 where that is
/// not positive), so the chord swings past the root and moves that end
/// too; and a bracket not at most half as long as three steps before is
/// halved instead, so no bracket shrinks slower than one halving in four
/// steps. A chord outside the open bracket (a NaN or infinite F at an
/// end, or an end where F is 0) is a halving too. A cubic's root to
/// 1e-12 takes at most 12 steps where halving takes 40 (the tests below);
/// the tiger's roots take three or four where halving took nine
/// (docs/performance.md).
pub fn refine(
    f: impl FnMut(f64) -> f64,
    lo: (f64, f64),
    hi: (f64, f64),
    steps: u32,
    tolerance: f64,
) -> f64 {
    Refinement::new(lo, hi, steps, tolerance).run(f)
}

/// What a [`Refinement`] wants next.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Step {
    /// F at this ray parameter, for [`Refinement::feed`].
    Probe(f64),
    /// The refined root.
    Root(f64),
}

/// [`refine`]'s steps one evaluation at a time, so that the brackets of
/// many rays can be refined side by side with F evaluated for all of them
/// at once (the screen-space tiles' leaves, `src/render/tiles.rs`): fed
/// F at each probe, it takes the very steps [`refine`] takes.
#[derive(Copy, Clone, Debug)]
pub struct Refinement {
    lo: (f64, f64),
    hi: (f64, f64),
    lo_inside: bool,
    moved: Moved,
    /// The bracket's length one, two and three steps ago.
    lengths: [f64; 3],
    steps_left: u32,
    tolerance: f64,
    /// The probe in hand and whether it halves the bracket.
    probe: Option<(f64, bool)>,
    /// A probe where F is exactly 0.
    zero: Option<f64>,
}

impl Refinement {
    pub fn new(lo: (f64, f64), hi: (f64, f64), steps: u32, tolerance: f64) -> Refinement {
        Refinement {
            lo,
            hi,
            lo_inside: lo.1 <= 0.0,
            moved: Moved::Neither,
            lengths: [f64::INFINITY; 3],
            steps_left: steps,
            tolerance,
            probe: None,
            zero: None,
        }
    }

    /// The root, with F evaluated by `f` at each probe.
    pub fn run(mut self, mut f: impl FnMut(f64) -> f64) -> f64 {
        loop {
            match self.step() {
                Step::Probe(t) => self.feed(f(t)),
                Step::Root(t) => return t,
            }
        }
    }

    /// The next probe, or the root once the bracket is refined.
    pub fn step(&mut self) -> Step {
        let ((lo, f_lo), (hi, f_hi)) = (self.lo, self.hi);
        if let Some(t) = self.zero {
            return Step::Root(t);
        }
        let length = hi - lo;
        if self.steps_left == 0 || length <= self.tolerance {
            return Step::Root(0.5 * (lo + hi));
        }
        self.steps_left -= 1;
        let chord = lo - f_lo * length / (f_hi - f_lo);
        let halve = length > 0.5 * self.lengths[2] || !(lo < chord && chord < hi);
        let t = if halve {
            0.5 * (lo + hi)
        } else {
            // Not `clamp`, which panics where rounding crosses the bounds.
            let margin = 0.5 * self.tolerance;
            chord.max(lo + margin).min(hi - margin)
        };
        self.lengths = [length, self.lengths[0], self.lengths[1]];
        self.probe = Some((t, halve));
        Step::Probe(t)
    }

    /// F at the probe that [`Refinement::step`] gave last.
    pub fn feed(&mut self, value: f64) {
        let (t, halve) = self.probe.take().expect("a probe to feed");
        if value == 0.0 {
            self.zero = Some(t);
            return;
        }
        if (value <= 0.0) == self.lo_inside {
            if self.moved == Moved::Lo {
                self.hi.1 *= scale(value, self.lo.1);
            }
            self.lo = (t, value);
            self.moved = if halve { Moved::Neither } else { Moved::Lo };
        } else {
            if self.moved == Moved::Hi {
                self.lo.1 *= scale(value, self.hi.1);
            }
            self.hi = (t, value);
            self.moved = if halve { Moved::Neither } else { Moved::Hi };
        }
    }
}

/// The Anderson-Björck factor for the end kept twice, from F at the moved
/// end's new and old places.
fn scale(new: f64, old: f64) -> f64 {
    let m = 1.0 - new / old;
    if m > 0.0 {
        m
    } else {
        0.5
    }
}

/// The most halvings of one certified interval: 2^-40 of a sample
/// interval is below every tolerance a picture can need, and it bounds the
/// search where the tolerance is 0 (a perspective ray at t = 0).
pub const MAX_SPLITS: u32 = 40;

/// The most parts one certified interval may search: where enclosures
/// hold 0 at many places F never reaches (F = sin(1000 t)^2 + 1e-20,
/// say), the search could otherwise take millions of steps on one ray.
/// The part in hand when the budget runs out counts as a hit, so a ray is
/// never wrongly empty; a regular root or a tangency needs about two
/// parts per halving, 2 * log2(interval / tolerance), some 30.
pub const MAX_PARTS: u32 = 128;

/// One part of a certified interval: its ends, F there, and its halvings.
#[derive(Copy, Clone)]
struct Part {
    a: (f64, f64),
    b: (f64, f64),
    splits: u32,
}

/// The first root in the sample interval from `a` to `b` (each a ray
/// parameter and F there), whose enclosure may contain 0, by the certified
/// rule: a part whose ends differ in sign is refined ([`refine`]); a part
/// no longer than `tolerance` (or halved [`MAX_SPLITS`] times) is a hit at
/// its midpoint, since F may vanish there and no sample can tell (a
/// tangency, or a part thinner than the tolerance: never a miss, perhaps a
/// false hit); any other part is halved, and each half whose enclosure may
/// contain 0 is searched, the nearer first; the [`MAX_PARTS`]-th part
/// searched is a hit whatever it holds. `None`: F has no root there, or
/// the search passed `limit` (a root at or past it may still come back,
/// for the caller to drop).
pub fn certified_root(
    field: &mut impl RayField,
    a: (f64, f64),
    b: (f64, f64),
    steps: u32,
    tolerance: f64,
    limit: f64,
) -> Option<f64> {
    let mut stack = [Part { a, b, splits: 0 }; MAX_SPLITS as usize + 1];
    let mut len = 1;
    let mut searched = 0;
    while len > 0 {
        len -= 1;
        searched += 1;
        let Part { a, b, splits } = stack[len];
        if a.0 >= limit {
            return None;
        }
        if sign_change(a.1, b.1) {
            return Some(refine(|t| field.value(t), a, b, steps, tolerance));
        }
        let mid = 0.5 * (a.0 + b.0);
        let undecided = b.0 - a.0 <= tolerance || splits == MAX_SPLITS || searched == MAX_PARTS;
        if undecided || mid <= a.0 || mid >= b.0 {
            return Some(mid);
        }
        let (near, far) = (field.may_vanish(a.0, mid), field.may_vanish(mid, b.0));
        if !(near || far) {
            continue;
        }
        let m = (mid, field.value(mid));
        // The far half goes below the near one: the stack pops the near first.
        for (wanted, part) in [(far, (m, b)), (near, (a, m))] {
            if wanted {
                stack[len] = Part {
                    a: part.0,
                    b: part.1,
                    splits: splits + 1,
                };
                len += 1;
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// F(t) along a ray with an exact enclosure from a list of roots'
    /// neighbourhoods: enough to drive the search.
    struct Along<F: FnMut(f64) -> f64> {
        f: F,
        /// The parts of the ray where F may vanish.
        zeros: Vec<(f64, f64)>,
        values: u32,
    }

    impl<F: FnMut(f64) -> f64> RayField for Along<F> {
        fn value(&mut self, t: f64) -> f64 {
            self.values += 1;
            (self.f)(t)
        }
        fn may_vanish(&mut self, t0: f64, t1: f64) -> bool {
            self.zeros.iter().any(|&(lo, hi)| t0 <= hi && lo <= t1)
        }
    }

    #[test]
    fn refinement_converges_faster_than_halving_and_stops_at_the_tolerance() {
        let f = |t: f64| t * t * t + t - 0.5;
        let mut evaluations = 0;
        let root = refine(
            |t| {
                evaluations += 1;
                f(t)
            },
            (0.0, f(0.0)),
            (1.0, f(1.0)),
            64,
            1e-12,
        );
        assert!(f(root).abs() < 1e-11, "F({root}) = {}", f(root));
        // Halving would need 40 steps for a bracket of 1e-12.
        assert!(evaluations <= 12, "{evaluations} evaluations");
        let coarse = refine(|t| t - 0.3, (0.0, -0.3), (1.0, 0.7), 64, 1.0 / 64.0);
        assert!((coarse - 0.3).abs() <= 1.0 / 128.0);
    }

    #[test]
    fn refinement_counts_its_steps_and_survives_infinite_and_nan_ends() {
        let mut evaluations = 0;
        refine(
            |t| {
                evaluations += 1;
                t * t - 0.09
            },
            (0.0, -0.09),
            (1.0, 0.91),
            3,
            0.0,
        );
        assert_eq!(evaluations, 3);
        // 1 / (0.3 - t): infinite at neither end, a pole inside; halvings
        // still keep a sign change and end at the pole.
        let pole = refine(
            |t| 1.0 / (0.3 - t),
            (0.0, 1.0 / 0.3),
            (1.0, -1.0 / 0.7),
            60,
            1e-9,
        );
        assert!((pole - 0.3).abs() < 1e-8);
        let infinite = refine(|t| t - 0.3, (0.0, -0.3), (1.0, f64::INFINITY), 60, 1e-9);
        assert!((infinite - 0.3).abs() < 1e-8);
        assert!(!sign_change(f64::NAN, 1.0) && sign_change(-1.0, 0.5));
    }

    #[test]
    fn certified_search_finds_a_part_thinner_than_any_sample() {
        // Positive except on (0.4, 0.4 + 1e-7): the ends never see it.
        let f = |t: f64| if t > 0.4 && t < 0.4 + 1e-7 { -1.0 } else { 1.0 };
        let mut along = Along {
            f,
            zeros: vec![(0.4, 0.4 + 1e-7)],
            values: 0,
        };
        let root = certified_root(&mut along, (0.0, 1.0), (1.0, 1.0), 20, 1e-9, 2.0).unwrap();
        assert!((0.4 - 1e-9..=0.4 + 1e-7 + 1e-9).contains(&root), "{root}");
        // Only the halves that may hold it are evaluated.
        assert!(along.values < 2 * 40, "{} evaluations", along.values);
    }

    #[test]
    fn certified_search_takes_the_nearer_root_and_respects_the_limit() {
        // Two thin negative bands: the nearer is found.
        let bands = [(0.3, 0.3 + 1e-6), (0.7, 0.7 + 1e-6)];
        let mut along = Along {
            f: |t: f64| {
                let inside = bands.iter().any(|&(lo, hi)| t > lo && t < hi);
                if inside {
                    -1.0
                } else {
                    1.0
                }
            },
            zeros: bands.to_vec(),
            values: 0,
        };
        let root = certified_root(&mut along, (0.0, 1.0), (1.0, 1.0), 20, 1e-9, 2.0).unwrap();
        assert!((0.3 - 1e-9..=0.3 + 1e-6 + 1e-9).contains(&root), "{root}");
        // A tangency: F >= 0 touching 0 at 0.5 is a hit at the tolerance.
        let mut touching = Along {
            f: |t: f64| (t - 0.5) * (t - 0.5),
            zeros: vec![(0.5, 0.5)],
            values: 0,
        };
        let t = certified_root(&mut touching, (0.0, 0.25), (1.0, 0.25), 60, 1e-6, 2.0).unwrap();
        assert!((t - 0.5).abs() <= 1e-6);
        // Past the limit the search stops early, or the caller drops it.
        let beyond = certified_root(&mut touching, (0.0, 0.25), (1.0, 0.25), 60, 1e-6, 0.45);
        assert!(beyond.is_none_or(|t| t >= 0.45));
        // Nothing may vanish: nothing is evaluated.
        let mut nowhere = Along {
            f: |_| 1.0,
            zeros: vec![],
            values: 0,
        };
        assert_eq!(
            certified_root(&mut nowhere, (0.0, 1.0), (1.0, 1.0), 60, 1e-6, 2.0),
            None
        );
        assert_eq!(nowhere.values, 0);
    }

    #[test]
    fn certified_search_is_bounded_where_enclosures_are_loose_everywhere() {
        // Enclosures that always hold 0, F that never does: the budget
        // ends the search with a hit.
        let mut loose = Along {
            f: |_| 1.0,
            zeros: vec![(f64::NEG_INFINITY, f64::INFINITY)],
            values: 0,
        };
        let hit = certified_root(&mut loose, (0.0, 1.0), (1.0, 1.0), 60, 0.0, 2.0);
        assert!(hit.is_some());
        assert!(loose.values <= MAX_PARTS);
    }
}
