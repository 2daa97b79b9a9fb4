# One GoogleTest executable per area folder (tests/<area>/*_test.cpp), so a slow or
# broken area does not hold the others; benchmarks live in tests/bench/.
include(GoogleTest)
# Measures shared by several areas' tests (tests/support/*.cpp).
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(facefarm_test_support STATIC ${support_sources})
target_link_libraries(facefarm_test_support PUBLIC facefarm_anim)
file(GLOB area_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${area_dirs})
  get_filename_component(area ${dir} NAME)
  if(NOT IS_DIRECTORY ${dir} OR area STREQUAL "bench" OR area STREQUAL "data")
    continue()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${area} ${sources})
  target_link_libraries(test_${area} PRIVATE facefarm_render facefarm_test_support PkgConfig::OIIO GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${area} PRIVATE
    FACEFARM_BINARY="$<TARGET_FILE:facefarm>"
    FACEFARM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    FACEFARM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_dependencies(test_${area} facefarm)
  gtest_discover_tests(test_${area} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${area}
    # The rig cache of the tests stays inside the build tree, not in the user's home.
    ENVIRONMENT FACEFARM_CACHE=${CMAKE_BINARY_DIR}/test-cache)
endforeach()

if(FACEFARM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(src ${bench_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE facefarm_render benchmark::benchmark)
  endforeach()
endif()

# Row 6's Cycles side of the skin: the Subsurface Radius that gives Cycles 3.4 facefarm's
# mean free paths (tests/bench/cycles_medium.py; no Blender needed).
add_test(NAME bench.CyclesRadiusGivesFacefarmsMeanFreePath
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/cycles_medium_test.py)
set_tests_properties(bench.CyclesRadiusGivesFacefarmsMeanFreePath PROPERTIES LABELS render TIMEOUT 60)

# Slurm end to end: the script starts a private single-node Slurm (own munge key and
# socket, ports, config and state under one temporary folder), submits a job array with
# `facefarm submit`, checks every frame was rendered once and the dependent job ran,
# and stops its daemons. Exit 77 (skipped) only without root or passwordless sudo.
add_test(NAME slurm.ArrayRendersEveryFrameOnceThenFinishes
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_array_test.sh $<TARGET_FILE:facefarm> ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(slurm.ArrayRendersEveryFrameOnceThenFinishes PROPERTIES
  LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600)

# scripts/face-api/attribute: greying the mouth of a rendered smile takes P(happy) away; a
# missing image is exit 2 with one line. Skipped (77) without Node or the classifier's packages.
add_test(NAME cli.AttributeOcclusionOfTheSmileDropsHappy
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/attribute_test.py $<TARGET_FILE:facefarm>
          ${PROJECT_SOURCE_DIR}/scripts ${PROJECT_SOURCE_DIR}/scenes)
set_tests_properties(cli.AttributeOcclusionOfTheSmileDropsHappy PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 600)

# Every script under scripts/ answers -h/--help with its usage, exit 0, without starting work.
add_test(NAME cli.EveryScriptAnswersHelpWithoutStartingWork
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/scripts_help_test.py ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(cli.EveryScriptAnswersHelpWithoutStartingWork PROPERTIES LABELS cli TIMEOUT 300)
