# libFuzzer targets of every reader of user input (FACEFARM_FUZZ=ON, clang only; built
# and run by scripts/fuzz in its own build folder). They link only the readers (the
# scene parser, frame ranges, and facefarm_anim), not the renderer, so the fuzz build
# compiles a third of the tree.
file(GLOB FACEFARM_SCENE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/renderer/scene/*.cpp)
add_library(facefarm_inputs STATIC ${FACEFARM_SCENE_SOURCES} ${PROJECT_SOURCE_DIR}/renderer/farm/frame_range.cpp)
target_include_directories(facefarm_inputs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(facefarm_inputs PUBLIC facefarm_anim tomlplusplus::tomlplusplus fmt::fmt)
foreach(target fuzz_scene fuzz_frame_range fuzz_obj fuzz_gltf fuzz_tables)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE facefarm_inputs)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
