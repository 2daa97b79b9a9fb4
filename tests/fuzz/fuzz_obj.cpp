// Fuzzes the OBJ importer: any bytes are an OBJ file; bad input must be an InputError.
#include "anim/core/input_error.h"
#include "anim/import/mesh_io.h"
#include "tests/fuzz/fuzz_file_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    facefarm::anim::read_obj(fuzz_input_file(data, size, ".obj"));
  } catch (const facefarm::InputError&) {
  }
  return 0;
}
