//! The complete example of docs/scene-format.md loads, from the repository root, into what its
//! comments say.

use std::path::Path;

use mottle::geometry::ObjectKind;
use mottle::scene::Scene;

#[test]
fn the_documented_example_loads() {
    let doc = std::fs::read_to_string("docs/scene-format.md").unwrap();
    let start = doc.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let text = &doc[start..start + doc[start..].find("```").unwrap()];
    let s = Scene::from_text(text, Path::new("scene.toml")).unwrap();
    // No warnings: the UV sphere's mesh has no zero-area triangles (data/SOURCES.md).
    assert_eq!(s.warnings, Vec::<String>::new());
    // 0.45..=2.40 µm every 10 nm, 12 nm Gaussian bands.
    assert_eq!(s.sensor.n_bands(), 196);
    assert!((s.sensor.wavelengths().last() - 2.40).abs() < 1e-12);
    assert!(
        s.sensor
            .fwhm()
            .unwrap()
            .iter()
            .all(|&f| (f - 0.012).abs() < 1e-12)
    );
    let sand = &s.materials[0];
    // Kept at the curve file's own resolution (180 earthlib bands); the sensor comes last.
    assert_eq!(sand.curves.as_ref().unwrap().n_bands(), 180);
    assert_eq!(sand.expand.unwrap().count, 100);
    assert_eq!(sand.expand.unwrap().seed, 7);
    assert_eq!(s.materials[1].maps, vec![0]);
    let g = s.geometry();
    assert_eq!(g.objects()[0].kind, ObjectKind::Heightfield);
    assert_eq!(g.objects()[0].n_triangles, 2 * 255 * 255);
    assert_eq!(g.objects()[1].name, "ball");
    // The ball: radius 10 m around (128, 128, 20).
    let b = &g.objects()[1];
    let v = g.vertices(b.first_triangle)[0];
    let r = (v - glam::DVec3::new(128.0, 128.0, 20.0)).length();
    assert!((r - 10.0).abs() < 0.01, "{r}");
    assert_eq!(s.camera.width(), 512);
    assert_eq!(s.camera.rays_per_pixel(), 4);
    assert!(s.illumination.is_some());
    // The camera looks at the terrain: the centre ray hits it (or the ball on it).
    let hit = s.tracer.closest_hit(&s.camera.ray(256, 256, 0)).unwrap();
    assert_eq!(hit.object, 1, "the ball sits under the image centre");
}
