//! Placing labels and the legend where they overlap least with what is already drawn.

/// A pixel rectangle, for keeping labels off each other, the markers and the legend.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rect {
    pub(super) x0: i32,
    pub(super) y0: i32,
    pub(super) x1: i32,
    pub(super) y1: i32,
}

impl Rect {
    pub(super) fn at(x: i32, y: i32, (w, h): (u32, u32)) -> Self {
        Rect { x0: x, y0: y, x1: x + w as i32, y1: y + h as i32 }
    }
    pub(super) fn around((x, y): (i32, i32), r: i32) -> Self {
        Rect { x0: x - r, y0: y - r, x1: x + r, y1: y + r }
    }
    fn overlap(&self, o: &Rect) -> i64 {
        let w = (self.x1.min(o.x1) - self.x0.max(o.x0)).max(0);
        let h = (self.y1.min(o.y1) - self.y0.max(o.y0)).max(0);
        i64::from(w) * i64::from(h)
    }
    fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.y0 >= o.y0 && self.x1 <= o.x1 && self.y1 <= o.y1
    }
}

/// Of `candidates`, the one overlapping `taken` least (by area times each obstacle's weight),
/// preferring those inside `bounds` and, among equals, the earlier.
pub(super) fn least_crowded(candidates: &[Rect], taken: &[(Rect, i64)], bounds: &Rect) -> Rect {
    let cost = |c: &Rect| {
        let outside = if c.inside(bounds) { 0 } else { i64::MAX / 2 };
        outside + taken.iter().map(|(t, weight)| c.overlap(t) * weight).sum::<i64>()
    };
    *candidates.iter().min_by_key(|c| cost(c)).expect("at least one candidate")
}
