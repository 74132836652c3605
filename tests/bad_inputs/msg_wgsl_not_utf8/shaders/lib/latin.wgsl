#define_import_path atelier::latin

// °C
fn latin() -> f32 { return 1.0; }
