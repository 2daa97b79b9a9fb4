// Fuzzes the glTF importer: inputs starting with "glTF" are read as binary .glb, the
// rest as .gltf JSON; bad input must be an InputError.
#include <cstring>

#include "anim/core/input_error.h"
#include "anim/import/mesh_io.h"
#include "tests/fuzz/fuzz_file_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  try {
    facefarm::anim::read_gltf(fuzz_input_file(data, size, binary ? ".glb" : ".gltf"));
  } catch (const facefarm::InputError&) {
  }
  return 0;
}
