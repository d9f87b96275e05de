//! Ray tracing: the bounding-volume hierarchy over the scene triangles and closest-hit queries.
