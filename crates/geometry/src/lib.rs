//! Plain geometry types that the reach spec, the collision checks and the environment share,
//! below all of them: an axis-aligned box ([`Aabb`]) and the paper's spherical obstacle
//! ([`Obstacle`]), which its code tests as an axis-aligned box. f64, glam.

pub use glam;
use glam::DVec3;

/// An axis-aligned box `[min, max]` (closed: points on the faces are inside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lowest corner.
    pub min: DVec3,
    /// Highest corner.
    pub max: DVec3,
}

impl Aabb {
    /// The box of `centre` with full edge lengths `size`.
    pub fn from_centre_size(centre: DVec3, size: DVec3) -> Self {
        Self {
            min: centre - size * 0.5,
            max: centre + size * 0.5,
        }
    }
    /// Whether `p` lies in the closed box (the paper's inclusive point test).
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
    /// Whether `other` lies entirely inside.
    pub fn contains_box(&self, other: &Aabb) -> bool {
        self.contains(other.min) && self.contains(other.max)
    }
    /// Whether the two closed boxes share a point.
    pub fn intersects(&self, other: &Aabb) -> bool {
        self.min.cmple(other.max).all() && other.min.cmple(self.max).all()
    }
    /// Centre.
    pub fn centre(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }
    /// Full edge lengths.
    pub fn size(&self) -> DVec3 {
        self.max - self.min
    }
    /// `p` clamped into the box.
    pub fn clamp(&self, p: DVec3) -> DVec3 {
        p.clamp(self.min, self.max)
    }
    /// Distance from `p` to the box (0 inside).
    pub fn distance_to(&self, p: DVec3) -> f64 {
        (p - self.clamp(p)).length()
    }
}

/// A static obstacle: a sphere, tested as an axis-aligned box (as the paper's code tests it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre of the sphere (and of its box).
    pub centre: DVec3,
    /// Sphere radius.
    pub radius: f64,
    /// Full edge lengths of the box the paper's code tests (2r plus PyBullet's 2 mm margin per
    /// side, as it measured them).
    pub aabb_size: DVec3,
}

impl Obstacle {
    /// The physics engine's collision margin per side that the paper's boxes include (m).
    pub const MARGIN: f64 = 0.002;

    /// A sphere of `radius` at `centre` with the paper's test box (`2r + 2·MARGIN` per axis).
    pub fn sphere(centre: DVec3, radius: f64) -> Self {
        Self {
            centre,
            radius,
            aabb_size: DVec3::splat(2.0 * (radius + Self::MARGIN)),
        }
    }
    /// The obstacle's test box.
    pub fn aabb(&self) -> Aabb {
        Aabb::from_centre_size(self.centre, self.aabb_size)
    }
    /// The same obstacle moved to `centre`.
    pub fn at(&self, centre: DVec3) -> Self {
        Self { centre, ..*self }
    }
    /// Whether centre, radius and box are finite and the sizes positive.
    pub fn is_valid(&self) -> bool {
        self.centre.is_finite()
            && self.radius.is_finite()
            && self.radius > 0.0
            && self.aabb_size.is_finite()
            && self.aabb_size.cmpgt(DVec3::ZERO).all()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn boxes_are_closed() {
        let b = Aabb {
            min: DVec3::ZERO,
            max: DVec3::ONE,
        };
        assert!(b.contains(DVec3::ONE) && b.contains(DVec3::ZERO));
        assert!(!b.contains(DVec3::new(1.0 + 1e-12, 0.5, 0.5)));
        let touching = Aabb {
            min: DVec3::new(1.0, 0.0, 0.0),
            max: DVec3::new(2.0, 1.0, 1.0),
        };
        assert!(b.intersects(&touching) && touching.intersects(&b));
        let apart = Aabb {
            min: DVec3::new(1.5, 0.0, 0.0),
            max: DVec3::new(2.0, 1.0, 1.0),
        };
        assert!(!b.intersects(&apart));
        assert_eq!(b.distance_to(DVec3::new(0.5, 0.5, 0.5)), 0.0);
        assert!((b.distance_to(DVec3::new(4.0, 0.5, 0.5)) - 3.0).abs() < 1e-15);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_sphere_gets_the_papers_test_box() {
        let o = Obstacle::sphere(DVec3::new(0.3, 0.0, 0.2), 0.015);
        assert!((o.aabb_size.x - 0.034).abs() < 1e-15);
        assert_eq!(o.aabb().centre(), o.centre);
        assert!(o.is_valid());
        assert!(!Obstacle::sphere(DVec3::ZERO, -1.0).is_valid());
        assert!(!Obstacle::sphere(DVec3::NAN, 0.1).is_valid());
        assert_eq!(o.at(DVec3::ONE).radius, o.radius);
    }
}
