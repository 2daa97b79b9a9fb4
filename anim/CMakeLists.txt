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

# The rig cache's code version: a hash of every source that the weights and the
# subdivision tables depend on, regenerated when one of them changes.
file(GLOB FACEFARM_RIG_CODE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rig/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/rig/*.h
     ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/core/*.h
     ${CMAKE_CURRENT_SOURCE_DIR}/model/bones.* ${CMAKE_CURRENT_SOURCE_DIR}/code_hash.cmake)
set(FACEFARM_RIG_CODE_HASH ${CMAKE_CURRENT_BINARY_DIR}/generated/anim/rig/rig_code_hash.h)
add_custom_command(
  OUTPUT ${FACEFARM_RIG_CODE_HASH}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${FACEFARM_RIG_CODE}" -DOUT=${FACEFARM_RIG_CODE_HASH}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/code_hash.cmake
  DEPENDS ${FACEFARM_RIG_CODE}
  COMMENT "Hashing the rig sources for the rig cache key" VERBATIM)

add_library(facefarm_anim STATIC ${FACEFARM_ANIM_SOURCES} ${FACEFARM_EMBEDDED_DATA} ${FACEFARM_RIG_CODE_HASH})
target_include_directories(facefarm_anim PUBLIC ${PROJECT_SOURCE_DIR} ${OSD_INCLUDE})
target_include_directories(facefarm_anim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(facefarm_anim PUBLIC tomlplusplus::tomlplusplus fmt::fmt ${OSD_CPU} TBB::tbb)
