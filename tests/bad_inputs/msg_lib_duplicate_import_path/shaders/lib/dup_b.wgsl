#define_import_path atelier::dup

fn dup_b() -> f32 { return 2.0; }
