//! Spatial relations between detection boxes, with tolerances relative to the boxes' own sizes
//! (never pixels), so one rule reads the same on a 512 px image and a 4K one. Image
//! coordinates: x grows to the right, y grows downwards; a box is `[x1, y1, x2, y2]`.
//!
//! These are the only geometric primitives the initial-state rules ([`super::geometric_init`])
//! can name; each is documented with the test that pins it down in `tests/geometry.rs`.

/// `[init.tolerance]` in a knowledge file, so the type is the knowledge schema's.
pub use crate::knowledge::init_rules::Tolerances;

/// The relations a rule may name. Binary ones read `rel(a, b)`: "a rel b".
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Relation {
    /// a rests directly on b: a's bottom meets b's top and they overlap horizontally.
    On,
    /// a is inside or over b: a's base point (bottom centre) lies within b, and a is smaller.
    In,
    /// a surrounds b's vertical axis (a disk threaded on a peg): b's centre x is within a's
    /// horizontal extent and their vertical extents meet.
    Around,
    /// The boxes intersect by more than `overlaps` of the smaller one.
    Overlaps,
    /// a is beside b, to its left: a's centre is left of b's and they barely overlap horizontally.
    LeftOf,
    RightOf,
    Wider,
    Narrower,
    /// a is held by the gripper b: `held` of a's area lies inside b's box.
    Held,
    /// Unary: no box of a's class lies under a (overlapping it horizontally, lower down).
    Lowest,
}

impl Relation {
    pub const ALL: [(&'static str, Relation); 10] = [
        ("on", Relation::On),
        ("in", Relation::In),
        ("around", Relation::Around),
        ("overlaps", Relation::Overlaps),
        ("left_of", Relation::LeftOf),
        ("right_of", Relation::RightOf),
        ("wider", Relation::Wider),
        ("narrower", Relation::Narrower),
        ("held", Relation::Held),
        ("lowest", Relation::Lowest),
    ];

    pub fn from_name(name: &str) -> Option<Relation> {
        Relation::ALL.iter().find(|(n, _)| *n == name).map(|(_, r)| *r)
    }

    pub fn name(self) -> &'static str {
        Relation::ALL.iter().find(|(_, r)| *r == self).map(|(n, _)| *n).unwrap_or("?")
    }

    pub fn arity(self) -> usize {
        if self == Relation::Lowest {
            1
        } else {
            2
        }
    }
}

/// A box with the measures the relations use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x1: f64,
    pub y1: f64,
    pub x2: f64,
    pub y2: f64,
}

impl Rect {
    /// Corners in either order are accepted; a detector may swap them.
    pub fn new(b: [f64; 4]) -> Rect {
        Rect { x1: b[0].min(b[2]), y1: b[1].min(b[3]), x2: b[0].max(b[2]), y2: b[1].max(b[3]) }
    }

    pub fn width(&self) -> f64 {
        self.x2 - self.x1
    }

    pub fn height(&self) -> f64 {
        self.y2 - self.y1
    }

    pub fn area(&self) -> f64 {
        self.width() * self.height()
    }

    pub fn cx(&self) -> f64 {
        (self.x1 + self.x2) / 2.0
    }

    pub fn cy(&self) -> f64 {
        (self.y1 + self.y2) / 2.0
    }

    /// Length of the shared x range (0 when apart).
    pub fn x_overlap(&self, o: &Rect) -> f64 {
        (self.x2.min(o.x2) - self.x1.max(o.x1)).max(0.0)
    }

    pub fn y_overlap(&self, o: &Rect) -> f64 {
        (self.y2.min(o.y2) - self.y1.max(o.y1)).max(0.0)
    }

    pub fn intersection(&self, o: &Rect) -> f64 {
        self.x_overlap(o) * self.y_overlap(o)
    }
}

/// Horizontal overlap as a fraction of the narrower box (0 for a zero-width box).
fn x_overlap_frac(a: &Rect, b: &Rect) -> f64 {
    let w = a.width().min(b.width());
    if w <= 0.0 {
        0.0
    } else {
        a.x_overlap(b) / w
    }
}

