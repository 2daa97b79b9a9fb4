# facefarm_anim: the face and its animation, from scene sections to a triangle
# mesh per frame. Never links Embree or anything from renderer/.
# One folder per subsystem: core (small shared types), model (the paper's trajectory
# model and its tables), head (the built-in head generator), import (OBJ/glTF in,
# OBJ out), rig (bones' skin weights, skinning, subdivision, the per-frame pipeline).
file(GLOB_RECURSE FACEFARM_ANIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# The AU and emotion tables are compiled into the library, so the binary works from
# any folder; users replace them with a scene key instead of editing the install.
file(GLOB FACEFARM_ANIM_DATA CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/*.toml)
set(FACEFARM_EMBEDDED_DATA ${CMAKE_CURRENT_BINARY_DIR}/embedded_data.cpp)
add_custom_command(
  OUTPUT ${FACEFARM_EMBEDDED_DATA}
  COMMAND ${CMAKE_COMMAND} -DOUT=${FACEFARM_EMBEDDED_DATA}
          -DDATA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_data.cmake
  DEPENDS ${FACEFARM_ANIM_DATA} ${CMAKE_CURRENT_SOURCE_DIR}/embed_data.cmake
  COMMENT "Embedding anim/data tables")

add_library(facefarm_anim STATIC ${FACEFARM_ANIM_SOURCES} ${FACEFARM_EMBEDDED_DATA})
target_include_directories(facefarm_anim PUBLIC ${PROJECT_SOURCE_DIR} ${OSD_INCLUDE})
target_link_libraries(facefarm_anim PUBLIC tomlplusplus::tomlplusplus fmt::fmt ${OSD_CPU} TBB::tbb)
target_compile_definitions(facefarm_anim PUBLIC FACEFARM_ANIM_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
