//! ENVI formats: headers, image cubes (write and read), spectral libraries (`.sli`), and ENVI
//! images as map rasters.

mod cube;
mod header;
mod interleave;
mod part_writer;
mod reader;
mod sli;
mod transpose;

pub use cube::{CubeWriter, header_path_for};
pub use header::{DataType, EnviHeader, Interleave};
pub use interleave::{BlockLayout, Part, PutPart, Sample, encode_parts_par, encode_pixels};
pub(crate) use reader::check_data_size;
pub use reader::{EnviImage, EnviLineReader, locate_envi_files, read_envi_image, read_envi_raster};
pub use sli::{read_sli, write_sli, write_sli_blocks};
