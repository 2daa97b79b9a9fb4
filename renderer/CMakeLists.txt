# facefarm_render: everything that turns a scene and per-frame meshes into EXR frames,
# plus the farm logic; the facefarm executable is only main.cpp on top of it.
file(GLOB_RECURSE FACEFARM_RENDER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/trace/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/farm/*.cpp)
add_library(facefarm_render STATIC ${FACEFARM_RENDER_SOURCES})
target_include_directories(facefarm_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(facefarm_render PUBLIC facefarm_anim embree PNG::PNG Freetype::Freetype
  OpenEXR::OpenEXR TBB::tbb tomlplusplus::tomlplusplus fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(facefarm_render PUBLIC FACEFARM_VERSION="${PROJECT_VERSION}"
  FACEFARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(facefarm main.cpp)
target_link_libraries(facefarm PRIVATE facefarm_render CLI11::CLI11)
