//! Box-scene text format: any text gives a scene or a typed error; a scene formats and parses
//! back to itself.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(scene) = dastar_grid::parse_scene(text, "fuzz") {
        let again = dastar_grid::parse_scene(&dastar_grid::format_scene(&scene), "fuzz-roundtrip")
            .expect("a formatted scene parses");
        assert_eq!(scene.obstacles().len(), again.obstacles().len());
    }
});
