//! Counts of the surface walk for a dense mesh: the stages that smooth over the mesh graph
//! or average over nearest neighbours count in vertices (smoothing passes, neighbours per
//! vertex), so on a finer triangulation of the same surface they reach a smaller share of
//! it: a pass of one-ring averaging spreads a value by about one edge, `k` nearest
//! neighbours cover an area of about `k` vertices. Subdivided once, a mesh has four times the
//! vertices and half the edge length, and 30 passes and 20 neighbours reach half as far.
//!
//! Above [`DENSE_VERTICES`] vertices, the counts grow with the vertex count (passes as
//! the squared reach, neighbours as the area they cover, both as the vertex count), so that
//! they reach the same share of the shape as on a mesh of [`DENSE_VERTICES`] vertices, up
//! to [`MAX_DENSITY_FACTOR`] times their value. Below it they are the counts the method was
//! fitted with (the PSB development models have 1,343 to 25,491 vertices, median 10,556; a
//! coarse mesh is refined up to [`super::refine::MIN_VERTICES`] first).

/// Vertices above which the walk's counts grow with the vertex count: above the densest PSB
/// development model (25,491 vertices), so that the counts the method was fitted with are
/// those of every model it was fitted on.
pub const DENSE_VERTICES: usize = 25_600;

/// The largest factor on the counts (a mesh of `4 × DENSE_VERTICES` vertices and more): a
/// bound on the time and memory they cost on very dense meshes.
pub const MAX_DENSITY_FACTOR: f32 = 4.0;

/// `count` for a mesh of `vertices` vertices: `count × vertices / DENSE_VERTICES`, within
/// `[count, MAX_DENSITY_FACTOR × count]`, rounded.
///
/// # Examples
/// ```
/// use junctura::mesh::resolution::{walk_count, DENSE_VERTICES};
/// assert_eq!(walk_count(30, 20_000), 30);
/// assert_eq!(walk_count(30, 2 * DENSE_VERTICES), 60);
/// assert_eq!(walk_count(20, 100 * DENSE_VERTICES), 80);
/// ```
pub fn walk_count(count: usize, vertices: usize) -> usize {
    let factor = (vertices as f32 / DENSE_VERTICES as f32).clamp(1.0, MAX_DENSITY_FACTOR);
    (count as f32 * factor).round() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_grow_with_the_vertices_above_the_dense_threshold_only() {
        assert_eq!(walk_count(20, 0), 20);
        assert_eq!(walk_count(20, DENSE_VERTICES), 20);
        assert_eq!(walk_count(20, DENSE_VERTICES * 3 / 2), 30);
        assert_eq!(walk_count(30, 4 * DENSE_VERTICES), 120);
        assert_eq!(walk_count(30, 40 * DENSE_VERTICES), 120);
        assert_eq!(walk_count(0, 40 * DENSE_VERTICES), 0);
    }
}
