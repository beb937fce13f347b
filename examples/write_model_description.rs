//! Regenerate the committed modelDescription/modelDescription.xml from the variable table:
//! `cargo run --example write_model_description`.

fn main() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/modelDescription.xml");
    std::fs::create_dir_all(path.parent().unwrap()).expect("create modelDescription/");
    let xml = hydraulic_actuator::model_description::model_description_xml(&hydraulic_actuator::model_description::guid());
    std::fs::write(&path, xml).expect("write modelDescription.xml");
    println!("wrote {}", path.display());
}
