//! OBJ meshes as the scene loader uses them: `parse_obj`, the mesh placed as an object, the BVH
//! built, and a few rays whose closest hit must equal a brute-force loop over every triangle.
//! The checks live in `fuzz/checks.rs`, shared with `tests/it/cli/fuzz_regressions.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
mod checks;

fuzz_target!(|data: &[u8]| {
    let _ = checks::obj_mesh(data);
});
