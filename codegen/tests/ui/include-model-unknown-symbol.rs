symdyn_codegen::include_model!("tests/ui/models/unknown-symbol.sdm");

fn main() {}
