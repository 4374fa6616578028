//! The support polygon of the active contacts and the signed margin of a point to it.

use nalgebra::{Vector2, Vector3};

/// Largest number of polygon vertices kept (corner points of the contacts).
pub const MAX_VERTICES: usize = 32;

/// A convex polygon in the ground plane, counter-clockwise, stored inline.
#[derive(Debug, Clone, Copy)]
pub struct SupportPolygon {
    vertices: [Vector2<f64>; MAX_VERTICES],
    len: usize,
}

fn cross(o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

impl SupportPolygon {
    /// The convex hull of the points' horizontal projections (Andrew's monotone chain, 1979).
    /// Allocates nothing; points beyond [`MAX_VERTICES`] are ignored.
    pub fn hull(points: &[Vector3<f64>]) -> SupportPolygon {
        let mut sorted = [Vector2::zeros(); MAX_VERTICES];
        let n = points.len().min(MAX_VERTICES - 1);
        for (s, p) in sorted.iter_mut().zip(points) {
            *s = Vector2::new(p.x, p.y);
        }
        let sorted = &mut sorted[..n];
        sorted.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        let mut hull = [Vector2::zeros(); MAX_VERTICES];
        let mut k = 0;
        for p in sorted.iter() {
            while k >= 2 && cross(&hull[k - 2], &hull[k - 1], p) <= 0.0 {
                k -= 1;
            }
            hull[k] = *p;
            k += 1;
        }
        let lower = k + 1;
        for p in sorted.iter().rev().skip(1) {
            while k >= lower && cross(&hull[k - 2], &hull[k - 1], p) <= 0.0 {
                k -= 1;
            }
            hull[k] = *p;
            k += 1;
        }
        SupportPolygon {
            vertices: hull,
            len: if n < 3 { n } else { k - 1 },
        }
    }

    /// The signed distance of `p` (horizontal projection) to the polygon's boundary: positive
    /// inside, negative outside (m). `-inf` for an empty polygon.
    pub fn margin(&self, p: &Vector3<f64>) -> f64 {
        if self.len < 3 {
            return f64::NEG_INFINITY;
        }
        let p = Vector2::new(p.x, p.y);
        let mut inside = f64::INFINITY;
        let mut outside: f64 = 0.0;
        let mut is_inside = true;
        for i in 0..self.len {
            let a = self.vertices[i];
            let b = self.vertices[(i + 1) % self.len];
            let edge = b - a;
            let length = edge.norm();
            if length == 0.0 {
                continue;
            }
            let signed = cross(&a, &b, &p) / length;
            inside = inside.min(signed);
            if signed < 0.0 {
                is_inside = false;
            }
            let u = ((p - a).dot(&edge) / (length * length)).clamp(0.0, 1.0);
            let d = (a + edge * u - p).norm();
            outside = if i == 0 { d } else { outside.min(d) };
        }
        if is_inside {
            inside
        } else {
            -outside
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_margin_is_distance_to_nearest_edge() {
        let square = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.5, 0.5, 0.0),
        ];
        let polygon = SupportPolygon::hull(&square);
        assert!((polygon.margin(&Vector3::new(0.5, 0.5, 0.0)) - 0.5).abs() < 1e-12);
        assert!((polygon.margin(&Vector3::new(0.9, 0.5, 0.0)) - 0.1).abs() < 1e-12);
        assert!((polygon.margin(&Vector3::new(2.0, 0.5, 0.0)) + 1.0).abs() < 1e-12);
        assert!((polygon.margin(&Vector3::new(2.0, 2.0, 0.0)) + 2f64.sqrt()).abs() < 1e-12);
    }
}
