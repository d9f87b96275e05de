mod docs_example;
mod scene_file;
mod sensor;
