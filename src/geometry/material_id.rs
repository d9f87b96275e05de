//! `MaterialId`: the small integer a material is known by once the scene is loaded.

/// A material's index in the scene's material list (the maps' `MaterialRegistry` and the
/// geometry's per-triangle material slot count the same way).
///
/// It lives with the geometry, the lowest layer whose records carry one: a ray hit
/// (`trace::Hit`) reports its triangle's material as a `MaterialId`, and the projectors and
/// maps above read it there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MaterialId(pub u16);

impl MaterialId {
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
