symdyn_codegen::include_model!("tests/ui/models/unknown-symbol.sdm", scalar = f16);

fn main() {}
