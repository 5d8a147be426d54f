symdyn_codegen::include_model!("tests/ui/models/not-utf8.sdm");

fn main() {}