/// a is above b, overlapping it horizontally, its bottom no more than `touch` above b's top
/// and no lower than b's bottom. Perspective makes stacked disks overlap by half their height,
/// so "directly" is decided by [`on`]'s check that nothing lies between.
fn on_shape(a: &Rect, b: &Rect, t: &Tolerances) -> bool {
    let h = a.height().min(b.height());
    a.y1 < b.y1 && a.cy() < b.cy() && a.y2 >= b.y1 - t.touch * h && a.y2 <= b.y2 && x_overlap_frac(a, b) >= t.overlap
}

/// a rests directly on b: `on_shape`, and no box of `others` lies between them (above b and
/// under a, within their joint vertical span, overlapping a horizontally). A peg that spans the
/// whole tower is not between any two of its disks.
pub fn on(a: &Rect, b: &Rect, others: &[Rect], t: &Tolerances) -> bool {
    on_shape(a, b, t)
        && !others.iter().any(|c| {
            c != a
                && c != b
                && c.cy() > a.cy()
                && c.cy() < b.cy()
                && c.y1 >= a.y1
                && c.y2 <= b.y2
                && x_overlap_frac(a, c) >= t.overlap
        })
}

pub fn inside(a: &Rect, b: &Rect, t: &Tolerances) -> bool {
    let (mx, my) = (t.margin * b.width(), t.margin * b.height());
    let (px, py) = (a.cx(), a.y2);
    a.area() < b.area() && px >= b.x1 - mx && px <= b.x2 + mx && py >= b.y1 - my && py <= b.y2 + my
}

pub fn around(a: &Rect, b: &Rect) -> bool {
    a.x1 <= b.cx() && b.cx() <= a.x2 && a.y_overlap(b) > 0.0 && a.width() > b.width()
}

pub fn overlaps(a: &Rect, b: &Rect, t: &Tolerances) -> bool {
    let smaller = a.area().min(b.area());
    smaller > 0.0 && a.intersection(b) >= t.overlaps * smaller
}

pub fn left_of(a: &Rect, b: &Rect, t: &Tolerances) -> bool {
    a.cx() < b.cx() && x_overlap_frac(a, b) < t.overlap
}

/// a is wider than b by more than `same_width` of the larger width.
pub fn wider(a: &Rect, b: &Rect, t: &Tolerances) -> bool {
    a.width() - b.width() > t.same_width * a.width().max(b.width())
}

/// Neither is wider than the other by the tolerance: the boxes cannot order them.
pub fn same_width(a: &Rect, b: &Rect, t: &Tolerances) -> bool {
    !wider(a, b, t) && !wider(b, a, t)
}

pub fn held(a: &Rect, gripper: &Rect, t: &Tolerances) -> bool {
    let area = a.area();
    area > 0.0 && a.intersection(gripper) >= t.held * area
}

/// No box among `peers` lies under a: overlapping it horizontally with its bottom lower by
/// more than the `touch` tolerance of a's height.
pub fn lowest(a: &Rect, peers: &[Rect], t: &Tolerances) -> bool {
    !peers.iter().any(|p| p != a && x_overlap_frac(a, p) >= t.overlap && p.y2 > a.y2 + t.touch * a.height())
}

/// Whether the binary relation holds; `others` are all the scene's boxes (for `on`).
pub fn holds(rel: Relation, a: &Rect, b: &Rect, others: &[Rect], t: &Tolerances) -> bool {
    match rel {
        Relation::On => on(a, b, others, t),
        Relation::In => inside(a, b, t),
        Relation::Around => around(a, b),
        Relation::Overlaps => overlaps(a, b, t),
        Relation::LeftOf => left_of(a, b, t),
        Relation::RightOf => left_of(b, a, t),
        Relation::Wider => wider(a, b, t),
        Relation::Narrower => wider(b, a, t),
        Relation::Held => held(a, b, t),
        Relation::Lowest => false,
    }
}
