#define_import_path atelier::dup

fn dup_a() -> f32 { return 1.0; }
