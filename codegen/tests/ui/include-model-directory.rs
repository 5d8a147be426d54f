symdyn_codegen::include_model!("tests/ui/models");

fn main() {}
